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
