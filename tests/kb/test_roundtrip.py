"""Every structure kind is saved as OWL individuals and loaded back identical, across processes."""

import subprocess
import sys

from kb import KnowledgeBase
from kb.codec import root_iri
from tests.conftest import FIXTURES


def _kind(structure):
    return "graph" if structure.kind == "graph" else None


def test_round_trip_in_one_session(kb, seed_case):
    iri = kb.save(seed_case)
    assert iri == root_iri(seed_case.kind, seed_case.label)
    assert kb.load(seed_case.label, kind=_kind(seed_case)) == seed_case


def test_round_trip_through_the_file(kb_path, seed_case):
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(seed_case)
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.load(seed_case.label, kind=_kind(seed_case)) == seed_case


def test_survives_the_process(kb_path):
    """Written by one Python process, read by another."""
    code = ("from kb import KnowledgeBase, examples\n"
            f"with KnowledgeBase.open({str(kb_path)!r}) as kb:\n"
            "    kb.save(examples.patrol_the_lab())\n")
    subprocess.run([sys.executable, "-c", code], check=True)
    from kb import examples
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.load("Patrol the lab") == examples.patrol_the_lab()


def test_round_trip_with_extension_terms(kb_path):
    """A task graph over classes that only an extension ontology defines."""
    from kb import TaskGraph, Transition, TransitionProperty
    graph = TaskGraph("floor care", ["Take", "Mop", "Release"], [
        Transition("Take", "Mop", 1, [TransitionProperty("HasSurface", None, None, True)],
                   ["Floor"]),
        Transition("Mop", "Release", 1, [], ["Sponge"])], ["HasSurface"], 1)
    with KnowledgeBase.open(kb_path, ontology=FIXTURES / "extension.ttl") as kb:
        kb.save(graph)
    with KnowledgeBase.open(kb_path) as kb:  # the extension was kept in the KB
        assert kb.load("floor care", kind="graph") == graph


def test_labels_are_case_and_space_insensitive(kb, seed_case):
    kb.save(seed_case)
    shouted = "  " + seed_case.label.upper().replace(" ", "   ") + "."
    assert kb.load(shouted, kind=_kind(seed_case)) == seed_case


def test_replacing_keeps_no_stale_parts(kb):
    from kb import examples
    kb.save(examples.give_the_qrio_tour())
    kb.save(examples.sound_the_alert())
    baseline = kb.triple_count()
    big = examples.give_the_qrio_tour()
    big.label = "sound the alert"
    kb.save(big)
    kb.save(examples.sound_the_alert())  # back to the small one
    # the replaced versions are archived (kb/history.py), one subject each; nothing else stays
    (archived,) = kb.values("SELECT (COUNT(*) AS ?n) WHERE { ?v tk:versionOf ?r ; ?p ?o }")[0]
    assert len(kb.versions("sound the alert")) == 3  # two archived, one live
    assert kb.triple_count() - archived == baseline
    assert kb.load("sound the alert") == examples.sound_the_alert()


def test_structures_lists_every_kind(kb):
    from kb import examples
    for make in examples.ALL.values():
        kb.save(make())
    kinds = {a.label: a.kind for a in kb.structures()}
    assert kinds["patrol the lab"] == "task"
    assert kinds["talk about the robots"] == "todolist"
    assert kinds["set the table"] == "taskmap"
    assert kinds["deliver the box"] == "network"
    assert kinds["cooking"] == "graph"
    assert [a.label for a in kb.structures("todolist")] == ["talk about the robots"]


def test_acknowledged_write_survives_kill_9(kb_path):
    """A structure whose save returned is there after the process is killed outright."""
    code = ("import os, signal\n"
            "from kb import KnowledgeBase, examples\n"
            f"kb = KnowledgeBase.open({str(kb_path)!r})\n"
            "kb.save(examples.give_the_qrio_tour())\n"
            "os.kill(os.getpid(), signal.SIGKILL)\n")
    r = subprocess.run([sys.executable, "-c", code])
    assert r.returncode == -9
    from kb import examples
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.load("give the QRIO tour") == examples.give_the_qrio_tour()
