"""Task maps on the simulated robot (seed 001 sections IV and V): real pybullet, DIRECT mode."""

from __future__ import annotations

import math

import pybullet as p
import pytest

from kb import examples
from kb.structures import ObjectState, Step, TaskMap, ZoneState
from sim.manipulation import watch_demonstration
from sim.pictures.scene import zone_picture
from sim.runner import run
from sim.scenario import scenario_from
from sim.world import World

BOWL_T, GLASS_T = (-0.0432, 0.0075), (-0.2226, 0.0148)
SINK = [0.0, 2.5, 1.570796]
TABLE = [2.5, 0.0, 0.0]


def obj(i, t, x, y):
    return {"id": i, "type": t, "pos": [x, y, 0.0]}


def kitchen(table=(), sink=(), table_pose=TABLE, faults=None):
    sc = scenario_from({"world": "kitchen", "zones": {
        "table": {"pose": list(table_pose), "objects": list(table)},
        "sink": {"pose": SINK, "objects": list(sink)}}})
    if faults:
        sc.faults = faults
    return sc


@pytest.fixture
def table_kb(kb):
    kb.save(examples.set_the_table())
    return kb


def moves(result):
    return [(e["event"], e["object"], e["zone"]) for e in result.transcript
            if e["event"] in ("pick", "place")]


def final_table(result):
    end = result.events("task_end")[0]
    return {o["id"]: o["pos"] for o in end["final"]["table"]["objects"]}


def near(pos, xy, tol=0.03):
    return math.hypot(pos[0] - xy[0], pos[1] - xy[1]) <= tol


# --------------------------------------------------------------------------- perception, eq. 2


def test_zone_states_are_read_in_the_zones_own_frame():
    """Moving (and turning) the table moves its furniture and objects in the world; the
    perceived zone-frame positions stay the same."""
    seen = []
    for pose in (TABLE, [1.5, 2.0, 0.8]):
        with World(kitchen(table=[obj("bowl", "bowl", -0.1, 0.2)], table_pose=pose)) as w:
            w.step(0.5)
            world_xy = p.getBasePositionAndOrientation(w.objects["bowl"],
                                                       physicsClientId=w.client)[0][:2]
            state = w.sense().extra["zones"]
            seen.append((world_xy, state["table"].objects[0].pos, state["table"].pose))
    (w1, z1, p1), (w2, z2, p2) = seen
    assert math.dist(w1, w2) > 1.0
    assert math.dist(z1[:2], z2[:2]) < 0.005 and abs(z1[2]) < 0.005
    assert near(z1, (-0.1, 0.2), 0.005)
    assert p2 == (1.5, 2.0, 0.8)


def test_demonstration_watched_in_the_simulator_gives_the_papers_map():
    """Section V-A: Hello, Follow me/Stop at each zone, Watch after each change, Completed."""
    with World(scenario_from("kitchen")) as w:
        tm, session = watch_demonstration(w, "set the table", [
            [("bowl", "table", BOWL_T)], [("glass", "table", GLASS_T)]])
    expected = examples.set_the_table()
    assert [(s.primitive, s.object, s.zone) for s in tm.steps] == [
        (s.primitive, s.object, s.zone) for s in expected.steps]
    assert near(tm.steps[1].pos, BOWL_T, 0.005) and near(tm.steps[3].pos, GLASS_T, 0.005)
    assert tm.final["sink"].objects == []
    assert "teacher: Completed" in session.log


# --------------------------------------------------------------------------- the perform tests


def test_first_perform_test_all_on_the_sink(table_kb):
    """V-B first test: the execution map is the task map; bowl then glass end at their
    final positions on the table; headless at least 10x faster than real time would be
    too strict on a shared machine, so only the order and the outcome are asserted here
    (the speed is in benchmarks/bench_execution_map.py)."""
    r = run(table_kb, "set the table", world="kitchen", max_time=300)
    assert r.status == "success", r.transcript[-1]
    assert moves(r) == [("pick", "bowl", "sink"), ("place", "bowl", "table"),
                        ("pick", "glass", "sink"), ("place", "glass", "table")]
    ends = [(e["event"], e["status"]) for e in r.transcript if e["event"].endswith("_end")
            and e["event"] in ("pick_end", "place_end")]
    assert all(status == "success" for _, status in ends) and len(ends) == 4
    table = final_table(r)
    assert near(table["bowl"], BOWL_T) and near(table["glass"], GLASS_T)
    times = [e["t"] for e in r.transcript]
    assert times == sorted(times)


def test_second_perform_test_bowl_already_in_place_moves_only_the_glass(table_kb):
    """V-B second test / fig. 7: the bowl's primitives are pruned; the bowl is not touched."""
    r = run(table_kb, "set the table", max_time=300, world=kitchen(
        table=[obj("bowl", "bowl", *BOWL_T)], sink=[obj("glass", "glass", -0.05, 0.1)]))
    assert r.status == "success"
    assert moves(r) == [("pick", "glass", "sink"), ("place", "glass", "table")]
    plan = r.events("plan")[0]
    assert {s["object"] for s in plan["pruned"]} == {"bowl"}
    assert near(final_table(r)["bowl"], BOWL_T, 0.01)


def test_obstruction_moved_to_the_sink_and_crowded_grasp_retried(table_kb):
    """Fig. 2 / section IV third case: a plate on the bowl's spot goes to free space on the
    sink first. Section V-B fault: bowl and glass 8 cm apart on the sink, the grasp fails and
    is retried."""
    r = run(table_kb, "set the table", max_time=400, seed=0, world=kitchen(
        table=[obj("plate", "plate", -0.03, 0.03)],
        sink=[obj("bowl", "bowl", -0.1326, 0.0051), obj("glass", "glass", -0.0512, 0.0123)],
        faults={"crowded_grasp": 1.0}))
    assert r.status == "success", r.transcript[-1]
    assert moves(r)[:2] == [("pick", "plate", "table"), ("place", "plate", "sink")]
    faults = r.events("fault")
    assert faults and faults[0]["fault"] == "crowded_grasp" and faults[0]["object"] == "bowl"
    retries = r.events("retry")
    assert retries and retries[0]["object"] == "bowl"
    table = final_table(r)
    assert set(table) == {"bowl", "glass"}
    end = r.events("task_end")[0]
    assert "plate" in {o["id"] for o in end["final"]["sink"]["objects"]}


def test_object_shaken_loose_on_the_way_is_replanned(table_kb):
    """A slip as the base moves off (seeded): the object falls back, the place fails, the
    rest is planned anew from what the robot sees, and the table still gets set."""
    r = run(table_kb, "set the table", max_time=400, seed=2, world=kitchen(
        sink=[obj("bowl", "bowl", 0.05, -0.15), obj("glass", "glass", -0.12, 0.12)],
        faults={"slip": 0.3}))
    assert r.status == "success", r.transcript[-1]
    assert r.events("fault")[0]["fault"] == "slip"
    assert r.events("replan")
    failed = [e for e in r.events("place_end") if e["status"] == "fail"]
    assert failed and "slipped" in failed[0]["reason"]
    assert set(final_table(r)) == {"bowl", "glass"}


# --------------------------------------------------------------------------- failures


def test_unreachable_final_state_fails_naming_the_object(table_kb):
    r = run(table_kb, "set the table", max_time=100,
            world=kitchen(sink=[obj("bowl", "bowl", 0.0, 0.0)]))
    assert r.status == "fail"
    end = r.events("task_end")[0]
    assert "glass" in end["reason"]
    assert r.sim_time < 1.0


def test_a_world_without_zones_fails_clearly(table_kb):
    r = run(table_kb, "set the table", world="lab", max_time=10)
    assert r.status == "fail"
    assert "zones of interest" in r.events("task_end")[0]["reason"]


def test_a_task_map_on_a_zone_the_world_lacks(kb):
    kb.save(TaskMap("stock the fridge", [Step("place", "milk", "fridge", (0, 0, 0))],
                    final={"fridge": ZoneState([ObjectState("milk", "milk", (0, 0, 0))])}))
    r = run(kb, "stock the fridge", world="kitchen", max_time=10)
    assert r.status == "fail"
    assert "'fridge'" in r.events("task_end")[0]["reason"]


def test_picture_of_the_table_is_a_png(tmp_path):
    with World(kitchen(table=[obj("bowl", "bowl", *BOWL_T)])) as w:
        path = tmp_path / "table.png"
        zone_picture(w, path, "table", width=64, height=48)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 200


def test_a_dialog_trained_task_calls_the_task_map(table_kb):
    """The task map is an activity of the repertoire: a task item runs it by its label."""
    from kb.structures import Task, TaskItem
    table_kb.save(Task("prepare dinner", [
        TaskItem("1", activity="set the table", on_success="2"),
        TaskItem("2", activity="say", params={"text": "Dinner is ready"})], first="1"))
    r = run(table_kb, "prepare dinner", world="kitchen", max_time=300)
    assert r.status == "success"
    names = [e["event"] for e in r.transcript]
    assert names.index("place_end") < names.index("say")
    assert [e["label"] for e in r.events("task_end")] == ["set the table", "prepare dinner"]


def test_one_zone_obstruction_is_set_aside_as_in_fig4(kb):
    """Fig. 4 on the robot: one zone of interest, a foreign mug on the cup's final spot: the
    planner adds a lone Pick of the mug; the robot sets it aside off the zone, then moves the
    cup."""
    from reasoning.task_map import learn_task_map
    kb.save(learn_task_map("tidy", [
        {"table": ZoneState([ObjectState("cup", "cup", (-0.2, -0.2, 0))])},
        {"table": ZoneState([ObjectState("cup", "cup", (-0.05, 0.1, 0))])}]))
    sc = scenario_from({"world": "kitchen", "zones": {"table": {"pose": TABLE, "objects": [
        obj("cup", "cup", -0.2, -0.2), obj("junk", "mug", -0.05, 0.12)]}}})
    r = run(kb, "tidy", world=sc, max_time=200)
    assert r.status == "success", r.transcript[-1]
    assert moves(r) == [("pick", "junk", "table"), ("pick", "cup", "table"),
                        ("place", "cup", "table")]
    assert r.events("set_aside")[0]["object"] == "junk"
    final = r.events("task_end")[0]["final"]["table"]["objects"]
    assert [o["id"] for o in final] == ["cup"] and near(final[0]["pos"], (-0.05, 0.1))


def test_a_zone_the_robot_cannot_drive_to_fails_at_once(table_kb):
    """The table moved right in front of the sink, leaving no room to dock there: Goto gets
    stuck, and the run fails naming the zone instead of retrying until the time is up."""
    sc = scenario_from({"world": "kitchen", "robot": {"at": [0.0, -0.5]}, "zones": {
        "table": {"pose": [0.0, 1.0, 0.0], "objects": []},
        "sink": {"pose": [0.0, 3.0, 1.570796], "objects": [
            obj("bowl", "bowl", -0.1, -0.1), obj("glass", "glass", -0.1, 0.1)]}}})
    r = run(table_kb, "set the table", world=sc, max_time=300)
    assert r.status == "fail"
    assert "'sink'" in r.events("task_end")[0]["reason"]
    assert r.sim_time < 60


def test_objects_beyond_the_arms_reach_are_worked_from_the_far_edge(kb):
    """A cup on the far half of the sink and a target on the far half of the table: the robot
    docks at the zones' +x edges for them (the near edge serves the bowl)."""
    from reasoning.task_map import learn_task_map
    cup, bowl = ObjectState("cup", "cup", (0.18, 0.2, 0)), ObjectState("bowl", "bowl",
                                                                        (-0.1, -0.2, 0))
    kb.save(learn_task_map("far", [
        {"table": ZoneState([]), "sink": ZoneState([cup, bowl])},
        {"table": ZoneState([ObjectState("cup", "cup", (0.2, -0.25, 0)),
                             ObjectState("bowl", "bowl", (-0.2, 0.3, 0))]),
         "sink": ZoneState([])}]))
    r = run(kb, "far", max_time=300, world=kitchen(
        sink=[obj("cup", "cup", 0.18, 0.2), obj("bowl", "bowl", -0.1, -0.2)]))
    assert r.status == "success", r.transcript[-1]
    table = final_table(r)
    assert near(table["cup"], (0.2, -0.25)) and near(table["bowl"], (-0.2, 0.3))
