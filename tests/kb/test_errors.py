"""Bad input gets a clear error naming the file, term or position, and nothing stored changes."""

import sqlite3

import pytest

from kb import KnowledgeBase, TaskGraph, Transition, examples
from ontology.errors import (ConflictError, KBFileError, NotFoundError, OntologyError,
                             UnknownTermError, ValidationError)
from tests.conftest import FIXTURES, file_digest


def test_corrupt_kb_file(tmp_path):
    bad = tmp_path / "kb.sqlite3"
    bad.write_bytes(b"this is not a database at all" * 100)
    before = file_digest(bad)
    with pytest.raises(KBFileError, match="kb.sqlite3: not a taskkb knowledge base"):
        KnowledgeBase.open(bad)
    assert file_digest(bad) == before


def test_a_damaged_store_is_a_kb_file_error(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.patrol_the_lab())
    manifest = next(kb_path.glob("MANIFEST-*"))
    manifest.write_bytes(manifest.read_bytes()[:20])
    with pytest.raises(KBFileError, match=str(kb_path.name)):
        with KnowledgeBase.open(kb_path) as kb:
            kb.load("patrol the lab")


def test_foreign_sqlite_file(tmp_path):
    other = tmp_path / "app.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE users (name TEXT)")
    con.execute("INSERT INTO users VALUES ('kevin')")
    con.commit()
    con.close()
    before = file_digest(other)
    with pytest.raises(KBFileError, match="app.db.*not a taskkb knowledge base"):
        KnowledgeBase.open(other)
    assert file_digest(other) == before


def test_a_directory_of_other_files_is_not_a_kb(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(KBFileError, match="not a taskkb knowledge base"):
        KnowledgeBase.open(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_an_old_format_file_names_the_migrate_command(tmp_path):
    old = tmp_path / "old.sqlite3"
    con = sqlite3.connect(old)
    for table in ("quads", "objs", "datas", "resources", "ontologies", "store", "taskkb_meta"):
        con.execute(f"CREATE TABLE {table} (x)")
    con.commit()
    con.close()
    with pytest.raises(KBFileError, match=r"earlier owlready2/SQLite format; convert it with "
                                          r"`taskkb migrate .*old.sqlite3 NEW`"):
        KnowledgeBase.open(old)


@pytest.mark.parametrize("name,where", [("malformed.owl", r"malformed.owl:7:"),
                                        ("malformed.ttl", r"malformed.ttl:")])
def test_malformed_extension_names_file_and_line(kb_path, name, where):
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.sound_the_alert())
    before = file_digest(kb_path)
    with pytest.raises(OntologyError, match=where):
        KnowledgeBase.open(kb_path, ontology=FIXTURES / name)
    assert file_digest(kb_path) == before


def test_missing_extension_file(kb_path, tmp_path):
    with pytest.raises(OntologyError, match="nope.owl: no such file"):
        KnowledgeBase.open(kb_path, ontology=tmp_path / "nope.owl")
    assert not kb_path.exists()  # a failed open does not leave a new KB behind


def test_unknown_class_in_graph_changes_nothing(kb):
    kb.save(examples.cooking_graph())
    before = kb.triple_count()
    bad = TaskGraph("cooking", ["Reach", "Teleport"], [Transition("Reach", "Teleport")])
    with pytest.raises(UnknownTermError, match="'Teleport'"):
        kb.save(bad)
    assert kb.triple_count() == before
    assert kb.load("cooking", kind="graph") == examples.cooking_graph()


def test_near_miss_class_name_suggests():
    with KnowledgeBase.open() as kb:
        with pytest.raises(UnknownTermError, match="did you mean Wipe"):
            kb.class_info("Wipee")


def test_label_taken_by_another_kind(kb):
    kb.save(examples.talk_about_the_robots())
    task = examples.sound_the_alert()
    task.label = "talk about the robots"
    with pytest.raises(ConflictError, match="already used by a stored todolist"):
        kb.save(task)
    assert kb.load("talk about the robots") == examples.talk_about_the_robots()


def test_missing_activity(kb):
    with pytest.raises(NotFoundError, match="'dance'"):
        kb.load("dance")
    with pytest.raises(NotFoundError):
        kb.delete("dance")


def test_delete_removes_every_part(kb):
    baseline = kb.triple_count()
    kb.save(examples.set_the_table())
    kb.delete("set the table")
    assert not kb.exists("set the table")
    root = "http://taskkb.org/kb/activity/set-the-table"
    assert kb.values(f"SELECT ?s WHERE {{ ?s ?p ?o FILTER(?s = <{root}> || "
                     f"STRSTARTS(STR(?s), '{root}/')) }}") == []
    # what stays is the archived version (one subject, kb/history.py) and the agent
    (n_archive,) = kb.values("SELECT (COUNT(*) AS ?n) WHERE { ?v tk:versionOf ?r ; ?p ?o }")[0]
    (n_agent,) = kb.values("SELECT (COUNT(*) AS ?n) WHERE { ?a a prov:Agent ; ?p ?o }")[0]
    assert kb.triple_count() == baseline + n_archive + n_agent


@pytest.mark.parametrize("cls,body,where", [
    ("Task", {"label": "t", "items": [{"id": "1", "activity": "say", "on_success": "9"}]},
     r"items\[0\].on_success: no item with id '9'"),
    ("Task", {"label": "t", "items": [{"id": "1", "kind": "jump"}]}, r"items\[0\].kind"),
    ("Task", {"items": []}, "label: missing"),
    ("Todolist", {"label": "l", "items": [{"activity": "a"}], "max_num_tries": 0},
     "max_num_tries: must be at least 1"),
    ("TaskMap", {"label": "m", "steps": [{"primitive": "pick", "object": "bowl",
                                          "zone": "sink", "pos": [0, 0]}]},
     r"steps\[0\].pos: expected 3 numbers"),
    ("TaskMap", {"label": "m", "final": {"table": {"objects": [{"id": "b", "type": "bowl"}]}}},
     r"final.table.objects\[0\].pos: missing"),
    ("BehaviorNetwork", {"label": "n", "nodes": [{"id": "a", "behavior": "Init"}],
                         "links": [{"from": "a", "to": "b", "type": "enabling"}]},
     r"links\[0\].to: no node with id 'b'"),
    ("BehaviorNetwork", {"label": "n", "nodes": [], "links": [{"from": "a", "to": "b",
                                                               "type": "sometimes"}]},
     r"links\[0\].type"),
    ("TaskGraph", {"name": "g", "nodes": ["Reach"], "edges": [{"from": "Reach", "to": "X"}]},
     r"edges\[0\].to: 'X' is not a node"),
])
def test_validation_names_the_field(cls, body, where):
    import kb.structures as structures
    with pytest.raises(ValidationError, match=where):
        getattr(structures, cls).from_dict(body)


def test_to_dict_from_dict_round_trip(seed_case):
    assert type(seed_case).from_dict(seed_case.to_dict()) == seed_case
