"""The TBox is consistent under HermiT, and an inconsistent extension is refused by name."""

import io
import shutil

import owlready2
import pytest

from kb import KnowledgeBase
from ontology import TBOX_PATH
from ontology.errors import OntologyError
from tests.conftest import FIXTURES, file_digest

needs_java = pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs Java")


@needs_java
def test_tbox_classifies_under_hermit():
    world = owlready2.World()
    onto = world.get_ontology("http://taskkb.org/ontology#")
    onto.load(fileobj=io.BytesIO(TBOX_PATH.read_bytes()), format="rdfxml")
    with onto:
        owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    assert list(world.inconsistent_classes()) == []
    # the reasoner saw the hierarchy: Wipe is (inferred and asserted) below Activity
    wipe = onto.search_one(iri="*#Wipe")
    assert onto.search_one(iri="*#Activity") in wipe.ancestors()
    world.close()


@needs_java
def test_inconsistent_extension_is_refused_and_kb_untouched(kb_path):
    with KnowledgeBase.open(kb_path):
        pass
    before = file_digest(kb_path)
    with pytest.raises(OntologyError, match="inconsistent.owl"):
        KnowledgeBase.open(kb_path, ontology=FIXTURES / "inconsistent.owl")
    assert file_digest(kb_path) == before


def _screen(tmp_path, body: str):
    from ontology.consistency import reasoner_needed
    from ontology.loader import ontology_document
    path = tmp_path / "ext.ttl"
    path.write_text("@prefix tk: <http://taskkb.org/ontology#> .\n"
                    "@prefix ex: <http://example.org/ext#> .\n"
                    "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                    "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
                    "<http://example.org/ext> a owl:Ontology .\n" + body)
    return path, reasoner_needed(ontology_document(TBOX_PATH)[1], ontology_document(path)[1])


def test_a_taxonomy_extension_is_cleared_without_the_reasoner(tmp_path):
    """New classes below named classes on one chain, with labels: consistent by construction
    (ontology/consistency.py), so HermiT is not started."""
    path, reason = _screen(tmp_path, "ex:Mop a owl:Class ; rdfs:subClassOf tk:Wipe, tk:Clean ; "
                                     'rdfs:label "mop" .\n'
                                     "ex:WetMop a owl:Class ; rdfs:subClassOf ex:Mop .\n"
                                     'tk:Wipe rdfs:comment "annotated from outside" .\n')
    assert reason is None
    with KnowledgeBase.open(tmp_path / "kb", ontology=path) as kb:
        assert [p.rsplit("#", 1)[-1] for p in kb.class_info("WetMop").parents] == ["Mop"]


@pytest.mark.parametrize("body,why", [
    ("ex:Both a owl:Class ; rdfs:subClassOf tk:Activity, tk:PhysicalObject .\n", "one chain"),
    ("tk:Wipe rdfs:subClassOf tk:PhysicalObject .\n", "superclass"),
    ("ex:x a ex:Thingy .\n", "type"),
    ("ex:A a owl:Class ; owl:disjointWith tk:Activity .\n", "disjointWith"),
    ("ex:A a owl:Class ; rdfs:subClassOf [ a owl:Restriction ] .\n", "blank"),
    ("ex:P a owl:Class ; rdfs:subClassOf tk:Activity .\n"
     "ex:Q a owl:Class ; rdfs:subClassOf tk:PhysicalObject .\n"
     "ex:R a owl:Class ; rdfs:subClassOf ex:P, ex:Q .\n", "one chain"),  # met through two parents
    ("ex:A a owl:Class ; rdfs:subClassOf ex:B .\nex:B a owl:Class ; rdfs:subClassOf ex:A .\n",
     "each other"),
])
def test_anything_beyond_a_taxonomy_goes_to_the_reasoner(tmp_path, body, why):
    _path, reason = _screen(tmp_path, body)
    assert reason is not None and why in reason


def test_the_inconsistent_fixture_is_not_screened_past_the_reasoner():
    from ontology.consistency import reasoner_needed
    from ontology.loader import ontology_document
    assert reasoner_needed(ontology_document(TBOX_PATH)[1],
                           ontology_document(FIXTURES / "inconsistent.owl")[1]) is not None


@needs_java
def test_an_unsatisfiable_class_without_members_is_still_refused(tmp_path, kb_path):
    """Below two disjoint TBox classes, with no individual: consistent, but the class is
    unsatisfiable; the screen sends it to HermiT, which names it."""
    path, _reason = _screen(tmp_path, "ex:Both a owl:Class ; "
                                      "rdfs:subClassOf tk:Activity, tk:PhysicalObject .\n")
    with pytest.raises(OntologyError, match="Both"):
        KnowledgeBase.open(kb_path, ontology=path)
