"""kb.sparql(): SPARQL 1.1 with standard semantics over the KB's dataset (Oxigraph's engine).

The regressions of issue 12 (wrong answers the earlier native/rdflib router gave silently) are
here by name; the W3C suite itself runs in tests/kb/test_w3c_sparql.py.
"""

from decimal import Decimal

import pytest
from rdflib import BNode, Graph, Literal, URIRef
from rdflib import namespace as _ns

from kb import KnowledgeBase, examples
from kb.codec import IRI
from ontology.errors import SparqlError

TK = "http://taskkb.org/ontology#"
KB = "http://taskkb.org/kb/"


@pytest.fixture
def stocked(kb):
    for make in examples.ALL.values():
        kb.save(make())
    return kb


def test_select_rows_are_rdf_terms_with_a_plain_view_beside(stocked):
    q = 'SELECT ?t ?n WHERE { ?t rdfs:label "talk about the robots" ; tk:maxNumTries ?n }'
    assert stocked.sparql(q) == [[URIRef(KB + "activity/talk-about-the-robots"),
                                  Literal(2)]]
    values = stocked.values(q)
    assert values == [[KB + "activity/talk-about-the-robots", 2]]
    assert isinstance(values[0][0], IRI) and isinstance(values[0][1], int)


def test_datatypes_and_language_tags_are_kept(kb):
    kb.sparql('INSERT DATA { kb:x tk:n 5 ; tk:d 1.50 ; tk:l "hallo"@de ; tk:s "plain" ; '
              'tk:f "2.5"^^xsd:float }')
    rows = dict((str(p)[len(TK):], o) for p, o in kb.sparql("SELECT ?p ?o WHERE { kb:x ?p ?o }"))
    assert rows["n"] == Literal("5", datatype=_ns.XSD.integer)
    assert rows["d"].datatype == _ns.XSD.decimal and rows["d"].toPython() == Decimal("1.50")
    assert rows["l"].language == "de" and str(rows["l"]) == "hallo"
    assert rows["s"] == Literal("plain") and rows["s"].datatype is None
    assert rows["f"].datatype == _ns.XSD.float


def test_select_with_names(stocked):
    names, rows = stocked.sparql_select("SELECT ?c ?l WHERE { ?c rdfs:subClassOf tk:Clean ; "
                                        "rdfs:label ?l } ORDER BY ?l")
    assert names == ["c", "l"]
    assert rows == [[TK + "Sweep", "sweep"], [TK + "Wipe", "wipe"]]


def test_two_hop_join_through_task_items(stocked):
    rows = stocked.values('SELECT ?a WHERE { ?t rdfs:label "sound the alert" ; tk:hasItem ?i . '
                          '?i tk:activityLabel ?a }')
    assert sorted(r[0] for r in rows) == ["say", "say"]


def test_subclass_path(stocked):
    rows = stocked.values("SELECT ?c WHERE { ?c rdfs:subClassOf* tk:RemoveSomething }")
    assert {r[0][len(TK):] for r in rows} == {"RemoveSomething", "Clean", "Wipe", "Sweep",
                                              "Unwrap"}


def test_ask(stocked):
    assert stocked.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Clean }") is True
    assert stocked.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Unwrap }") is False


def test_construct_and_describe(stocked):
    g = stocked.sparql("CONSTRUCT { ?c rdfs:subClassOf tk:Clean } WHERE "
                       "{ ?c rdfs:subClassOf tk:Clean }")
    assert isinstance(g, Graph) and len(g) == 2
    d = stocked.sparql("DESCRIBE tk:Wipe")
    assert (URIRef(TK + "Wipe"), None, None) in d


def test_update_is_applied_and_persisted(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        kb.sparql('INSERT DATA { kb:kevin a tk:Person ; rdfs:label "Kevin" }')
        kb.sparql('INSERT { ?p tk:text "seen" } WHERE { ?p a tk:Person }')
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.values('SELECT ?l ?t WHERE { kb:kevin rdfs:label ?l ; tk:text ?t }') == \
            [["Kevin", "seen"]]
        kb.sparql("DELETE WHERE { kb:kevin ?p ?o }")
        assert kb.sparql("ASK { kb:kevin ?p ?o }") is False


def test_update_to_tbox_is_seen_by_class_tables(kb):
    kb.sparql('INSERT DATA { tk:Scrub a owl:Class ; rdfs:subClassOf tk:Clean ; '
              'rdfs:label "scrub" }')
    assert kb.class_info("Scrub").parents == ("Clean",)


def test_unknown_iris_answer_empty_not_error(kb):
    assert kb.sparql("SELECT ?x WHERE { ?x a tk:NoSuchClass }") == []


@pytest.mark.parametrize("query,where", [
    ("SELECT ?x WHERE { ?x ?y }", "line 1, column"),
    ("SELECT ?x\nWHERE {\n  ?x a tk:Task .\n  FILTER( }", "line 4"),
    ("INSERT DATA { kb:x rdfs:label }", "malformed SPARQL"),
    ("FETCH ?x", "malformed SPARQL"),
    ("   ", "empty SPARQL query"),
])
def test_malformed_queries_name_position(kb, query, where):
    before = kb.triple_count()
    with pytest.raises(SparqlError, match=where):
        kb.sparql(query)
    assert kb.triple_count() == before


def test_prefixes_may_also_be_declared(kb):
    q = "PREFIX tk: <http://taskkb.org/ontology#>\nASK { tk:Wipe rdfs:subClassOf tk:Clean }"
    assert kb.sparql(q) is True
    q = "PREFIX t: <http://taskkb.org/ontology#> SELECT ?c WHERE { ?c rdfs:subClassOf t:Clean }"
    assert len(kb.sparql(q)) == 2


def test_stored_structures_carry_a_timestamp(kb):
    kb.save(examples.sound_the_alert())
    (row,) = kb.values('SELECT ?d WHERE { ?t rdfs:label "sound the alert" ; tk:createdAt ?d }')
    import datetime
    assert isinstance(row[0], datetime.datetime)


def test_comments_and_hashes_inside_strings_and_iris(kb):
    q = ("# the cleaning activities\nSELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean . "
         "?c rdfs:label ?l FILTER(?l != \"a # in a string\") } # done")
    assert sorted(r[0] for r in kb.values(q)) == [TK + "Sweep", TK + "Wipe"]
    assert kb.sparql("# c\nASK { ?c rdfs:subClassOf tk:Clean } # x") is True


# ------------------------------------------------------------------ issue 12's wrong answers

def test_delete_template_with_variables_unbound_in_where_deletes_nothing(kb):
    kb.sparql("PREFIX foaf: <http://xmlns.com/foaf/0.1/> INSERT DATA { kb:a foaf:knows kb:b . "
              "kb:b foaf:name 'B' ; foaf:age 3 }")
    kb.sparql("PREFIX foaf: <http://xmlns.com/foaf/0.1/> "
              "DELETE { ?s ?p ?o } WHERE { kb:a foaf:knows ?s }")
    assert len(kb.sparql("SELECT * WHERE { kb:b ?p ?o }")) == 2


def test_order_by_every_key_in_turn(kb):
    kb.sparql("INSERT DATA { kb:s1 tk:p 2 . kb:s1 tk:q 1 . kb:s2 tk:p 1 }")
    rows = kb.values("SELECT ?s ?p ?o WHERE { ?s ?p ?o FILTER(?s IN (kb:s1, kb:s2)) } "
                     "ORDER BY ?s ?p ?o")
    assert rows == [[KB + "s1", TK + "p", 2], [KB + "s1", TK + "q", 1], [KB + "s2", TK + "p", 1]]
    rows = kb.values("SELECT ?c WHERE { ?c rdfs:subClassOf tk:RemoveSomething } "
                     "ORDER BY DESC(?c)")
    assert [r[0][len(TK):] for r in rows] == ["Unwrap", "Clean"]


def test_sum_and_avg_of_decimals_stay_decimal(kb):
    kb.sparql("INSERT DATA { kb:a tk:v 1.1 . kb:b tk:v 2.2 }")
    (total, mean), = kb.sparql("SELECT (SUM(?v) AS ?t) (AVG(?v) AS ?m) WHERE { ?x tk:v ?v }")
    assert total.datatype == _ns.XSD.decimal and total.toPython() == Decimal("3.3")
    assert mean.datatype == _ns.XSD.decimal and mean.toPython() == Decimal("1.65")


def test_bind_of_an_unbound_variable_does_not_multiply_rows(kb):
    kb.sparql("INSERT DATA { kb:a tk:v 1 . kb:b tk:v 2 }")
    rows = kb.sparql("SELECT ?x ?z WHERE { ?x tk:v ?v BIND(?nothing AS ?z) }")
    assert len(rows) == 2 and all(r[1] is None for r in rows)


def test_the_outer_projection_of_a_subquery_is_kept(kb):
    kb.sparql("INSERT DATA { kb:a tk:v 1 }")
    result = kb.execute("SELECT ?x WHERE { { SELECT * WHERE { ?x tk:v ?y } } }")
    assert result.vars == ["x"] and result.rows == [[URIRef(KB + "a")]]


def test_optional_answers_iris_not_internal_ids(kb):
    kb.sparql("INSERT DATA { kb:a tk:link kb:o . kb:o tk:next kb:p }")
    rows = kb.sparql("SELECT ?o ?o2 WHERE { kb:a tk:link ?o OPTIONAL { ?o ?p2 ?o2 } }")
    assert rows == [[URIRef(KB + "o"), URIRef(KB + "p")]]


def test_graph_from_with_and_the_graph_management_updates(kb):
    kb.sparql("INSERT DATA { GRAPH <urn:g1> { kb:a tk:v 1 } GRAPH <urn:g2> { kb:b tk:v 2 } }")
    assert kb.values("SELECT ?x WHERE { GRAPH <urn:g1> { ?x tk:v ?v } }") == [[KB + "a"]]
    assert kb.values("SELECT ?x FROM <urn:g2> WHERE { ?x tk:v ?v }") == [[KB + "b"]]
    assert kb.values("SELECT ?g FROM NAMED <urn:g1> WHERE { GRAPH ?g { ?s ?p ?o } }") == \
        [["urn:g1"]]
    kb.sparql("WITH <urn:g1> INSERT { ?x tk:w 9 } WHERE { ?x tk:v 1 }")
    assert kb.sparql("ASK { GRAPH <urn:g1> { kb:a tk:w 9 } }") is True
    kb.sparql("COPY <urn:g1> TO <urn:g3> ; MOVE <urn:g2> TO <urn:g4> ; ADD <urn:g1> TO <urn:g4>")
    assert len(kb.sparql("SELECT * WHERE { GRAPH <urn:g4> { ?s ?p ?o } }")) == 3
    assert kb.sparql("ASK { GRAPH <urn:g2> { ?s ?p ?o } }") is False
    kb.sparql("CLEAR GRAPH <urn:g3> ; DROP GRAPH <urn:g4>")
    assert kb.sparql("ASK { GRAPH <urn:g3> { ?s ?p ?o } }") is False
    assert {"urn:g4", "urn:g2"}.isdisjoint(kb.graph_names())


def test_a_query_without_a_dataset_sees_the_union_and_graph_names_the_structures(stocked):
    rows = stocked.values('SELECT ?g WHERE { GRAPH ?g { ?g rdfs:label "patrol the lab" } }')
    assert rows == [[KB + "activity/patrol-the-lab"]]
    assert stocked.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Clean }") is True
    # with a dataset of its own, only that: the TBox is not in an unrelated graph
    assert stocked.sparql("ASK FROM <urn:none> { tk:Wipe rdfs:subClassOf tk:Clean }") is False
    assert stocked.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Clean }",
                          default_graph_uri=["http://taskkb.org/ontology"]) is True


def test_an_update_without_graph_writes_the_default_graph(stocked):
    stocked.sparql('INSERT DATA { kb:note rdfs:label "a note" }')
    assert stocked.sparql("ASK { kb:note ?p ?o }", default_graph_uri=[], named_graph_uri=[]) \
        is False  # an empty dataset
    # the stored structures are in named graphs: an update reaches them with GRAPH or WITH
    root = KB + "activity/patrol-the-lab"
    stocked.sparql(f"DELETE WHERE {{ <{root}> tk:createdAt ?d }}")  # default graph: no match
    assert stocked.sparql(f"ASK {{ <{root}> tk:createdAt ?d }}") is True
    stocked.sparql(f"WITH <{root}> DELETE {{ <{root}> tk:createdAt ?d }} "
                   f"WHERE {{ <{root}> tk:createdAt ?d }}")
    assert stocked.sparql(f"ASK {{ <{root}> tk:createdAt ?d }}") is False


def test_protocol_using_parameters_on_updates(kb):
    kb.sparql("INSERT DATA { GRAPH <urn:src> { kb:a tk:v 1 } }")
    kb.sparql("INSERT { GRAPH <urn:dst> { ?x tk:copied true } } WHERE { ?x tk:v 1 }",
              using_graph_uri=["urn:src"])
    assert kb.sparql("ASK { GRAPH <urn:dst> { kb:a tk:copied true } }") is True
    with pytest.raises(SparqlError, match="own USING or WITH"):
        kb.sparql("WITH <urn:src> DELETE { ?x tk:v 1 } WHERE { ?x tk:v 1 }",
                  using_graph_uri=["urn:src"])


def test_blank_nodes_come_back_as_blank_nodes(kb):
    kb.sparql("INSERT DATA { kb:a tk:has [ tk:v 1 ] }")
    (b,), = kb.sparql("SELECT ?b WHERE { kb:a tk:has ?b }")
    assert isinstance(b, BNode)


def test_a_failed_update_changes_nothing(kb):
    before = kb.triple_count()
    with pytest.raises(SparqlError):
        kb.sparql("INSERT DATA { kb:q tk:v 1 } ; CREATE GRAPH <urn:twice> ; "
                  "CREATE GRAPH <urn:twice>")
    assert kb.triple_count() == before and kb.sparql("ASK { kb:q ?p ?o }") is False
