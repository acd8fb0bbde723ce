"""``kb.sparql.execute``: results as rdflib terms and the per-query time limit (issue 6)."""

from __future__ import annotations

import sys
import time
from decimal import Decimal

import pytest
from rdflib import Literal, URIRef

from kb import examples
from kb.sparql import SparqlResult, SparqlTimeout, execute
from ontology.errors import SparqlError

TK = "http://taskkb.org/ontology#"
XSD = "http://www.w3.org/2001/XMLSchema#"
DATA = ('INSERT DATA { kb:x rdfs:label "hallo"@de ; tk:n 5 ; tk:f 1.5 ; tk:b true ; '
        'tk:d "2020-01-01"^^xsd:date ; tk:s "plain" ; tk:r kb:y }')
RUNAWAY = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }"


@pytest.fixture
def store(kb):
    kb.save(examples.patrol_the_lab())
    kb.sparql(DATA)
    return kb


def test_select_terms_keep_datatypes_and_language_tags(store):
    result = execute(store, "SELECT ?p ?o WHERE { kb:x ?p ?o }")
    assert result.form == "SELECT" and result.vars == ["p", "o"]
    got = {str(p): o for p, o in result.rows}
    assert got["http://www.w3.org/2000/01/rdf-schema#label"] == Literal("hallo", lang="de")
    assert got[TK + "n"] == Literal(5)
    assert got[TK + "f"].datatype == URIRef(XSD + "decimal") and got[TK + "f"].toPython() == \
        pytest.approx(1.5)
    assert got[TK + "b"] == Literal(True)
    assert got[TK + "d"] == Literal("2020-01-01", datatype=URIRef(XSD + "date"))
    assert got[TK + "s"] == Literal("plain") and got[TK + "s"].datatype is None
    assert got[TK + "r"] == URIRef("http://taskkb.org/kb/y")


def test_terms_follow_the_same_rows_and_order_as_kb_sparql(store):
    for query in ("SELECT ?p ?o WHERE { kb:x ?p ?o } ORDER BY ?o",
                  "SELECT ?p ?o WHERE { kb:x ?p ?o } ORDER BY DESC(?p) LIMIT 3",
                  'SELECT ?i ?a WHERE { ?t rdfs:label "patrol the lab" ; tk:hasItem ?i . '
                  'OPTIONAL { ?i tk:activityLabel ?a } }',
                  "SELECT ?o WHERE { kb:x ?p ?o MINUS { kb:x tk:n ?o } }"):  # the last: rdflib
        values = [[None if v is None else str(v) if isinstance(v, str) else v for v in row]
                  for row in store.sparql(query)]
        assert [[plain(t) for t in row] for row in execute(store, query).rows] == values, query


def plain(term):
    """A term as kb.sparql's rows hold it."""
    if term is None or isinstance(term, URIRef):
        return None if term is None else str(term)
    value = term.toPython()
    if isinstance(value, Decimal):
        return float(value)
    return str(value) if isinstance(value, Literal) else value


def test_ask_construct_and_update(store):
    assert execute(store, "ASK { kb:x tk:n 5 }") == SparqlResult("ASK", boolean=True)
    assert execute(store, "ASK { kb:x tk:n 6 }").boolean is False
    graph = execute(store, "CONSTRUCT { kb:x ?p ?o } WHERE { kb:x ?p ?o }").graph
    assert len(graph) == 7 and graph.namespace_manager.store.namespace("tk") is not None
    assert execute(store, "DELETE DATA { kb:x tk:n 5 }", timeout=5).form == "UPDATE"
    assert store.sparql("ASK { kb:x tk:n 5 }") is False


def test_malformed_query_is_a_positioned_sparql_error(store):
    with pytest.raises(SparqlError, match="line 1, column"):
        execute(store, "SELECT ?x WHERE { ?x ?y }", timeout=5)


@pytest.mark.parametrize("query", [
    RUNAWAY,  # native engine: stopped by SQLite's progress handler
    "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i MINUS { ?a ?b ?i } }",  # rdflib
    "CONSTRUCT { ?a ?b ?i } WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }",
])
def test_a_runaway_query_stops_at_its_time_limit(store, query):
    tracer = sys.gettrace()
    started = time.monotonic()
    with pytest.raises(SparqlTimeout, match="time limit of 0.2 s") as err:
        execute(store, query, timeout=0.2)
    assert 0.2 <= time.monotonic() - started < 3
    assert err.value.status_code == 503 and isinstance(err.value, SparqlError)
    assert sys.gettrace() is tracer  # the guard is gone again
    assert store.world.graph.db.execute("SELECT 1").fetchone() == (1,)  # no handler left
    assert execute(store, "ASK { kb:x tk:n 5 }", timeout=0.2).boolean is True


def test_a_runaway_update_is_rolled_back(store):
    before = store.triple_count()
    with pytest.raises(SparqlTimeout):
        execute(store, "INSERT { ?a tk:seen ?i } WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }",
                timeout=0.2)
    assert store.triple_count() == before
    assert store.sparql("ASK { ?a tk:seen ?b }") is False


def test_runs_without_a_limit(store):
    assert execute(store, "SELECT ?o WHERE { kb:x tk:n ?o }").rows == [[Literal(5)]]
