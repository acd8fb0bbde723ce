"""Track searches for a target it cannot see (issue #14 item 4): it turns on the spot, then
explores the arena, instead of waiting where the target was last seen."""

from __future__ import annotations

import math

from kb import examples
from sim.goal_behaviors import CAMERA_RANGE, CLEARANCE, explore_points
from sim.worlds import arena


def test_exploration_points_cover_the_arena_clear_of_its_walls():
    walls = [(tuple(w["from"]), tuple(w["to"])) for w in arena.WALLS]
    points = explore_points(walls, (1.5, 1.1))
    assert len(points) >= 4
    assert all(1.0 <= x <= arena.W - 1.0 and 1.0 <= y <= arena.H - 1.0 for x, y in points)
    # every spot of the floor is within the camera's range of some point
    for gx in (0.5, 2.7, 4.9):
        for gy in (0.5, 3.3, 6.1):
            assert min(math.dist((gx, gy), p) for p in points) < CAMERA_RANGE
    assert explore_points([], (0, 0)) == []
    assert CLEARANCE > 0


def test_fig5_network_from_a_far_corner_facing_away_finds_the_source(client):
    """The issue's case: the source (light green) 5.6 m away, behind the robot, out of the
    camera's 3 m range. The fig. 5 network of kb/examples.py, stored and run by POST /run in
    the built-in arena, now finds it and delivers the box."""
    client.app.state.kb.save(examples.deliver_the_box())
    r = client.post("/run", json={"activity": "deliver the box", "max_time": 240, "world": {
        "world": "arena", "robot": {"at": [0.9, 5.8], "yaw": 1.57}, "seed": 4}})
    body = r.json()
    assert body["status"] == "success", body.get("reason")
    nodes = [e["node"] for e in body["transcript"] if e["event"] == "signal"]
    assert nodes == ["Track(light-green)#1", "PickUp(box)", "Track(light-orange)",
                     "Track(yellow)", "Track(dark-green)", "Drop(box)", "Track(light-green)#2"]


def test_visiting_network_from_beyond_the_gate_goes_round_and_through_it(client):
    """Fig. 6's network started above its first gate, facing away: the gate's two Tracks
    steer to the one pose that meets both, entered from the side the goals face."""
    import json
    from pathlib import Path

    from kb.structures import BehaviorNetwork
    fixture = Path(__file__).parent / "fixtures" / "visiting_network.json"
    client.app.state.kb.save(BehaviorNetwork.from_dict(json.loads(fixture.read_text())))
    r = client.post("/run", json={"activity": "visit the targets", "max_time": 240, "world": {
        "world": "visiting", "robot": {"at": [4.01, 4.59], "yaw": -0.5}}})
    body = r.json()
    assert body["status"] == "success", body.get("reason")
    signals = [e["node"] for e in body["transcript"] if e["event"] == "signal"]
    assert set(signals[:2]) == {"Track(light-orange)", "Track(yellow)"}
    assert signals[2] == "Track(light-green)"
