"""Structures <-> OWL individuals: how each kind is laid out as triples in the KB.

Every structure is a tree of named individuals under one root IRI in the KB namespace
(``http://taskkb.org/kb/activity/patrol-the-lab``, parts below it:
``.../patrol-the-lab/item/3``), so a structure is written, replaced and deleted as one unit. Links
between parts are object properties; the activity an item runs is its label (``tk:activityLabel``)
so a task may call a task trained later; classes a structure refers to (a graph's activities,
properties and objects) are annotation values holding the class IRI, which keeps the ABox in
OWL 2 DL. ``docs/ontology.md`` shows each layout with SPARQL.

Triples here are plain Python: ``(subject_iri, predicate_iri, object)`` where the object is an
:class:`IRI` or a literal (str, int, float, bool). Nothing here touches owlready2.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections import defaultdict
from functools import lru_cache
from typing import Any, Callable, Iterable
from urllib.parse import quote

from kb.structures import (CONDITION_CLASSES, BehaviorNetwork, Condition, Contingency,
                           InferredTask, NetworkLink,
                           NetworkNode, ObjectState, Step, Structure, Task, TaskGraph, TaskItem,
                           TaskMap,
                           Todolist, TodoItem, Transition, TransitionProperty, ZoneState,
                           normalize_label)
from ontology.errors import KBFileError
from ontology.vocab import (KB_NAMESPACE, NAMESPACE, OWL_NAMED_INDIVIDUAL, RDF_TYPE, RDFS_LABEL,
                            TK)


class IRI(str):
    """A resource (as opposed to a string literal) in a triple's object position."""

    __slots__ = ()


Triple = tuple[str, str, Any]

#: the class of each kind's root individual, and back
KIND_CLASS = {"inferred": TK.InferredTask, "task": TK.Task, "todolist": TK.Todolist,
              "graph": TK.TaskGraph, "network": TK.BehaviorNetwork, "taskmap": TK.TaskMap}
#: most specific first: an inferred task is typed both tk:InferredTask and tk:Task
CLASS_KIND = {v: k for k, v in KIND_CLASS.items()}
ITEM_CLASS = {"activity": TK.TaskItem, "if": TK.IfItem, "while": TK.WhileItem,
              "exit": TK.ExitItem, "fail": TK.FailItem}
CLASS_ITEM = {v: k for k, v in ITEM_CLASS.items()}
LINK_CLASS = {"permanent": TK.PermanentLink, "enabling": TK.EnablingLink,
              "ordering": TK.OrderingLink}
CLASS_LINK = {v: k for k, v in LINK_CLASS.items()}

_SLUG = re.compile(r"[^a-z0-9]+")


def slug(label: str) -> str:
    """A readable IRI segment for a label; a hash suffix keeps distinct labels distinct."""
    key = normalize_label(label)
    s = _SLUG.sub("-", key).strip("-")
    if s.replace("-", " ") != key or not s:
        s = f"{s}-{hashlib.sha1(key.encode()).hexdigest()[:8]}".strip("-")
    return s


def root_iri(kind: str, label: str) -> str:
    """Where a structure lives. Activities share one label space; graphs have their own."""
    space = "graph" if kind == "graph" else "activity"
    return f"{KB_NAMESPACE}{space}/{slug(label)}"


@lru_cache(maxsize=65536)
def _segment(s: str) -> str:
    return "/" + quote(s, safe="")


def _part(root: str, *segments: Any) -> str:
    return root + "".join(_segment(str(s)) for s in segments)


class _Writer:
    def __init__(self) -> None:
        self.triples: list[Triple] = []

    def node(self, iri: str, cls: str) -> str:
        self.triples.append((iri, RDF_TYPE, IRI(cls)))
        self.triples.append((iri, RDF_TYPE, IRI(OWL_NAMED_INDIVIDUAL)))
        return iri

    def add(self, s: str, p: str, o: Any) -> None:
        if o is None:
            return
        self.triples.append((s, p, o))

    def params(self, s: str, params: dict) -> None:
        if params:
            self.add(s, TK.params, json.dumps(params, sort_keys=True))

    def condition(self, iri: str, c: Condition, position: int = 0) -> str:
        self.node(iri, TK.Condition)
        self.add(iri, RDF_TYPE, IRI(TK[CONDITION_CLASSES[c.predicate]]))
        self.add(iri, TK.predicate, c.predicate)
        if c.zone:
            self.add(iri, TK.zone, c.zone)
        self.add(iri, TK.subject, c.subject)
        self.add(iri, TK.negated, c.negated)
        self.add(iri, TK.position, position)
        if c.text:
            self.add(iri, TK.text, c.text)
        return IRI(iri)


def encode(structure: Structure, class_iri: Callable[[str], str]) -> tuple[str, list[Triple]]:
    """The root IRI and all triples of ``structure``.

    ``class_iri`` maps a class name to its IRI (raising ``UnknownTermError``); task graphs need
    it because their vertices, properties and objects are classes of the TBox.
    """
    from kb import provenance  # late: provenance builds on this module's IRI and Triple
    root = root_iri(structure.kind, structure.label)
    w = _Writer()
    w.node(root, KIND_CLASS[structure.kind])
    w.add(root, RDFS_LABEL, structure.label)
    when = provenance.now()
    w.add(root, TK.createdAt, when)
    # who, when, how and from what (PROV-O), so every backend that stores these triples has it
    derived, steps = [], None
    if isinstance(structure, InferredTask) and structure.graph:
        derived.append(root_iri("graph", structure.graph))
    elif isinstance(structure, TaskMap):
        steps = len(structure.steps)
    elif isinstance(structure, BehaviorNetwork):
        steps = len(structure.nodes)
    w.triples.extend(provenance.root_triples(root, structure.kind, when, derived, steps))
    if isinstance(structure, InferredTask):
        w.node(root, TK.Task)
        w.add(root, TK.fromGraph, structure.graph)
    if isinstance(structure, Task):
        _encode_task(w, root, structure)
    elif isinstance(structure, Todolist):
        w.add(root, TK.maxNumTries, structure.max_num_tries)
        for n, item in enumerate(structure.items):
            iri = w.node(_part(root, "item", n), TK.TodoItem)
            w.add(root, TK.hasTodoItem, IRI(iri))
            w.add(iri, TK.position, n)
            w.add(iri, TK.activityLabel, item.activity)
            w.params(iri, item.params)
    elif isinstance(structure, TaskGraph):
        _encode_graph(w, root, structure, class_iri)
    elif isinstance(structure, BehaviorNetwork):
        _encode_network(w, root, structure)
    elif isinstance(structure, TaskMap):
        _encode_taskmap(w, root, structure)
    else:  # pragma: no cover - guarded by the type
        raise TypeError(f"cannot store {type(structure).__name__}")
    return root, w.triples


def _encode_task(w: _Writer, root: str, task: Task) -> None:
    iris = {it.id: _part(root, "item", it.id) for it in task.items}
    for n, it in enumerate(task.items):
        iri = w.node(iris[it.id], ITEM_CLASS[it.kind])
        w.add(root, TK.hasItem, IRI(iri))
        w.add(iri, TK.itemId, it.id)
        w.add(iri, TK.position, n)
        w.add(iri, TK.activityLabel, it.activity)
        w.params(iri, it.params)
        if it.text:
            w.add(iri, TK.text, it.text)
        if it.condition is not None:
            w.add(iri, TK.checks, w.condition(_part(iris[it.id], "condition"), it.condition))
        for name, prop in (("enabling", TK.enablingPrecondition),
                           ("permanent", TK.permanentPrecondition)):
            for k, c in enumerate(getattr(it, name)):
                w.add(iri, prop, w.condition(_part(iris[it.id], name, k), c, k))
        for link, prop in (("on_success", TK.onSuccess), ("on_failure", TK.onFailure)):
            target = getattr(it, link)
            if target is not None:
                w.add(iri, prop, IRI(iris[target]))
    if task.first is not None:
        w.add(root, TK.firstItem, IRI(iris[task.first]))
    for n, c in enumerate(task.contingencies):
        iri = w.node(_part(root, "contingency", n), TK.Contingency)
        w.add(root, TK.hasContingency, IRI(iri))
        w.add(iri, TK.position, n)
        w.add(iri, TK.event, w.condition(_part(root, "contingency", n, "event"), c.event))
        w.add(iri, TK.activityLabel, c.activity)
        w.params(iri, c.params)
        w.add(iri, TK.resume, c.resume)


def _encode_graph(w: _Writer, root: str, g: TaskGraph, class_iri: Callable[[str], str]) -> None:
    graph_root_triples(w, root, g, class_iri, whole=True)
    for n, name in enumerate(g.vertices):
        graph_vertex_triples(w, root, n, name, class_iri)
    for n, t in enumerate(g.transitions):
        graph_transition_triples(w, root, n, t, class_iri)


def vertex_iri(root: str, name: str) -> str:
    return _part(root, "vertex", name)


def transition_iri(root: str, n: int) -> str:
    return _part(root, "transition", n)


def graph_root_triples(w: _Writer, root: str, g: TaskGraph,
                       class_iri: Callable[[str], str], whole: bool = False,
                       since: int | None = None) -> None:
    """The graph's own scalar triples (demonstration count, P_g) and its demonstration records;
    parts link themselves. ``whole``: the graph is written whole, with a record for every
    demonstration; otherwise only the records of demonstrations ``since`` .. now (an
    incremental update: :func:`kb.provenance.graph_demonstration_triples`)."""
    from kb import provenance
    w.add(root, TK.demonstrations, g.demonstrations)
    for name in g.properties:
        w.add(root, TK.graphProperty, IRI(class_iri(name)))
    w.triples.extend(provenance.graph_demonstration_triples(
        root, g.demonstrations, every=whole, since=since))


def graph_vertex_triples(w: _Writer, root: str, n: int, name: str,
                         class_iri: Callable[[str], str]) -> None:
    iri = w.node(vertex_iri(root, name), TK.GraphVertex)
    w.add(root, TK.hasVertex, IRI(iri))
    w.add(iri, TK.position, n)
    w.add(iri, TK.activityClass, IRI(class_iri(name)))


def graph_transition_triples(w: _Writer, root: str, n: int, t: Transition,
                             class_iri: Callable[[str], str]) -> None:
    iri = w.node(transition_iri(root, n), TK.Transition)
    w.add(root, TK.hasTransition, IRI(iri))
    w.add(iri, TK.position, n)
    w.add(iri, TK.fromVertex, IRI(vertex_iri(root, t.source)))
    w.add(iri, TK.toVertex, IRI(vertex_iri(root, t.target)))
    w.add(iri, TK.weight, t.weight)
    for obj in t.objects:
        w.add(iri, TK.objectClass, IRI(class_iri(obj)))
    for k, p in enumerate(t.properties):
        piri = w.node(_part(root, "transition", n, "property", k), TK.TransitionProperty)
        w.add(iri, TK.hasTransitionProperty, IRI(piri))
        w.add(piri, TK.position, k)
        w.add(piri, TK.propertyClass, IRI(class_iri(p.property)))
        w.add(piri, TK.isVariable, p.variable)
        w.add(piri, TK.fromValue, json.dumps(p.before))
        w.add(piri, TK.toValue, json.dumps(p.after))


def _encode_network(w: _Writer, root: str, net: BehaviorNetwork) -> None:
    iris = {}
    for n, node in enumerate(net.nodes):
        iri = w.node(_part(root, "node", node.id), TK.NetworkNode)
        iris[node.id] = IRI(iri)
        w.add(root, TK.hasNode, IRI(iri))
        w.add(iri, TK.itemId, node.id)
        w.add(iri, TK.position, n)
        btype, target = split_behavior(node.behavior)
        w.add(iri, TK.behaviorType, btype)
        w.add(iri, TK.target, target)
        w.add(iri, TK.text, node.behavior)
        w.params(iri, node.params)
        w.add(iri, TK.intervalStart, float(node.interval[0]))
        w.add(iri, TK.intervalEnd, float(node.interval[1]))
        w.add(iri, TK.salient, node.salient)
    for n, lk in enumerate(net.links):
        iri = w.node(_part(root, "link", n), LINK_CLASS[lk.type])
        w.add(root, TK.hasLink, IRI(iri))
        w.add(iri, TK.position, n)
        w.add(iri, TK.linkFrom, iris[lk.source])
        w.add(iri, TK.linkTo, iris[lk.target])


def split_behavior(behavior: str) -> tuple[str, str | None]:
    """``"Track(green)"`` -> ``("Track", "green")``; ``"Init"`` -> ``("Init", None)``."""
    m = re.fullmatch(r"\s*([^()]+?)\s*(?:\(\s*(.*?)\s*\))?\s*", behavior)
    if not m:
        return behavior, None
    return m.group(1), (m.group(2) or None)


def _encode_taskmap(w: _Writer, root: str, tm: TaskMap) -> None:
    for n, s in enumerate(tm.steps):
        iri = w.node(_part(root, "step", n), TK.TaskMapStep)
        w.add(root, TK.hasStep, IRI(iri))
        w.add(iri, TK.position, n)
        w.add(iri, TK.primitive, s.primitive)
        w.add(iri, TK.objectId, s.object)
        w.add(iri, TK.zone, s.zone)
        _xyz(w, iri, s.pos)
    for which, prop, zones in (("final", TK.hasFinalState, tm.final),
                               ("initial", TK.hasInitialState, tm.initial)):
        for zname, state in zones.items():
            ziri = w.node(_part(root, which, zname), TK.ZoneState)
            w.add(root, prop, IRI(ziri))
            w.add(ziri, TK.zone, zname)
            w.add(ziri, TK.hasPose, state.pose is not None)
            if state.pose is not None:
                w.add(ziri, TK.x, float(state.pose[0]))
                w.add(ziri, TK.y, float(state.pose[1]))
                w.add(ziri, TK.yaw, float(state.pose[2]))
            for k, obj in enumerate(state.objects):
                oiri = w.node(_part(ziri, "object", k), TK.ObjectPlacement)
                w.add(ziri, TK.hasPlacement, IRI(oiri))
                w.add(oiri, TK.position, k)
                w.add(oiri, TK.objectId, obj.id)
                w.add(oiri, TK.objectType, obj.type)
                _xyz(w, oiri, obj.pos)


def _xyz(w: _Writer, iri: str, pos: Iterable[float]) -> None:
    x, y, z = pos
    w.add(iri, TK.x, float(x))
    w.add(iri, TK.y, float(y))
    w.add(iri, TK.z, float(z))


# --------------------------------------------------------------------------- decoding


class _Node:
    """The triples of one subject, with typed getters that name what is missing."""

    def __init__(self, iri: str, props: dict[str, list], nodes: dict[str, _Node]):
        self.iri, self.props, self.nodes = iri, props, nodes

    def all(self, p: str) -> list:
        return self.props.get(p, [])

    def one(self, p: str, default: Any = ...) -> Any:
        values = self.props.get(p)
        if not values:
            if default is ...:
                raise KBFileError(f"stored structure is torn: {self.iri} has no {_local(p)}")
            return default
        return values[0]

    def ref(self, p: str) -> _Node | None:
        iri = self.one(p, None)
        return None if iri is None else self.nodes.get(iri)

    def refs(self, p: str) -> list[_Node]:
        out = [self.nodes[i] for i in self.all(p) if i in self.nodes]
        return sorted(out, key=lambda n: n.one(TK.position, 0))

    def params(self) -> dict:
        raw = self.one(TK.params, None)
        return json.loads(raw) if raw else {}

    def types(self) -> list[str]:
        return self.all(RDF_TYPE)


def _local(iri: str) -> str:
    return iri[len(NAMESPACE):] if iri.startswith(NAMESPACE) else iri


def decode(root: str, triples: Iterable[Triple], class_name: Callable[[str], str]) -> Structure:
    """Rebuild the structure rooted at ``root`` from its triples (the inverse of :func:`encode`)."""
    props: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for s, p, o in triples:
        props[s][p].append(o)
    nodes: dict[str, _Node] = {}
    for s, pd in props.items():
        nodes[s] = _Node(s, pd, nodes)
    if root not in nodes:
        raise KBFileError(f"no structure stored at {root}")
    r = nodes[root]
    kind = _most_specific_kind(r.types())
    label = str(r.one(RDFS_LABEL))
    if kind == "inferred":
        t = _decode_task(r, label)
        return InferredTask(t.label, t.items, t.first, t.contingencies,
                            str(r.one(TK.fromGraph, "")))
    if kind == "task":
        return _decode_task(r, label)
    if kind == "todolist":
        return Todolist(label, [TodoItem(str(n.one(TK.activityLabel)), n.params())
                                for n in r.refs(TK.hasTodoItem)], int(r.one(TK.maxNumTries, 1)))
    if kind == "graph":
        return _decode_graph(r, label, class_name)
    if kind == "network":
        return _decode_network(r, label)
    if kind == "taskmap":
        return _decode_taskmap(r, label)
    raise KBFileError(f"{root} is not a stored structure of a known kind")


def _most_specific_kind(types) -> str | None:
    found = {CLASS_KIND[t] for t in types if t in CLASS_KIND}
    for kind in KIND_CLASS:  # ordered most specific first
        if kind in found:
            return kind
    return None


def _condition(n: _Node) -> Condition:
    return Condition(str(n.one(TK.predicate)), str(n.one(TK.subject)),
                     bool(n.one(TK.negated, False)), str(n.one(TK.text, "")),
                     str(n.one(TK.zone, "")))


def _decode_task(r: _Node, label: str) -> Task:
    items = []
    for n in r.refs(TK.hasItem):
        kind = next((CLASS_ITEM[t] for t in n.types() if t in CLASS_ITEM), "activity")
        succ, fail = n.ref(TK.onSuccess), n.ref(TK.onFailure)
        cond = n.ref(TK.checks)
        act = n.one(TK.activityLabel, None)
        items.append(TaskItem(
            id=str(n.one(TK.itemId)), kind=kind, activity=None if act is None else str(act),
            params=n.params(), condition=_condition(cond) if cond else None,
            enabling=[_condition(c) for c in n.refs(TK.enablingPrecondition)],
            permanent=[_condition(c) for c in n.refs(TK.permanentPrecondition)],
            on_success=str(succ.one(TK.itemId)) if succ else None,
            on_failure=str(fail.one(TK.itemId)) if fail else None,
            text=str(n.one(TK.text, ""))))
    first = r.ref(TK.firstItem)
    conts = [Contingency(_condition(c.ref(TK.event)), str(c.one(TK.activityLabel)), c.params(),
                         bool(c.one(TK.resume, True))) for c in r.refs(TK.hasContingency)]
    return Task(label, items, str(first.one(TK.itemId)) if first else None, conts)


def _decode_graph(r: _Node, label: str, class_name: Callable[[str], str]) -> TaskGraph:
    vertices = r.refs(TK.hasVertex)
    vname = {v.iri: class_name(v.one(TK.activityClass)) for v in vertices}
    transitions = []
    for t in r.refs(TK.hasTransition):
        props = [TransitionProperty(class_name(p.one(TK.propertyClass)),
                                    json.loads(p.one(TK.fromValue, "null")),
                                    json.loads(p.one(TK.toValue, "null")),
                                    bool(p.one(TK.isVariable, False)))
                 for p in t.refs(TK.hasTransitionProperty)]
        transitions.append(Transition(vname[t.one(TK.fromVertex)], vname[t.one(TK.toVertex)],
                                      int(t.one(TK.weight, 1)), props,
                                      sorted(class_name(o) for o in t.all(TK.objectClass))))
    return TaskGraph(label, [vname[v.iri] for v in vertices], transitions,
                     sorted(class_name(p) for p in r.all(TK.graphProperty)),
                     int(r.one(TK.demonstrations, 0)))


def _decode_network(r: _Node, label: str) -> BehaviorNetwork:
    nodes = r.refs(TK.hasNode)
    ids = {n.iri: str(n.one(TK.itemId)) for n in nodes}
    out_nodes = [NetworkNode(ids[n.iri], str(n.one(TK.text)), n.params(),
                             (float(n.one(TK.intervalStart)), float(n.one(TK.intervalEnd))),
                             bool(n.one(TK.salient, False))) for n in nodes]
    links = []
    for lk in r.refs(TK.hasLink):
        kind = next((CLASS_LINK[t] for t in lk.types() if t in CLASS_LINK), None)
        if kind is None:
            raise KBFileError(f"stored structure is torn: {lk.iri} has no link type")
        links.append(NetworkLink(ids[lk.one(TK.linkFrom)], ids[lk.one(TK.linkTo)], kind))
    return BehaviorNetwork(label, out_nodes, links)


def _decode_taskmap(r: _Node, label: str) -> TaskMap:
    steps = [Step(str(s.one(TK.primitive)), str(s.one(TK.objectId)), str(s.one(TK.zone)),
                  (float(s.one(TK.x)), float(s.one(TK.y)), float(s.one(TK.z))))
             for s in r.refs(TK.hasStep)]

    def zones(prop: str) -> dict[str, ZoneState]:
        out = {}
        for z in sorted((r.nodes[i] for i in r.all(prop) if i in r.nodes),
                        key=lambda n: n.iri):
            pose = None
            if z.one(TK.hasPose, False):
                pose = (float(z.one(TK.x)), float(z.one(TK.y)), float(z.one(TK.yaw)))
            objs = [ObjectState(str(o.one(TK.objectId)), str(o.one(TK.objectType)),
                                (float(o.one(TK.x)), float(o.one(TK.y)), float(o.one(TK.z))))
                    for o in z.refs(TK.hasPlacement)]
            out[str(z.one(TK.zone))] = ZoneState(objs, pose)
        return out

    return TaskMap(label, steps, zones(TK.hasFinalState), zones(TK.hasInitialState))
