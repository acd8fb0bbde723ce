"""Provenance and history through the Python API, on both backends: who taught a structure,
when and how (PROV-O, asked by SPARQL), and earlier versions kept when a save replaces a
structure or a delete removes it (kb/provenance.py, kb/history.py)."""

from __future__ import annotations

import datetime
import threading

import pytest

from kb import TaskGraph, examples
from kb.structures import InferredTask
from kb.codec import IRI, encode, root_iri
from kb.history import archive_triples, parse_snapshot, snapshot, structure_triples
from kb.provenance import (DEFAULT_AGENT, acting_as, current_agent, learned_by, read)
from ontology.errors import NotFoundError, ValidationError

WHO = """SELECT ?who ?how ?t WHERE {{
  ?s rdfs:label '{label}' ; prov:wasAttributedTo ?a ; tk:learnedBy ?how ;
     prov:generatedAtTime ?t .
  ?a a prov:Agent ; rdfs:label ?who . }}"""


def _smaller_alert():
    t = examples.sound_the_alert()
    t.items = [t.items[0]]
    t.items[0].on_success = t.items[0].on_failure = None
    return t


def test_who_when_and_how_by_sparql(store):
    before = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0, tzinfo=None)
    with acting_as("alice"):
        store.save(examples.sound_the_alert())
    store.save(examples.set_the_table())  # nobody said who: the default agent
    with acting_as("bob", how="import"):
        store.save(examples.talk_about_the_robots())
    (who, how, t), = store.values(WHO.format(label="sound the alert"))
    assert (who, how) == ("alice", "dialog")
    assert before <= t <= before + datetime.timedelta(seconds=30)
    assert [r[:2] for r in store.values(WHO.format(label="set the table"))] == \
        [[DEFAULT_AGENT, "demonstration"]]
    assert [r[:2] for r in store.values(WHO.format(label="talk about the robots"))] == \
        [["bob", "import"]]
    prov = store.provenance("sound the alert")
    assert (prov.agent, prov.how, prov.time) == ("alice", "dialog", t)


def test_derived_from_demonstrations_and_graphs(store):
    with acting_as("carol"):
        store.save(examples.set_the_table())
    prov = store.provenance("set the table")
    (demo,) = prov.demonstrations
    assert prov.derived_from == (demo.iri,)
    assert (demo.agent, demo.steps) == ("carol", len(examples.set_the_table().steps))
    rows = store.values("SELECT ?n WHERE { ?s rdfs:label 'set the table' ; prov:wasDerivedFrom ?d ."
                        " ?d a tk:DemonstrationRecord ; tk:stepCount ?n }")
    assert rows == [[len(examples.set_the_table().steps)]]
    store.save(TaskGraph("sorting"))
    store.save(InferredTask("sort it", [], None, [], "sorting"))
    prov = store.provenance("sort it")
    assert prov.how == "inference" and prov.derived_from == (root_iri("graph", "sorting"),)


def test_graph_demonstrations_each_have_a_record(store):
    kb = store
    from reasoning.task_graph import learn_demonstrations
    steps = [{"activity": "Reach", "objects": ["Orange"]},
             {"activity": "Take", "properties": {"IsInHand": True}}]
    with acting_as("dana"):
        learn_demonstrations(kb, "sorting", [steps])
    with acting_as("eve"):
        learn_demonstrations(kb, "sorting", [steps])
    prov = kb.provenance("sorting", kind="graph")
    assert prov.how == "demonstration" and prov.agent == "dana"
    assert [(d.position, d.agent) for d in prov.demonstrations] == [(0, "dana"), (1, "eve")]
    assert all(d.time is not None for d in prov.demonstrations)
    # incremental updates re-state older records without duplicating them
    rows = kb.values("SELECT ?d ?t WHERE { ?d a tk:DemonstrationRecord ; "
                     "prov:generatedAtTime ?t }")
    assert len(rows) == 2


def test_replace_and_delete_keep_versions(store):
    with acting_as("alice"):
        store.save(examples.sound_the_alert())
    with acting_as("bob"):
        store.save(_smaller_alert())
    versions = store.versions("sound the alert")
    assert [(v.number, v.agent, v.reason) for v in versions] == \
        [(1, "alice", "replaced"), (2, "bob", "current")]
    assert store.load_version("sound the alert", 1) == examples.sound_the_alert()
    assert store.load_version("sound the alert", 2) == _smaller_alert()
    with acting_as("carol"):
        store.delete("sound the alert")
    assert not store.exists("sound the alert")
    versions = store.versions("sound the alert")
    assert [(v.number, v.agent, v.how, v.reason) for v in versions] == \
        [(1, "alice", "dialog", "replaced"), (2, "bob", "dialog", "deleted")]
    assert all(v.invalidated is not None and v.kind == "task" for v in versions)
    assert store.load_version("sound the alert", 2) == _smaller_alert()
    # a new save continues the numbering
    store.save(examples.sound_the_alert())
    assert [v.number for v in store.versions("sound the alert")] == [1, 2, 3]
    assert store.load_version("sound the alert", 3) == examples.sound_the_alert()


def test_old_versions_are_not_live_tasks(store):
    store.save(examples.sound_the_alert())
    store.save(_smaller_alert())
    store.save(examples.patrol_the_lab())
    store.delete("patrol the lab")
    rows = store.values("SELECT ?t WHERE { ?t a tk:Task }")
    assert [str(r[0]) for r in rows] == [root_iri("task", "sound the alert")]
    assert {a.label for a in store.structures()} == {"sound the alert"}
    # ... while SPARQL answers who taught version 1
    rows = store.values("SELECT ?who WHERE { ?v tk:versionOf ?r ; tk:versionNumber 1 ; "
                        "prov:wasAttributedTo ?a . ?a rdfs:label ?who . "
                        "?r rdfs:label 'sound the alert' }")
    assert rows == [[DEFAULT_AGENT]]


def test_unknown_versions_are_not_found(store):
    with pytest.raises(NotFoundError, match="'dance'"):
        store.versions("dance")
    store.save(examples.sound_the_alert())
    with pytest.raises(NotFoundError, match="no version 7 .* versions are 1"):
        store.load_version("sound the alert", 7)


def test_graph_history_is_its_own_label_space(kb):
    kb.save(TaskGraph("cooking", ["Reach"], [], [], 1))
    kb.save(TaskGraph("cooking", ["Reach", "Take"], [], [], 2))
    assert [v.reason for v in kb.versions("cooking", kind="graph")] == ["replaced", "current"]
    assert kb.load_version("cooking", 1, kind="graph").vertices == ["Reach"]
    with pytest.raises(NotFoundError):
        kb.versions("cooking")  # the activity label space has no "cooking"


def test_snapshot_round_trips_every_literal_kind():
    triples = [("http://a/s", "http://a/p", IRI("http://a/o")),
               ("http://a/s", "http://a/p", 'line "one"\nline\\two \u00e9\t'),
               ("http://a/s", "http://a/p", 3), ("http://a/s", "http://a/p", -0.25),
               ("http://a/s", "http://a/p", 1e-300), ("http://a/s", "http://a/p", True),
               ("http://a/s", "http://a/p", datetime.datetime(2026, 1, 2, 3, 4, 5))]
    back = parse_snapshot(snapshot(triples))
    assert sorted(map(repr, back)) == sorted(map(repr, triples))
    assert all(type(o) is type(t[2]) for (_, _, o), t in
               zip(sorted(back, key=repr), sorted(triples, key=repr)))


def test_archive_is_pure_and_decodes_back(kb):
    root, triples = encode(examples.patrol_the_lab(), kb.class_iri)
    rec, record = archive_triples(root, triples, 4, "deleted")
    assert rec == "http://taskkb.org/kb/history/activity/patrol-the-lab/4"
    assert {s for s, _p, _o in record} == {rec}
    back_root, back = structure_triples(record)
    assert back_root == root and sorted(map(repr, back)) == sorted(map(repr, set(triples)))
    assert read(root, back).agent == DEFAULT_AGENT


def test_agent_context_is_per_thread_and_checked():
    seen = []
    with acting_as("alice"):
        t = threading.Thread(target=lambda: seen.append(current_agent()))
        t.start()
        t.join()
        assert current_agent() == "alice"
    assert seen == [DEFAULT_AGENT] and current_agent() == DEFAULT_AGENT
    with pytest.raises(ValidationError, match="agent name"):
        with acting_as(""):
            pass
    with pytest.raises(ValidationError, match="how: expected one of"):
        with learned_by("telepathy"):
            pass


def test_the_service_doc_queries_answer(kb):
    """The SPARQL examples of docs/service.md, "Provenance and history", give what they say."""
    import re
    from pathlib import Path

    from reasoning.task_graph import learn_demonstrations
    doc = (Path(__file__).parents[2] / "docs" / "service.md").read_text()
    section = doc[doc.index("## Provenance and history"):]
    queries = re.findall(r"```sparql\n(.*?)```", section, re.S)
    assert len(queries) == 3
    with acting_as("alice"):
        kb.save(examples.patrol_the_lab())
        learn_demonstrations(kb, "sorting", [[{"activity": "Reach", "objects": ["Orange"]}]])
    with acting_as("bob"):
        kb.save(examples.patrol_the_lab())
        learn_demonstrations(kb, "sorting", [[{"activity": "Take"}]])
    who = kb.values(queries[0])
    assert [r[:3] for r in who] == [["patrol the lab", "bob", "dialog"],
                                    ["sorting", "alice", "demonstration"]]
    assert kb.values(queries[1]) == [[1, "alice", "replaced"]]
    assert [r[:2] for r in kb.values(queries[2])] == [[0, "alice"], [1, "bob"]]
