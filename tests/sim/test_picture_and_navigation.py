"""Navigation around walls, following, determinism (the path picture: test_pictures.py)."""

from __future__ import annotations

import math

import pytest

from kb import KnowledgeBase
from kb.structures import Task, TaskItem
from sim.navigation import clear, plan
from sim.runner import run

WALLED = {"locations": {"a": [0.0, 0.0], "b": [4.0, 0.0]}, "robot": {"at": "a"},
          "obstacles": [{"from": [2.0, -1.5], "to": [2.0, 1.5]}]}


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    with KnowledgeBase.open(tmp_path_factory.mktemp("nav") / "kb.sqlite3") as store:
        yield store


def test_planner_goes_around_a_wall_and_keeps_clearance():
    wall = [((2.0, -1.5), (2.0, 1.5))]
    path = plan((0.0, 0.0), (4.0, 0.0), wall, 0.55)
    assert len(path) >= 2 and path[-1] == (4.0, 0.0)
    pts = [(0.0, 0.0)] + path
    assert all(clear(a, b, wall, 0.55 * 0.6) for a, b in zip(pts, pts[1:]))
    assert plan((0, 0), (4, 0), [], 0.55) == [(4, 0)]


def test_goto_drives_around_a_wall(kb):
    r = run(kb, "go to", WALLED, params={"location": "b"}, max_time=60)
    assert r.status == "success"
    x, y = r.path[-1][1:]
    assert math.dist((x, y), (4.0, 0.0)) < 0.4
    assert max(abs(p[2]) for p in r.path) > 1.5  # it went round the end of the wall


def test_follow_keeps_about_a_metre(kb):
    r = run(kb, "follow", {"locations": {"a": [0, 0]}, "robot": {"at": "a"},
                           "people": [{"name": "Kevin", "at": [3.0, 0.0]}]},
            params={"person": "Kevin"}, max_time=15)
    assert r.status == "timeout"
    x, y = r.path[-1][1:]
    assert 0.8 < math.dist((x, y), (3.0, 0.0)) < 1.4


def test_runs_are_deterministic(kb):
    t = Task("there and back", [TaskItem("1", activity="go to", params={"location": "b"},
                                         on_success="2"),
                                TaskItem("2", activity="go to", params={"location": "a"})])
    one, two = run(kb, t, WALLED, max_time=80), run(kb, t, WALLED, max_time=80)
    assert one.status == "success"
    assert one.transcript == two.transcript and one.path == two.path


@pytest.mark.parametrize("at", [[2.0, 0.0], [2.0, 0.3], [2.0, -0.2]])
def test_reactive_avoidance_passes_an_unmapped_pillar(kb, at):
    """A pillar not on the map stands in the way: Goto's detour turns, passes, replans."""
    r = run(kb, "go to", {"locations": {"a": [0, 0], "b": [4, 0]}, "robot": {"at": "a"},
                          "targets": [{"name": "pillar", "color": "red", "at": at}]},
            params={"location": "b"}, max_time=60)
    assert r.status == "success" and r.sim_time < 30
    # the robot never drove through the pillar
    assert min(math.dist(p[1:], at) for p in r.path) > 0.4


def test_follow_a_walking_person(kb):
    """Follow(p) (seed 000 VI): Kevin walks 5 m down a corridor; the robot keeps ~1 m."""
    r = run(kb, "follow", {"locations": {"a": [0, 0], "end": [6.5, 0]}, "robot": {"at": "a"},
                           "people": [{"name": "Kevin", "at": [1.5, 0.0],
                                       "walk": [{"t": 3, "at": [1.5, 0.0]},
                                                {"t": 23, "at": "end"}]}]},
            params={"person": "Kevin"}, max_time=30)
    assert r.status == "timeout"  # following never ends by itself
    mid = min(r.path, key=lambda p: abs(p[0] - 13))  # Kevin at x = 4.0 then
    assert 2.0 < mid[1] < 3.6
    x, y = r.path[-1][1:]
    assert 0.7 < math.dist((x, y), (6.5, 0.0)) < 1.5
