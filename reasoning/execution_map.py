"""The execution map: plan a task map from the observed state, and repair it while it runs
(seed 001, section IV, figs. 2-4 and 7; section V-B).

:func:`plan` turns a learned :class:`~kb.structures.TaskMap` and the initial state the robot
observes into the steps of this one execution, in four phases:

0. **Match.** Each object of the map is bound to an observed object: same ``id`` first, else an
   unbound observed object of the same ``type`` (the one closest to the map object's final spot,
   preferring its final zone). Observed objects bound to nothing are *foreign*.
1. **Prune what already holds** (fig. 4 "Place(S0, A)", fig. 7). An object already in its final
   zone within ``tolerance`` of its final position keeps none of its steps.
2. **Prune what does not influence the end** (fig. 4 "Place(S1, C)"). Steps on an object the
   final state does not hold are dropped when that object is not in any zone now; if it is in a
   zone, a lone Pick takes it away (as the demonstration's Pick without Place did).
3. **Move what is elsewhere** (fig. 2). Every remaining object is picked where it *is* (its
   observed zone and position: the bowl on the table in the wrong spot is picked from the table,
   fig. 5) and placed at its final position; objects keep the order in which the map first
   touched them, so an unchanged scene gives back the task map (section V-B, first test).
   An object the teacher brought in from outside the zones (its first step is a Place) and that
   no zone holds now keeps its lone Place (fig. 4, "Place(S1, B)").
4. **Free the spot first** (fig. 2 "not free", fig. 4 "Pick(S0, C)"). Before a Place, any object
   within ``clearance`` of the target that is not at its own final spot is moved away first:
   picked and placed on free space in another zone (the third case of section IV), or, when
   there is no other zone, picked alone (set aside outside the zones, as fig. 4 shows). A task
   object moved aside is later picked from where it was put.

Any other object the final state needs that is not observed in any zone makes it
unreachable: :class:`UnreachableError` (a :class:`ValidationError`) names it.

At execution time :class:`Monitor` is the deterministic finite-state machine of section IV: after
every step the caller reports the perceived state and what the gripper holds; the step is
assessed against its expected effect (:func:`step_achieved`), and on failure it is retried
(``retry``, while the step's precondition still holds) or the rest is planned anew from the
perceived state (``replan``, e.g. after an object slipped out of the gripper). Readings and the
fault model are in ``docs/taskmaps.md``.

Nothing here does I/O.
"""

from __future__ import annotations

import copy
import heapq
import itertools
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterable

from kb.structures import ObjectState, Step, TaskMap, ZoneState
from ontology.errors import ValidationError
from reasoning.task_map import POSITION_TOLERANCE, Zones, check_snapshots, planar_distance

#: planar distance (m) within which another object blocks a Place (a bowl's footprint ~ 8 cm)
CLEARANCE = 0.08
#: half extents (m) of a zone's free area in its own frame, when the caller gives none
DEFAULT_EXTENT = (0.35, 0.25)
#: free space keeps this many clearances from everything (an obstruction may be larger than
#: what it blocks: a plate on the bowl's spot)
FREE_FACTOR = 1.5
#: grid spacing (m) of the free-space search
GRID = 0.05


class UnreachableError(ValidationError):
    """The final state needs an object that is in no zone of the observed scene."""


@dataclass
class ExecutionMap:
    """The planned steps and a record of what the planner did, phase by phase."""

    steps: list[Step]
    pruned: list[tuple[Step, str]] = field(default_factory=list)  # (task-map step, why)
    added: list[tuple[Step, str]] = field(default_factory=list)  # (new step, why)
    binding: dict[str, str] = field(default_factory=dict)  # task-map id -> observed id

    def to_dict(self) -> dict:
        return {"steps": [s.to_dict() for s in self.steps],
                "pruned": [dict(s.to_dict(), reason=r) for s, r in self.pruned],
                "added": [dict(s.to_dict(), reason=r) for s, r in self.added],
                "binding": dict(self.binding)}


# --------------------------------------------------------------------------- helpers


def _where(state: Zones, oid: str) -> tuple[str, ObjectState] | None:
    for zone, zs in state.items():
        for o in zs.objects:
            if o.id == oid:
                return zone, o
    return None


class _Locator:
    """Where objects are, in a state the planner changes only through :meth:`apply`: the
    answers of :func:`_where` and of a scan of a zone for the objects near a point, without
    the scans (issue 14: they made planning quadratic in the objects). Ids are unique in an observed scene (``check_snapshots``); should a Place ever
    add an id that is still in a zone, :meth:`__call__` answers by the scan from then on, so
    the answer is always :func:`_where`'s."""

    def __init__(self, state: Zones, radius: float) -> None:
        self.state = state
        self.at = {o.id: (z, o) for z, zs in state.items() for o in zs.objects}
        self.unique = len(self.at) == sum(len(zs.objects) for zs in state.values())
        self.radius = radius
        self._cell = radius * (1 + 1e-9)  # a hair over: rounding never hides a neighbour
        self._grid: dict[tuple[str, int, int], list[ObjectState]] = {}
        self._seq: dict[int, int] = {}  # id(object) -> when it entered its zone (list order)
        self._order = itertools.count()
        self._zone_ids: dict[str, list[str]] = {}  # each zone's object ids, in list order
        for z, zs in state.items():
            for o in zs.objects:
                self._enter(z, o)

    def __call__(self, oid: str) -> tuple[str, ObjectState] | None:
        return self.at.get(oid) if self.unique else _where(self.state, oid)

    def near(self, zone: str, pos: tuple[float, ...]) -> list[ObjectState]:
        """The objects of ``zone`` within ``radius`` (planar) of ``pos``, in the zone's order."""
        c, r, hypot, (x, y) = self._cell, self.radius, math.hypot, pos[:2]
        gx, gy = math.floor(x / c), math.floor(y / c)
        found = [o for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                 for o in self._grid.get((zone, gx + dx, gy + dy), ())
                 if hypot(o.pos[0] - x, o.pos[1] - y) <= r]  # planar_distance(o.pos, pos)
        return sorted(found, key=lambda o: self._seq[id(o)])

    def apply(self, step: Step, hand: list[ObjectState]) -> ObjectState | None:
        """:func:`_apply` on the state, with the ids of each zone's objects kept beside its
        list, so a Pick finds its object by a search of strings rather than of objects (the
        same first match); the index follows."""
        if step.primitive == "pick":
            objects = self.state.setdefault(step.zone, ZoneState([])).objects
            ids = self._ids(step.zone)
            try:
                k = ids.index(step.object)
            except ValueError:
                return None
            obj = objects.pop(k)
            del ids[k]
            hand.append(obj)
        else:
            ids = self._ids(step.zone)  # before the Place adds to the list
            obj = _apply(self.state, step, hand)
            ids.append(obj.id)
        self.moved(step, obj)
        return obj

    def _ids(self, zone: str) -> list[str]:
        ids = self._zone_ids.get(zone)
        if ids is None:
            ids = self._zone_ids[zone] = [o.id for o in self.state.get(zone, ZoneState()).objects]
        return ids

    def moved(self, step: Step, obj: ObjectState) -> None:
        """``obj`` left (a Pick) or entered (a Place) ``step.zone``."""
        c = self._cell
        key = (step.zone, math.floor(obj.pos[0] / c), math.floor(obj.pos[1] / c))
        if step.primitive == "pick":
            if self.at.get(obj.id, (None, None))[1] is obj:
                del self.at[obj.id]
            cell = self._grid[key]
            del cell[next(k for k, o in enumerate(cell) if o is obj)]
            del self._seq[id(obj)]
            return
        if obj.id in self.at:
            self.unique = False
        else:
            self.at[obj.id] = (step.zone, obj)
        self._enter(step.zone, obj)

    def _enter(self, zone: str, obj: ObjectState) -> None:
        c = self._cell
        self._grid.setdefault((zone, math.floor(obj.pos[0] / c), math.floor(obj.pos[1] / c)),
                              []).append(obj)
        self._seq[id(obj)] = next(self._order)


def _bind(task_map: TaskMap, observed: Zones) -> dict[str, str]:
    """Phase 0: task-map object id -> observed object id (id first, then type)."""
    types: dict[str, str] = {}
    for zs in list(task_map.initial.values()) + list(task_map.final.values()):
        for o in zs.objects:
            types.setdefault(o.id, o.type)
    final_at = {o.id: (z, o.pos) for z, zs in task_map.final.items() for o in zs.objects}
    order = _object_order(task_map)
    for oid in order:
        types.setdefault(oid, oid)
    obs = {o.id: (z, o) for z, zs in observed.items() for o in zs.objects}
    binding: dict[str, str] = {}
    for oid in order:
        if oid in obs and obs[oid][1].type == types[oid]:
            binding[oid] = oid
    taken = set(binding.values())
    for oid in order:
        if oid in binding:
            continue
        best = None
        for cand, (zone, o) in obs.items():
            if cand in taken or o.type != types[oid]:
                continue
            if oid in final_at:
                fz, fpos = final_at[oid]
                key = (zone != fz, planar_distance(o.pos, fpos) if zone == fz else 0.0, cand)
            else:
                key = (False, 0.0, cand)
            if best is None or key < best[0]:
                best = (key, cand)
        if best is not None:
            binding[oid] = best[1]
            taken.add(best[1])
    return binding


def _object_order(task_map: TaskMap) -> list[str]:
    """Objects in the order the map first touches them, then final-state objects it never did."""
    order: dict[str, None] = {}  # a dict keeps the first-touch order, and looks up at once
    for s in task_map.steps:
        order.setdefault(s.object)
    for zs in task_map.final.values():
        for o in zs.objects:
            order.setdefault(o.id)
    return list(order)


def free_spot(state: Zones, zone: str, keep_clear: Iterable[tuple[float, float, float]] = (),
              clearance: float = CLEARANCE,
              extent: tuple[float, ...] = DEFAULT_EXTENT) -> tuple[float, float, float] | None:
    """The free point of ``zone`` nearest its centre: ``clearance`` from every object there and
    from every spot in ``keep_clear``; None when the zone is full.

    ``extent`` is the free area in the zone's frame: half extents ``(hx, hy)`` around the
    origin, or bounds ``(xmin, xmax, ymin, ymax)`` (e.g. the part the arm reaches). The
    candidates are the points of a :data:`GRID` over that area; a point is free when no
    blocker is within ``clearance`` (planar distance) of it. One question; a planner that asks
    again and again while objects come and go keeps a :class:`FreeSpace` instead.
    """
    objects = state[zone].objects if zone in state else []
    return FreeSpace(extent, clearance, objects, keep_clear).spot()


class FreeSpace:
    """The free points of one zone, kept while objects come and go.

    Seed 001 section IV, third case of fig. 2: an obstruction is moved "to free space" in
    another zone. :func:`free_spot` answers that once; a plan that clears hundreds of
    obstructions asks hundreds of times while the zone fills, and rescanning the taken points
    near the centre each time made planning quadratic in the objects (``docs/performance.md``).

    Here every candidate point counts the blockers within the clearance of it (a blocker
    touches the points of its own disc: about 45 at the planner's 12 cm over a 5 cm grid,
    however crowded the zone), and the points are walked once, nearest the centre first: a
    cursor stops at the first free point and moves on only when that point is taken, since
    placing more objects never frees a point. Taking an object away can free points the cursor
    has passed; those go on a heap and are looked at first at the next question. So adding or
    removing an object costs its disc, a question costs the points taken since the last one,
    and one plan costs the points of the area plus its steps' discs: linear, where it was the
    product of the steps and the taken points.

    The answer is the literal definition's (every point, nearest the centre first, against
    every blocker; ``tests/reasoning/test_execution_map.py`` holds the two together): points
    are ordered as :func:`_area` orders them and the distance test is
    :func:`~reasoning.task_map.planar_distance`'s.
    """

    def __init__(self, extent: tuple[float, ...], clearance: float,
                 objects: Iterable[ObjectState] = (),
                 keep_clear: Iterable[tuple[float, ...]] = ()) -> None:
        if len(extent) == 2:
            bounds = (-extent[0], extent[0], -extent[1], extent[1])
        else:
            bounds = tuple(extent)
        self.area = _area(*(round(b, 6) for b in bounds))
        self.clearance = clearance
        self._taken = [0] * len(self.area.points)  # blockers within clearance, by rank
        self._next = 0  # every point before it was taken when passed (or is in _again)
        self._again: list[int] = []  # a heap of ranks before _next freed since
        self._heights: dict[float, int] = {}  # resting heights of the objects there
        self._low: list[float] = []  # a heap of those heights (gone ones skipped)
        for pos in keep_clear:
            self._mark(pos, 1)
        for o in objects:
            self.add(o.pos)

    def add(self, pos: tuple[float, ...]) -> None:
        """An object now rests at ``pos`` (zone frame)."""
        self._mark(pos, 1)
        z = pos[2]
        self._heights[z] = self._heights.get(z, 0) + 1
        heapq.heappush(self._low, z)

    def remove(self, pos: tuple[float, ...]) -> None:
        """The object that rested at ``pos`` left the zone."""
        self._mark(pos, -1)
        z = pos[2]
        self._heights[z] -= 1
        if not self._heights[z]:
            del self._heights[z]

    def spot(self) -> tuple[float, float, float] | None:
        """The free point nearest the centre, at the height of the lowest object there (0
        with none); None when every point is taken."""
        taken, n = self._taken, len(self._taken)
        while self._next < n and taken[self._next]:
            self._next += 1
        again = self._again
        while again and taken[again[0]]:
            heapq.heappop(again)
        best = min(again[0] if again else n, self._next)
        if best >= n:
            return None
        while self._low and self._low[0] not in self._heights:
            heapq.heappop(self._low)
        x, y = self.area.points[best]
        return (round(x, 4), round(y, 4), self._low[0] if self._low else 0.0)

    def _mark(self, pos: tuple[float, ...], delta: int) -> None:
        """Count a blocker at ``pos`` in (``delta`` 1) or out (-1) of every point of its disc,
        by the literal test (planar_distance, inlined: the planner's inner loop)."""
        bx, by = pos[0], pos[1]
        c, area, taken, hypot = self.clearance, self.area, self._taken, math.hypot
        i0 = max(0, math.floor((bx - c - area.xmin) / GRID) - 1)
        i1 = min(len(area.xs) - 1, math.ceil((bx + c - area.xmin) / GRID) + 1)
        j0 = max(0, math.floor((by - c - area.ymin) / GRID) - 1)
        j1 = min(len(area.ys) - 1, math.ceil((by + c - area.ymin) / GRID) + 1)
        ys = area.ys[j0:j1 + 1]
        for i in range(i0, i1 + 1):
            dx = area.xs[i] - bx
            if dx > c or -dx > c:
                continue
            row = area.rank[i]
            for j, y in enumerate(ys, j0):
                if hypot(dx, y - by) <= c:
                    r = row[j]
                    taken[r] += delta
                    if delta < 0 and not taken[r] and r < self._next:
                        heapq.heappush(self._again, r)


@dataclass(frozen=True)
class _Area:
    """The free-space grid of an area: its coordinates, its points nearest the centre first
    (``points[rank]``), and the rank of point (i, j)."""

    xmin: float
    ymin: float
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    points: tuple[tuple[float, float], ...]
    rank: tuple[tuple[int, ...], ...]


@lru_cache(maxsize=64)
def _area(xmin: float, xmax: float, ymin: float, ymax: float) -> _Area:
    xs = tuple(xmin + i * GRID for i in range(int((xmax - xmin) / GRID + 1e-9) + 1))
    ys = tuple(ymin + j * GRID for j in range(int((ymax - ymin) / GRID + 1e-9) + 1))
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    order = sorted(((x - cx) ** 2 + (y - cy) ** 2, x, y, i, j)
                   for i, x in enumerate(xs) for j, y in enumerate(ys))
    rank = [[0] * len(ys) for _ in xs]
    for r, (_, _, _, i, j) in enumerate(order):
        rank[i][j] = r
    return _Area(xmin, ymin, xs, ys, tuple((x, y) for _, x, y, _, _ in order),
                 tuple(tuple(row) for row in rank))


def _apply(state: Zones, step: Step, hand: list[ObjectState]) -> ObjectState | None:
    """Advance the simulated state by one step (the robot holds at most one object); answer
    the object that left or entered the step's zone (None: a Pick of what is not there)."""
    if step.primitive == "pick":
        objects = state.setdefault(step.zone, ZoneState([])).objects
        for k, o in enumerate(objects):
            if o.id == step.object:
                del objects[k]
                hand.append(o)
                return o
        return None
    obj = next((o for o in hand if o.id == step.object), None)
    if obj is not None:
        hand.remove(obj)
    otype = obj.type if obj else step.object
    placed = ObjectState(step.object, otype, step.pos)
    state.setdefault(step.zone, ZoneState([])).objects.append(placed)
    return placed


# --------------------------------------------------------------------------- the planner


def plan(task_map: TaskMap, observed: Zones, tolerance: float = POSITION_TOLERANCE,
         clearance: float = CLEARANCE,
         extents: dict[str, tuple[float, float]] | None = None) -> ExecutionMap:
    """The execution map for ``task_map`` from the ``observed`` initial state (section IV).

    ``extents`` gives each zone's free-area half extents (m) for the obstruction phase. Raises
    :class:`UnreachableError` naming an object the final state needs and no zone holds, and
    :class:`ValidationError` for an observed zone the task map does not know.
    """
    extents = extents or {}
    if observed:
        check_snapshots([observed], "initial")
    known = set(task_map.final) | set(task_map.initial) | {s.zone for s in task_map.steps}
    for zone in observed:
        if zone not in known:
            raise ValidationError(f"initial.{zone}: unknown zone {zone!r}; the task map "
                                  f"{task_map.label!r} knows {', '.join(sorted(known))}")
    binding = _bind(task_map, observed)
    final_at = {o.id: (z, o) for z, zs in task_map.final.items() for o in zs.objects}
    order = _object_order(task_map)
    # the planner's own copy of the scene: new lists, the same (never changed) objects
    state: Zones = {z: ZoneState(list(zs.objects), zs.pose) for z, zs in observed.items()}
    where = _Locator(state, clearance)
    steps_of: dict[str, list[Step]] = {}
    for s in task_map.steps:
        steps_of.setdefault(s.object, []).append(s)
    out = ExecutionMap([], binding=dict(binding))

    # targets: observed id -> (zone, pos); phase 1 and 2 decide who needs moving
    todo: list[tuple[str, str, tuple[float, float, float]]] = []  # (observed id, zone, pos)
    takeaway: list[str] = []
    at_final: set[str] = set()
    for oid in order:
        obs_id = binding.get(oid)
        here = where(obs_id) if obs_id else None
        if oid in final_at:
            fzone, fobj = final_at[oid]
            first = steps_of.get(oid, [None])[0]
            if here is None and first is not None and first.primitive == "place":
                # the teacher brought it in from outside the zones (fig. 4, Place(S1, B)):
                # the robot fetches it the same way, so the Place stays
                todo.append((oid, fzone, fobj.pos))
                continue
            if here is None:
                raise UnreachableError(
                    f"initial: the final state of {task_map.label!r} needs {fobj.type} "
                    f"{oid!r} in zone {fzone!r}, but no {fobj.type} is in any zone of the scene")
            zone, o = here
            if zone == fzone and planar_distance(o.pos, fobj.pos) <= tolerance:
                at_final.add(obs_id)
                for s in steps_of.get(oid, []):
                    out.pruned.append((s, f"phase 1: {oid} is already at its final position "
                                          f"in {fzone}"))
                continue
            todo.append((obs_id, fzone, fobj.pos))
        else:
            if here is None:
                for s in steps_of.get(oid, []):
                    out.pruned.append((s, f"phase 2: {oid} is not in the final state and not "
                                          "in the scene"))
                continue
            takeaway.append(obs_id)
            for s in steps_of.get(oid, []):
                if s.primitive == "place":
                    out.pruned.append((s, f"phase 2: {oid} is not in the final state"))
    final_spots = {z: [fo.pos for _, (fz, fo) in final_at.items() if fz == z]
                   for z in set(task_map.final) | set(state)}

    original = {(s.primitive, s.object, s.zone) for s in task_map.steps}
    hand: list[ObjectState] = []
    unbind = {v: k for k, v in binding.items()}  # observed id -> task-map id (one each)
    # free space of the zones obstructions go to, made when first asked and kept up to date
    spaces: dict[str, FreeSpace] = {}

    def space(zone: str) -> FreeSpace:
        if zone not in spaces:
            spaces[zone] = FreeSpace(extents.get(zone, DEFAULT_EXTENT), FREE_FACTOR * clearance,
                                     state[zone].objects if zone in state else (),
                                     final_spots.get(zone, []))
        return spaces[zone]

    def emit(step: Step, why: str | None = None) -> None:
        out.steps.append(step)
        moved = where.apply(step, hand)  # _apply(state, step, hand), and the index follows
        if moved is not None and step.zone in spaces:
            if step.primitive == "pick":
                spaces[step.zone].remove(moved.pos)
            else:
                spaces[step.zone].add(moved.pos)
        src = unbind.get(step.object, step.object)
        if why is not None or (step.primitive, src, step.zone) not in original:
            out.added.append((step, why or "phase 3: picked where it is now"))

    bound = set(binding.values())
    for obs_id, fzone, fpos in todo:
        outside = obs_id not in bound
        if where(obs_id) is None and not outside:  # set aside earlier: in no zone
            continue
        for blocker in [b for b in where.near(fzone, fpos)
                        if b.id != obs_id and b.id not in at_final]:
            _clear(blocker, fzone, state, space, emit, hand)
        here = where(obs_id)
        if here is not None:
            emit(Step("pick", obs_id, here[0], here[1].pos))
        emit(Step("place", obs_id, fzone, fpos))
        at_final.add(obs_id)  # in place now: it never blocks a later Place
    for obs_id in takeaway:
        here = where(obs_id)
        if here is not None:
            emit(Step("pick", obs_id, here[0], here[1].pos))
            hand.clear()
    return out


def _clear(blocker: ObjectState, zone: str, state: Zones, space, emit,
           hand: list[ObjectState]) -> None:
    """Fig. 2, "final position not free": move ``blocker`` out of ``zone`` first, to free space
    in another zone (section IV, third case), or set it aside when there is no other zone."""
    why = f"phase 4: {blocker.id} blocks the final position in {zone}"
    emit(Step("pick", blocker.id, zone, blocker.pos), why)
    for other in sorted(z for z in state if z != zone):
        spot = space(other).spot()  # free_spot(state, other, final spots, 1.5 clearance)
        if spot is not None:
            emit(Step("place", blocker.id, other, spot), f"{why}; moved to free space in {other}")
            return
    hand.clear()  # set aside outside the zones of interest (fig. 4: a Pick alone)


# --------------------------------------------------------------------------- assessing a step


def step_achieved(step: Step, observed: Zones, holding: str | None,
                  tolerance: float = POSITION_TOLERANCE, anywhere: bool = False) -> bool:
    """Whether ``step``'s effect holds in the perceived state (section IV, last paragraph).

    A Pick holds when the gripper has the object and it is no longer in the zone; a Place holds
    when the gripper is empty of it and it rests in the zone within ``tolerance`` of the target
    (``anywhere``: anywhere in the zone -- a move to free space only has to clear the way).
    """
    here = _where(observed, step.object)
    if step.primitive == "pick":
        return holding == step.object and (here is None or here[0] != step.zone)
    return (holding != step.object and here is not None and here[0] == step.zone
            and (anywhere or planar_distance(here[1].pos, step.pos) <= tolerance))


def step_possible(step: Step, observed: Zones, holding: str | None) -> bool:
    """Whether retrying ``step`` makes sense: a Pick's object still in its zone (and the hand
    free), a Place's object still in the hand."""
    if step.primitive == "pick":
        here = _where(observed, step.object)
        return holding is None and here is not None and here[0] == step.zone
    return holding == step.object


class Monitor:
    """The execution-time supervisor (section IV): step by step, assess, retry or replan.

    Use::

        m = Monitor(task_map, observed)
        while (step := m.current) is not None:
            ...run step on the robot...
            decision = m.report(perceived_state, holding)   # "next", "retry", "replan", "fail"

    ``events`` collects ``{"event": "retry"|"replan", ...}`` records for the transcript.
    """

    def __init__(self, task_map: TaskMap, observed: Zones, max_retries: int = 2,
                 max_replans: int = 3, **plan_options) -> None:
        self.task_map = task_map
        self.options = plan_options
        self.max_retries = max_retries
        self.max_replans = max_replans
        self.execution = plan(task_map, observed, **plan_options)
        self.steps: list[Step] = list(self.execution.steps)
        self.loose: set[tuple[str, str]] = set()
        self._note_loose(self.execution)
        self.index = 0
        self.tries = 0
        self.replans = 0
        self.events: list[dict] = []
        self.reason = ""

    def _note_loose(self, em: ExecutionMap) -> None:
        self.loose |= {(s.object, s.zone) for s, why in em.added
                       if s.primitive == "place" and "free space" in why}

    def _plan(self, observed: Zones) -> list[Step]:
        em = plan(self.task_map, observed, **self.options)
        self._note_loose(em)
        return list(em.steps)

    @property
    def current(self) -> Step | None:
        return self.steps[self.index] if self.index < len(self.steps) else None

    @property
    def done(self) -> bool:
        return self.index >= len(self.steps)

    def report(self, observed: Zones, holding: str | None) -> str:
        """Assess the current step against ``observed`` and decide what happens next."""
        step = self.current
        if step is None:
            return "done"
        tol = self.options.get("tolerance", POSITION_TOLERANCE)
        if step_achieved(step, observed, holding, tol,
                         anywhere=(step.object, step.zone) in self.loose):
            self.index += 1
            self.tries = 0
            return "next" if not self.done else "done"
        if self.tries < self.max_retries and step_possible(step, observed, holding):
            self.tries += 1
            self.events.append({"event": "retry", "primitive": step.primitive,
                                "object": step.object, "zone": step.zone, "try": self.tries + 1})
            return "retry"
        if self.replans >= self.max_replans:
            self.reason = (f"{step.primitive} {step.object} in {step.zone} still fails after "
                           f"{self.replans} replans")
            return "fail"
        self.replans += 1
        if holding is not None:
            # the hand is not empty (a Place failed but the object is held): finish it
            return self._replan(f"{step.primitive} {step.object}", lambda: self._replan_holding(
                copy.deepcopy(observed), holding, step))
        return self._replan(f"{step.primitive} {step.object}", lambda: self._plan(observed))

    def report_final(self, observed: Zones, holding: str | None) -> str:
        """The map ran out but the final state does not hold (a place drifted, an object was
        knocked): plan the rest anew, or fail when out of replans."""
        if self.replans >= self.max_replans:
            self.reason = (f"the final state was not reached after {self.replans} replans")
            return "fail"
        self.replans += 1
        return self._replan("the final check", lambda: self._plan(observed))

    def _replan(self, after: str, plan) -> str:
        """Start over on the steps ``plan()`` makes (``fail`` when it cannot plan)."""
        try:
            self.steps = plan()
        except ValidationError as exc:
            self.reason = str(exc)
            return "fail"
        self.index = 0
        self.tries = 0
        self.events.append({"event": "replan", "after": after,
                            "steps": [s.to_dict() for s in self.steps]})
        return "replan" if self.steps else "done"

    def _replan_holding(self, observed: Zones, holding: str, failed: Step) -> list[Step]:
        rest = [s for s in self.steps[self.index:] if s.object == holding and
                s.primitive == "place"][:1] or [failed]
        after = copy.deepcopy(observed)
        _apply(after, rest[0], [])
        return rest + self._plan(after)


def expected_state(task_map: TaskMap) -> Zones:
    """The desired final state of every zone."""
    return copy.deepcopy(task_map.final)


def final_reached(task_map: TaskMap, observed: Zones, tolerance: float = POSITION_TOLERANCE
                  ) -> bool:
    """Whether ``observed`` satisfies the map's final state (objects matched id, then type)."""
    try:
        return not plan(task_map, observed, tolerance=tolerance).steps
    except ValidationError:
        return False


def distance(a: Iterable[float], b: Iterable[float]) -> float:
    """3-D Euclidean distance (for reports)."""
    return math.dist(tuple(a), tuple(b))
