"""Import and export of the whole KB: Turtle and RDF/XML round trips, merge rules, bad files."""

import pytest

from kb import KnowledgeBase, examples
from ontology.errors import OntologyError
from tests.conftest import FIXTURES


@pytest.mark.parametrize("fmt,suffix", [("turtle", ".ttl"), ("xml", ".owl")])
def test_export_import_round_trip(tmp_path, fmt, suffix):
    src, dst = tmp_path / "a.sqlite3", tmp_path / "b.sqlite3"
    with KnowledgeBase.open(src, ontology=FIXTURES / "extension.ttl") as kb:
        for make in examples.ALL.values():
            kb.save(make())
        exported = tmp_path / f"kb{suffix}"
        exported.write_bytes(kb.export(fmt))
        n_src = kb.triple_count()
    with KnowledgeBase.open(dst) as kb:
        seen = []
        kb.import_file(exported, progress=lambda done, total: seen.append((done, total)))
        assert seen and seen[-1][0] == seen[-1][1]
        for make in examples.ALL.values():
            s = make()
            assert kb.load(s.label, kind="graph" if s.kind == "graph" else None) == s
        assert kb.class_info("Mop").parents == ("Clean",)  # extension terms came along
        assert kb.triple_count() == n_src
        # importing the same file again changes nothing
        kb.import_file(exported)
        assert kb.triple_count() == n_src


def test_import_replaces_structures_whole(tmp_path):
    with KnowledgeBase.open(tmp_path / "a.sqlite3") as kb:
        kb.save(examples.give_the_qrio_tour())
        export = tmp_path / "tour.ttl"
        export.write_bytes(kb.export("turtle"))
    with KnowledgeBase.open(tmp_path / "b.sqlite3") as kb:
        other = examples.sound_the_alert()
        other.label = "give the QRIO tour"
        kb.save(other)
        kb.import_file(export)
        assert kb.load("give the QRIO tour") == examples.give_the_qrio_tour()


def test_malformed_import_changes_nothing(kb, kb_path, tmp_path):
    kb.save(examples.patrol_the_lab())
    before = kb.triple_count()
    with pytest.raises(OntologyError, match="malformed.ttl"):
        kb.import_file(FIXTURES / "malformed.ttl")
    assert kb.triple_count() == before
    assert kb.load("patrol the lab") == examples.patrol_the_lab()


def test_export_rejects_unknown_format(kb):
    from ontology.errors import ValidationError
    with pytest.raises(ValidationError, match="'json'"):
        kb.export("json")
