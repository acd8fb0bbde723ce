"""The executor interface every activity kind runs through (seed 000, section III, fig. 1).

An activity is called once per control tick as::

    status, command = activity(sensors, command)

``sensors`` is what the robot perceives this tick (from the simulation state, not from rendered
pixels); ``command`` is the one object passed through every activity on the Current Activity
List, in priority order, so an activity of higher priority sees (and may override) what a lower
one asked for -- the paper's example is obstacle avoidance veering the way navigation was going.
The call never blocks: it looks at the sensors, writes the command, and returns a
:class:`~sim.status.Status`.

The lifecycle follows py_trees' ``behaviour.py``: subclasses implement :meth:`Activity.update`
and may override :meth:`Activity.initialise` and :meth:`Activity.terminate`; ``__call__`` calls
them at the right moments. A parent that preempts a child calls :meth:`Activity.halt`.

:class:`ActivityList` (the Current Activity List) and :class:`ActivitySelector` are the
top-level loop of fig. 1. Reading chosen: the paper's selector is triggered by speech; here it
is triggered by :meth:`ActivitySelector.start` (a run request, or an activity asking for one),
and it removes an activity as soon as it reports SUCCESS or FAILURE. "Conflicting" activities
are those that declare the same ``resource`` (``"base"``, ``"arm"``, ``"speech"``): starting one
halts the other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

from sim.status import Status


# --------------------------------------------------------------------------- sensors and command


@dataclass
class PersonPercept:
    """A person the robot perceives this tick (in line of sight and within sight range)."""

    name: str
    position: tuple[float, float]
    distance: float
    near: bool  # within "here" range: "Kevin is here / there / around"
    talking: bool = False


@dataclass
class Sensors:
    """What the robot perceives on one tick, computed from the simulation state.

    ``locations`` and ``obstacles`` are the robot's a-priori map (seed 000 section VI: a map
    with location labels); ``people`` holds only the people it can see; ``heard`` what people
    said to it since the last tick; ``ranges`` a few range-finder rays ``(angle, distance)``
    relative to the heading (distance is ``max_range`` when nothing is hit).
    """

    t: float = 0.0
    dt: float = 0.1
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, yaw
    speed: float = 0.0
    people: dict[str, PersonPercept] = field(default_factory=dict)
    heard: list[tuple[str, str]] = field(default_factory=list)
    speaking: bool = False
    ranges: list[tuple[float, float]] = field(default_factory=list)
    max_range: float = 1.5
    locations: dict[str, tuple[float, float]] = field(default_factory=dict)
    obstacles: list[tuple[tuple[float, float], tuple[float, float]]] = field(default_factory=list)
    objects: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    holding: str | None = None
    end_effector: tuple[float, float, float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)  # for other engineers' sensors

    def person(self, name: str) -> PersonPercept | None:
        """The percept of ``name`` (case-insensitive), or None when the robot does not see them."""
        key = name.casefold()
        for p in self.people.values():
            if p.name.casefold() == key:
                return p
        return None

    def location(self, name: Any) -> tuple[float, float] | None:
        """A map location by label ("the door", "Door", "door") or ``[x, y]``; None if unknown."""
        if isinstance(name, (list, tuple)) and len(name) == 2:
            try:
                x, y = float(name[0]), float(name[1])
            except (TypeError, ValueError):
                return None
            return (x, y) if math.isfinite(x) and math.isfinite(y) else None
        if not isinstance(name, str):
            return None
        key = location_key(name)
        for label, xy in self.locations.items():
            if location_key(label) == key:
                return xy
        return None

    def distance_to(self, xy: tuple[float, float]) -> float:
        return math.hypot(xy[0] - self.pose[0], xy[1] - self.pose[1])


def location_key(label: str) -> str:
    """How location labels are compared: case-folded, without a leading article."""
    words = label.casefold().replace("_", " ").split()
    if words and words[0] in ("the", "a", "an"):
        words = words[1:]
    return " ".join(words)


@dataclass
class Utterance:
    """Speech output: ``text``, optionally addressed ``to`` a person (Ask)."""

    text: str
    to: str | None = None


@dataclass
class Command:
    """The actuator commands of one tick (seed 000 section III: the *command* object).

    ``v`` and ``w`` are the base's forward (m/s) and turn (rad/s) velocities, ``base_owner``
    the activity that set them. ``arm_joints`` or ``arm_target`` (an end-effector position,
    solved by inverse kinematics) move the arm; ``grasp`` names an object to attach to the
    gripper, ``release`` lets go. ``speech`` is what to say. ``events`` are transcript entries
    (``{"event": ..., ...}``) that the runner stamps with the sim time.
    """

    v: float = 0.0
    w: float = 0.0
    base_owner: str | None = None
    arm_joints: list[float] | None = None
    arm_target: tuple[float, float, float] | None = None
    grasp: str | None = None
    release: bool = False
    speech: list[Utterance] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def drive(self, v: float, w: float, owner: str | None = None) -> None:
        self.v, self.w, self.base_owner = v, w, owner

    def say(self, text: str, to: str | None = None) -> None:
        self.speech.append(Utterance(text, to))

    def emit(self, event: str, **fields: Any) -> None:
        self.events.append({"event": event, **fields})


# --------------------------------------------------------------------------- the activity


class Activity:
    """Base of every executable activity: behaviors, tasks, todolists, task maps, networks.

    Subclasses implement :meth:`update`. ``name`` is the lower-case word used in transcript
    events (``goto``, ``say``, ``task``); ``label`` the natural-language label it runs under.
    """

    name: str = "activity"
    #: what the activity drives; starting one on the selector halts another of the same resource
    resource: str | None = None

    def __init__(self, label: str | None = None) -> None:
        self.label = label or self.name
        self.status = Status.INVALID

    # -- lifecycle hooks
    def initialise(self) -> None:
        """Called on the first tick of a run: when the activity has never run, or after it
        finished or was halted and is called again. Reset per-run state here."""

    def update(self, sensors: Sensors, command: Command) -> Status:
        """Called on every tick while the activity runs: read ``sensors``, write ``command``,
        return the status at once (never block, never sleep)."""
        raise NotImplementedError

    def terminate(self, new_status: Status) -> None:
        """Called once when a run ends: with SUCCESS or FAILURE right after :meth:`update`
        returned it, or with INVALID when a parent halts the activity while it is RUNNING.
        Release what :meth:`initialise` took (halt children, stop motion)."""

    # -- driving it
    def __call__(self, sensors: Sensors, command: Command) -> tuple[Status, Command]:
        if self.status != Status.RUNNING:
            self.initialise()
        status = self.update(sensors, command)
        if status != Status.RUNNING:
            self.terminate(status)
        self.status = status
        return status, command

    def halt(self) -> None:
        """Preempt the activity: :meth:`terminate` with INVALID if it is running."""
        if self.status == Status.RUNNING:
            self.terminate(Status.INVALID)
        self.status = Status.INVALID

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.label!r}, {self.status.value})"


# --------------------------------------------------------------------------- the top-level loop


@dataclass
class Entry:
    activity: Activity
    priority: int = 0


class ActivityList:
    """The Current Activity List: activities run every tick, lowest priority first, through
    one command object, so higher-priority activities see and can override lower ones."""

    def __init__(self) -> None:
        self.entries: list[Entry] = []

    def add(self, activity: Activity, priority: int = 0) -> None:
        self.entries.append(Entry(activity, priority))
        self.entries.sort(key=lambda e: e.priority)

    def remove(self, activity: Activity) -> None:
        activity.halt()
        self.entries = [e for e in self.entries if e.activity is not activity]

    def __iter__(self):
        return iter(list(self.entries))

    def __len__(self) -> int:
        return len(self.entries)

    def tick(self, sensors: Sensors, command: Command | None = None
             ) -> tuple[Command, list[tuple[Activity, Status]]]:
        command = command or Command()
        results = []
        for entry in list(self.entries):
            status, command = entry.activity(sensors, command)
            results.append((entry.activity, status))
        return command, results


class ActivitySelector:
    """Puts commanded activities on the Current Activity List, removes conflicting ones, and
    removes completed or failed ones (seed 000 section III). ``finished`` keeps the final
    status of every activity it removed, in order."""

    def __init__(self) -> None:
        self.current = ActivityList()
        self.finished: list[tuple[Activity, Status]] = []

    def start(self, activity: Activity, priority: int = 0) -> None:
        if activity.resource is not None:
            for entry in self.current:
                if entry.activity.resource == activity.resource:
                    self.current.remove(entry.activity)
        self.current.add(activity, priority)

    def stop(self, activity: Activity) -> None:
        self.current.remove(activity)

    def tick(self, sensors: Sensors) -> Command:
        command, results = self.current.tick(sensors)
        for activity, status in results:
            if status in (Status.SUCCESS, Status.FAILURE):
                self.current.entries = [e for e in self.current.entries
                                        if e.activity is not activity]
                self.finished.append((activity, status))
        return command

    def running(self, activities: Iterable[Activity]) -> bool:
        ids = {id(e.activity) for e in self.current}
        return any(id(a) in ids for a in activities)
