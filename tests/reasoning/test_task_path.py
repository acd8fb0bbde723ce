"""``GraphIndex.path`` (seed 003, Algorithm 2 step 3) against a slow, obviously-correct reference.

The index settles the target's layer through the target's incoming edges instead of expanding
the whole last layer; these tests hold it to the plain layer-by-layer search on many random
graphs, sparse and dense, with tied weights so the tie-breaks are exercised.
"""

import random

import pytest

from kb import TaskGraph, Transition
from reasoning.task_inference import GraphIndex, InferenceError


def reference_path(graph: TaskGraph, source: str, target: str) -> list[str] | None:
    """Fewest hops; per layer each vertex keeps the heaviest total from the previous layer,
    equal totals going to the alphabetically first predecessor. Every layer fully expanded."""
    if source == target:
        return [source]
    succ: dict[str, list[tuple[str, int]]] = {}
    for t in graph.transitions:
        succ.setdefault(t.source, []).append((t.target, t.weight))
    dist, best, back = {source: 0}, {source: 0}, {}
    frontier = [source]
    while frontier and target not in dist:
        layer: dict[str, tuple[int, str]] = {}
        for u in frontier:
            for v, w in succ.get(u, ()):
                if v in dist:
                    continue
                cand = (best[u] + w, u)
                old = layer.get(v)
                if old is None or cand[0] > old[0] or (cand[0] == old[0] and u < old[1]):
                    layer[v] = cand
        for v, (w, u) in layer.items():
            dist[v], best[v], back[v] = dist[u] + 1, w, u
        frontier = sorted(layer)
    if target not in dist:
        return None
    out = [target]
    while out[-1] != source:
        out.append(back[out[-1]])
    return out[::-1]


def random_graph(rng: random.Random, n: int, edges: int) -> TaskGraph:
    names = [f"A{i}" for i in range(n)]
    seen, transitions = set(), []
    for _ in range(edges):
        u, v = rng.choice(names), rng.choice(names)
        if u != v and (u, v) not in seen:
            seen.add((u, v))
            transitions.append(Transition(u, v, rng.choice([1, 1, 2, 3])))
    return TaskGraph("g", names, transitions)


@pytest.mark.parametrize("n,edges", [(6, 8), (12, 20), (20, 60), (30, 400), (40, 1200)])
def test_path_equals_the_reference(n, edges):
    rng = random.Random(n * 1000 + edges)
    for _ in range(15):
        g = random_graph(rng, n, edges)
        idx = GraphIndex(g)
        for _ in range(20):
            s, t = rng.choice(g.vertices), rng.choice(g.vertices)
            want = reference_path(g, s, t)
            if want is None:
                with pytest.raises(InferenceError, match="no path"):
                    idx.path(s, t)
            else:
                assert idx.path(s, t) == want, (s, t)


def test_tie_on_the_last_hop_goes_to_the_first_predecessor():
    # A -> B, A -> C (equal weight), both -> D (equal weight): B wins by name
    g = TaskGraph("t", ["A", "B", "C", "D"], [
        Transition("A", "C", 2), Transition("A", "B", 2),
        Transition("C", "D", 1), Transition("B", "D", 1)])
    assert GraphIndex(g).path("A", "D") == ["A", "B", "D"]
    g.transitions[2].weight = 2  # now C -> D is heavier
    assert GraphIndex(g).path("A", "D") == ["A", "C", "D"]
