"""PickUp in the arena from the poses where section 4.1's runs lost the box (seed 002,
``docs/performance.md``): reached for from 0.92-0.98 m, at the edge of the arm's range, the
hand stalled short of the box or the arm's swing knocked it off its stand onto the floor,
where no arm pose reaches it, and PickUp timed out. Real pybullet, sim time."""

import copy
import math

import pytest

from sim.activity import ActivitySelector
from sim.behaviors import AvoidObstacles
from sim.network_executor import BehaviorActivity
from sim.scenario import scenario_from
from sim.status import Status
from sim.world import TICK, World
from sim.worlds import arena


def pick_up(robot_at, yaw, box_at=None, max_time=30.0):
    """Run the 'pick up' primitive on the box; (status, the box's lowest height before the
    grasp, sim time)."""
    sc = copy.deepcopy(arena.SCENARIO)
    sc["robot"] = {"at": list(robot_at), "yaw": yaw}
    if box_at is not None:
        for prop in sc["props"]:
            if prop["name"] == "box":
                prop["at"] = list(box_at)
    with World(scenario_from(sc), seed=0) as w:
        act = BehaviorActivity("PickUp", "pick up", {"object": "box"})
        selector = ActivitySelector()
        selector.start(act, 0)
        selector.start(AvoidObstacles(), 10)
        lowest, status = math.inf, Status.RUNNING
        while w.t < max_time:
            s = w.sense()
            if s.holding is None:
                lowest = min(lowest, s.objects["box"][2])
            w.act(selector.tick(s))
            done = [st for a, st in selector.finished if a is act]
            if done:
                status = done[0]
                break
            w.step(TICK)
        return status, lowest, w.t


@pytest.mark.parametrize("robot_at,yaw", [((2.96, 1.24), -0.14), ((2.92, 1.11), -0.18)])
def test_a_box_reached_for_from_the_edge_of_the_arms_range_stays_on_its_stand(robot_at, yaw):
    status, lowest, t = pick_up(robot_at, yaw)
    assert status == Status.SUCCESS, t
    assert lowest > 0.5  # on its stand (0.56) until grasped, not swept to the floor
