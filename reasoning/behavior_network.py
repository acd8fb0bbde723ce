"""Learning a behavior network from one observed demonstration.

Seed ``002_c033a969663b0262.txt`` (Nicolescu & Mataric), section 3.2, "Behavior network
construction": while the learner follows its teacher, every behavior it owns reports whether its
effects (postconditions) hold; those reports, sampled into a TRACE
(``{"dt", "frames": [{"t", "effects", "params", "salient"}]}``, ``DESIGN.md``), are all the
algorithm sees.

* **On-line part** (:class:`NetworkBuilder`, step 1 of the algorithm): a node is opened when a
  behavior's effects become true; while they hold, its parameters are overwritten with the
  latest observed values (the last observed angle and distance are what ``Track`` learns) and its
  saliency flag collects the teacher's cues; when they become false the node is closed and, if
  the previous node of the same behavior ended within ``epsilon`` of this one's start, the two are
  merged (the interval spans both, the later parameters win, saliency is OR-ed).
* **Off-line part** (:func:`filter_nodes`, :func:`keep_salient`, :func:`build_links`, steps 3
  and 4): nodes shorter than ``min_duration`` (2 s in the paper) or with a distance parameter
  over ``max_distance`` (2 m) are false indications and are dropped; if the teacher marked any
  time as salient, only nodes whose interval holds a salient frame are kept; then every pair of
  kept nodes (J earlier, K later) gets one link whose type comes from the interval end-points.
  :class:`kb.structures.BehaviorNetwork` always gets the ``Init`` node, with every behavior as an
  ordering predecessor (section 2: Init has all behaviors as predecessors and detects completion).

Readings chosen where the paper leaves a choice (also in ``docs/networks.md``):

* **Link rules.** The paper states them twice. The notation list of 3.2 (fig. 2) says: K starts
  inside J (``t1J <= t1K <= t2J``) -> J is a predecessor; permanent if K also ends inside J
  (``t2K <= t2J``), else enabling; K starts after J ends (``t1K > t2J``) -> ordering. Step 4
  says: ``t2J >= t2K`` permanent; ``t2J < t2K and t1K < t2J`` enabling; ``t2J < t1K`` ordering.
  They agree everywhere except when K starts exactly when J ends (``t1K == t2J < t2K``): the
  notation list makes that enabling, step 4 makes no link at all. We follow the **notation
  list** (:func:`link_type`): it covers every case, and the boundary is the common one in a
  sampled trace -- the teacher takes the box (PickUp ends) in the very frame Drop's effect
  starts, and "the box was held just before dropping it" is exactly an enabling precondition.
  :func:`link_type_step4` keeps the other reading for comparison; the tests hold the two against
  each other.
* **Intervals.** A node seen true on frames ``i..j`` has interval ``[t_i, t_(j+1)]``: it ends at
  the time its effects were first seen false (the "just became false" step), or at
  ``t_j + dt`` if they still held in the last frame. So a duration is what was observed, and a
  hand-over (one effect ending, another starting in the same frame) gives equal end-points.
* **Same type.** "A previous behavior of the same type" is read as the same BEHAVIOR_ID
  (behavior type *and* target): ``Track(green)`` never merges with ``Track(yellow)``.
* **Distances.** Every numeric parameter whose name contains ``distance`` is held against
  ``max_distance`` (metres), using the learned (last observed) value.
* **No cue at all.** A trace without a single salient frame keeps every node that survived the
  filter: the teacher gave no hints, as in the clean-environment experiments the paper builds on.
* **Missing effects.** A behavior absent from a frame's ``effects`` counts as false in that frame.

References
----------
M. N. Nicolescu and M. J. Mataric, "Experience-based representation construction: learning from
human and robot teachers", 2001 (seed 002), sections 2 and 3.2, figures 2 and 5.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Iterable

from kb.structures import BehaviorNetwork, NetworkLink, NetworkNode
from ontology.errors import ValidationError

#: behavior types a learner owns (seed 002 section 4: track, open doors, pick up, drop, push);
#: each is a subclass of ``tk:Behavior`` in the TBox
BEHAVIOR_TYPES: tuple[str, ...] = ("Track", "PickUp", "Drop", "Push", "OpenDoor")
INIT = "Init"

#: documented defaults of ``POST /networks`` (the last two from seed 002 section 3.2, step 3)
DEFAULT_EPSILON = 1.0
DEFAULT_MIN_DURATION = 2.0
DEFAULT_MAX_DISTANCE = 2.0

_ID = re.compile(r"([A-Za-z][A-Za-z0-9_]*)(?:\(([^()]+)\))?")


# --------------------------------------------------------------------------- the TRACE


def parse_behavior_id(value: Any, where: str) -> tuple[str, str | None]:
    """``"Track(green)"`` -> ``("Track", "green")``; ValidationError naming ``where`` otherwise."""
    if not isinstance(value, str):
        raise ValidationError(f"{where}: a behavior id must be a string, got {value!r}")
    m = _ID.fullmatch(value.strip())
    if not m:
        raise ValidationError(f"{where}: {value!r} is not a behavior id like 'Track(green)'")
    btype, target = m.group(1), m.group(2)
    if btype not in BEHAVIOR_TYPES:
        raise ValidationError(f"{where}: unknown behavior type {btype!r} in {value!r}; known: "
                              f"{', '.join(BEHAVIOR_TYPES)}")
    if target is not None and not target.strip():
        raise ValidationError(f"{where}: empty target in {value!r}")
    return btype, (target.strip() if target else None)


def observed_behavior(value: Any, where: str) -> tuple[str, str]:
    """A BEHAVIOR_ID of a TRACE: a behavior type *with its target* (DESIGN.md, TRACE). Every
    behavior a learner owns acts on something (the color it tracks, the box it picks up,
    drops or pushes, the door it opens); a network learned from ``"Track"`` alone would track
    nothing until its time ran out, so the trace is refused instead (issue #14, clear ends)."""
    btype, target = parse_behavior_id(value, where)
    if target is None:
        example = {"Track": "green", "OpenDoor": "door"}.get(btype, "box")
        raise ValidationError(f"{where}: {value!r} names no target; {btype} needs one, as in "
                              f"'{btype}({example})'")
    return btype, target


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValidationError(f"{where}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ValidationError(f"{where}: must be a finite number, got {value}")
    return float(value)


def _json_value(value: Any, where: str) -> Any:
    """A parameter value: JSON data with every number finite."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        _number(value, where)
        return value
    if isinstance(value, list):
        return [_json_value(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        return {str(k): _json_value(v, f"{where}.{k}") for k, v in value.items()}
    raise ValidationError(f"{where}: not a JSON value ({type(value).__name__})")


@dataclass
class Frame:
    """One sample of what the learner's behaviors report (seed 002 section 3.1)."""

    t: float
    effects: dict[str, bool] = field(default_factory=dict)
    params: dict[str, dict] = field(default_factory=dict)
    salient: bool = False

    def to_dict(self) -> dict:
        return {"t": self.t, "effects": dict(self.effects), "params": dict(self.params),
                "salient": self.salient}


@dataclass
class Trace:
    """A demonstration as the learner observed it: ``dt`` and time-ordered frames."""

    dt: float
    frames: list[Frame] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"dt": self.dt, "frames": [f.to_dict() for f in self.frames]}

    @property
    def duration(self) -> float:
        return self.frames[-1].t - self.frames[0].t + self.dt if self.frames else 0.0

    @classmethod
    def from_dict(cls, d: Any, where: str = "trace") -> Trace:
        """Validate a TRACE; ValidationError naming the field (``trace.frames[3].t``)."""
        if not isinstance(d, dict):
            raise ValidationError(f"{where}: expected an object with 'dt' and 'frames', got "
                                  f"{type(d).__name__}")
        if "dt" not in d:
            raise ValidationError(f"{where}.dt: missing")
        dt = _number(d["dt"], f"{where}.dt")
        if dt <= 0:
            raise ValidationError(f"{where}.dt: must be greater than 0, got {dt:g}")
        frames_in = d.get("frames")
        if "frames" not in d:
            raise ValidationError(f"{where}.frames: missing")
        if not isinstance(frames_in, list):
            raise ValidationError(f"{where}.frames: expected a list of frames, got "
                                  f"{type(frames_in).__name__}")
        if not frames_in:
            raise ValidationError(f"{where}.frames: a demonstration needs at least one frame")
        known: dict[str, str] = {}  # behavior ids already checked
        frames: list[Frame] = []
        last = -math.inf
        for i, f in enumerate(frames_in):
            at = f"{where}.frames[{i}]"
            if not isinstance(f, dict):
                raise ValidationError(f"{at}: expected an object, got {type(f).__name__}")
            if "t" not in f:
                raise ValidationError(f"{at}.t: missing")
            t = _number(f["t"], f"{at}.t")
            if t <= last:
                raise ValidationError(f"{at}.t: times must increase, got {t:g} after {last:g}")
            last = t
            effects_in = f.get("effects", {})
            if not isinstance(effects_in, dict):
                raise ValidationError(f"{at}.effects: expected an object of behavior -> true/"
                                      f"false, got {type(effects_in).__name__}")
            effects: dict[str, bool] = {}
            for bid, value in effects_in.items():
                if bid not in known:
                    observed_behavior(bid, f"{at}.effects")
                    known[bid] = bid
                if not isinstance(value, bool):
                    raise ValidationError(f"{at}.effects.{bid}: expected true or false, got "
                                          f"{value!r}")
                effects[bid] = value
            params_in = f.get("params", {})
            if params_in is None:
                params_in = {}
            if not isinstance(params_in, dict):
                raise ValidationError(f"{at}.params: expected an object of behavior -> "
                                      f"parameters, got {type(params_in).__name__}")
            params: dict[str, dict] = {}
            for bid, values in params_in.items():
                if bid not in known:
                    observed_behavior(bid, f"{at}.params")
                    known[bid] = bid
                if not isinstance(values, dict):
                    raise ValidationError(f"{at}.params.{bid}: expected an object, got "
                                          f"{values!r}")
                params[bid] = _json_value(values, f"{at}.params.{bid}")
            salient = f.get("salient", False)
            if not isinstance(salient, bool):
                raise ValidationError(f"{at}.salient: expected true or false, got {salient!r}")
            frames.append(Frame(t, effects, params, salient))
        return cls(dt, frames)


# --------------------------------------------------------------------------- on-line part


@dataclass
class ObservedNode:
    """A behavior instance while it is being observed: what step 1 maintains."""

    behavior: str
    start: float
    end: float
    params: dict = field(default_factory=dict)
    salient: bool = False
    merged: int = 0  # how many later observations were merged into this one

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def interval(self) -> tuple[float, float]:
        return (self.start, self.end)


class NetworkBuilder:
    """The on-line part of the construction algorithm, fed one frame at a time.

    The simulator's learner calls :meth:`observe` at every step while it follows its teacher;
    :func:`learn_network` feeds it a stored TRACE. Both end with :meth:`finish`.
    """

    def __init__(self, dt: float, epsilon: float = DEFAULT_EPSILON) -> None:
        self.dt = dt
        self.epsilon = epsilon
        self.nodes: list[ObservedNode] = []
        self._open: dict[str, ObservedNode] = {}
        self._last_closed: dict[str, ObservedNode] = {}
        self._last_t: float | None = None
        self.any_salient = False
        self.salient_times: list[float] = []

    def observe(self, frame: Frame) -> None:
        """Step 1 for one time step: open, update, or close (and maybe merge) nodes."""
        t = frame.t
        if frame.salient:
            self.any_salient = True
            self.salient_times.append(t)
        for bid, node in list(self._open.items()):
            if not frame.effects.get(bid, False):  # just became false
                node.end = t
                del self._open[bid]
                self._close(bid, node)
        for bid, holds in frame.effects.items():
            if not holds:
                continue
            node = self._open.get(bid)
            if node is None:  # just became true: a new instance
                node = ObservedNode(bid, t, t)
                self._open[bid] = node
                self.nodes.append(node)
            node.end = t
            observed = frame.params.get(bid)
            if observed:
                node.params.update(observed)  # the last observed values are kept
            node.salient = node.salient or frame.salient
        self._last_t = t

    def _close(self, bid: str, node: ObservedNode) -> None:
        prev = self._last_closed.get(bid)
        if prev is not None and node.start - prev.end <= self.epsilon:
            prev.end = node.end
            prev.params.update(node.params)
            prev.salient = prev.salient or node.salient
            prev.merged += 1 + node.merged
            self.nodes.remove(node)
            return
        self._last_closed[bid] = node

    def finish(self) -> list[ObservedNode]:
        """Close what still holds at the end of the demonstration; return the nodes in order."""
        end = (self._last_t if self._last_t is not None else 0.0) + self.dt
        for bid, node in list(self._open.items()):
            node.end = end
            del self._open[bid]
            self._close(bid, node)
        return list(self.nodes)


# --------------------------------------------------------------------------- off-line part


@dataclass
class Dropped:
    """A node the off-line part removed, and why (``short``, ``far`` or ``not salient``)."""

    behavior: str
    interval: tuple[float, float]
    reason: str

    def to_dict(self) -> dict:
        return {"behavior": self.behavior, "interval": list(self.interval), "reason": self.reason}


def _distances(params: dict) -> Iterable[float]:
    for key, value in params.items():
        if "distance" in key.lower() and isinstance(value, (int, float)) \
                and not isinstance(value, bool):
            yield float(value)


def filter_nodes(nodes: list[ObservedNode], min_duration: float = DEFAULT_MIN_DURATION,
                 max_distance: float = DEFAULT_MAX_DISTANCE
                 ) -> tuple[list[ObservedNode], list[Dropped]]:
    """Step 3: drop nodes shorter than ``min_duration`` or with a distance over ``max_distance``."""
    kept, dropped = [], []
    for node in nodes:
        if node.duration < min_duration:
            dropped.append(Dropped(node.behavior, node.interval, "short"))
        elif any(d > max_distance for d in _distances(node.params)):
            dropped.append(Dropped(node.behavior, node.interval, "far"))
        else:
            kept.append(node)
    return kept, dropped


def keep_salient(nodes: list[ObservedNode], any_salient: bool
                 ) -> tuple[list[ObservedNode], list[Dropped]]:
    """Teacher cues (section 3.1): with any cue in the trace keep only nodes marked salient."""
    if not any_salient:
        return list(nodes), []
    kept = [n for n in nodes if n.salient]
    return kept, [Dropped(n.behavior, n.interval, "not salient") for n in nodes if not n.salient]


def link_type(j: tuple[float, float], k: tuple[float, float]) -> str | None:
    """The type of the link J -> K (K added later) by section 3.2's notation list (fig. 2).

    ``None`` only when K starts before J, which the algorithm never asks about.
    """
    t1j, t2j = j
    t1k, t2k = k
    if t1j <= t1k <= t2j:
        return "permanent" if t2k <= t2j else "enabling"
    if t1k > t2j:
        return "ordering"
    return None


def link_type_step4(j: tuple[float, float], k: tuple[float, float]) -> str | None:
    """The same link by the algorithm's step 4 as printed; ``None`` where it adds no link
    (``t1K == t2J < t2K``). Kept to document and test the reading :func:`link_type` replaces."""
    t1j, t2j = j
    t1k, t2k = k
    if t2j >= t2k:
        return "permanent"
    if t1k < t2j:
        return "enabling"
    if t2j < t1k:
        return "ordering"
    return None


def node_ids(nodes: list[ObservedNode]) -> list[str]:
    """Unique ids: the behavior id, with ``#1``, ``#2``... when a behavior occurs more than once."""
    counts: dict[str, int] = {}
    for n in nodes:
        counts[n.behavior] = counts.get(n.behavior, 0) + 1
    seen: dict[str, int] = {}
    out = []
    for n in nodes:
        if counts[n.behavior] == 1:
            out.append(n.behavior)
        else:
            seen[n.behavior] = seen.get(n.behavior, 0) + 1
            out.append(f"{n.behavior}#{seen[n.behavior]}")
    return out


def build_links(ids: list[str], intervals: list[tuple[float, float]]) -> list[NetworkLink]:
    """Step 4: one link from every node to every node added after it, typed by :func:`link_type`.

    ``ids``/``intervals`` are in the order the nodes were added (by start time).
    """
    links = []
    for a in range(len(ids)):
        for b in range(a + 1, len(ids)):
            kind = link_type(intervals[a], intervals[b])
            if kind is not None:
                links.append(NetworkLink(ids[a], ids[b], kind))
    return links


def assemble(label: str, nodes: list[ObservedNode]) -> BehaviorNetwork:
    """The network over ``nodes`` (already filtered): Init first, then the behaviors by start."""
    order = sorted(range(len(nodes)), key=lambda i: (nodes[i].start, i))
    nodes = [nodes[i] for i in order]
    ids = node_ids(nodes)
    end = max((n.end for n in nodes), default=0.0)
    out = [NetworkNode(INIT, INIT, {}, (end, end), False)]
    out += [NetworkNode(i, n.behavior, dict(n.params), (n.start, n.end), n.salient)
            for i, n in zip(ids, nodes)]
    links = build_links(ids, [n.interval for n in nodes])
    links += [NetworkLink(i, INIT, "ordering") for i in ids]
    return BehaviorNetwork(label, out, links)


@dataclass
class Learned:
    """What :func:`learn_network` answers: the network, and what the off-line part removed."""

    network: BehaviorNetwork
    dropped: list[Dropped]
    observed: int  # nodes after the on-line part (merges done)

    def to_dict(self) -> dict:
        return {**self.network.to_dict(), "dropped": [d.to_dict() for d in self.dropped],
                "observed": self.observed}


def check_options(epsilon: Any = None, min_duration: Any = None,
                  max_distance: Any = None) -> tuple[float, float, float]:
    """Validate the learning options (None -> the documented default)."""
    out = []
    for name, value, default in (("epsilon", epsilon, DEFAULT_EPSILON),
                                 ("min_duration", min_duration, DEFAULT_MIN_DURATION),
                                 ("max_distance", max_distance, DEFAULT_MAX_DISTANCE)):
        if value is None:
            out.append(default)
            continue
        v = _number(value, name)
        if v < 0 or (name == "max_distance" and v == 0):
            raise ValidationError(f"{name}: must be {'greater than' if name == 'max_distance' else 'at least'} 0, got {v:g}")
        out.append(v)
    return out[0], out[1], out[2]


def learn_network(trace: Trace | dict, label: str, epsilon: float | None = None,
                  min_duration: float | None = None, max_distance: float | None = None,
                  max_nodes: int | None = None) -> Learned:
    """Build a behavior network from one demonstration (seed 002 section 3.2, steps 1-4).

    ``trace`` is a :class:`Trace` or its JSON shape (validated; ValidationError names the
    field). Returns a :class:`Learned` with the :class:`~kb.structures.BehaviorNetwork`.
    ``max_nodes`` bounds the behavior nodes that survive the filter: every pair of them gets a
    link, so ValidationError is raised before the links are built when there are more.

    >>> frames = [{"t": float(t), "effects": {"Track(green)": t < 5, "PickUp(box)": t >= 3}}
    ...           for t in range(10)]
    >>> net = learn_network({"dt": 1.0, "frames": frames}, "demo").network
    >>> [(lk.source, lk.target, lk.type) for lk in net.links if lk.target != "Init"]
    [('Track(green)', 'PickUp(box)', 'enabling')]
    """
    eps, min_dur, max_dist = check_options(epsilon, min_duration, max_distance)
    if not isinstance(trace, Trace):
        trace = Trace.from_dict(trace)
    builder = NetworkBuilder(trace.dt, eps)
    for frame in trace.frames:
        builder.observe(frame)
    nodes = builder.finish()
    kept, dropped = filter_nodes(nodes, min_dur, max_dist)
    kept, unmarked = keep_salient(kept, builder.any_salient)
    if max_nodes is not None and len(kept) > max_nodes:
        raise ValidationError(f"trace: at most {max_nodes} behavior nodes allowed in a network, "
                              f"the trace makes {len(kept)} (after the filter)")
    network = BehaviorNetwork.from_dict(assemble(label, kept).to_dict())  # validates the label
    return Learned(network, dropped + unmarked, len(nodes))


def trace_from_intervals(intervals: dict[str, list], dt: float, end: float,
                         salient: Iterable[float] = (), start: float = 0.0) -> dict:
    """A TRACE (JSON shape) in which each behavior's effects hold over the given intervals.

    ``intervals`` maps a behavior id to ``[(t1, t2)]`` or ``[(t1, t2, params)]``; frames are
    sampled every ``dt`` from ``start`` to ``end``; a frame is salient when a time in
    ``salient`` falls within half a step of it. For hand-made demonstrations (tests, benchmarks,
    documentation): fig. 4(b) of seed 002 written down as numbers.
    """
    marks = sorted(salient)
    frames = []
    n = int(round((end - start) / dt))
    for i in range(n + 1):
        t = round(start + i * dt, 9)
        effects, params = {}, {}
        for bid, spans in intervals.items():
            holds = False
            for span in spans:
                if span[0] <= t < span[1]:
                    holds = True
                    if len(span) > 2:
                        params[bid] = dict(span[2])
            effects[bid] = holds
        frames.append({"t": t, "effects": effects, "params": params,
                       "salient": any(abs(t - m) <= dt / 2 for m in marks)})
    return {"dt": dt, "frames": frames}
