"""The vocabulary module and the OWL file name the same terms, and every term is documented."""

import pytest
from rdflib import Graph, URIRef
from rdflib.namespace import OWL, RDF, RDFS

from ontology import TBOX_PATH, TK
from ontology import vocab

NS = vocab.NAMESPACE


@pytest.fixture(scope="module")
def tbox() -> Graph:
    return Graph().parse(TBOX_PATH, format="xml")


def _terms(graph: Graph, kind) -> set[str]:
    return {str(s)[len(NS):] for s in graph.subjects(RDF.type, kind) if str(s).startswith(NS)}


@pytest.mark.parametrize("kind,names", [
    (OWL.Class, vocab.CLASSES), (OWL.ObjectProperty, vocab.OBJECT_PROPERTIES),
    (OWL.DatatypeProperty, vocab.DATA_PROPERTIES),
    (OWL.AnnotationProperty, vocab.ANNOTATION_PROPERTIES)])
def test_vocab_matches_owl_file_both_ways(tbox, kind, names):
    assert _terms(tbox, kind) == set(names)
    assert len(names) == len(set(names)), "a term is listed twice"


def test_every_term_has_label_and_comment(tbox):
    missing = [t for t in vocab.TERMS
               if tbox.value(URIRef(TK[t]), RDFS.label) is None
               or tbox.value(URIRef(TK[t]), RDFS.comment) is None]
    assert missing == []


def test_closed_namespace_refuses_unknown_terms():
    assert TK.Wipe == NS + "Wipe"
    assert TK["UserDefinedProperty"] == NS + "UserDefinedProperty"
    with pytest.raises(AttributeError, match="tk:Wpie"):
        TK.Wpie


def test_contract_classes_present():
    for name in ("Activity", "Behavior", "Task", "TaskItem", "Todolist", "TaskGraph",
                 "BehaviorNetwork", "TaskMap", "PhysicalObject", "Location", "Property",
                 "UserDefinedProperty", "HasDestination", "IsInHand", "HasPosition",
                 "RemoveSomething", "Clean", "Wipe", "Sweep", "Unwrap", "Reach", "Take",
                 "Release", "PutSomethingSomewhere"):
        assert name in TK


def test_seed_taxonomy_shape(tbox):
    def parent(c):
        return {str(o)[len(NS):] for o in tbox.objects(URIRef(TK[c]), RDFS.subClassOf)}
    assert parent("Wipe") == {"Clean"} and parent("Sweep") == {"Clean"}
    assert parent("Clean") == {"RemoveSomething"} and parent("Unwrap") == {"RemoveSomething"}
    assert parent("RemoveSomething") == {"Activity"}
    assert parent("HasDestination") == {"UserDefinedProperty"}
    assert parent("UserDefinedProperty") == {"Property"}
    assert parent("Orange") == {"Fruit"}
