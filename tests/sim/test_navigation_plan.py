"""The planner's bounding-box shortcut gives exactly the plans of the literal visibility-graph
planner (the networkx habit: a fast path tested against the obvious reference)."""

from __future__ import annotations

import heapq
import math
import random

import pytest

from sim.navigation import (
    clear,
    inflated_corners,
    plan,
    point_segment_distance,
    segment_distance,
)


def reference_plan(start, goal, obstacles, clearance=0.55, relax_near_only=False):
    """sim.navigation.plan as first written: every distance computed exactly."""
    if clear(start, goal, obstacles, clearance):
        return [goal]
    margin = clearance * 1.25
    nodes = [start, goal]
    for o in obstacles:
        for c in inflated_corners(o, margin):
            if all(point_segment_distance(c, q) >= clearance for q in obstacles):
                nodes.append(c)

    def ok(i, j):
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

    dist, prev, heap, done = {0: 0.0}, {}, [(0.0, 0)], set()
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


def scene(rng):
    """A room with random partitions and posts (zero-length segments), as the arena has."""
    w, h = rng.uniform(4, 9), rng.uniform(4, 9)
    walls = [((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0))]
    for _ in range(rng.randint(0, 4)):
        x, y = rng.uniform(0, w), rng.uniform(0, h)
        a = rng.uniform(0, math.pi)
        n = rng.uniform(0.5, 3)
        walls.append(((x, y), (x + n * math.cos(a), y + n * math.sin(a))))
    for _ in range(rng.randint(0, 7)):
        p = (rng.uniform(0, w), rng.uniform(0, h))
        walls.append((p, p))
    pts = [(rng.uniform(0.3, w - 0.3), rng.uniform(0.3, h - 0.3)) for _ in range(2)]
    return pts[0], pts[1], walls


@pytest.mark.parametrize("relax", [False, True])
def test_plan_matches_the_literal_planner(relax):
    rng = random.Random(14)
    detours = 0
    for _ in range(150):
        start, goal, walls = scene(rng)
        clearance = rng.choice([0.55, 0.75])
        got = plan(start, goal, walls, clearance, relax_near_only=relax)
        assert got == reference_plan(start, goal, walls, clearance, relax_near_only=relax)
        detours += len(got) > 1
    assert detours > 15  # the scenes make the planner work, not just the straight line
