"""SCENARIO through POST /run (DESIGN.md "Shapes"): faults and seeds (seed 001 section V-B),
the merge of a scenario with its named world, doors. Real app, real pybullet (DIRECT)."""

from __future__ import annotations

import pytest

from kb import examples
from tests.conftest import own_app, unchanged

CROWDED_SINK = [{"id": "bowl", "type": "bowl", "pos": [-0.1326, 0.0051, 0.0]},
                {"id": "glass", "type": "glass", "pos": [-0.0512, 0.0123, 0.0]}]


@pytest.fixture
def table(client):
    client.app.state.kb.save(examples.set_the_table())
    return client


@pytest.fixture(scope="module")
def _table_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        c.app.state.kb.save(examples.set_the_table())
        yield c


@pytest.fixture
def table_once(_table_app):
    """The app with "set the table" stored, once for the module's refused runs: the KB must
    be unchanged after each."""
    with unchanged(_table_app):
        yield _table_app


def test_faults_and_seed_from_http_give_the_same_run_twice(table):
    """The paper's first perform test with crowded grasps and drops switched on: the
    transcript shows the injected fault and the retry, and the same seed repeats the run."""
    body = {"activity": "set the table", "max_time": 100, "world": {
        "world": "kitchen", "zones": {"sink": {"objects": CROWDED_SINK}},
        "faults": {"crowded_grasp": 1.0, "drop": 0.5}, "seed": 3}}
    first = table.post("/run", json=body)
    assert first.status_code == 200, first.text
    events = first.json()["transcript"]
    faults = [e for e in events if e["event"] == "fault"]
    assert faults[0]["fault"] == "crowded_grasp" and faults[0]["object"] == "bowl"
    retry = next(e for e in events if e["event"] == "retry")
    assert retry["object"] == "bowl" and retry["t"] >= faults[0]["t"]
    assert first.json()["status"] == "success"
    again = table.post("/run", json=body)
    assert again.json()["transcript"] == events


def test_slips_on_the_way_are_replanned_and_reported(table):
    r = table.post("/run", json={"activity": "set the table", "max_time": 400, "world": {
        "world": "kitchen", "zones": {"sink": {"objects": [
            {"id": "bowl", "type": "bowl", "pos": [0.05, -0.15, 0.0]},
            {"id": "glass", "type": "glass", "pos": [-0.12, 0.12, 0.0]}]}},
        "faults": {"slip": 0.3}, "seed": 2}})
    body = r.json()
    names = [e["event"] for e in body["transcript"]]
    assert "fault" in names and "replan" in names
    assert names.index("fault") < names.index("replan")
    assert body["status"] == "success", body["transcript"][-1]


def test_a_zone_without_a_pose_keeps_the_worlds_and_the_others_stay(table):
    """Issue #14: "set the table" from a new start state in the kitchen, zones given without
    poses. The sink is not given: it keeps its glass; the bowl, now on the table, is taken
    off it."""
    r = table.post("/run", json={"activity": "set the table", "max_time": 300, "world": {
        "world": "kitchen",
        "zones": {"table": {"objects": [{"id": "bowl", "type": "bowl",
                                         "pos": [0.1, 0.1, 0.0]}]}}}})
    body = r.json()
    assert body["status"] == "success", body["transcript"][-1]
    plan = next(e for e in body["transcript"] if e["event"] == "plan")
    assert [(s["primitive"], s["object"], s["zone"]) for s in plan["steps"]] == [
        ("pick", "bowl", "table"), ("place", "bowl", "table"),
        ("pick", "glass", "sink"), ("place", "glass", "table")]


def test_merge_rule_in_the_scenario_itself():
    from sim.scenario import scenario_from
    sc = scenario_from({"world": "kitchen", "zones": {
        "table": {"objects": []},
        "shelf": {"pose": [2.5, 2.5, 0.0], "objects": [
            {"id": "glass", "type": "glass", "pos": [0.0, 0.0, 0.0]}]}},
        "locations": {"shelf": [1.25, 2.5]}, "people": [{"name": "Ann", "at": "start"}]})
    assert sc.zones["table"].pose == (2.5, 0.0, 0.0)
    assert [o.id for o in sc.zones["sink"].objects] == ["bowl"]  # the glass moved to the shelf
    assert list(sc.zones) == ["table", "sink", "shelf"]
    assert {"start", "table", "sink", "shelf"} <= set(sc.locations)
    assert len(sc.obstacles) == 4 and [p.name for p in sc.people] == ["Ann"]


@pytest.mark.parametrize("world,words", [
    ({"world": "kitchen", "faults": {"gremlins": 0.1}}, "world.faults.gremlins: unknown field"),
    ({"world": "kitchen", "faults": {"drop": 1.5}}, "world.faults.drop: must be at most 1"),
    ({"world": "kitchen", "faults": {"drop": "often"}}, "world.faults.drop"),
    ({"world": "kitchen", "faults": [0.1]}, "world.faults: expected a JSON object"),
    ({"world": "kitchen", "seed": -1}, "world.seed"),
    ({"world": "kitchen", "seed": 1.5}, "world.seed"),
    ({"world": "kitchen", "zones": {"fridge": {"objects": []}}}, "world.zones.fridge.pose"),
    ({"world": "kitchen", "zones": {"table": {"objects": [
        {"id": "glass", "type": "glass", "pos": [0, 0, 0]}]}, "sink": {"objects": [
            {"id": "glass", "type": "glass", "pos": [0, 0, 0]}]}}}, "'glass' is on more than"),
    ({"world": "lab", "doors": {"front": {"open": True}}}, "world.doors.front.from: missing"),
    ({"world": "lab", "doors": {"door": {"open": "yes"}}}, "world.doors.door.open"),
    ({"world": "lab", "doors": {"door": {"shut": True}}}, "world.doors.door.shut"),
])
def test_bad_scenarios_are_refused_naming_the_field(table_once, world, words):
    r = table_once.post("/run", json={"activity": "set the table", "world": world})
    assert r.status_code == 422, r.text
    assert words in r.json()["detail"]


def test_too_many_objects_on_a_zone_names_the_limit(table_once):
    from sim.scenario import MAX_ZONE_OBJECTS
    objects = [{"id": f"cup{i}", "type": "cup", "pos": [0, 0, 0]}
               for i in range(MAX_ZONE_OBJECTS + 1)]
    r = table_once.post("/run", json={"activity": "set the table", "world": {
        "world": "kitchen", "zones": {"table": {"objects": objects}}}})
    assert r.status_code == 422 and f"at most {MAX_ZONE_OBJECTS}" in r.json()["detail"]


# --------------------------------------------------------------------------- doors


def test_a_closed_door_blocks_the_way_and_an_open_one_does_not(client):
    """The lab's door: open by default; closed by a scenario, the robot cannot drive out
    through it to a place beyond."""
    world = {"world": "lab", "robot": {"at": "door"}, "locations": {"outside": [1.1, -1.5]}}
    r = client.post("/run", json={"activity": "go to", "params": {"location": "outside"},
                                  "world": world, "max_time": 40})
    assert r.json()["status"] == "success", r.json()["transcript"][-1]
    closed = {**world, "doors": {"door": {"open": False}}}
    r = client.post("/run", json={"activity": "go to", "params": {"location": "outside"},
                                  "world": closed, "max_time": 40})
    assert r.json()["status"] != "success"
    assert r.json()["reason"]


def test_door_state_api_on_the_world():
    from sim.scenario import scenario_from
    from sim.world import World
    with World(scenario_from({"world": "lab", "doors": {"door": {"open": False}}})) as w:
        assert w.door_open("door") is False and w.doors_open() == {"door": False}
        assert any(seg == w.door_panel("door") for seg in w.sense().obstacles)
        assert w.sense().extra["doors"] == {"door": False}
    with World(scenario_from("lab")) as w:
        assert w.door_open("door") is True
        with pytest.raises(KeyError):
            w.door_open("window")
