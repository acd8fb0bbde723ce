"""SCENARIO: the world a run happens in, as validated plain data (DESIGN.md, "Shapes").

``{"world": BUILT_IN_NAME (optional), "locations": {LABEL: [x, y]}, "obstacles": [{"from":
[x, y], "to": [x, y]}], "robot": {"at": LABEL or [x, y]}, "people": [{"name", "at", "from",
"until", "talk"}], "zones": ZONE STATE, "targets": [{"name", "color", "at"}]}``

An extra, optional person field ``"walk": [{"t": SECONDS, "at": LABEL or [x, y]}, ...]``
makes the person walk from ``at`` through those places, reaching each at its time ("Kevin
walks to the door", fig. 8).

:func:`scenario_from` accepts a built-in world's name or such an object. With ``"world"`` the
object extends that built-in world: its locations are merged in (a label given again moves the
location), its obstacles, people and targets are added, and ``robot`` and ``zones`` replace the
built-in ones when given. Errors raise :class:`ValidationError` naming the field
(``world.people[1].until``).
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
    #: door name -> open (seed 000 conditions "if the door is open"); a door given again in a
    #: scenario that extends a built-in world changes that door's state only
    doors: dict[str, bool] = field(default_factory=dict)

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
            "doors": {d: {"open": v} for d, v in self.doors.items()},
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


KEYS = ("world", "locations", "obstacles", "robot", "people", "zones", "targets", "doors")
#: the most of each a scenario may hold (a run is bounded in size as well as in time)
LIMITS = {"locations": 500, "obstacles": 300, "people": 100, "targets": 200, "zones": 50,
          "doors": 50}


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
        sc.zones = zones_from_dict(value["zones"], f"{where}.zones")
    for i, td in enumerate(_list(value.get("targets", []), f"{where}.targets")):
        w = f"{where}.targets[{i}]"
        if not isinstance(td, dict):
            raise ValidationError(f"{w}: expected an object, got {_kind(td)}")
        for k in ("name", "at"):
            if k not in td:
                raise ValidationError(f"{w}.{k}: missing")
        sc.targets.append(Target(_name(td["name"], f"{w}.name"),
                                 _name(td.get("color", td["name"]), f"{w}.color"),
                                 _point(td["at"], f"{w}.at")))
    doors = value.get("doors", {})
    if not isinstance(doors, dict):
        raise ValidationError(f"{where}.doors: expected an object of NAME: {{\"open\": bool}}, "
                              f"got {_kind(doors)}")
    for name, state in doors.items():
        w = f"{where}.doors.{name}"
        if not isinstance(state, dict) or not isinstance(state.get("open"), bool):
            raise ValidationError(f"{w}: expected {{\"open\": true or false}}, got "
                                  f"{_kind(state)}")
        sc.doors[_name(name, f"{where}.doors")] = state["open"]
    # every label used must be a location
    sc.position(sc.robot_at, f"{where}.robot.at")
    for i, pr in enumerate(sc.people):
        sc.position(pr.at, f"{where}.people[{i}].at")
        for j, (_, place) in enumerate(pr.walk):
            sc.position(place, f"{where}.people[{i}].walk[{j}].at")
    return sc
