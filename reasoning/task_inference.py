"""Task inference over a learned task graph (seed 003, section III-D, Algorithm 2).

Given a request (a_key, a_stop) and the current properties:

1. a_start: the given start, else the vertex the current properties point to (the vertex whose
   incoming transitions leave the world the way it is now), else the graph's entry vertex;
   a start outside V ends inference (the paper returns an empty T: here a clear error);
2. a_key and a_stop: the vertices of maximum Wu-Palmer similarity to the requested classes
   (eq. 1), explained by the sibling/backtracking analysis (``reasoning/backtracking.py``);
3. the fewest-hops paths a_start -> a_key and a_key -> a_stop; among equally short paths the one
   of greatest total weight ("find_shortest_path_with_max_weight");
4. T = the two paths merged at a_key;
5. the variables: every user-defined property on a transition of T, with candidate values --
   the individuals of the KB and the objects of the current scene that belong to the property's
   ``tk:valueClass`` (Box, Trash, SqueezeArea for HasDestination in the sorting scenario), or,
   for a literal-valued property, the values seen in the demonstrations.

Readings chosen: ties between equally similar vertices go to the one with the greater total
weight of transitions, then the name; a key whose best similarity is 0 (it shares only the root
with every vertex) is "no similar vertex"; with a_start = a_key the first path is just a_key.
The paper says "Dijkstra" for the paths; with hop counts as costs that is a breadth-first
search, done here with the weight tie-break folded in.
"""

from __future__ import annotations

import weakref
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any

from kb.structures import TaskGraph
from ontology.errors import ValidationError
from reasoning.backtracking import find_analogue
from reasoning.similarity import similarity_values
from reasoning.taxonomy import Taxonomy


class InferenceError(ValidationError):
    """Inference cannot answer: no similar vertex, a start outside the graph, or no path."""


@dataclass(frozen=True)
class VertexMatch:
    """The graph vertex chosen for a requested activity, with its similarity and why."""

    requested: str
    activity: str
    similarity: float
    method: str
    path: tuple[str, ...]

    def to_dict(self) -> dict:
        return {"requested": self.requested, "activity": self.activity,
                "similarity": self.similarity, "method": self.method, "path": list(self.path)}


@dataclass
class Variable:
    """A value the user must fill in: ``property`` of ``activity``, with candidates."""

    activity: str
    property: str
    candidates: list[str] = field(default_factory=list)
    position: int = 0  # index of the activity in the inferred sequence

    def to_dict(self) -> dict:
        return {"activity": self.activity, "property": self.property,
                "candidates": list(self.candidates), "position": self.position}


@dataclass
class Inference:
    """The inferred task T (seed 003, Algorithm 2) and what the user still has to give."""

    graph: str
    activities: list[str]
    start: str
    key_match: VertexMatch
    stop_match: VertexMatch
    variables: list[Variable]

    def to_dict(self) -> dict:
        return {"graph": self.graph, "activities": list(self.activities), "start": self.start,
                "key_match": self.key_match.to_dict(), "stop_match": self.stop_match.to_dict(),
                "variables": [v.to_dict() for v in self.variables]}


class GraphIndex:
    """Adjacency, weights and entry vertex of a task graph, built once per graph version."""

    def __init__(self, graph: TaskGraph) -> None:
        self.graph = graph
        self.succ: dict[str, list[tuple[str, int]]] = defaultdict(list)
        self.edge = {}
        self.total_weight: dict[str, int] = defaultdict(int)
        into: dict[str, list] = defaultdict(list)
        balance: dict[str, int] = defaultdict(int)
        for t in graph.transitions:
            self.succ[t.source].append((t.target, t.weight))
            self.edge[(t.source, t.target)] = t
            self.total_weight[t.source] += t.weight
            self.total_weight[t.target] += t.weight
            balance[t.source] += t.weight
            balance[t.target] -= t.weight
            into[t.target].append(t)
        for adj in self.succ.values():
            adj.sort()
        self.into = into
        vertices = graph.vertices
        self.entry = max(vertices, key=lambda v: (balance[v], self.total_weight[v],
                                                  [-ord(c) for c in v])) if vertices else None

    def best_vertex(self, tax: Taxonomy, requested: str) -> VertexMatch:
        """argmax over V of Sim(a, requested), ties by total weight then name."""
        requested = tax.require(requested)
        best, key = None, None
        vertices = self.graph.vertices
        values = similarity_values(tax, requested, vertices)
        top = max(values, default=0.0)
        for v, value in zip(vertices, values):
            if value < top:
                continue
            k = (value, self.total_weight[v], [-ord(c) for c in v])
            if key is None or k > key:
                best, key = v, k
        if best is None or key[0] <= 0.0:
            raise InferenceError(f"no vertex of graph {self.graph.name!r} is similar to "
                                 f"{requested!r} (they share only the root)")
        why = find_analogue(tax, requested, [best])
        method, path = (why.method, why.path) if why else ("similarity", (requested,))
        if best == requested:
            method, path = "exact", (requested,)
        return VertexMatch(requested, best, key[0], method, path)

    def path(self, source: str, target: str) -> list[str]:
        """Fewest hops from ``source`` to ``target``; ties broken by greatest total weight."""
        if source == target:
            return [source]
        dist = {source: 0}
        best = {source: 0}
        back: dict[str, str] = {}
        frontier = [source]
        succ = self.succ
        into = self.into.get(target, ())
        while frontier and target not in dist:
            # The target's layer is decided by the frontier's edges into the target alone, so
            # when one exists settle it through its in-edges instead of expanding every edge
            # of the layer (in a dense learned graph that last layer is nearly all of E).
            # Same rule as below: heaviest total, then the alphabetically first predecessor.
            settle = None
            for t in into:
                bu = best.get(t.source)
                if bu is None or dist[t.source] != dist[frontier[0]]:
                    continue
                total = bu + t.weight
                if settle is None or total > settle[0] or \
                        (total == settle[0] and t.source < settle[1]):
                    settle = (total, t.source)
            if settle is not None:
                dist[target] = dist[settle[1]] + 1
                back[target] = settle[1]
                break
            layer: dict[str, tuple[int, str]] = {}
            for u in frontier:
                bu = best[u]
                for v, w in succ.get(u, ()):
                    if v in dist:
                        continue
                    total = bu + w
                    old = layer.get(v)
                    # heavier first; equal weight: the alphabetically first predecessor
                    if old is None or total > old[0] or (total == old[0] and u < old[1]):
                        layer[v] = (total, u)
            for v, (w, u) in layer.items():
                dist[v] = dist[u] + 1
                best[v] = w
                back[v] = u
            frontier = sorted(layer)
        if target not in dist:
            raise InferenceError(f"no path from {source!r} to {target!r} in graph "
                                 f"{self.graph.name!r}")
        out = [target]
        while out[-1] != source:
            out.append(back[out[-1]])
        return out[::-1]

    def start_from_properties(self, properties: dict[str, Any]) -> str | None:
        """The vertex whose incoming transitions best explain the current property values."""
        if not properties:
            return None
        scores: dict[str, tuple[int, int]] = {}
        for v, ts in self.into.items():
            hits = 0
            for t in ts:
                for p in t.properties:
                    if not p.variable and p.property in properties and \
                            properties[p.property] == p.after:
                        hits += t.weight
            if hits:
                scores[v] = (hits, self.total_weight[v])
        if not scores:
            return None
        return max(scores, key=lambda v: (scores[v], [-ord(c) for c in v]))


def infer(tax: Taxonomy, graph: TaskGraph, key: str, stop: str, start: str | None = None,
          properties: dict[str, Any] | None = None, scene: list[str] | None = None,
          individuals: dict[str, str] | None = None,
          value_classes: dict[str, list[str]] | None = None,
          index: GraphIndex | None = None) -> Inference:
    """Algorithm 2 on ``graph``.

    ``properties`` are the current property values (for a_start); ``scene`` the objects seen now
    (class or individual names; individuals resolved through ``individuals``, the KB's
    ``name -> class`` map); ``value_classes`` maps a user-defined property to its candidate
    classes (``tk:valueClass`` in the TBox).
    """
    if not graph.vertices:
        raise InferenceError(f"graph {graph.name!r} has no vertices yet: demonstrate first")
    idx = index or GraphIndex(graph)
    individuals = individuals or {}
    if start is not None:
        start_cls = tax.require(start)
        if start_cls not in idx.graph.vertices:
            raise InferenceError(f"start activity {start!r} is not a vertex of graph "
                                 f"{graph.name!r}")
    else:
        start_cls = idx.start_from_properties(properties or {}) or idx.entry
    key_m = idx.best_vertex(tax, key)
    stop_m = idx.best_vertex(tax, stop)
    first = idx.path(start_cls, key_m.activity)
    second = idx.path(key_m.activity, stop_m.activity)
    activities = first + second[1:]
    variables = []
    for i, (u, v) in enumerate(zip(activities, activities[1:])):
        t = idx.edge[(u, v)]
        for p in t.properties:
            if p.variable:
                variables.append(Variable(v, p.property, _candidates(
                    tax, p, (value_classes or {}).get(p.property, []), scene or [],
                    properties or {}, individuals), i + 1))
    return Inference(graph.name, activities, start_cls, key_m, stop_m, variables)


def _candidates(tax: Taxonomy, prop, classes: list[str], scene: list[str],
                properties: dict[str, Any], individuals: dict[str, str]) -> list[str]:
    if not classes:  # literal-valued: what the demonstrations showed
        return [str(v) for v in (prop.after or [])]
    out: list[str] = []

    def fits(cls: str | None) -> bool:
        return cls is not None and cls in tax and any(
            c in tax and tax.is_a(cls, c) for c in classes)

    for name in scene:  # what the sensors see now comes first (seed 003 fig. 5)
        cls = name if name in tax else individuals.get(name)
        if fits(cls) and name not in out:
            out.append(name)
    for value in properties.values():
        if isinstance(value, str):
            cls = value if value in tax else individuals.get(value)
            if fits(cls) and value not in out:
                out.append(value)
    for name, cls in sorted(individuals.items()):
        if fits(cls) and name not in out:
            out.append(name)
    return out


# --------------------------------------------------------------------------- over a KB


def infer_task(kb, name: str, key: str, stop: str, start: str | None = None,
               properties: dict[str, Any] | None = None,
               scene: list[str] | None = None) -> Inference:
    """Algorithm 2 on the stored graph ``name`` of ``kb`` (what ``POST /graphs/{name}/infer``
    answers). Candidates for each variable come from the scene and the KB's individuals of the
    property's ``tk:valueClass``."""
    from ontology.vocab import TK
    from reasoning.taxonomy import taxonomy
    for field_name, value in (("key", key), ("stop", stop)):
        if not isinstance(value, str) or not value.strip():
            raise ValidationError(f"{field_name}: expected an activity class name")
    if start is not None and not isinstance(start, str):
        raise ValidationError("start: expected an activity class name")
    if properties is not None and not isinstance(properties, dict):
        raise ValidationError("properties: expected an object {PROPERTY: VALUE}")
    if scene is not None and (not isinstance(scene, list)
                              or not all(isinstance(s, str) for s in scene)):
        raise ValidationError("objects: expected a list of class or individual names")
    tax = taxonomy(kb)
    for field_name, value in (("key", key), ("stop", stop), ("start", start)):
        if value is not None and value not in tax and value.removeprefix("tk:") not in tax:
            tax.require(value)  # UnknownTermError names it
    index = graph_index(kb, name)
    graph = index.graph
    value_classes: dict[str, list[str]] = {}
    individuals: dict[str, str] = {}
    for t in graph.transitions:
        for p in t.properties:
            if p.variable and p.property not in value_classes:
                classes = kb.class_annotations(p.property, TK.valueClass)
                value_classes[p.property] = classes
                subtree = set().union(*(tax.descendants(c) for c in classes if c in tax)) \
                    if classes else set()
                individuals.update(kb.instances_of(sorted(subtree)))
    for name_ in scene or []:
        if name_ not in tax and name_ not in individuals:
            cls = kb.individual_class(name_)
            if cls:
                individuals[name_] = cls
    return infer(tax, graph, key, stop, start, properties, scene, individuals, value_classes,
                 index)


_INDEXES: "weakref.WeakKeyDictionary[object, dict]" = weakref.WeakKeyDictionary()


def graph_index(kb, name: str) -> GraphIndex:
    """The index of the stored graph ``name``, kept until the KB's data changes; the learner's
    in-memory graph is reused when it is current, so inference after learning reads nothing."""
    from reasoning import task_graph
    version = (kb.data_version, kb.tbox_version)
    per_kb = _INDEXES.setdefault(kb, {})
    hit = per_kb.get(name)
    if hit is not None and hit[0] == version:
        return hit[1]
    learner = task_graph._LEARNERS.get(kb, {}).get(name)
    graph = learner[1].graph if learner is not None and learner[0] == version \
        else kb.load(name, kind="graph")
    index = GraphIndex(graph)
    per_kb[name] = (version, index)
    return index


def save_inferred_task(kb, graph_name: str, label: Any, activities: Any,
                       values: Any = None, learn: bool = True, obj: Any = None):
    """Store an inferred structure, with its variables filled, as a task (seed 003, fig. 5b).

    ``activities`` is the inferred sequence as the user accepted it -- possibly with an activity
    replaced ("replace" in fig. 5b: Unwrap -> Wipe in the cleaning scenario); ``values`` fills
    the variables: ``[{"activity", "property", "value", "position" (optional)}]``. Every variable
    on a transition of the graph along the sequence must be given a value. With ``learn`` the
    sequence (with its values) is also learned into the graph as one more demonstration, so the
    graph grows the new branch. Returns the stored :class:`kb.structures.InferredTask`.
    """
    from kb.structures import InferredTask, TaskItem
    from reasoning.task_graph import learn_demonstrations
    from reasoning.taxonomy import taxonomy
    if not isinstance(label, str) or not label.strip():
        raise ValidationError("label: expected the new task's label")
    if not isinstance(activities, list) or not activities or \
            not all(isinstance(a, str) for a in activities):
        raise ValidationError("activities: expected a non-empty list of activity class names")
    tax = taxonomy(kb)
    graph = kb.load(graph_name, kind="graph")
    acts = []
    for i, a in enumerate(activities):
        try:
            cls = tax.require(a)
        except Exception as exc:
            raise ValidationError(f"activities[{i}]: {exc}") from None
        if not tax.is_a(cls, "Activity"):
            raise ValidationError(f"activities[{i}]: {a!r} is not an activity class")
        acts.append(cls)
    filled: dict[int, dict[str, Any]] = {}
    for j, v in enumerate(values or []):
        where = f"values[{j}]"
        if not isinstance(v, dict) or "property" not in v or "value" not in v:
            raise ValidationError(f"{where}: expected {{'activity', 'property', 'value'}}")
        prop = v["property"]
        if not isinstance(prop, str) or prop not in tax or \
                not tax.is_a(prop, "UserDefinedProperty"):
            raise ValidationError(f"{where}.property: {prop!r} is not a user-defined property")
        pos = v.get("position")
        if pos is None:
            matches = [i for i, a in enumerate(acts) if a == v.get("activity")]
            if not matches:
                raise ValidationError(f"{where}.activity: {v.get('activity')!r} is not in the "
                                      "task's activities")
            pos = matches[0]
        if not isinstance(pos, int) or not 0 <= pos < len(acts):
            raise ValidationError(f"{where}.position: out of range")
        filled.setdefault(pos, {})[prop] = v["value"]
    edges = {(t.source, t.target): t for t in graph.transitions}
    missing = []
    for i, (u, w) in enumerate(zip(acts, acts[1:])):
        t = edges.get((u, w))
        for p in (t.properties if t else []):
            if p.variable and p.property not in filled.get(i + 1, {}):
                missing.append(f"{p.property} of {w} (position {i + 1})")
    if missing:
        raise ValidationError(f"values: fill in {', '.join(missing)}")
    if obj is not None and (not isinstance(obj, str) or not obj.strip()):
        raise ValidationError("object: expected a class, individual or scene object name")
    classes = kb.classes()
    items = []
    for i, a in enumerate(acts):
        params = {"class": a, **filled.get(i, {})}
        if obj is not None:
            params["object"] = obj
        items.append(TaskItem(str(i + 1), activity=classes[a].label or a, params=params,
                              on_success=str(i + 2) if i + 1 < len(acts) else None))
    task = InferredTask(" ".join(label.split()), items, "1", [], graph.name)
    if kb.exists(task.label) and kb.load(task.label).kind != task.kind:
        from ontology.errors import ConflictError
        raise ConflictError(f"label {task.label!r} is already used by another activity")
    kb.save(task)
    if learn:
        learn_demonstrations(kb, graph.name, [[{"activity": a, "properties": filled.get(i, {})}
                                               for i, a in enumerate(acts)]])
    return task
