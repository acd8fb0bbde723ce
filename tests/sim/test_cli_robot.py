"""``taskkb run`` (faults and seeds from the command line) and ``taskkb learn`` (a learner
robot following a teacher robot), run as a user runs them."""

from __future__ import annotations

import json
from pathlib import Path

from kb import KnowledgeBase, examples
from kb.structures import BehaviorNetwork
from tests.service.test_cli import assert_one_line_failure, taskkb

FIXTURE = Path(__file__).parent / "fixtures" / "visiting_network.json"


def test_run_with_faults_and_a_seed_is_reproducible(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.set_the_table())
    args = ("run", "set the table", "--kb", str(kb_path), "--world", "kitchen", "--seed", "3",
            "--fault", "drop=1", "--max-time", "25", "--json")
    first = taskkb(*args)
    assert first.returncode == 1  # a timeout is not a success
    body = json.loads(first.stdout)
    assert body["status"] == "timeout" and body["reason"]
    assert [e["fault"] for e in body["transcript"] if e["event"] == "fault"][0] == "drop"
    assert "retry" in [e["event"] for e in body["transcript"]]
    assert json.loads(taskkb(*args).stdout)["transcript"] == body["transcript"]
    r = taskkb("run", "set the table", "--kb", str(kb_path), "--world", "kitchen",
               "--fault", "gremlins=1")
    assert_one_line_failure(r)
    assert "gremlins" in r.stderr
    r = taskkb("run", "say", "--kb", str(kb_path))
    assert_one_line_failure(r)
    assert "params.text" in r.stderr


def test_learn_from_a_robot_teacher(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(BehaviorNetwork.from_dict(json.loads(FIXTURE.read_text())))
    r = taskkb("learn", "visit, copied", "--teacher", "visit the targets", "--kb", str(kb_path),
               "--world", "visiting", "--seed", "1")
    assert r.returncode == 0, r.stderr
    assert "reproduces the teacher's task" in r.stdout and "NOT" not in r.stdout
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.load("visit, copied").kind == "network"
    r = taskkb("learn", "copy", "--teacher", "nobody", "--kb", str(kb_path))
    assert_one_line_failure(r)
