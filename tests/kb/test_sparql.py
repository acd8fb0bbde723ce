"""kb.sparql(): full SPARQL 1.1 over the store, native engine first, rdflib for the rest."""

import pytest
from rdflib import Graph, URIRef

from kb import KnowledgeBase, examples
from kb.codec import IRI
from ontology.errors import SparqlError

TK = "http://taskkb.org/ontology#"


@pytest.fixture
def stocked(kb):
    for make in examples.ALL.values():
        kb.save(make())
    return kb


def test_select_rows_are_plain_values(stocked):
    rows = stocked.sparql('SELECT ?t ?n WHERE { ?t rdfs:label "talk about the robots" ; '
                          'tk:maxNumTries ?n }')
    assert rows == [["http://taskkb.org/kb/activity/talk-about-the-robots", 2]]
    assert isinstance(rows[0][0], IRI) and isinstance(rows[0][1], int)


def test_select_with_names(stocked):
    names, rows = stocked.sparql_select("SELECT ?c ?l WHERE { ?c rdfs:subClassOf tk:Clean ; "
                                        "rdfs:label ?l } ORDER BY ?l")
    assert names == ["c", "l"]
    assert rows == [[TK + "Sweep", "sweep"], [TK + "Wipe", "wipe"]]


def test_two_hop_join_through_task_items(stocked):
    rows = stocked.sparql('SELECT ?a WHERE { ?t rdfs:label "sound the alert" ; tk:hasItem ?i . '
                          '?i tk:activityLabel ?a }')
    assert sorted(r[0] for r in rows) == ["say", "say"]


def test_subclass_path(stocked):
    rows = stocked.sparql("SELECT ?c WHERE { ?c rdfs:subClassOf* tk:RemoveSomething }")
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


def test_minus_falls_back_to_rdflib(stocked):
    rows = stocked.sparql("SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean . "
                          "MINUS { ?c rdfs:label \"sweep\" } }")
    assert rows == [[TK + "Wipe"]]


def test_update_is_applied_and_persisted(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        kb.sparql('INSERT DATA { kb:kevin a tk:Person ; rdfs:label "Kevin" }')
        kb.sparql('INSERT { ?p tk:text "seen" } WHERE { ?p a tk:Person }')
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.sparql('SELECT ?l ?t WHERE { kb:kevin rdfs:label ?l ; tk:text ?t }') == \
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


def test_order_by_follows_sparql_not_internal_ids(kb):
    """owlready2 orders IRIs by storid; the router re-sorts plain-variable ORDER BY."""
    rows = kb.sparql("SELECT ?c WHERE { ?c rdfs:subClassOf tk:Behavior } ORDER BY ?c")
    names = [r[0] for r in rows]
    assert names == sorted(names) and len(names) > 5
    rows = kb.sparql("SELECT ?c WHERE { ?c rdfs:subClassOf tk:RemoveSomething } "
                     "ORDER BY DESC(?c)")
    assert [r[0][len(TK):] for r in rows] == ["Unwrap", "Clean"]
    rows = kb.sparql("SELECT ?c ?l WHERE { ?c rdfs:subClassOf tk:Behavior ; rdfs:label ?l } "
                     "ORDER BY DESC(?l) LIMIT 2 OFFSET 1")
    labels = [r[1] for r in kb.sparql("SELECT ?c ?l WHERE { ?c rdfs:subClassOf tk:Behavior ; "
                                      "rdfs:label ?l }")]
    assert [r[1] for r in rows] == sorted(labels, reverse=True)[1:3]


def test_stored_structures_carry_a_timestamp(kb):
    kb.save(examples.sound_the_alert())
    (row,) = kb.sparql('SELECT ?d WHERE { ?t rdfs:label "sound the alert" ; tk:createdAt ?d }')
    import datetime
    assert isinstance(row[0], datetime.datetime)


def test_comments_stay_on_the_fast_engine(kb):
    q = ("# the cleaning activities\nSELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean . "
         "?c rdfs:label ?l FILTER(?l != \"a # in a string\") } # done")
    assert sorted(r[0] for r in kb.sparql(q)) == [TK + "Sweep", TK + "Wipe"]
    from kb.sparql import strip_comments
    # answered by owlready2's engine, not the fallback
    assert strip_comments(q) in kb._sparql._prepared
    assert kb.sparql("# c\nASK { ?c rdfs:subClassOf tk:Clean } # x") is True


def test_lookups_differing_only_in_a_literal_share_one_translation(kb):
    for make in (examples.sound_the_alert, examples.patrol_the_lab):
        kb.save(make())
    a = kb.sparql('SELECT ?t WHERE { ?t rdfs:label "sound the alert" }')
    b = kb.sparql('SELECT ?t WHERE { ?t rdfs:label "patrol the lab" }')
    assert a == [["http://taskkb.org/kb/activity/sound-the-alert"]]
    assert b == [["http://taskkb.org/kb/activity/patrol-the-lab"]]
    assert 'SELECT ?t WHERE { ?t rdfs:label ??1 }' in kb._sparql._prepared
    # a tagged literal stays in the text and still matches
    assert kb.sparql('SELECT ?c WHERE { ?c rdfs:label "wipe"@en }') == [[TK + "Wipe"]]
