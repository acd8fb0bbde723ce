"""Scenarios, the lab world, perception and the robot's hooks (real pybullet, DIRECT)."""

from __future__ import annotations

import math

import pytest

from ontology.errors import ValidationError
from sim import worlds
from sim.scenario import scenario_from
from sim.world import HERE_RADIUS, World


def test_builtin_worlds_are_found_by_module():
    assert "lab" in worlds.names()
    lab = scenario_from("lab")
    assert {"door", "QRIOs", "AIBOs", "lab center"} <= set(lab.locations)


def test_scenario_extends_a_builtin_world():
    sc = scenario_from({"world": "lab", "locations": {"door": [1.0, 1.5], "sofa": [3, 3]},
                        "obstacles": [{"from": [3, 1], "to": [4, 1]}],
                        "robot": {"at": "sofa"},
                        "people": [{"name": "Kevin", "at": "QRIOs", "from": 5}]})
    assert sc.locations["door"] == (1.0, 1.5) and sc.locations["QRIOs"] == (9.5, 3.2)
    assert len(sc.obstacles) == len(scenario_from("lab").obstacles) + 1
    assert sc.robot_at == "sofa" and sc.people[0].until is None and sc.people[0].talk == 10


@pytest.mark.parametrize("bad,field", [
    ("moon", "world: 'moon' is not a built-in world"),
    ({"world": "moon"}, "world.world: 'moon'"),
    (42, "world: expected a built-in world name or a scenario object"),
    ({"locations": {"a": [1]}}, "world.locations.a: expected [x, y]"),
    ({"obstacles": [{"from": [0, 0]}]}, "world.obstacles[0].to: missing"),
    ({"obstacles": [{"from": [0, "x"], "to": [1, 1]}]}, "world.obstacles[0].from[1]"),
    ({"robot": {"at": "kitchen"}}, "world.robot.at: 'kitchen' is not a location"),
    ({"people": [{"at": [0, 0]}]}, "world.people[0].name: missing"),
    ({"people": [{"name": "K", "at": [0, 0], "from": 5, "until": 2}]},
     "world.people[0].until: 2"),
    ({"people": [{"name": "K", "at": [0, 0], "talk": -1}]}, "world.people[0].talk"),
    ({"people": [{"name": "K", "at": "attic"}]}, "world.people[0].at: 'attic'"),
    ({"targets": [{"name": "t"}]}, "world.targets[0].at: missing"),
    ({"zones": {"table": {"objects": [{"id": "x"}]}}}, "world.zones.table.objects[0].type"),
    ({"flying": True}, "world.flying: unknown field"),
    ({"locations": {"far": [1e9, 0]}}, "world.locations.far: [1e+09, 0] is more than 1000 m"),
    ({"people": [{"name": "K", "at": [0, 0], "walk": [{"t": 1}]}]}, "world.people[0].walk[0]"),
    ({"people": [{"name": "K", "at": [0, 0], "walk": [{"t": 5, "at": [1, 1]},
                                                     {"t": 2, "at": [2, 2]}]}]},
     "world.people[0].walk[1].t"),
    ({"people": [{"name": "K", "at": [0, 0], "walk": [{"t": 1, "at": "moon"}]}]},
     "world.people[0].walk[0].at: 'moon'"),
    ({"obstacles": [{"from": [0, 0], "to": [1, 0]}] * 301}, "world.obstacles: at most 300"),
])
def test_bad_scenarios_name_the_field(bad, field):
    with pytest.raises(ValidationError) as err:
        scenario_from(bad)
    assert field in str(err.value)


def test_walls_hide_people_and_here_means_near():
    sc = scenario_from({"world": "lab", "robot": {"at": "QRIOs"}, "people": [
        {"name": "Manuela", "at": "office"}, {"name": "Kevin", "at": [10.3, 2.3]},
        {"name": "Paul", "at": [5.0, 4.0]}, {"name": "Later", "at": [9, 3], "from": 5}]})
    with World(sc) as w:
        s = w.sense()
        assert set(s.people) == {"Kevin", "Paul"}  # Manuela is behind the partition
        assert s.people["Kevin"].near and not s.people["Paul"].near
        assert s.people["Kevin"].distance < HERE_RADIUS < s.people["Paul"].distance
        assert not w.line_of_sight((9.5, 3.2), (10.5, 8.8))
        assert w.line_of_sight((9.5, 3.2), (5.0, 4.0))
        w.step(5.0)
        assert "Later" in w.sense().people


def test_the_robot_drives_at_its_speed_and_turns():
    sc = scenario_from({"locations": {"o": [0, 0]}, "robot": {"at": "o"}})
    from sim.activity import Command
    with World(sc) as w:
        for _ in range(50):
            w.act(Command(v=0.4))
            w.step(0.1)
        x, y, yaw = w.robot.pose()
        assert 1.6 < x < 2.1 and abs(y) < 0.1  # 5 s at 0.4 m/s, with the start-up
        for _ in range(20):
            w.act(Command(w=1.0))
            w.step(0.1)
        assert abs(w.robot.pose()[2]) > 0.8


def test_arm_ik_and_gripper_hooks():
    sc = scenario_from({"locations": {"o": [0, 0]}, "robot": {"at": "o"}})
    from sim.activity import Command
    with World(sc) as w:
        target = (0.6, 0.0, 0.7)
        for _ in range(30):
            w.act(Command(arm_target=target))
            w.step(0.1)
        ee = w.robot.end_effector()
        assert math.dist(ee, target) < 0.05
        cube = w.add_object("cube", (ee[0], ee[1], ee[2] - 0.05), mass=0.05)
        w.act(Command(grasp="cube"))
        assert w.sense().holding == "cube" and w.robot.held == cube
        w.act(Command(release=True))
        assert w.sense().holding is None
