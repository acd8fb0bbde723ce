"""Task-graph learning from demonstrations (seed 003, section III-B/C, Algorithm 1).

A demonstration is a sequence of observations ``{"activity": CLASS, "properties": {PROPERTY:
VALUE}, "objects": [OBJECT]}``. For every consecutive pair (a_{i-1}, a_i) the learner

1. adds a_i (and a_1) to the vertices V,
2. adds the properties it sees to the graph properties P_g,
3. collects the transition properties P_t: those whose value differs between a_{i-1} and a_i,
4. replaces the value of every property below ``tk:UserDefinedProperty`` by a variable
   (lines 14-16) -- the ontology decides, so a subclass added in an OWL file changes learning,
5. adds the edge with weight 1, or increments its weight, adds properties it did not have, and
   generalises its objects position by position to their common class (lines 17-28).

Readings chosen where the paper is silent (docs/reasoning.md):

* the state persists within a demonstration: a property not observed at a step keeps its last
  observed value, so only real changes become transition properties;
* a transition's objects are those observed at a_i (at a_{i-1} when a_i names none), kept as a
  set of classes (individuals are replaced by their class); a new object generalises the stored
  object it shares the deepest common class with (the paper pairs them by position, which a
  set has not);
* the common class of two classes is their deepest common ancestor (ties: by name); classes of
  different trees generalise to the first one's root;
* a variable keeps the values seen in demonstrations (``to`` lists them) as examples; they are
  offered as candidates only for literal-valued properties.

The learner keeps an edge index, so one demonstration costs O(steps x properties) whatever the
size of the graph, and reports which vertices and transitions it touched so the store rewrites
only those (``KnowledgeBase.update_graph``).
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from typing import Any, Callable

from kb.structures import TaskGraph, Transition, TransitionProperty
from ontology.errors import UnknownTermError, ValidationError
from reasoning.taxonomy import Taxonomy


@dataclass
class Observation:
    """One step of a demonstration: an activity class with the properties and objects seen."""

    activity: str
    properties: dict[str, Any] = field(default_factory=dict)
    objects: list[str] = field(default_factory=list)

    @classmethod
    def from_dict(cls, d: Any, where: str = "step") -> Observation:
        if not isinstance(d, dict):
            raise ValidationError(f"{where}: expected an object with 'activity', got "
                                  f"{type(d).__name__}")
        if "activity" not in d:
            raise ValidationError(f"{where}.activity: missing")
        act = d["activity"]
        if not isinstance(act, str) or not act.strip():
            raise ValidationError(f"{where}.activity: expected a class name")
        props = d.get("properties", {})
        if not isinstance(props, dict):
            raise ValidationError(f"{where}.properties: expected an object "
                                  "{PROPERTY: VALUE}")
        for k, v in props.items():
            try:
                json.dumps(v, allow_nan=False)
            except (TypeError, ValueError):
                raise ValidationError(f"{where}.properties.{k}: not a JSON value") from None
        objs = d.get("objects", [])
        if not isinstance(objs, list) or not all(isinstance(o, str) and o for o in objs):
            raise ValidationError(f"{where}.objects: expected a list of class or individual "
                                  "names")
        return cls(act.strip(), dict(props), list(objs))


def parse_demonstration(steps: Any, tax: Taxonomy,
                        individual_class: Callable[[str], str | None] = lambda name: None,
                        where: str = "steps") -> list[Observation]:
    """Validate a demonstration against the ontology; ValidationError names the bad field.

    Activities must be classes below ``tk:Activity``, property names classes below
    ``tk:Property``, objects classes or individuals the KB knows (``individual_class`` maps an
    individual's name to its class). Objects come back as class names.
    """
    if not isinstance(steps, list) or not steps:
        raise ValidationError(f"{where}: expected a non-empty list of observations")
    out = []
    known: dict[tuple[str, str], str] = {}  # (name, root) -> class, checked once per call

    def below(name: str, root: str, at: str, what: str) -> str:
        hit = known.get((name, root))
        if hit is None:
            hit = known[(name, root)] = _class_below(tax, name, root, at, what)
        return hit

    for i, raw in enumerate(steps):
        obs = Observation.from_dict(raw, f"{where}[{i}]")
        obs.activity = below(obs.activity, "Activity", f"{where}[{i}].activity",
                             "an activity class")
        obs.properties = {below(k, "Property", f"{where}[{i}].properties.{k}",
                                "a property class"): v
                          for k, v in obs.properties.items()}
        classes = []
        for j, o in enumerate(obs.objects):
            name = o[3:] if o.startswith("tk:") else o
            if name in tax.parents:
                classes.append(name)
                continue
            cls = individual_class(o)
            if cls is None or cls not in tax:
                raise ValidationError(f"{where}[{i}].objects[{j}]: {o!r} is neither a class nor "
                                      "an individual of the KB")
            classes.append(cls)
        obs.objects = classes
        out.append(obs)
    return out


def _class_below(tax: Taxonomy, name: str, root: str, where: str, what: str) -> str:
    try:
        cls = tax.require(name)
    except UnknownTermError as exc:
        raise ValidationError(f"{where}: {exc}") from None
    if root not in tax or not tax.is_a(cls, root):
        raise ValidationError(f"{where}: {name!r} is not {what} (not below tk:{root})")
    return cls


def common_class(tax: Taxonomy, a: str, b: str) -> str:
    """The deepest class above both ``a`` and ``b`` (seed 003 Algorithm 1, line 28)."""
    if a == b:
        return a
    anc_b = tax.ancestors[b]
    shared = [c for c in tax.ancestors[a] if c in anc_b]
    if not shared:
        return tax.root_of(a)
    return max(shared, key=lambda c: (tax.depth[c], [-ord(ch) for ch in c]))


@dataclass
class Changes:
    """What one demonstration touched: new vertices, transitions whose content changed, and
    transitions whose weight alone grew (the common case, stored with one update)."""

    vertices: set[str] = field(default_factory=set)
    transitions: set[int] = field(default_factory=set)
    weights: set[int] = field(default_factory=set)

    def merge(self, other: Changes) -> None:
        self.vertices |= other.vertices
        self.transitions |= other.transitions
        self.weights = (self.weights | other.weights) - self.transitions


class TaskGraphLearner:
    """Algorithm 1, incremental: feed demonstrations one at a time with :meth:`learn`."""

    def __init__(self, graph: TaskGraph, tax: Taxonomy) -> None:
        self.graph = copy.deepcopy(graph)
        self.tax = tax
        self._vertex = set(self.graph.vertices)
        self._edge = {(t.source, t.target): n for n, t in enumerate(self.graph.transitions)}
        self._props = set(self.graph.properties)
        self._udp: dict[str, bool] = {}

    def is_user_defined(self, prop: str) -> bool:
        hit = self._udp.get(prop)
        if hit is None:
            hit = self._udp[prop] = ("UserDefinedProperty" in self.tax
                                     and self.tax.is_a(prop, "UserDefinedProperty"))
        return hit

    def learn(self, steps: list[Observation]) -> Changes:
        """Add one (validated) demonstration; return what it touched."""
        g = self.graph
        g.demonstrations += 1
        changes = Changes()
        touched_v, touched_t = changes.vertices, changes.transitions
        if not steps:
            return changes
        self._add_vertex(steps[0].activity, touched_v)
        state = dict(steps[0].properties)
        self._add_props(state)
        for prev, cur in zip(steps, steps[1:]):
            self._add_vertex(cur.activity, touched_v)
            before = dict(state)
            state.update(cur.properties)
            self._add_props(cur.properties)
            changed = []
            # the state only gains keys, so the changed properties are among its keys
            for p in sorted(k for k in state if before.get(k) != state[k]):
                if self.is_user_defined(p):  # lines 14-16: the value becomes a variable
                    changed.append(TransitionProperty(p, None, _examples([], state[p]), True))
                else:
                    changed.append(TransitionProperty(p, before.get(p), state[p]))
            objects = sorted(set(cur.objects or prev.objects))
            key = (prev.activity, cur.activity)
            n = self._edge.get(key)
            if n is None:  # lines 17-19
                n = len(g.transitions)
                g.transitions.append(Transition(prev.activity, cur.activity, 1, changed, objects))
                self._edge[key] = n
                touched_t.add(n)
            elif self._update_edge(g.transitions[n], changed, objects):  # lines 20-28
                touched_t.add(n)
            else:
                changes.weights.add(n)
        changes.weights -= touched_t
        return changes

    def _add_vertex(self, name: str, touched: set[str]) -> None:
        if name not in self._vertex:
            self._vertex.add(name)
            self.graph.vertices.append(name)
            touched.add(name)

    def _add_props(self, props: dict) -> None:
        for p in props:
            if p not in self._props:
                self._props.add(p)
                self.graph.properties.append(p)
        self.graph.properties.sort()

    def _update_edge(self, t: Transition, changed: list[TransitionProperty],
                     objects: list[str]) -> bool:
        """Lines 20-28; True when more than the weight changed."""
        t.weight += 1
        structural = False
        have = {p.property: p for p in t.properties}
        for p in changed:
            old = have.get(p.property)
            if old is None:
                t.properties.append(p)
                structural = True
            elif old.variable and p.variable:
                merged = _examples(old.after, *(p.after or []))
                if merged != old.after:
                    old.after = merged
                    structural = True
        objs = list(t.objects)
        for o in objects:
            if o in objs:
                continue
            if objs:  # line 28: generalise the closest object to the common class
                best = max(range(len(objs)), key=lambda j: (
                    self.tax.depth[common_class(self.tax, objs[j], o)], -j))
                objs[best] = common_class(self.tax, objs[best], o)
            else:
                objs.append(o)
        objs = sorted(set(objs))
        if objs != t.objects:
            t.objects = objs
            structural = True
        return structural


def _examples(existing: Any, *values: Any) -> list:
    """The observed values of a variable, without repeats, in first-seen order."""
    out = list(existing) if isinstance(existing, list) else []
    for v in values:
        if v is not None and v not in out:
            out.append(v)
    return out


# --------------------------------------------------------------------------- over a KB

import threading  # noqa: E402
import weakref  # noqa: E402

_LOCK = threading.Lock()
_LEARNERS: "weakref.WeakKeyDictionary[object, dict]" = weakref.WeakKeyDictionary()


def learn_demonstrations(kb, name: str, demonstrations: list[Any]) -> TaskGraph:
    """Validate ``demonstrations`` (each a list of observations), learn them into the stored
    graph ``name`` (created if missing) and store the change; return the graph.

    Every demonstration is validated before anything is learned, so a rejected request leaves
    the stored graph as it was. The learner is kept between calls (keyed by the KB's data
    version), so a stream of demonstrations never re-reads the graph; the graph returned is the
    learner's own -- read it, do not change it (``TaskGraph.from_dict(g.to_dict())`` copies).
    """
    from kb.structures import _label  # the shared label rule (letters, <= 200 characters)
    from reasoning.taxonomy import taxonomy
    name = _label(name, "name")
    if not isinstance(demonstrations, list) or not demonstrations:
        raise ValidationError("demonstrations: expected a non-empty list")
    tax = taxonomy(kb)
    multi = len(demonstrations) > 1
    parsed = [parse_demonstration(d, tax, kb.individual_class,
                                  where=f"demonstrations[{i}].steps" if multi else "steps")
              for i, d in enumerate(demonstrations)]
    with _LOCK:
        cache = _LEARNERS.setdefault(kb, {})
        version = (kb.data_version, kb.tbox_version)
        hit = cache.get(name)
        if hit is not None and hit[0] == version:
            learner = hit[1]
        else:
            graph = kb.load(name, kind="graph") if kb.exists(name, kind="graph") \
                else TaskGraph(name)
            learner = TaskGraphLearner(graph, tax)
        changes = Changes()
        try:
            for steps in parsed:
                changes.merge(learner.learn(steps))
            kb.update_graph(learner.graph, changes.vertices, changes.transitions,
                            changes.weights)
        except BaseException:
            # the store rolled back; the learner is ahead of it, so forget it
            cache.pop(name, None)
            raise
        cache[name] = ((kb.data_version, kb.tbox_version), learner)
        return learner.graph
