"""Learning a pick/place task map from one demonstration (seed 001, section III, eqs. 2-3, fig. 1).

A demonstration is a sequence of *snapshots*; each snapshot is a ZONE STATE (zone name ->
:class:`~kb.structures.ZoneState`, object positions in the zone's own frame, eq. 2). Between two
consecutive snapshots S_k and S_{k+1} of the same zone the three rules of section III infer
the primitives (eq. 3), one object at a time:

* an object in S_{k+1} that is not in S_k            -> ``Place`` in that zone;
* an object in S_k that is not in S_{k+1}            -> ``Pick`` in that zone;
* an object in both, at a different position         -> ``Pick`` then ``Place`` in that zone.

The strip-like task map (fig. 1) is the list of steps, the final state of every zone and the
initial state; it is stored as ``tk:TaskMap`` by :meth:`kb.KnowledgeBase.save`.

Readings chosen where the paper leaves a choice open (``docs/taskmaps.md``):

* **Identity across snapshots.** Objects are matched by ``id`` first. What is left unmatched on
  both sides of the same zone is matched by ``type`` (nearest pairs first), so a perception
  pipeline that numbers instances afresh each time (the paper's ``obj_id: 0`` for everything,
  ``model_id`` being the type) still sees one object moving rather than one vanishing and a new
  one appearing. Across zones, an object placed under an id never seen before takes the id of
  an object of the same type picked in the same interval (the same glass went sink -> table).
* **"Different position"** means a planar (x, y) distance above ``tolerance`` (default
  3 cm) in the zone's frame. Height is ignored: the printed transcripts show resting heights that
  differ by several millimetres between the Place and the final state of the same object.
* **Order within one interval.** When one interval changes several objects (the paper assumes
  one object per action, but a person may do two before saying "Watch"), every Pick comes before
  every Place (a hand must be free before it carries), zones in snapshot order, objects by id.
* **A snapshot names only the zones it observed** ("Watch" focuses on one zone); the others keep
  their last state. The first snapshot (after "Follow me / Stop") defines the zones of interest:
  a later snapshot naming another zone is rejected as an unknown zone.
* **A Pick with no later Place** means the object left the zones of interest (taken away). It
  stays in the map; the final state no longer holds the object.
* **A Place with no earlier Pick** means the object was brought in from outside the zones.
* An empty demonstration (fewer than two snapshots, or no change at all) is rejected.

Nothing here does I/O; :func:`learn_task_map` returns a :class:`~kb.structures.TaskMap`.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Iterable

from kb.structures import ObjectState, Step, TaskMap, ZoneState, zones_from_dict
from ontology.errors import ValidationError

#: planar distance (m, zone frame) above which an object "is in a different position"
POSITION_TOLERANCE = 0.03

Zones = dict[str, ZoneState]


def planar_distance(a: Iterable[float], b: Iterable[float]) -> float:
    """Distance in the zone's (x, y) plane; the height is ignored (see the module docstring)."""
    ax, ay, *_ = a
    bx, by, *_ = b
    return math.hypot(ax - bx, ay - by)


# --------------------------------------------------------------------------- validation


def parse_snapshots(raw: Any, where: str = "snapshots") -> list[Zones]:
    """Validate a JSON list of ZONE STATEs; raise :class:`ValidationError` naming the field.

    Checks each snapshot's shape (via :func:`kb.structures.zones_from_dict`), that no object id
    appears in two zones of one snapshot, and that every zone was shown in the first snapshot.
    """
    if not isinstance(raw, list):
        raise ValidationError(f"{where}: expected a list of zone states, got "
                              f"{type(raw).__name__}")
    if len(raw) < 2:
        raise ValidationError(f"{where}: a demonstration needs at least two zone-state snapshots "
                              f"(the initial state and one after a change), got {len(raw)}")
    snaps = [zones_from_dict(s, f"{where}[{i}]") for i, s in enumerate(raw)]
    check_snapshots(snaps, where)
    return snaps


def check_snapshots(snaps: list[Zones], where: str = "snapshots") -> None:
    """The semantic checks of :func:`parse_snapshots` for already-typed snapshots."""
    if not snaps or not snaps[0]:
        raise ValidationError(f"{where}[0]: the first snapshot must show the zones of interest")
    known = set(snaps[0])
    for i, snap in enumerate(snaps):
        seen: dict[str, str] = {}
        for zone, state in snap.items():
            if zone not in known:
                raise ValidationError(f"{where}[{i}].{zone}: unknown zone {zone!r}; the zones of "
                                      f"interest shown first are {', '.join(sorted(known))}")
            for obj in state.objects:
                if obj.id in seen:
                    raise ValidationError(f"{where}[{i}].{zone}: object id {obj.id!r} is also in "
                                          f"zone {seen[obj.id]!r}; ids must be unique in a "
                                          "snapshot")
                seen[obj.id] = zone


# --------------------------------------------------------------------------- the three rules


def match_objects(before: list[ObjectState], after: list[ObjectState]
                  ) -> tuple[list[tuple[ObjectState, ObjectState]], list[ObjectState],
                             list[ObjectState]]:
    """Pair objects of two states of one zone: by id, then by type (nearest pairs first).

    Returns ``(pairs, vanished, appeared)``.
    """
    after_by_id = {o.id: o for o in after}
    pairs, rest_b = [], []
    used: set[str] = set()
    for o in before:
        if o.id in after_by_id:
            pairs.append((o, after_by_id[o.id]))
            used.add(o.id)
        else:
            rest_b.append(o)
    rest_a = [o for o in after if o.id not in used]
    candidates = sorted(((planar_distance(b.pos, a.pos), i, j)
                         for i, b in enumerate(rest_b) for j, a in enumerate(rest_a)
                         if b.type == a.type))
    taken_b: set[int] = set()
    taken_a: set[int] = set()
    for _, i, j in candidates:
        if i in taken_b or j in taken_a:
            continue
        taken_b.add(i)
        taken_a.add(j)
        pairs.append((rest_b[i], rest_a[j]))
    vanished = [o for i, o in enumerate(rest_b) if i not in taken_b]
    appeared = [o for j, o in enumerate(rest_a) if j not in taken_a]
    return pairs, vanished, appeared


def infer_steps(before: Zones, after: Zones, tolerance: float = POSITION_TOLERANCE
                ) -> tuple[list[Step], Zones]:
    """The primitives that turn ``before`` into ``after`` (section III's three rules, eq. 3).

    ``after`` may name only some zones (the others are unchanged). Returns the steps (Picks
    first) and the new full state, with ids carried over from ``before`` where objects were
    matched by type.
    """
    picks: list[Step] = []
    places: list[tuple[str, ObjectState]] = []
    new_state: Zones = {z: ZoneState(list(s.objects), s.pose) for z, s in before.items()}
    for zone, now in after.items():
        prev = before.get(zone, ZoneState([]))
        pairs, vanished, appeared = match_objects(prev.objects, now.objects)
        objects: list[ObjectState] = []
        for old, new in sorted(pairs, key=lambda p: p[0].id):
            kept = ObjectState(old.id, old.type, new.pos)
            objects.append(kept)
            if planar_distance(old.pos, new.pos) > tolerance:
                picks.append(Step("pick", old.id, zone, old.pos))
                places.append((zone, kept))
        for old in sorted(vanished, key=lambda o: o.id):
            picks.append(Step("pick", old.id, zone, old.pos))
        for new in sorted(appeared, key=lambda o: o.id):
            objects.append(new)
            places.append((zone, new))
        new_state[zone] = ZoneState(objects, now.pose if now.pose is not None else prev.pose)
    # an object placed under a fresh id takes the id of a same-type object picked just before
    present = {o.id for s in before.values() for o in s.objects}
    placed_ids = {o.id for _, o in places}
    loose = [p for p in picks if p.object not in placed_ids]
    type_of = {o.id: o.type for s in before.values() for o in s.objects}
    renamed: dict[str, str] = {}
    for zone, obj in places:
        if obj.id in present or obj.id in renamed:
            continue
        for p in loose:
            if type_of.get(p.object) == obj.type and p.object not in renamed.values():
                renamed[obj.id] = p.object
                break
    steps = list(picks)
    for zone, obj in places:
        oid = renamed.get(obj.id, obj.id)
        steps.append(Step("place", oid, zone, obj.pos))
    if renamed:
        for zone, state in new_state.items():
            state.objects = [ObjectState(renamed.get(o.id, o.id), o.type, o.pos)
                             for o in state.objects]
    return steps, new_state


def learn_task_map(label: str, snapshots: list[Zones],
                   tolerance: float = POSITION_TOLERANCE) -> TaskMap:
    """The strip-like task map of one demonstration (seed 001 fig. 1).

    ``snapshots[0]`` is the initial state of every zone of interest; each later snapshot is what
    "Watch" saw after a change. Raises :class:`ValidationError` for an unknown zone, an id in
    two zones, or a demonstration that shows no change.

    >>> from kb.structures import ObjectState as O, ZoneState as Z
    >>> tm = learn_task_map("move it", [{"a": Z([O("b", "bowl", (0, 0, 0))]), "t": Z([])},
    ...                                 {"a": Z([]), "t": Z([O("b", "bowl", (.1, 0, 0))])}])
    >>> [(s.primitive, s.object, s.zone) for s in tm.steps]
    [('pick', 'b', 'a'), ('place', 'b', 't')]
    """
    if len(snapshots) < 2:
        raise ValidationError("snapshots: a demonstration needs at least two zone-state "
                              f"snapshots, got {len(snapshots)}")
    check_snapshots(snapshots)
    state: Zones = copy.deepcopy(snapshots[0])
    initial = copy.deepcopy(state)
    steps: list[Step] = []
    for snap in snapshots[1:]:
        new_steps, state = infer_steps(state, snap, tolerance)
        steps.extend(new_steps)
    if not steps:
        raise ValidationError("snapshots: the demonstration shows no change in any zone, so "
                              "there is nothing to learn")
    return TaskMap(label, steps, final=state, initial=initial)


def learn_from_json(label: Any, snapshots: Any, tolerance: float = POSITION_TOLERANCE) -> TaskMap:
    """Validate a client's ``{"label", "snapshots"}`` and learn the task map from it."""
    from kb.structures import _label  # the shared label rule (non-empty, <= 200 characters)
    text = _label(label, "label")
    return learn_task_map(text, parse_snapshots(snapshots), tolerance)
