"""Inferred tasks grounded on the robot (seed 003): sorting oranges and wiping a plate in
pybullet, from structures the task-graph reasoning inferred."""

import pytest

from kb import examples
from reasoning.task_graph import learn_demonstrations
from reasoning.teaching_effort import teach_cleaning, teach_sorting
from sim.runner import run

ONE_BAD_ORANGE = {"world": "sorting", "zones": {
    "table": {"pose": [2.5, 0.0, 0.0], "objects": [
        {"id": "bad_orange", "type": "orange", "pos": [-0.1, 0.0, 0.0]}]},
    "box": {"pose": [0.0, 2.5, 1.570796], "objects": []},
    "trash": {"pose": [0.0, -2.5, -1.570796], "objects": []},
    "squeeze_area": {"pose": [-2.5, 0.0, 3.141593], "objects": []}}}


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    from kb import KnowledgeBase
    kb = KnowledgeBase.open(tmp_path_factory.mktemp("kb") / "kb.sqlite3")
    learn_demonstrations(kb, "sandwich", examples.sandwich_demonstrations())
    teach_sorting(kb)
    teach_cleaning(kb)
    yield kb
    kb.close()


def _events(result, name):
    return [e for e in result.transcript if e["event"] == name]


def test_good_orange_goes_into_the_box(taught):
    r = run(taught, "put the good orange into the box", "sorting", max_time=200)
    assert r.status == "success"
    (place,) = _events(r, "place")
    assert place["object"] == "good_orange" and place["zone"] == "box"
    assert r.transcript[-1]["event"] == "task_end"


def test_bad_orange_goes_into_the_trash(taught):
    r = run(taught, "put the bad orange into the trash", "sorting", max_time=200)
    assert r.status == "success"
    assert [(e["object"], e["zone"]) for e in _events(r, "place")] == [("bad_orange", "trash")]


def test_squeezing_tells_good_from_bad(taught):
    bad = run(taught, "identify the good orange", ONE_BAD_ORANGE, max_time=200)
    assert bad.status == "fail"
    assert _events(bad, "squeeze")[0]["texture"] == "soft"
    ok = run(taught, "identify the bad orange", ONE_BAD_ORANGE, max_time=200)
    assert ok.status == "success"


def test_the_plate_is_wiped_with_the_sponge(taught):
    r = run(taught, "clean the plate", "cleaning", max_time=300)
    assert r.status == "success"
    (wipe,) = _events(r, "wipe")
    assert (wipe["object"], wipe["tool"]) == ("plate", "sponge")
    assert _events(r, "wipe_end")[0]["status"] == "success"
    times = [e["t"] for e in r.transcript]
    assert times == sorted(times)


def test_run_over_http(taught, tmp_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    app = create_app(taught.path)
    with TestClient(app) as client:
        body = client.post("/run", json={"activity": "put the bad orange into the trash",
                                         "world": "sorting", "max_time": 200}).json()
    assert body["status"] == "success"
    assert any(e["event"] == "place" and e["zone"] == "trash" for e in body["transcript"])
