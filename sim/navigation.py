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


def _corners(seg: Segment, r: float) -> list[Point]:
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
    if clear(start, goal, obstacles, clearance):
        return [goal]
    margin = clearance * 1.25
    nodes: list[Point] = [start, goal]
    for o in obstacles:
        for c in _corners(o, margin):
            if all(point_segment_distance(c, q) >= clearance for q in obstacles):
                nodes.append(c)
    # the start or goal may sit closer to a wall than the clearance: relax for their own edges
    def ok(i: int, j: int) -> bool:
        if i > 1 and j > 1:
            return clear(nodes[i], nodes[j], obstacles, clearance)
        if not relax_near_only:
            return clear(nodes[i], nodes[j], obstacles, clearance * 0.6)
        ends = [nodes[k] for k in (i, j) if k <= 1]
        for o in obstacles:
            near = any(point_segment_distance(e, o) < clearance for e in ends)
            if segment_distance((nodes[i], nodes[j]), o) < (clearance * 0.6 if near
                                                            else clearance):
                return False
        return True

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
