"""``taskkb migrate``: a KB of the earlier owlready2/SQLite format comes across whole.

``tests/fixtures/old-kb.sqlite3.gz`` was written by the previous store (commit 5d69c27) with
the extension ontology: every seed structure saved by alice, then "patrol the lab" replaced and
"sound the alert" deleted by bob, a task graph learned from one demonstration and a triple
inserted by a SPARQL update.
"""

import gzip
import subprocess
import sys

import pytest

from kb import KnowledgeBase, examples
from kb.migrate import migrate
from ontology.errors import KBFileError
from tests.conftest import FIXTURES


@pytest.fixture
def old(tmp_path):
    path = tmp_path / "old.sqlite3"
    path.write_bytes(gzip.decompress((FIXTURES / "old-kb.sqlite3.gz").read_bytes()))
    return path


def test_every_structure_version_and_provenance_record_comes_across(old, tmp_path):
    before = old.read_bytes()
    counts = migrate(old, tmp_path / "new")
    assert old.read_bytes() == before  # the old file is never written
    assert counts["structures"] == 8 and counts["versions"] == 2
    with KnowledgeBase.open(tmp_path / "new", ontology=FIXTURES / "extension.ttl") as kb:
        for make in examples.ALL.values():
            s = make()
            if s.label == "sound the alert":
                assert not kb.exists(s.label)
                continue
            assert kb.load(s.label, kind="graph" if s.kind == "graph" else None) == s
        assert [(v.number, v.reason, v.agent) for v in kb.versions("patrol the lab")] == \
            [(1, "replaced", "alice"), (2, "current", "bob")]
        assert [(v.number, v.reason) for v in kb.versions("sound the alert")] == [(1, "deleted")]
        assert kb.load_version("sound the alert", 1) == examples.sound_the_alert()
        assert kb.provenance("patrol the lab").agent == "bob"
        assert kb.values("SELECT ?l WHERE { kb:kevin rdfs:label ?l }") == [["Kevin"]]
        assert kb.class_info("Mop").parents == ("Clean",)  # the extension came along
        # each structure in its own graph, as the new layout has it
        assert kb.values('SELECT ?g WHERE { GRAPH ?g { ?g rdfs:label "patrol the lab" } }') == \
            [["http://taskkb.org/kb/activity/patrol-the-lab"]]


def test_the_command_converts_and_opening_the_old_file_names_it(old, tmp_path):
    with pytest.raises(KBFileError, match="taskkb migrate"):
        KnowledgeBase.open(old)
    r = subprocess.run([sys.executable, "-m", "service.cli", "migrate", str(old),
                        str(tmp_path / "new")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "8 structures, 2 earlier versions" in r.stdout
    r = subprocess.run([sys.executable, "-m", "service.cli", "migrate", str(old),
                        str(tmp_path / "new")], capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and r.stderr.count("\n") == 1 and "already exists" in r.stderr


def test_a_file_that_is_not_an_old_kb_is_refused(tmp_path):
    other = tmp_path / "notes.sqlite3"
    other.write_bytes(b"not a database")
    with pytest.raises(KBFileError, match="not a taskkb knowledge base of the earlier"):
        migrate(other, tmp_path / "new")
    assert not (tmp_path / "new").exists()
