"""SCENARIO: the world a run happens in, as validated plain data (DESIGN.md, "Shapes").

``{"world": BUILT_IN_NAME (optional), "locations": {LABEL: [x, y]}, "obstacles": [{"from":
[x, y], "to": [x, y]}], "robot": {"at": LABEL or [x, y]}, "people": [{"name", "at", "from",
"until", "talk"}], "zones": ZONE STATE, "targets": [{"name", "color", "at"}], "doors": {NAME:
{"open": bool}}, "faults": {"crowded_grasp": P, "drop": P, "slip": P}, "seed": N}``

An extra, optional person field ``"walk": [{"t": SECONDS, "at": LABEL or [x, y]}, ...]``
makes the person walk from ``at`` through those places, reaching each at its time ("Kevin
walks to the door", fig. 8).

:func:`scenario_from` accepts a built-in world's name or such an object. With ``"world"`` the
object changes only what it gives of that built-in world (the merge rule, ``docs/executor.md``):

* ``locations`` merge by label (a label given again moves the location); ``obstacles`` and
  ``people`` given are added to the world's; ``targets`` merge by name (a name given again
  moves or recolours that target, a new name adds one);
* ``zones`` merge by zone name: a zone given replaces that zone's objects and keeps the world's
  pose unless it gives its own; a zone the world does not have is added and must give a pose;
  a world zone not given keeps its objects, except any object whose id the scenario puts on
  another zone (an object is in one place only);
* ``doors`` merge by name: ``{"open": bool}`` sets a world door's state; a new door needs
  ``"from"`` (its hinge) and ``"to"`` (the end of the closed panel), [x, y] each;
* ``props`` (loose bodies: ``{"name", "shape": box | cylinder | sphere, "at": [x, y, z],
  "size", "color": [r, g, b, a], "mass"}``) merge by name;
* ``robot`` fields given replace the world's; ``faults`` and ``seed`` are the run's own.

``faults`` are the probabilities of seed 001 section V-B's faults (:mod:`sim.manipulation`),
each in [0, 1], all 0 by default; ``seed`` (a non-negative integer, default 0) seeds every
random draw of the run, so the same scenario with the same seed gives the same run.
Errors raise :class:`ValidationError` naming the field (``world.people[1].until``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from kb.structures import ZoneState, zones_from_dict
from ontology.errors import ValidationError

Point = tuple[float, float]

DEFAULT_TALK = 10.0


@dataclass
class Person:
    """Someone in the world: at ``at`` (a location label or [x, y]) from ``start`` to ``until``
    sim seconds (None: to the end), talking ``talk`` seconds when the robot asks them."""

    name: str
    at: str | Point
    start: float = 0.0
    until: float | None = None
    talk: float = DEFAULT_TALK
    #: optional walk: (sim time, place) waypoints; between them the person walks in a
    #: straight line, before the first they stand at ``at``, after the last at the last place
    walk: list[tuple[float, str | Point]] = field(default_factory=list)

    def present(self, t: float) -> bool:
        return self.start <= t and (self.until is None or t < self.until)


@dataclass
class Target:
    name: str
    color: str
    at: Point


@dataclass
class Door:
    """A hinged door: the panel turns about ``hinge`` and, closed, reaches to ``end``."""

    name: str
    hinge: Point
    end: Point
    open: bool = False


@dataclass
class Prop:
    """A loose body of the world (the arena's box and its stand, a box to push): ``at`` is
    its centre [x, y, z]; ``size`` half extents (box), [radius, height] (cylinder) or
    [radius] (sphere); ``mass`` 0 makes it immovable."""

    name: str
    shape: str
    at: tuple[float, float, float]
    size: tuple[float, ...]
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    mass: float = 0.1


PROP_SIZES = {"box": 3, "cylinder": 2, "sphere": 1}

FAULTS = ("crowded_grasp", "drop", "slip")


@dataclass
class Scenario:
    """A validated SCENARIO; ``position(at)`` resolves a label or [x, y] to coordinates."""

    world: str | None = None
    locations: dict[str, Point] = field(default_factory=dict)
    obstacles: list[tuple[Point, Point]] = field(default_factory=list)
    robot_at: str | Point = (0.0, 0.0)
    robot_yaw: float = 0.0
    people: list[Person] = field(default_factory=list)
    zones: dict[str, ZoneState] = field(default_factory=dict)
    targets: list[Target] = field(default_factory=list)
    doors: dict[str, Door] = field(default_factory=dict)
    props: list[Prop] = field(default_factory=list)
    #: fault probabilities (seed 001 section V-B), by name in :data:`FAULTS`
    faults: dict[str, float] = field(default_factory=dict)
    seed: int | None = None

    def person_at(self, person: Person, t: float) -> Point:
        """Where ``person`` stands at sim time ``t`` (following their walk, if any)."""
        here = self.position(person.at)
        prev_t = None
        for wt, place in person.walk:
            xy = self.position(place)
            if t < wt:
                if prev_t is None:
                    return here
                f = (t - prev_t) / (wt - prev_t) if wt > prev_t else 1.0
                return (here[0] + (xy[0] - here[0]) * f, here[1] + (xy[1] - here[1]) * f)
            prev_t, here = wt, xy
        return here

    def position(self, at: str | Point, where: str = "at") -> Point:
        if isinstance(at, str):
            from sim.activity import location_key
            for label, xy in self.locations.items():
                if location_key(label) == location_key(at):
                    return xy
            raise ValidationError(f"{where}: {at!r} is not a location of this world "
                                  f"(known: {', '.join(sorted(self.locations)) or 'none'})")
        return at

    def to_dict(self) -> dict:
        def at(v):
            return v if isinstance(v, str) else list(v)
        return {
            "world": self.world,
            "locations": {k: list(v) for k, v in self.locations.items()},
            "obstacles": [{"from": list(a), "to": list(b)} for a, b in self.obstacles],
            "robot": {"at": at(self.robot_at), "yaw": self.robot_yaw},
            "people": [{"name": p.name, "at": at(p.at), "from": p.start, "until": p.until,
                        "talk": p.talk, "walk": [{"t": t, "at": at(a)} for t, a in p.walk]}
                       for p in self.people],
            "zones": {z: s.to_dict() for z, s in self.zones.items()},
            "targets": [{"name": t.name, "color": t.color, "at": list(t.at)}
                        for t in self.targets],
            "doors": {d.name: {"from": list(d.hinge), "to": list(d.end), "open": d.open}
                      for d in self.doors.values()},
            "props": [{"name": pr.name, "shape": pr.shape, "at": list(pr.at),
                       "size": list(pr.size), "color": list(pr.color), "mass": pr.mass}
                      for pr in self.props],
            "faults": dict(self.faults),
            "seed": self.seed,
        }


# --------------------------------------------------------------------------- validation

def _kind(v: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null"}.get(type(v), "a number" if isinstance(v, (int, float))
                                    else type(v).__name__)


def _num(v: Any, where: str, minimum: float | None = None) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValidationError(f"{where}: expected a finite number, got {_kind(v)}")
    if minimum is not None and v < minimum:
        raise ValidationError(f"{where}: must be at least {minimum}, got {v}")
    return float(v)


#: how far from the origin a scenario may place anything (m)
EXTENT = 1000.0


def _point(v: Any, where: str) -> Point:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ValidationError(f"{where}: expected [x, y], got {_kind(v)}"
                              + (f" of {len(v)}" if isinstance(v, (list, tuple)) else ""))
    x, y = _num(v[0], f"{where}[0]"), _num(v[1], f"{where}[1]")
    if abs(x) > EXTENT or abs(y) > EXTENT:
        raise ValidationError(f"{where}: [{x:g}, {y:g}] is more than {EXTENT:g} m from the "
                              "origin")
    return x, y


def _at(v: Any, where: str) -> str | Point:
    if isinstance(v, str):
        if not v.strip():
            raise ValidationError(f"{where}: must not be empty")
        return v
    return _point(v, where)


def _name(v: Any, where: str) -> str:
    if not isinstance(v, str) or not v.strip():
        raise ValidationError(f"{where}: expected a non-empty string, got {_kind(v)}")
    return v.strip()


def _list(v: Any, where: str) -> list:
    if not isinstance(v, list):
        raise ValidationError(f"{where}: expected a list, got {_kind(v)}")
    return v


KEYS = ("world", "locations", "obstacles", "robot", "people", "zones", "targets", "doors",
        "props", "faults", "seed")
#: the most of each a scenario may hold (a run is bounded in size as well as in time)
LIMITS = {"locations": 500, "obstacles": 300, "people": 100, "targets": 200, "zones": 50,
          "doors": 50, "props": 100}
#: the most objects one zone may hold in a scenario (a run's physics stays bounded)
MAX_ZONE_OBJECTS = 100


def scenario_from(value: Any, where: str = "world") -> Scenario:
    """Validate a SCENARIO (or a built-in world's name) into a :class:`Scenario`."""
    from sim import worlds

    if isinstance(value, str):
        scenario = scenario_from(worlds.get(value, where), where)
        scenario.world = scenario.world or value  # a world given by name keeps its name
        return scenario
    if not isinstance(value, dict):
        raise ValidationError(f"{where}: expected a built-in world name or a scenario object, "
                              f"got {_kind(value)}")
    unknown = [k for k in value if k not in KEYS]
    if unknown:
        raise ValidationError(f"{where}.{unknown[0]}: unknown field (scenario fields: "
                              f"{', '.join(KEYS)})")
    for key, most in LIMITS.items():
        if isinstance(value.get(key), (list, dict)) and len(value[key]) > most:
            raise ValidationError(f"{where}.{key}: at most {most} allowed, got "
                                  f"{len(value[key])}")
    base = Scenario()
    if value.get("world") is not None:
        name = value["world"]
        if not isinstance(name, str):
            raise ValidationError(f"{where}.world: expected a built-in world name, got "
                                  f"{_kind(name)}")
        base = scenario_from(worlds.get(name, f"{where}.world"), f"{where}.world")
        base.world = name
    sc = base
    locs = value.get("locations", {})
    if not isinstance(locs, dict):
        raise ValidationError(f"{where}.locations: expected an object of label: [x, y], got "
                              f"{_kind(locs)}")
    for label, xy in locs.items():
        sc.locations[_name(label, f"{where}.locations")] = _point(xy, f"{where}.locations.{label}")
    for i, ob in enumerate(_list(value.get("obstacles", []), f"{where}.obstacles")):
        w = f"{where}.obstacles[{i}]"
        if not isinstance(ob, dict):
            raise ValidationError(f"{w}: expected {{\"from\": [x, y], \"to\": [x, y]}}, got "
                                  f"{_kind(ob)}")
        for k in ("from", "to"):
            if k not in ob:
                raise ValidationError(f"{w}.{k}: missing")
        sc.obstacles.append((_point(ob["from"], f"{w}.from"), _point(ob["to"], f"{w}.to")))
    if value.get("robot") is not None:
        rb = value["robot"]
        if not isinstance(rb, dict):
            raise ValidationError(f"{where}.robot: expected an object, got {_kind(rb)}")
        if "at" in rb:
            sc.robot_at = _at(rb["at"], f"{where}.robot.at")
        if "yaw" in rb:
            sc.robot_yaw = _num(rb["yaw"], f"{where}.robot.yaw")
    for i, pd in enumerate(_list(value.get("people", []), f"{where}.people")):
        w = f"{where}.people[{i}]"
        if not isinstance(pd, dict):
            raise ValidationError(f"{w}: expected an object, got {_kind(pd)}")
        for k in ("name", "at"):
            if k not in pd:
                raise ValidationError(f"{w}.{k}: missing")
        start = _num(pd.get("from", 0.0), f"{w}.from", 0.0)
        until = pd.get("until")
        until = None if until is None else _num(until, f"{w}.until")
        if until is not None and until < start:
            raise ValidationError(f"{w}.until: {until} is before from ({start})")
        walk = []
        for j, step in enumerate(_list(pd.get("walk", []), f"{w}.walk")):
            ws = f"{w}.walk[{j}]"
            if not isinstance(step, dict) or "t" not in step or "at" not in step:
                raise ValidationError(f"{ws}: expected {{\"t\": SECONDS, \"at\": LABEL or "
                                      "[x, y]}")
            wt = _num(step["t"], f"{ws}.t", 0.0)
            if walk and wt < walk[-1][0]:
                raise ValidationError(f"{ws}.t: {wt} is before the previous waypoint's time")
            walk.append((wt, _at(step["at"], f"{ws}.at")))
        sc.people.append(Person(_name(pd["name"], f"{w}.name"), _at(pd["at"], f"{w}.at"),
                                start, until, _num(pd.get("talk", DEFAULT_TALK), f"{w}.talk", 0.0),
                                walk))
    if value.get("zones") is not None:
        sc.zones = merge_zones(sc.zones, zones_from_dict(value["zones"], f"{where}.zones"),
                               f"{where}.zones", named=value.get("world") is not None)
    if value.get("doors") is not None:
        sc.doors = merge_doors(sc.doors, value["doors"], f"{where}.doors")
    for i, pd in enumerate(_list(value.get("props", []), f"{where}.props")):
        prop = prop_from(pd, f"{where}.props[{i}]")
        same = [k for k, q in enumerate(sc.props) if q.name == prop.name]
        if same:
            sc.props[same[0]] = prop
        else:
            sc.props.append(prop)
    if value.get("faults") is not None:
        sc.faults = faults_from(value["faults"], f"{where}.faults")
    if value.get("seed") is not None:
        sc.seed = seed_from(value["seed"], f"{where}.seed")
    for i, td in enumerate(_list(value.get("targets", []), f"{where}.targets")):
        w = f"{where}.targets[{i}]"
        if not isinstance(td, dict):
            raise ValidationError(f"{w}: expected an object, got {_kind(td)}")
        for k in ("name", "at"):
            if k not in td:
                raise ValidationError(f"{w}.{k}: missing")
        target = Target(_name(td["name"], f"{w}.name"),
                        _name(td.get("color", td["name"]), f"{w}.color"),
                        _point(td["at"], f"{w}.at"))
        same = [k for k, t in enumerate(sc.targets) if t.name == target.name]
        if same and value.get("world") is not None:  # merge by name with the world's
            sc.targets[same[0]] = target
        else:
            sc.targets.append(target)
    # every label used must be a location
    sc.position(sc.robot_at, f"{where}.robot.at")
    for i, pr in enumerate(sc.people):
        sc.position(pr.at, f"{where}.people[{i}].at")
        for j, (_, place) in enumerate(pr.walk):
            sc.position(place, f"{where}.people[{i}].walk[{j}].at")
    return sc


def merge_zones(world: dict[str, ZoneState], given: dict[str, ZoneState], where: str,
                named: bool = True) -> dict[str, ZoneState]:
    """The zones of a scenario over its built-in world's (the merge rule in the module
    docstring): given zones replace the objects of the world's zone of that name and keep its
    pose unless they give one; new zones need a pose (when there is a world to add them to);
    an object given on one zone is taken off every world zone not given."""
    for zone, state in given.items():
        if len(state.objects) > MAX_ZONE_OBJECTS:
            raise ValidationError(f"{where}.{zone}.objects: at most {MAX_ZONE_OBJECTS} objects "
                                  f"a zone (the limit), got {len(state.objects)}")
        if state.pose is None:
            if zone in world:
                state.pose = world[zone].pose
            elif named and world:
                raise ValidationError(f"{where}.{zone}.pose: {zone!r} is not a zone of this "
                                      f"world (zones: {', '.join(sorted(world))}), so it "
                                      "needs a pose [x, y, yaw]")
    placed = {o.id for state in given.values() for o in state.objects}
    out: dict[str, ZoneState] = {}
    for zone, state in world.items():
        if zone in given:
            out[zone] = given[zone]
        else:
            out[zone] = ZoneState([o for o in state.objects if o.id not in placed], state.pose)
    for zone, state in given.items():
        out.setdefault(zone, state)
    ids = [o.id for state in out.values() for o in state.objects]
    dup = next((i for i in ids if ids.count(i) > 1), None)
    if dup is not None:
        raise ValidationError(f"{where}: object {dup!r} is on more than one zone")
    return out


def merge_doors(world: dict[str, Door], given: Any, where: str) -> dict[str, Door]:
    """Doors over the world's: ``{NAME: {"open": bool}}`` sets a known door's state, a new one
    also gives ``"from"`` (hinge) and ``"to"`` (the closed panel's end)."""
    if not isinstance(given, dict):
        raise ValidationError(f"{where}: expected an object of door name: {{\"open\": "
                              f"bool}}, got {_kind(given)}")
    out = {k: Door(d.name, d.hinge, d.end, d.open) for k, d in world.items()}
    for name, spec in given.items():
        w = f"{where}.{name}"
        name = _name(name, where)
        if not isinstance(spec, dict):
            raise ValidationError(f"{w}: expected {{\"open\": true or false}}, got "
                                  f"{_kind(spec)}")
        bad = [k for k in spec if k not in ("open", "from", "to")]
        if bad:
            raise ValidationError(f"{w}.{bad[0]}: unknown field (door fields: open, from, to)")
        is_open = spec.get("open", False)
        if not isinstance(is_open, bool):
            raise ValidationError(f"{w}.open: expected true or false, got {_kind(is_open)}")
        if name in out and "from" not in spec and "to" not in spec:
            out[name].open = is_open
            continue
        for k in ("from", "to"):
            if k not in spec:
                raise ValidationError(
                    f"{w}.{k}: missing ({name!r} is not a door of this world"
                    + (f"; doors: {', '.join(sorted(out))}" if out else "; it has none")
                    + ", so a new door needs its hinge 'from' and the closed panel's end "
                      "'to')")
        hinge, end = _point(spec["from"], f"{w}.from"), _point(spec["to"], f"{w}.to")
        if math.dist(hinge, end) < 0.3:
            raise ValidationError(f"{w}: a door panel must be at least 0.3 m long")
        out[name] = Door(name, hinge, end, is_open)
    return out


def faults_from(value: Any, where: str) -> dict[str, float]:
    """``{"crowded_grasp": P, "drop": P, "slip": P}``, each a probability (missing: 0)."""
    if not isinstance(value, dict):
        raise ValidationError(f"{where}: expected an object of fault: probability, got "
                              f"{_kind(value)}")
    out = {}
    for name, prob in value.items():
        if name not in FAULTS:
            raise ValidationError(f"{where}.{name}: unknown fault (faults: "
                                  f"{', '.join(FAULTS)})")
        prob = _num(prob, f"{where}.{name}", 0.0)
        if prob > 1.0:
            raise ValidationError(f"{where}.{name}: a probability is at most 1, got {prob:g}")
        out[name] = prob
    return out


def seed_from(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2 ** 63:
        raise ValidationError(f"{where}: expected a non-negative integer, got "
                              f"{value!r}" if not isinstance(value, (dict, list)) else
                              f"{where}: expected a non-negative integer, got {_kind(value)}")
    return value


def prop_from(value: Any, where: str) -> Prop:
    if not isinstance(value, dict):
        raise ValidationError(f"{where}: expected an object, got {_kind(value)}")
    bad = [k for k in value if k not in ("name", "shape", "at", "size", "color", "mass")]
    if bad:
        raise ValidationError(f"{where}.{bad[0]}: unknown field (prop fields: name, shape, at, "
                              "size, color, mass)")
    for k in ("name", "at", "size"):
        if k not in value:
            raise ValidationError(f"{where}.{k}: missing")
    shape = value.get("shape", "box")
    if shape not in PROP_SIZES:
        raise ValidationError(f"{where}.shape: {shape!r} is not one of "
                              f"{', '.join(PROP_SIZES)}")
    at = _list(value["at"], f"{where}.at")
    if len(at) != 3:
        raise ValidationError(f"{where}.at: expected [x, y, z]")
    at = tuple(_num(v, f"{where}.at[{i}]") for i, v in enumerate(at))
    _point(at[:2], f"{where}.at")
    size = _list(value["size"], f"{where}.size")
    if len(size) != PROP_SIZES[shape]:
        raise ValidationError(f"{where}.size: a {shape} takes {PROP_SIZES[shape]} numbers")
    size = tuple(_num(v, f"{where}.size[{i}]", 0.005) for i, v in enumerate(size))
    if max(size) > 5.0:
        raise ValidationError(f"{where}.size: at most 5 m")
    color = value.get("color", [0.7, 0.7, 0.7, 1.0])
    color = _list(color, f"{where}.color")
    if len(color) != 4:
        raise ValidationError(f"{where}.color: expected [r, g, b, a]")
    color = tuple(_num(v, f"{where}.color[{i}]", 0.0) for i, v in enumerate(color))
    return Prop(_name(value["name"], f"{where}.name"), shape, at, size, color,
                _num(value.get("mass", 0.1), f"{where}.mass", 0.0))
