"""Following a leader (seed 002 section 3.1: "the robot follows a human/robot teacher").

:func:`follow` keeps a robot ``FOLLOW_DISTANCE`` behind its leader, straight for it unless that
line passes a post (then along the leader's trail); :class:`TrailFollower` retraces a leader's
path exactly, as a robot learner retraces its robot teacher's (``docs/networks.md``).
"""

from __future__ import annotations

import math

from sim.goal_behaviors import _wrap

FOLLOW_DISTANCE = 1.35


def follow(pose: tuple[float, float, float], leader: tuple[float, float],
           distance: float = FOLLOW_DISTANCE, trail: list[tuple[float, float]] = (),
           posts: list[tuple[float, float]] = ()) -> tuple[float, float]:
    """(v, w) that keep the robot ``distance`` behind ``leader``. It heads straight for the
    leader when that line keeps clear of the ``posts``, else for the latest point of the
    leader's ``trail`` that it can reach in a straight line (so it goes round a post the way
    its leader did instead of cutting the corner into it)."""
    x, y, yaw = pose
    d = math.hypot(leader[0] - x, leader[1] - y)
    aim = leader
    if posts and not _clear((x, y), leader, posts):
        for point in reversed(trail):
            if _clear((x, y), point, posts):
                aim = point
                break
    err = _wrap(math.atan2(aim[1] - y, aim[0] - x) - yaw)
    w = max(-1.2, min(1.2, 2.0 * err))
    if d <= distance:  # close enough: stand still unless the leader went round the back
        return 0.0, (w if abs(err) > 1.3 else 0.0)
    v = 0.0 if abs(err) > 0.8 else min(0.5, 0.9 * (d - distance) + 0.1) * math.cos(err)
    return v, w


class TrailFollower:
    """Follow a leader along its own path (its trail of positions), never cutting corners, and
    stop ``distance`` from it: a robot learner retraces where its robot teacher went, so it
    sees each target from about where the teacher did."""

    def __init__(self, distance: float = FOLLOW_DISTANCE) -> None:
        self.distance = distance
        self.i = 0

    def __call__(self, pose, leader, trail) -> tuple[float, float]:
        x, y, yaw = pose
        while self.i < len(trail) - 1 and math.dist(trail[self.i], (x, y)) < 0.35:
            self.i += 1
        if math.dist(leader, (x, y)) <= self.distance or not trail:
            return 0.0, 0.0
        aim = trail[min(self.i, len(trail) - 1)]
        err = _wrap(math.atan2(aim[1] - y, aim[0] - x) - yaw)
        w = max(-1.2, min(1.2, 2.0 * err))
        gap = math.dist(leader, (x, y)) - self.distance
        v = 0.0 if abs(err) > 0.8 else min(0.5, 0.9 * gap + 0.1) * math.cos(err)
        return v, w


def _clear(a, b, posts, clearance: float = 0.62) -> bool:
    from sim.navigation import point_segment_distance
    return all(point_segment_distance(c, (a, b)) >= clearance for c in posts)


