"""kb.execute(): results as rdflib terms, engine-serialised answers, and time limits.

A time limit needs a store that can stop a query: a KB opened through a store process of its
own (``KnowledgeBase.serve``, what the HTTP service uses) or a SPARQL server. The in-process
embedded store runs a query to its end (pyoxigraph cannot cancel one).
"""

import json
import time

import pytest
from rdflib import Literal, URIRef

from kb import KnowledgeBase, examples
from kb.sparql import SparqlResult, SparqlTimeout
from ontology.errors import SparqlError

TK = "http://taskkb.org/ontology#"
XSD = "http://www.w3.org/2001/XMLSchema#"
DATA = ('INSERT DATA { kb:x rdfs:label "hallo"@de ; tk:n 5 ; tk:f 1.5 ; tk:b true ; '
        'tk:d "2020-01-01"^^xsd:date ; tk:s "plain" ; tk:r kb:y }')
RUNAWAY = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . ?j ?k ?l }"


@pytest.fixture
def store(kb):
    kb.save(examples.patrol_the_lab())
    kb.sparql(DATA)
    return kb


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """A KB kept by a store process with a 1 s limit, as the HTTP service keeps its own."""
    with KnowledgeBase.serve(tmp_path_factory.mktemp("served") / "kb", timeout_s=1) as kb:
        kb.sparql(DATA)
        yield kb


def test_select_terms_keep_datatypes_and_language_tags(store):
    result = store.execute("SELECT ?p ?o WHERE { kb:x ?p ?o }")
    assert result.form == "SELECT" and result.vars == ["p", "o"]
    got = {str(p): o for p, o in result.rows}
    assert got["http://www.w3.org/2000/01/rdf-schema#label"] == Literal("hallo", lang="de")
    assert got[TK + "n"] == Literal(5)
    assert got[TK + "f"].datatype == URIRef(XSD + "decimal") and str(got[TK + "f"]) == "1.5"
    assert got[TK + "b"] == Literal(True)
    assert got[TK + "d"] == Literal("2020-01-01", datatype=URIRef(XSD + "date"))
    assert got[TK + "s"] == Literal("plain") and got[TK + "s"].datatype is None
    assert got[TK + "r"] == URIRef("http://taskkb.org/kb/y")


def test_ask_construct_and_update(store):
    assert store.execute("ASK { kb:x tk:n 5 }") == SparqlResult("ASK", boolean=True)
    assert store.execute("ASK { kb:x tk:n 6 }").boolean is False
    graph = store.execute("CONSTRUCT { kb:x ?p ?o } WHERE { kb:x ?p ?o }").graph
    assert len(graph) == 7 and graph.namespace_manager.store.namespace("tk") is not None
    assert store.execute("DELETE DATA { kb:x tk:n 5 }").form == "UPDATE"
    assert store.sparql("ASK { kb:x tk:n 5 }") is False


@pytest.mark.parametrize("query,where", [
    ("SELECT ?x WHERE { ?x ?y }", "line 1, column"),
    ("SELECT ?x\nWHERE {\n  ?x a tk:Task .\n  FILTER( }", "line 4, column"),
])
def test_malformed_query_names_the_position_in_the_users_text(store, query, where):
    with pytest.raises(SparqlError, match=where):
        store.execute(query)


def test_answers_serialised_by_the_engine(store):
    body = store.execute_serialized("SELECT ?o WHERE { kb:x tk:n ?o }",
                                    "application/sparql-results+json")
    assert json.loads(body)["results"]["bindings"] == [
        {"o": {"type": "literal", "value": "5", "datatype": XSD + "integer"}}]
    csv = store.execute_serialized("SELECT ?o WHERE { kb:x tk:n ?o }", "text/csv")
    assert csv.decode().splitlines() == ["o", "5"]
    ttl = store.execute_serialized("CONSTRUCT { kb:x tk:n ?o } WHERE { kb:x tk:n ?o }",
                                   "text/turtle")
    assert b"<http://taskkb.org/kb/x>" in ttl and b"5" in ttl


def test_a_runaway_query_stops_at_the_store_process_limit(served):
    started = time.monotonic()
    with pytest.raises(SparqlTimeout, match="time limit") as err:
        served.execute(RUNAWAY, timeout=1)
    assert time.monotonic() - started < 5
    assert err.value.status_code == 503 and isinstance(err.value, SparqlError)
    # the store process answers the next request at once
    assert served.execute("ASK { kb:x tk:n 5 }", timeout=1).boolean is True


def test_runs_without_a_limit(store):
    assert store.execute("SELECT ?o WHERE { kb:x tk:n ?o }").rows == [[Literal(5)]]
