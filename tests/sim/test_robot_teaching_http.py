"""Robot-to-robot teaching through POST /networks (seed 002 section 5, DESIGN.md): a learner
follows a teacher robot running a stored network and learns its own. Real app, real pybullet.

The teacher network is fig. 6(b)'s visiting-targets task, as the simulated human taught it
(``sim.human_teacher.human_teaches``; kept in ``fixtures/visiting_network.json`` so the test does not
spend a demonstration on it)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from kb.structures import BehaviorNetwork
from tests.conftest import own_app, unchanged

FIXTURE = Path(__file__).parent / "fixtures" / "visiting_network.json"


def teach(client):
    client.app.state.kb.save(BehaviorNetwork.from_dict(json.loads(FIXTURE.read_text())))
    return client


@pytest.fixture
def taught(client):
    return teach(client)


@pytest.fixture(scope="module")
def _taught_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        yield teach(c)


@pytest.fixture
def taught_once(_taught_app):
    """The app with the teacher network stored, once for the module's refused requests: the
    KB must be unchanged after each."""
    with unchanged(_taught_app):
        yield _taught_app


def test_a_robot_teacher_passes_the_visiting_task_on(taught, auth):
    r = taught.post("/networks", headers=auth, json={
        "label": "visit the targets, second hand",
        "teacher": {"network": "visit the targets", "world": "visiting", "seed": 1}})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["label"] == "visit the targets, second hand"
    assert body["reproduces"] is True and body["teacher_status"] == "success"
    behaviors = [n["behavior"] for n in body["nodes"]]
    assert {"Track(light-orange)", "Track(yellow)", "Track(light-green)", "Track(pink)",
            "Track(orange)"} <= set(behaviors)
    assert not {"Track(green)", "Track(bottom-yellow)"} & set(behaviors)  # the distractors
    frames = body["trace"]["frames"]
    assert frames and body["trace"]["dt"] == pytest.approx(0.1)
    assert any(f["salient"] for f in frames)  # the teacher's one-bit signals
    assert {lk["type"] for lk in body["links"]} <= {"permanent", "enabling", "ordering"}
    stored = taught.get("/activities/visit the targets, second hand").json()
    assert stored["kind"] == "network" and len(stored["nodes"]) == len(body["nodes"])
    # the learner's network runs: it is the task
    run = taught.post("/run", json={"activity": "visit the targets, second hand",
                                    "world": "visiting", "max_time": 200})
    assert run.json()["status"] == "success", run.json().get("reason")


@pytest.mark.parametrize("teacher,status,words", [
    ({"network": "fly to the moon"}, 404, "fly to the moon"),
    ({"network": "say"}, 404, "say"),
    ({}, 422, "teacher.network"),
    ({"network": "visit the targets", "world": "moon"}, 422, "teacher.world"),
    ({"network": "visit the targets", "seed": "x"}, 422, "teacher.seed"),
    ({"network": "visit the targets", "speed": 2}, 422, "teacher.speed: unknown field"),
    ("visit the targets", 422, "teacher: expected"),
])
def test_bad_teachers_are_refused(taught_once, auth, teacher, status, words):
    r = taught_once.post("/networks", headers=auth, json={"label": "copy", "teacher": teacher})
    assert r.status_code == status, r.text
    assert words in r.json()["detail"]


def test_a_teacher_that_is_not_a_network_and_trace_limits(taught, auth):
    from kb import examples
    taught.app.state.kb.save(examples.sound_the_alert())
    r = taught.post("/networks", headers=auth, json={
        "label": "copy", "teacher": {"network": "sound the alert"}})
    assert r.status_code == 422 and "not a behavior network" in r.json()["detail"]
    r = taught.post("/networks", json={"label": "copy", "teacher": {"network": "x"}})
    assert r.status_code == 401
    from service.routes.networks import MAX_TRACE_FRAMES
    frames = [{"t": i * 0.1, "effects": {}} for i in range(MAX_TRACE_FRAMES + 1)]
    r = taught.post("/networks", headers=auth, json={"label": "long", "trace": {
        "dt": 0.1, "frames": frames}})
    assert r.status_code == 422 and (f"trace.frames: at most {MAX_TRACE_FRAMES} allowed"
                                     in r.json()["detail"])
    r = taught.post("/networks", headers=auth, json={
        "label": "both", "trace": {"dt": 1, "frames": []}, "teacher": {"network": "x"}})
    assert r.status_code == 422 and "not both" in r.json()["detail"]
