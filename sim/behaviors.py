"""The primitive behaviors of seed 000 section VI, as activities.

* :class:`Goto` -- Goto(x, y) / Goto(name): plan on the map (:mod:`sim.navigation`), then
  heading control along the waypoints; FAILURE for an unknown location or when no progress
  is made for ``STUCK_AFTER`` seconds of running.
* :class:`Say` -- Say(s): speak ``s``; done when the speech has been spoken.
* :class:`Ask` -- Ask(s, p): speak ``s`` to ``p`` if ``p`` is here (else FAILURE at once), then
  wait for ``p`` to say they are finished; FAILURE if ``p`` leaves before that.
* :class:`Follow` -- Follow(p): keep about 1 m behind ``p``; FAILURE when ``p`` has not been
  seen for ``LOST_AFTER`` seconds; it never succeeds by itself (a parent halts it).
* :class:`StateChecker` -- StateChecker(a): SUCCESS when assertion ``a`` holds, FAILURE when
  not, in one tick; it leaves the command alone.
* :class:`AvoidObstacles` -- the reactive obstacle avoidance of section III's example: runs at
  a higher priority than navigation, and when something is close ahead it stops the forward
  motion and turns the way navigation was already turning.

Each start emits a transcript event named after the behavior (``goto`` with ``location``,
``say`` with ``text``, ``ask`` with ``text`` and ``person``) and each end ``<name>_end`` with
``status``.
"""

from __future__ import annotations

import math
from typing import Any

from kb.structures import Condition
from ontology.errors import ValidationError
from sim import navigation, robot as robot_mod
from sim.activity import Activity, Command, Sensors
from sim.perception import holds
from sim.status import Status
from sim.world import speech_duration

ARRIVE = 0.35  # m
WAYPOINT = 0.5  # m
STUCK_AFTER = 20.0  # s without getting 0.1 m closer
LOST_AFTER = 3.0  # s
FOLLOW_DISTANCE = 1.0  # m


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def steer(sensors: Sensors, goal: tuple[float, float], slow_down: bool = True
          ) -> tuple[float, float]:
    """Heading control towards ``goal``: (v, w). Turns on the spot when far off heading."""
    x, y, yaw = sensors.pose
    d = math.hypot(goal[0] - x, goal[1] - y)
    err = _wrap(math.atan2(goal[1] - y, goal[0] - x) - yaw)
    w = max(-robot_mod.MAX_TURN, min(robot_mod.MAX_TURN, 2.5 * err))
    if abs(err) > 0.6:
        return 0.0, w
    v = robot_mod.MAX_SPEED * math.cos(err)
    if slow_down:
        v = min(v, 0.15 + 0.6 * d)
    return v, w


#: what each primitive behavior cannot run without (a tuple of alternatives, each a tuple of
#: parameter names that must all be given and non-empty)
NEEDS: dict[str, tuple[tuple[str, ...], ...]] = {
    "Goto": (("location",), ("x", "y"), ("to",)), "Say": (("text",),),
    "Ask": (("person", "text"),), "Follow": (("person",),)}


def missing_params(class_name: str, params: dict | None) -> str | None:
    """What a call of behavior ``class_name`` with ``params`` lacks ("params.text"), or None
    when it has what it needs (or the behavior needs nothing)."""
    needs = NEEDS.get(class_name)
    if not needs:
        return None
    params = params or {}

    def given(name: str) -> bool:
        v = params.get(name)
        return v is not None and not (isinstance(v, str) and not v.strip())
    if any(all(given(n) for n in alt) for alt in needs):
        return None
    return "params." + next(n for n in needs[0] if not given(n))


def _required(label: str, params: dict | None, *names: str) -> dict:
    """``params`` if each of ``names`` is a non-empty value in it, else a ValidationError that
    names what the behavior needs (seed 000 section III: a behavior's parameters are what
    its label is called with; "say" without text has nothing to do)."""
    params = params or {}
    for name in names:
        value = params.get(name)
        if value is None or (isinstance(value, str) and not value.strip()):
            raise ValidationError(f"params.{name}: {label!r} needs a {name} "
                                  f"(params: {', '.join(names)})")
    return params


class Goto(Activity):
    """Drive to ``params["location"]`` (a map label or [x, y]); also ``x``/``y`` params."""

    name = "goto"
    resource = "base"

    def __init__(self, label: str = "go to", params: dict | None = None) -> None:
        super().__init__(label)
        params = params or {}
        if "location" in params:
            self.location: Any = params["location"]
        elif "x" in params and "y" in params:
            self.location = [params["x"], params["y"]]
        else:
            self.location = params.get("to")
        if self.location is None or (isinstance(self.location, str)
                                     and not self.location.strip()):
            raise ValidationError(f"params.location: {label!r} needs a place to go to "
                                  "(params: location, or x and y)")

    #: detours around what the map does not show: turn until the rays are clear for CLEAR m,
    #: then drive on for PASS s curving slightly back, then follow the plan again
    BLOCKED, CLEAR, PASS = 0.45, 1.0, 3.0

    def initialise(self) -> None:
        self.goal = None
        self.detour: str | None = None
        self.turn = 1.0
        self.pass_until = 0.0
        self.waypoints: list[tuple[float, float]] = []
        self.best = math.inf
        self.best_t = 0.0
        self.last_t = None

    def _shown(self):
        return list(self.location) if isinstance(self.location, (list, tuple)) else self.location

    def update(self, sensors: Sensors, command: Command) -> Status:
        if self.goal is None:
            command.emit("goto", location=self._shown())
            goal = sensors.location(self.location)
            if goal is None:
                why = ("no location given (params: location, or x and y)"
                       if self.location is None else f"{self.location!r} is not on the map")
                command.emit("goto_end", location=self._shown(), status="fail", reason=why)
                return Status.FAILURE
            self.goal = goal
            self.waypoints = navigation.plan(sensors.pose[:2], goal, sensors.obstacles,
                                             robot_mod.RADIUS)
            self.best, self.best_t = sensors.distance_to(goal), sensors.t
        if self.last_t is not None and sensors.t - self.last_t > 2.5 * sensors.dt:
            self.best_t = sensors.t  # was suspended: the stuck clock restarts
        self.last_t = sensors.t
        d = sensors.distance_to(self.goal)
        if d < ARRIVE:
            command.drive(0.0, 0.0, self.label)
            command.emit("goto_end", location=self._shown(), status="success")
            return Status.SUCCESS
        if d < self.best - 0.1:
            self.best, self.best_t = d, sensors.t
        elif sensors.t - self.best_t > STUCK_AFTER:
            command.emit("goto_end", location=self._shown(), status="fail", reason="stuck")
            return Status.FAILURE
        while len(self.waypoints) > 1 and sensors.distance_to(self.waypoints[0]) < WAYPOINT:
            self.waypoints.pop(0)
        v, w = steer(sensors, self.waypoints[0], slow_down=len(self.waypoints) == 1)
        v, w = self._detour(sensors, v, w, d)
        command.drive(v, w, self.label)
        return Status.RUNNING

    def _detour(self, sensors: Sensors, v: float, w: float, d: float) -> tuple[float, float]:
        ahead = min((r for a, r in sensors.ranges if abs(a) <= 0.3), default=sensors.max_range)
        wide = min((r for _, r in sensors.ranges), default=sensors.max_range)
        if self.detour is None:
            if v > 0 and ahead < self.BLOCKED and d > ahead + 0.6:
                left = min((r for a, r in sensors.ranges if a > 0), default=sensors.max_range)
                right = min((r for a, r in sensors.ranges if a < 0), default=sensors.max_range)
                self.turn = (math.copysign(1.0, w) if abs(w) > 0.2
                             else (1.0 if left >= right else -1.0))
                self.detour = "turn"
            else:
                return v, w
        if self.detour == "pass":
            if sensors.t >= self.pass_until:
                self.detour = None
                return v, w
            if ahead < self.BLOCKED:
                self.detour = "turn"
            else:
                return robot_mod.MAX_SPEED * 0.75, -self.turn * 0.15
        if wide >= self.CLEAR:
            self.detour, self.pass_until = "pass", sensors.t + self.PASS
            return robot_mod.MAX_SPEED * 0.75, 0.0
        return 0.0, self.turn * robot_mod.MAX_TURN * 0.6


class Say(Activity):
    """Speak ``params["text"]``."""

    name = "say"
    resource = "speech"

    def __init__(self, label: str = "say", params: dict | None = None) -> None:
        super().__init__(label)
        self.text = str(_required(label, params, "text")["text"])

    def initialise(self) -> None:
        self.until: float | None = None

    def update(self, sensors: Sensors, command: Command) -> Status:
        if self.until is None:
            command.say(self.text)
            command.emit("say", text=self.text)
            self.until = sensors.t + speech_duration(self.text)
            return Status.RUNNING
        if sensors.t + 1e-9 >= self.until:
            command.emit("say_end", text=self.text, status="success")
            return Status.SUCCESS
        return Status.RUNNING


def ask_utterance(person: str, text: str) -> str:
    text = text.strip().rstrip("?.!")
    if text.casefold().startswith(("to ", "please ")):
        text = text.split(" ", 1)[1]
    return f"{person}, could you please {text}?"


class Ask(Activity):
    """Ask ``params["person"]`` to do ``params["text"]`` and wait until they are finished."""

    name = "ask"
    resource = "speech"

    def __init__(self, label: str = "ask", params: dict | None = None) -> None:
        super().__init__(label)
        params = _required(label, params, "person", "text")
        self.person = str(params["person"])
        self.text = str(params["text"])

    def initialise(self) -> None:
        self.asked = False
        self.last_seen = 0.0

    def update(self, sensors: Sensors, command: Command) -> Status:
        seen = sensors.person(self.person)
        if not self.asked:
            if seen is None or not seen.near:
                command.emit("ask_end", person=self.person, status="fail",
                             reason=f"{self.person} is not here")
                return Status.FAILURE
            utter = ask_utterance(self.person, self.text)
            command.say(utter, to=self.person)
            command.emit("ask", person=self.person, text=utter)
            self.asked, self.last_seen = True, sensors.t
            return Status.RUNNING
        if any(who.casefold() == self.person.casefold() for who, _ in sensors.heard):
            command.emit("ask_end", person=self.person, status="success")
            return Status.SUCCESS
        if seen is not None:
            self.last_seen = sensors.t
        elif sensors.t - self.last_seen > LOST_AFTER:
            command.emit("ask_end", person=self.person, status="fail",
                         reason=f"{self.person} left")
            return Status.FAILURE
        return Status.RUNNING


class Follow(Activity):
    """Follow ``params["person"]`` at about 1 m."""

    name = "follow"
    resource = "base"

    def __init__(self, label: str = "follow", params: dict | None = None) -> None:
        super().__init__(label)
        self.person = str(_required(label, params, "person")["person"])

    def initialise(self) -> None:
        self.started = False
        self.last_seen = 0.0

    def update(self, sensors: Sensors, command: Command) -> Status:
        if not self.started:
            command.emit("follow", person=self.person)
            self.started, self.last_seen = True, sensors.t
        seen = sensors.person(self.person)
        if seen is None:
            if sensors.t - self.last_seen > LOST_AFTER:
                command.emit("follow_end", person=self.person, status="fail")
                return Status.FAILURE
            return Status.RUNNING
        self.last_seen = sensors.t
        if seen.distance > FOLLOW_DISTANCE + 0.2:
            v, w = steer(sensors, seen.position)
            command.drive(min(v, 0.5 * (seen.distance - FOLLOW_DISTANCE)), w, self.label)
        return Status.RUNNING


class StateChecker(Activity):
    """SUCCESS when the condition holds on this tick's sensors, else FAILURE."""

    name = "check"

    def __init__(self, label: str = "check", params: dict | None = None,
                 condition: Condition | None = None) -> None:
        super().__init__(label)
        if condition is None:
            c = (params or {}).get("condition", {"predicate": "sees", "subject": "someone"})
            condition = c if isinstance(c, Condition) else Condition.from_dict(
                c, "params.condition")  # ValidationError naming the field
        self.condition = condition

    def update(self, sensors: Sensors, command: Command) -> Status:
        return Status.SUCCESS if holds(self.condition, sensors) else Status.FAILURE


class AvoidObstacles(Activity):
    """Stop forward motion when something is within ``DISTANCE`` ahead; turn away from it,
    the way navigation was already turning when it was turning. Stateless, one tick at a
    time (other executors rely on exactly this); :class:`Goto` makes its own detours. A
    behavior whose action is to touch something (Push, OpenDoor) says so with
    ``command.extra["contact"]`` and is let through."""

    name = "avoid"
    DISTANCE = 0.45

    def update(self, sensors: Sensors, command: Command) -> Status:
        if command.extra.get("contact"):  # a behavior that means to touch (Push, OpenDoor)
            return Status.RUNNING
        ahead = [d for a, d in sensors.ranges if abs(a) <= 0.3]
        if command.v > 0 and ahead and min(ahead) < self.DISTANCE:
            left = min((d for a, d in sensors.ranges if a > 0), default=sensors.max_range)
            right = min((d for a, d in sensors.ranges if a < 0), default=sensors.max_range)
            turn = command.w if abs(command.w) > 0.2 else (1.0 if left >= right else -1.0)
            command.v, command.w = 0.0, math.copysign(robot_mod.MAX_TURN * 0.6, turn)
        return Status.RUNNING
