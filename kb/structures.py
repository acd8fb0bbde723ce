"""The learned structures as plain data: what every layer above ``kb/`` passes around.

Each kind has ``to_dict()`` (the JSON shape of the public contract in ``DESIGN.md``) and
``from_dict()``, which validates client input and raises :class:`ValidationError` naming the
offending field (``steps[2].zone``). ``kb/codec.py`` maps the same dataclasses to OWL
individuals; nothing here knows about owlready2.

Kinds and their seed sections:

* :class:`Task` -- task items with enabling/permanent preconditions and success/failure links,
  plus contingencies (seed 000 section IV-B, fig. 2).
* :class:`Todolist` -- unordered items with ``max_num_tries`` (seed 000 section IV-C).
* :class:`TaskGraph` -- vertices, weighted transitions with properties and objects
  (seed 003 section III-B, Algorithm 1).
* :class:`BehaviorNetwork` -- nodes with intervals and saliency, permanent/enabling/ordering
  links (seed 002 sections 2 and 3.2).
* :class:`TaskMap` -- Pick/Place steps, initial and final zone states (seed 001 section III).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from ontology.errors import ValidationError

# --------------------------------------------------------------------------- validation helpers


def _need(obj: Any, key: str, where: str) -> Any:
    if not isinstance(obj, dict):
        raise ValidationError(f"{where or 'body'}: expected a JSON object, got {_kind(obj)}")
    if key not in obj:
        raise ValidationError(f"{_at(where, key)}: missing")
    return obj[key]


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            int: "a number", float: "a number", type(None): "null"}.get(type(value),
                                                                        type(value).__name__)


def _at(where: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{where}[{key}]"
    return f"{where}.{key}" if where else key


def _str(value: Any, where: str, allow_empty: bool = False) -> str:
    if not isinstance(value, str):
        raise ValidationError(f"{where}: expected a string, got {_kind(value)}")
    if not allow_empty and not value.strip():
        raise ValidationError(f"{where}: must not be empty")
    return value


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise ValidationError(f"{where}: expected true or false, got {_kind(value)}")
    return value


def _int(value: Any, where: str, minimum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValidationError(f"{where}: expected an integer, got {_kind(value)}")
    if minimum is not None and value < minimum:
        raise ValidationError(f"{where}: must be at least {minimum}, got {value}")
    return value


def _num(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValidationError(f"{where}: expected a number, got {_kind(value)}")
    if not math.isfinite(value):
        raise ValidationError(f"{where}: must be a finite number, got {value}")
    return float(value)


def _list(value: Any, where: str) -> list:
    if not isinstance(value, list):
        raise ValidationError(f"{where}: expected a list, got {_kind(value)}")
    return value


def _vec(value: Any, where: str, n: int) -> list[float]:
    items = _list(value, where)
    if len(items) != n:
        raise ValidationError(f"{where}: expected {n} numbers, got {len(items)}")
    return [_num(v, _at(where, i)) for i, v in enumerate(items)]


def _params(value: Any, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValidationError(f"{where}: expected an object, got {_kind(value)}")
    try:
        json.dumps(value)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"{where}: not JSON-serialisable ({exc})") from None
    return dict(value)


def normalize_label(label: str) -> str:
    """The key a label is stored under: case-folded, whitespace collapsed, end punctuation dropped.

    "Patrol the lab", "patrol  the lab." and "PATROL THE LAB" name one activity.
    """
    return " ".join(label.casefold().split()).strip(" .!?")


def _label(value: Any, where: str) -> str:
    text = " ".join(_str(value, where).split())
    if not normalize_label(text):
        raise ValidationError(f"{where}: {value!r} has no letters or digits")
    if len(text) > 200:
        raise ValidationError(f"{where}: longer than 200 characters")
    return text


# --------------------------------------------------------------------------- tasks (seed 000)

#: what a condition can assert (seed 000 section VI, StateChecker(a)): about people -- "you see
#: P", "P is here" -- and about the world -- "the door is open", "the cup is on the table"
#: (a zone of seed 001), "you are holding the cup"; ``ontology/taskkb.owl`` has a class for each
CONDITION_PREDICATES = ("sees", "present", "door_open", "in_zone", "holding")
#: the TBox class of each predicate's conditions
CONDITION_CLASSES = {"sees": "SeesCondition", "present": "PresenceCondition",
                     "door_open": "DoorCondition", "in_zone": "ZoneCondition",
                     "holding": "HoldingCondition"}
ITEM_KINDS = ("activity", "if", "while", "exit", "fail")


@dataclass
class Condition:
    """An assertion StateChecker evaluates: "you see Kevin", "Kevin is not here", "the door is
    open", "the cup is on the table" (``zone`` = "table"), "you are holding the cup".

    ``subject`` is a person's name or "someone" (sees, present), a door ("door"), or an object
    by id, type or kind ("cup", "dishes", "anything") for in_zone and holding.
    """

    predicate: str
    subject: str
    negated: bool = False
    text: str = ""
    zone: str = ""

    def to_dict(self) -> dict:
        d = {"predicate": self.predicate, "subject": self.subject, "negated": self.negated,
             "text": self.text}
        if self.zone:
            d["zone"] = self.zone
        return d

    @classmethod
    def from_dict(cls, d: Any, where: str = "condition") -> Condition:
        pred = _str(_need(d, "predicate", where), _at(where, "predicate"))
        if pred not in CONDITION_PREDICATES:
            raise ValidationError(f"{_at(where, 'predicate')}: {pred!r} is not one of "
                                  f"{', '.join(CONDITION_PREDICATES)}")
        zone = _str(d.get("zone", ""), _at(where, "zone"), allow_empty=True)
        if pred == "in_zone" and not zone:
            raise ValidationError(f"{_at(where, 'zone')}: an in_zone condition needs the zone")
        return cls(pred, _str(_need(d, "subject", where), _at(where, "subject")),
                   _bool(d.get("negated", False), _at(where, "negated")),
                   _str(d.get("text", ""), _at(where, "text"), allow_empty=True), zone)


@dataclass
class TaskItem:
    """One node of a task (seed 000 fig. 2).

    ``kind`` is ``activity`` (run ``activity`` with ``params``), ``if``/``while`` (StateChecker
    on ``condition``; ``on_success`` is the True branch, ``on_failure`` the False branch),
    ``exit`` or ``fail`` (end the task with that status). Links hold item ids.
    """

    id: str
    kind: str = "activity"
    activity: str | None = None
    params: dict = field(default_factory=dict)
    condition: Condition | None = None
    enabling: list[Condition] = field(default_factory=list)
    permanent: list[Condition] = field(default_factory=list)
    on_success: str | None = None
    on_failure: str | None = None
    text: str = ""

    def to_dict(self) -> dict:
        return {"id": self.id, "kind": self.kind, "activity": self.activity,
                "params": self.params,
                "condition": self.condition.to_dict() if self.condition else None,
                "enabling": [c.to_dict() for c in self.enabling],
                "permanent": [c.to_dict() for c in self.permanent],
                "on_success": self.on_success, "on_failure": self.on_failure, "text": self.text}

    @classmethod
    def from_dict(cls, d: Any, where: str = "item") -> TaskItem:
        kind = _str(d.get("kind", "activity") if isinstance(d, dict) else None, _at(where, "kind"))
        if kind not in ITEM_KINDS:
            raise ValidationError(f"{_at(where, 'kind')}: {kind!r} is not one of "
                                  f"{', '.join(ITEM_KINDS)}")
        item = cls(id=_str(_need(d, "id", where), _at(where, "id")), kind=kind)
        if kind == "activity":
            item.activity = _label(_need(d, "activity", where), _at(where, "activity"))
        elif d.get("activity") is not None:
            raise ValidationError(f"{_at(where, 'activity')}: a {kind} item runs no activity")
        item.params = _params(d.get("params"), _at(where, "params"))
        if kind in ("if", "while"):
            item.condition = Condition.from_dict(_need(d, "condition", where),
                                                 _at(where, "condition"))
        for name in ("enabling", "permanent"):
            conds = _list(d.get(name, []), _at(where, name))
            setattr(item, name, [Condition.from_dict(c, _at(_at(where, name), i))
                                 for i, c in enumerate(conds)])
        for name in ("on_success", "on_failure"):
            value = d.get(name)
            setattr(item, name, None if value is None else _str(value, _at(where, name)))
        item.text = _str(d.get("text", ""), _at(where, "text"), allow_empty=True)
        return item


@dataclass
class Contingency:
    """An interrupt event mapped to (activity, resume) (seed 000 section IV-B, "Meanwhile if")."""

    event: Condition
    activity: str
    params: dict = field(default_factory=dict)
    resume: bool = True

    def to_dict(self) -> dict:
        return {"event": self.event.to_dict(), "activity": self.activity, "params": self.params,
                "resume": self.resume}

    @classmethod
    def from_dict(cls, d: Any, where: str = "contingency") -> Contingency:
        return cls(Condition.from_dict(_need(d, "event", where), _at(where, "event")),
                   _label(_need(d, "activity", where), _at(where, "activity")),
                   _params(d.get("params"), _at(where, "params")),
                   _bool(d.get("resume", True), _at(where, "resume")))


@dataclass
class Task:
    """A dialog-trained task: a directed graph of task items (seed 000 section IV-B, fig. 3)."""

    kind: ClassVar[str] = "task"
    label: str
    items: list[TaskItem] = field(default_factory=list)
    first: str | None = None
    contingencies: list[Contingency] = field(default_factory=list)

    def item(self, item_id: str) -> TaskItem:
        for it in self.items:
            if it.id == item_id:
                return it
        raise KeyError(item_id)

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "first": self.first,
                "items": [i.to_dict() for i in self.items],
                "contingencies": [c.to_dict() for c in self.contingencies]}

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> Task:
        label = _label(_need(d, "label", where), _at(where, "label"))
        items = [TaskItem.from_dict(x, _at(_at(where, "items"), i))
                 for i, x in enumerate(_list(d.get("items", []), _at(where, "items")))]
        ids = [i.id for i in items]
        seen: set[str] = set()
        for n, i in enumerate(ids):
            if i in seen:
                raise ValidationError(f"{_at(_at(where, 'items'), n)}.id: duplicate id {i!r}")
            seen.add(i)
        for n, it in enumerate(items):
            for link in ("on_success", "on_failure"):
                target = getattr(it, link)
                if target is not None and target not in seen:
                    raise ValidationError(f"{_at(_at(where, 'items'), n)}.{link}: no item "
                                          f"with id {target!r}")
        first = d.get("first", ids[0] if ids else None)
        if first is not None and first not in seen:
            raise ValidationError(f"{_at(where, 'first')}: no item with id {first!r}")
        conts = [Contingency.from_dict(x, _at(_at(where, "contingencies"), i)) for i, x in
                 enumerate(_list(d.get("contingencies", []), _at(where, "contingencies")))]
        return cls(label, items, first, conts)


@dataclass
class InferredTask(Task):
    """A task whose activities were inferred from a task graph (seed 003, Algorithm 2), with
    the variables filled in: each item runs an activity class (its label in ``activity``) with
    the chosen property values in ``params``. Public kind "graph" (DESIGN.md repertoire)."""

    kind: ClassVar[str] = "inferred"
    graph: str = ""

    def to_dict(self) -> dict:
        out = super().to_dict()
        out["kind"] = PUBLIC_KIND[self.kind]
        out["graph"] = self.graph
        return out

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> InferredTask:
        task = Task.from_dict(d, where)
        graph = _str(d.get("graph", ""), _at(where, "graph"), allow_empty=True)
        return cls(task.label, task.items, task.first, task.contingencies, graph)


@dataclass
class TodoItem:
    """One entry of a todolist: an activity with its parameters (seed 000 section IV-C)."""

    activity: str
    params: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"activity": self.activity, "params": self.params}

    @classmethod
    def from_dict(cls, d: Any, where: str = "item") -> TodoItem:
        return cls(_label(_need(d, "activity", where), _at(where, "activity")),
                   _params(d.get("params"), _at(where, "params")))


@dataclass
class Todolist:
    """Activities run in no particular order, round robin, with retries (seed 000 IV-C)."""

    kind: ClassVar[str] = "todolist"
    label: str
    items: list[TodoItem] = field(default_factory=list)
    max_num_tries: int = 1

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "max_num_tries": self.max_num_tries,
                "items": [i.to_dict() for i in self.items]}

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> Todolist:
        label = _label(_need(d, "label", where), _at(where, "label"))
        items = [TodoItem.from_dict(x, _at(_at(where, "items"), i))
                 for i, x in enumerate(_list(d.get("items", []), _at(where, "items")))]
        return cls(label, items, _int(d.get("max_num_tries", 1), _at(where, "max_num_tries"), 1))


# --------------------------------------------------------------------------- task graphs (seed 003)


@dataclass
class TransitionProperty:
    """A property that changed across a transition; ``variable`` when user-defined."""

    property: str  # a class name below tk:Property
    before: Any = None
    after: Any = None
    variable: bool = False

    def to_dict(self) -> dict:
        return {"property": self.property, "from": self.before, "to": self.after,
                "variable": self.variable}

    @classmethod
    def from_dict(cls, d: Any, where: str = "property") -> TransitionProperty:
        return cls(_str(_need(d, "property", where), _at(where, "property")), d.get("from"),
                   d.get("to"), _bool(d.get("variable", False), _at(where, "variable")))


@dataclass
class Transition:
    """An edge (a_{i-1}, a_i) with weight, properties P_t and objects O_t (seed 003 III-B)."""

    source: str
    target: str
    weight: int = 1
    properties: list[TransitionProperty] = field(default_factory=list)
    objects: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"from": self.source, "to": self.target, "weight": self.weight,
                "properties": [p.to_dict() for p in self.properties],
                "objects": list(self.objects)}

    @classmethod
    def from_dict(cls, d: Any, where: str = "edge") -> Transition:
        props = _list(d.get("properties", []), _at(where, "properties"))
        objs = _list(d.get("objects", []), _at(where, "objects"))
        return cls(_str(_need(d, "from", where), _at(where, "from")),
                   _str(_need(d, "to", where), _at(where, "to")),
                   _int(d.get("weight", 1), _at(where, "weight"), 1),
                   [TransitionProperty.from_dict(p, _at(_at(where, "properties"), i))
                    for i, p in enumerate(props)],
                   [_str(o, _at(_at(where, "objects"), i)) for i, o in enumerate(objs)])


@dataclass
class TaskGraph:
    """G(V, E, P_g): activity vertices, weighted transitions, graph properties (seed 003 III-B)."""

    kind: ClassVar[str] = "graph"
    name: str
    vertices: list[str] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)
    properties: list[str] = field(default_factory=list)
    demonstrations: int = 0

    @property
    def label(self) -> str:
        return self.name

    def to_dict(self) -> dict:
        return {"name": self.name, "nodes": list(self.vertices),
                "edges": [t.to_dict() for t in self.transitions],
                "properties": list(self.properties), "demonstrations": self.demonstrations}

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> TaskGraph:
        name = _label(_need(d, "name", where), _at(where, "name"))
        nodes = _list(d.get("nodes", []), _at(where, "nodes"))
        edges = _list(d.get("edges", []), _at(where, "edges"))
        props = _list(d.get("properties", []), _at(where, "properties"))
        graph = cls(name, [_str(v, _at(_at(where, "nodes"), i)) for i, v in enumerate(nodes)],
                    [Transition.from_dict(e, _at(_at(where, "edges"), i))
                     for i, e in enumerate(edges)],
                    [_str(p, _at(_at(where, "properties"), i)) for i, p in enumerate(props)],
                    _int(d.get("demonstrations", 0), _at(where, "demonstrations"), 0))
        known = set(graph.vertices)
        for i, t in enumerate(graph.transitions):
            for end, value in (("from", t.source), ("to", t.target)):
                if value not in known:
                    raise ValidationError(f"{_at(_at(where, 'edges'), i)}.{end}: {value!r} is not "
                                          "a node of the graph")
        return graph


# --------------------------------------------------------------------------- behavior networks (002)

LINK_TYPES = ("permanent", "enabling", "ordering")


@dataclass
class NetworkNode:
    """A behavior instance: type with target (``Track(green)``), parameters, interval, saliency."""

    id: str
    behavior: str
    params: dict = field(default_factory=dict)
    interval: tuple[float, float] = (0.0, 0.0)
    salient: bool = False

    def to_dict(self) -> dict:
        return {"id": self.id, "behavior": self.behavior, "params": self.params,
                "interval": list(self.interval), "salient": self.salient}

    @classmethod
    def from_dict(cls, d: Any, where: str = "node") -> NetworkNode:
        t1, t2 = _vec(d.get("interval", [0.0, 0.0]), _at(where, "interval"), 2)
        if t2 < t1:
            raise ValidationError(f"{_at(where, 'interval')}: ends ({t2}) before it starts ({t1})")
        return cls(_str(_need(d, "id", where), _at(where, "id")),
                   _str(_need(d, "behavior", where), _at(where, "behavior")),
                   _params(d.get("params"), _at(where, "params")), (t1, t2),
                   _bool(d.get("salient", False), _at(where, "salient")))


@dataclass
class NetworkLink:
    """A precondition link: ``source``'s effects are a ``type`` precondition of ``target``."""

    source: str
    target: str
    type: str

    def to_dict(self) -> dict:
        return {"from": self.source, "to": self.target, "type": self.type}

    @classmethod
    def from_dict(cls, d: Any, where: str = "link") -> NetworkLink:
        kind = _str(_need(d, "type", where), _at(where, "type"))
        if kind not in LINK_TYPES:
            raise ValidationError(f"{_at(where, 'type')}: {kind!r} is not one of "
                                  f"{', '.join(LINK_TYPES)}")
        return cls(_str(_need(d, "from", where), _at(where, "from")),
                   _str(_need(d, "to", where), _at(where, "to")), kind)


@dataclass
class BehaviorNetwork:
    """Behaviors linked by permanent, enabling and ordering preconditions (seed 002 section 2)."""

    kind: ClassVar[str] = "network"
    label: str
    nodes: list[NetworkNode] = field(default_factory=list)
    links: list[NetworkLink] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind,
                "nodes": [n.to_dict() for n in self.nodes],
                "links": [lk.to_dict() for lk in self.links]}

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> BehaviorNetwork:
        label = _label(_need(d, "label", where), _at(where, "label"))
        nodes = [NetworkNode.from_dict(x, _at(_at(where, "nodes"), i))
                 for i, x in enumerate(_list(d.get("nodes", []), _at(where, "nodes")))]
        ids = {n.id for n in nodes}
        if len(ids) != len(nodes):
            raise ValidationError(f"{_at(where, 'nodes')}: node ids are not unique")
        links = [NetworkLink.from_dict(x, _at(_at(where, "links"), i))
                 for i, x in enumerate(_list(d.get("links", []), _at(where, "links")))]
        for i, lk in enumerate(links):
            for end, value in (("from", lk.source), ("to", lk.target)):
                if value not in ids:
                    raise ValidationError(f"{_at(_at(where, 'links'), i)}.{end}: no node with "
                                          f"id {value!r}")
        return cls(label, nodes, links)


# --------------------------------------------------------------------------- task maps (seed 001)


@dataclass
class ObjectState:
    """One object of a zone state: id, type, position in the zone's frame (seed 001 eq. 2)."""

    id: str
    type: str
    pos: tuple[float, float, float]

    def to_dict(self) -> dict:
        return {"id": self.id, "type": self.type, "pos": list(self.pos)}

    @classmethod
    def from_dict(cls, d: Any, where: str = "object") -> ObjectState:
        return cls(_str(_need(d, "id", where), _at(where, "id")),
                   _str(_need(d, "type", where), _at(where, "type")),
                   tuple(_vec(_need(d, "pos", where), _at(where, "pos"), 3)))


@dataclass
class ZoneState:
    """S^i_k: the objects a zone of interest holds, and optionally its pose [x, y, yaw]."""

    objects: list[ObjectState] = field(default_factory=list)
    pose: tuple[float, float, float] | None = None

    def to_dict(self) -> dict:
        out: dict = {"objects": [o.to_dict() for o in self.objects]}
        if self.pose is not None:
            out["pose"] = list(self.pose)
        return out

    @classmethod
    def from_dict(cls, d: Any, where: str = "zone") -> ZoneState:
        objs = _list(_need(d, "objects", where), _at(where, "objects"))
        state = cls([ObjectState.from_dict(o, _at(_at(where, "objects"), i))
                     for i, o in enumerate(objs)])
        ids = [o.id for o in state.objects]
        if len(set(ids)) != len(ids):
            raise ValidationError(f"{_at(where, 'objects')}: object ids are not unique")
        if d.get("pose") is not None:
            state.pose = tuple(_vec(d["pose"], _at(where, "pose"), 3))
        return state


def zones_from_dict(d: Any, where: str) -> dict[str, ZoneState]:
    """Validate a ZONE STATE object (zone name -> zone state)."""
    if not isinstance(d, dict):
        raise ValidationError(f"{where}: expected an object of zones, got {_kind(d)}")
    return {_str(z, where): ZoneState.from_dict(s, _at(where, z)) for z, s in d.items()}


def zones_to_dict(zones: dict[str, ZoneState]) -> dict:
    return {z: s.to_dict() for z, s in zones.items()}


STEP_PRIMITIVES = ("pick", "place")


@dataclass
class Step:
    """One Pick or Place on one object in one zone (seed 001 section III, fig. 1)."""

    primitive: str
    object: str
    zone: str
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def to_dict(self) -> dict:
        return {"primitive": self.primitive, "object": self.object, "zone": self.zone,
                "pos": list(self.pos)}

    @classmethod
    def from_dict(cls, d: Any, where: str = "step") -> Step:
        prim = _str(_need(d, "primitive", where), _at(where, "primitive"))
        if prim not in STEP_PRIMITIVES:
            raise ValidationError(f"{_at(where, 'primitive')}: {prim!r} is not pick or place")
        return cls(prim, _str(_need(d, "object", where), _at(where, "object")),
                   _str(_need(d, "zone", where), _at(where, "zone")),
                   tuple(_vec(d.get("pos", [0, 0, 0]), _at(where, "pos"), 3)))


@dataclass
class TaskMap:
    """The strip-like map: steps and the final state of every zone (seed 001 section III)."""

    kind: ClassVar[str] = "taskmap"
    label: str
    steps: list[Step] = field(default_factory=list)
    final: dict[str, ZoneState] = field(default_factory=dict)
    initial: dict[str, ZoneState] = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind,
                "steps": [s.to_dict() for s in self.steps], "final": zones_to_dict(self.final),
                "initial": zones_to_dict(self.initial)}

    @classmethod
    def from_dict(cls, d: Any, where: str = "") -> TaskMap:
        label = _label(_need(d, "label", where), _at(where, "label"))
        steps = [Step.from_dict(s, _at(_at(where, "steps"), i))
                 for i, s in enumerate(_list(d.get("steps", []), _at(where, "steps")))]
        return cls(label, steps, zones_from_dict(d.get("final", {}), _at(where, "final")),
                   zones_from_dict(d.get("initial", {}), _at(where, "initial")))


#: every storable kind, by its ``kind`` name
KINDS: dict[str, type] = {c.kind: c for c in (Task, InferredTask, Todolist, TaskGraph,
                                              BehaviorNetwork, TaskMap)}
#: the kind names of the public contract, where the internal one differs
PUBLIC_KIND = {"inferred": "graph"}
Structure = Task | Todolist | TaskGraph | BehaviorNetwork | TaskMap
