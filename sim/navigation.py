"""Path planning on the robot's map: a visibility graph around wall segments.

Seed 000's Goto(x, y)/Goto(name) drives to a map location with "high-level navigation" and
obstacle avoidance (sections IV-A, VI); the paper does not say how. Reading chosen: the map's
obstacles are line segments (walls, partitions, tables seen from above); the planner inflates
them by the robot's radius, links the start, the goal and the inflated corners whenever the
straight line between them keeps that clearance, and takes the shortest path (Dijkstra).
Pure geometry, no pybullet: it runs on ``Sensors.obstacles``.
"""

from __future__ import annotations

import heapq
import math

Point = tuple[float, float]
Segment = tuple[Point, Point]


def point_segment_distance(pt: Point, seg: Segment) -> float:
    (ax, ay), (bx, by) = seg
    dx, dy = bx - ax, by - ay
    n = dx * dx + dy * dy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((pt[0] - ax) * dx + (pt[1] - ay) * dy) / n))
    return math.hypot(pt[0] - ax - t * dx, pt[1] - ay - t * dy)


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_intersect(s1: Segment, s2: Segment) -> bool:
    a, b = s1
    c, d = s2
    d1, d2 = _cross(c, d, a), _cross(c, d, b)
    d3, d4 = _cross(a, b, c), _cross(a, b, d)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def segment_distance(s1: Segment, s2: Segment) -> float:
    if segments_intersect(s1, s2):
        return 0.0
    return min(point_segment_distance(s1[0], s2), point_segment_distance(s1[1], s2),
               point_segment_distance(s2[0], s1), point_segment_distance(s2[1], s1))


def clear(a: Point, b: Point, obstacles: list[Segment], clearance: float) -> bool:
    """Whether the straight line a-b keeps ``clearance`` from every obstacle."""
    return all(segment_distance((a, b), o) >= clearance for o in obstacles)


#: how much farther than asked two boxes must be apart for :class:`_Boxes` to skip the exact
#: distance (far above the rounding of a few metres' arithmetic, so no answer changes)
_SURELY = 1e-9


def _box(seg: Segment) -> tuple[float, float, float, float]:
    (ax, ay), (bx, by) = seg
    return min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)


class _Boxes:
    """The obstacles with their bounding boxes, to skip those surely far enough away.

    Two segments are at least as far apart as their bounding boxes, so an obstacle whose box
    is more than ``limit`` (plus :data:`_SURELY`) from a segment's box keeps ``limit`` from it
    and its exact distance need not be computed: every answer is the one the exact test alone
    gives, only cheaper (the planner's cost was most of a network run's control)."""

    def __init__(self, obstacles: list[Segment]) -> None:
        self.items = [(o, _box(o)) for o in obstacles]

    def clear(self, a: Point, b: Point, limit: float) -> bool:
        """:func:`clear` (a-b keeps ``limit`` from every obstacle)."""
        x0, y0, x1, y1 = min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1])
        far = (limit + _SURELY) ** 2
        seg = (a, b)
        for o, (ox0, oy0, ox1, oy1) in self.items:
            gx = max(ox0 - x1, x0 - ox1, 0.0)
            gy = max(oy0 - y1, y0 - oy1, 0.0)
            if gx * gx + gy * gy > far:
                continue
            if segment_distance(seg, o) < limit:
                return False
        return True

    def point_clear(self, c: Point, limit: float) -> bool:
        """Whether point ``c`` keeps ``limit`` from every obstacle."""
        far = (limit + _SURELY) ** 2
        for o, (ox0, oy0, ox1, oy1) in self.items:
            gx = max(ox0 - c[0], c[0] - ox1, 0.0)
            gy = max(oy0 - c[1], c[1] - oy1, 0.0)
            if gx * gx + gy * gy > far:
                continue
            if point_segment_distance(c, o) < limit:
                return False
        return True


def inflated_corners(seg: Segment, r: float) -> list[Point]:
    (ax, ay), (bx, by) = seg
    length = math.hypot(bx - ax, by - ay)
    if length < 1e-9:  # a point (a post): the four corners of a square around it
        ux, uy = 1.0, 0.0
    else:
        ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy, ux
    return [(ax - ux * r + nx * r, ay - uy * r + ny * r), (ax - ux * r - nx * r, ay - uy * r - ny * r),
            (bx + ux * r + nx * r, by + uy * r + ny * r), (bx + ux * r - nx * r, by + uy * r - ny * r)]


def plan(start: Point, goal: Point, obstacles: list[Segment], clearance: float = 0.55,
         relax_near_only: bool = False) -> list[Point]:
    """Waypoints from ``start`` to ``goal`` (the goal last, the start left out).

    Falls back to the straight line when no collision-free path exists (the reactive
    obstacle avoidance and the stuck check of Goto then decide). The legs from the start and
    to the goal keep only 0.6 of the clearance (either may sit closer to a wall than it);
    with ``relax_near_only`` only from the obstacles that end is already that close to, so a
    post a few metres on is still given its full clearance (the arena's Router).
    """
    boxes = _Boxes(obstacles)
    if boxes.clear(start, goal, clearance):
        return [goal]
    margin = clearance * 1.25
    nodes: list[Point] = [start, goal]
    for o in obstacles:
        for c in inflated_corners(o, margin):
            if boxes.point_clear(c, clearance):
                nodes.append(c)
    if relax_near_only:  # the obstacles the start and the goal are already close to
        near_end = [{k for k, o in enumerate(obstacles)
                     if point_segment_distance(e, o) < clearance} for e in (start, goal)]
        relaxed = [(_Boxes([o for k, o in enumerate(obstacles) if k in near]),
                    _Boxes([o for k, o in enumerate(obstacles) if k not in near]))
                   for near in (near_end[0], near_end[1], near_end[0] | near_end[1])]

    # the start or goal may sit closer to a wall than the clearance: relax for their own edges
    def ok(i: int, j: int) -> bool:
        if i > 1 and j > 1:
            return boxes.clear(nodes[i], nodes[j], clearance)
        if not relax_near_only:
            return boxes.clear(nodes[i], nodes[j], clearance * 0.6)
        near, rest = relaxed[2 if i <= 1 and j <= 1 else min(i, j)]
        return (near.clear(nodes[i], nodes[j], clearance * 0.6)
                and rest.clear(nodes[i], nodes[j], clearance))

    dist = {0: 0.0}
    prev: dict[int, int] = {}
    heap = [(0.0, 0)]
    done: set[int] = set()
    while heap:
        d, i = heapq.heappop(heap)
        if i in done:
            continue
        done.add(i)
        if i == 1:
            break
        for j in range(len(nodes)):
            if j in done or j == i or not ok(i, j):
                continue
            nd = d + math.dist(nodes[i], nodes[j])
            if nd < dist.get(j, math.inf):
                dist[j], prev[j] = nd, i
                heapq.heappush(heap, (nd, j))
    if 1 not in prev:
        return [goal]
    path, k = [], 1
    while k != 0:
        path.append(nodes[k])
        k = prev[k]
    return path[::-1]
