"""Goal behaviors' perception (seed 002 fig. 3: camera detection, laser tracking out of view)
and the network executor's registration and lifecycle."""

import math
import os

import pytest

from kb.structures import BehaviorNetwork, NetworkLink, NetworkNode
from sim.activity import Command, Sensors
from sim.executors import Resolver
from sim.goal_behaviors import (CAMERA_HALF_FOV, LASER_RANGE, Drop, Perceiver,
                                PickUp, TargetTracker, Track, angle_of, make)
from sim.network_executor import NetworkActivity
from sim.status import Status


def test_paper_angle_convention():
    assert angle_of(0.0) == 90.0  # straight ahead
    assert angle_of(math.pi / 2) == pytest.approx(180.0)  # left
    assert angle_of(-math.pi / 2) == pytest.approx(0.0)  # right


def test_camera_detects_and_laser_keeps_tracking_out_of_view():
    tr = TargetTracker()
    target = {"t": (1.5, 0.0)}
    # behind the robot at first: never seen, so not tracked
    assert not tr.update((0, 0, math.pi), target)["t"].tracked
    # in the camera's view: detected
    seen = tr.update((0, 0, 0.0), target)["t"]
    assert seen.visible and seen.tracked and seen.angle == pytest.approx(90.0)
    # turned so it is 70 deg to the right: out of the camera's view, still tracked (laser)
    side = tr.update((0, 0, math.radians(70)), target)["t"]
    assert not side.visible and side.tracked and side.angle == pytest.approx(20.0, abs=0.01)
    # behind the half-plane: lost, and not picked up again until the camera sees it
    assert not tr.update((0, 0, math.radians(100)), target)["t"].tracked
    assert not tr.update((0, 0, math.radians(70)), target)["t"].tracked


def test_tracking_needs_line_of_sight_and_laser_range():
    tr = TargetTracker()
    far = {"t": (2.6, 0.0)}
    assert tr.update((0, 0, 0.0), far)["t"].tracked  # the camera sees 3 m
    # out of the camera's view and beyond the laser's 2 m: lost
    assert LASER_RANGE < 2.6
    assert not tr.update((0, 0, CAMERA_HALF_FOV + 0.3), far)["t"].tracked
    # a teacher standing in between hides it
    tr = TargetTracker()
    assert not tr.update((0, 0, 0.0), {"t": (2.0, 0.0)}, [((1.0, 0.05), 0.25)])["t"].tracked


def test_seeded_noise_is_reproducible():
    a = TargetTracker(seed=3, angle_noise=2.0, distance_noise=0.05)
    b = TargetTracker(seed=3, angle_noise=2.0, distance_noise=0.05)
    pa = [a.update((0, 0, 0.0), {"t": (1.0, 0.2)})["t"].distance for _ in range(5)]
    pb = [b.update((0, 0, 0.0), {"t": (1.0, 0.2)})["t"].distance for _ in range(5)]
    assert pa == pb and len(set(pa)) == 5


def obs_at(pose, objects, holding=None, t=0.0, perceiver=None, targets=("g",)):
    perceiver = perceiver or Perceiver(targets)
    return perceiver.observe(Sensors(t=t, pose=pose, objects=objects, holding=holding)), perceiver


def test_track_goal_with_tolerance_and_hysteresis():
    track = Track("Track(g)", {"angle": 90.0, "distance": 1.2})
    objects = {"g": (1.2, 0.0, 0.3)}
    ob, per = obs_at((0, 0, 0.0), objects)
    assert track.effects(ob)
    ob, _ = obs_at((-0.25, 0, 0.0), objects, perceiver=per)  # 1.45 m: outside 0.15, inside keep
    assert track.effects(ob)
    fresh = Track("Track(g)", {"angle": 90.0, "distance": 1.2})
    assert not fresh.effects(ob)  # not reached yet: the plain tolerance applies
    watching = Track("Track(g)")  # no goal: the observed effect is "tracked"
    assert watching.effects(ob) and watching.observed(ob)["distance"] == pytest.approx(1.45)


def test_pickup_and_drop_effects():
    per = Perceiver([])
    s = Sensors(t=0.0, objects={"box": (1, 0, 0.5)})
    assert not Drop("Drop(box)").effects(per.observe(s))  # never held: not dropped
    held = per.observe(Sensors(t=1.0, objects={"box": (0, 0, 1)}, holding="box"))
    assert PickUp("PickUp(box)").effects(held)
    let_go = per.observe(Sensors(t=2.0, objects={"box": (1, 0, 0.1)}))
    assert Drop("Drop(box)").effects(let_go) and not PickUp("PickUp(box)").effects(let_go)
    later = per.observe(Sensors(t=7.0, objects={"box": (1, 0, 0.1)}))
    assert not Drop("Drop(box)").effects(later)


def test_make_knows_the_repertoire_and_rejects_others():
    assert isinstance(make("Track(red)", {"angle": 0, "distance": 1}), Track)
    from ontology.errors import ValidationError
    with pytest.raises(ValidationError, match="Fly"):
        make("Fly(away)")


def test_network_kind_is_registered_and_runs_to_success_on_sensors():
    net = BehaviorNetwork("look at it", [NetworkNode("Init", "Init"),
                                         NetworkNode("Track(g)", "Track(g)",
                                                     {"angle": 90, "distance": 1.2})],
                          [NetworkLink("Track(g)", "Init", "ordering")])
    act = Resolver(None).build(net)
    assert isinstance(act, NetworkActivity)
    far = Sensors(t=0.0, pose=(-1.0, 0, 0.0), objects={"g": (1.2, 0, 0.3)})
    status, cmd = act(far, Command())
    assert status == Status.RUNNING and cmd.v > 0  # drives towards the goal pose
    assert [e["event"] for e in cmd.events] == ["task_start", "track"]
    there = Sensors(t=0.1, pose=(0.0, 0, 0.0), objects={"g": (1.2, 0, 0.3)})
    status, cmd = act(there, Command())
    assert status == Status.SUCCESS
    assert ("signal", "Track(g)") in [(e["event"], e.get("node")) for e in cmd.events]
    assert act.signals == [(0.1, "Track(g)")]


def test_network_that_cannot_progress_fails_with_a_reason():
    net = BehaviorNetwork("stuck", [NetworkNode("Drop(box)", "Drop(box)"),
                                    NetworkNode("Track(g)", "Track(g)", {"angle": 90,
                                                                         "distance": 1})],
                          [NetworkLink("Drop(box)", "Track(g)", "ordering")])
    act = NetworkActivity(net)
    status = Status.RUNNING
    t = 0.0
    while status == Status.RUNNING and t < 200:
        status, cmd = act(Sensors(t=t, objects={}), Command())
        t += 1.0
    assert status == Status.FAILURE
    assert "time-out" in cmd.events[-1]["reason"]


def test_goal_behaviors_are_primitives_by_their_tbox_labels(kb):
    act = Resolver(kb)("track", {"target": "g", "angle": 90, "distance": 1.2})
    assert act.behavior_id == "Track(g)"
    status, cmd = act(Sensors(t=0.0, pose=(0.0, 0, 0.0), objects={"g": (1.2, 0, 0.3)}),
                      Command())
    assert status == Status.SUCCESS and cmd.events[-1]["event"] == "track_end"
    assert Resolver(kb)("pick up", {"object": "box"}).behavior_id == "PickUp(box)"


def test_noisy_perception_does_not_depend_on_string_hashing():
    """The tracker draws its noise target by target; the order must not be a set's, which
    changes with PYTHONHASHSEED, or a seeded run differs from process to process (found: the
    fleet demo's robot-taught run succeeded or timed out depending on the process)."""
    import subprocess
    import sys
    code = ("from sim.activity import Sensors\n"
            "from sim.goal_behaviors import Perceiver\n"
            "names = [f'target-{i}' for i in range(8)]\n"
            "objects = {n: (1.0 + i / 4, 0.1 * i - 0.3, 0.0) for i, n in enumerate(names)}\n"
            "p = Perceiver(set(names), seed=7, angle_noise=2.0, distance_noise=0.05)\n"
            "obs = p.observe(Sensors(pose=(0.0, 0.0, 0.0), objects=objects))\n"
            "print(sorted((n, round(pc.angle, 9), round(pc.distance, 9))"
            " for n, pc in obs.targets.items()))\n")
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, "PYTHONHASHSEED": str(h)}, check=True).stdout
            for h in (1, 2, 3)}
    assert len(outs) == 1, outs
