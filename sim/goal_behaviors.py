"""Behaviors with goal representations: Track, PickUp, Drop, Push, OpenDoor (seed 002 section 2).

Each behavior of seed 002 keeps computing whether its effects (postconditions) hold, from the
robot's own sensors, whether or not it is acting: that is what lets a learner map what it sees
while following a teacher onto what it can do (section 3.1), and what a behavior network's
links read at run time (section 2). A behavior here is therefore two things:

* ``effects(obs)`` -- met / not met this tick. With no goal parameters (the learner watching)
  it is the *observed* effect; with parameters (a network node) it is the goal;
* ``act(obs, command)`` -- what the behavior does when the network activates it.

Perception is computed from the simulation state, not from pixels (DESIGN.md). The tracker
follows section 4.1 and fig. 3: the colour camera *detects* a target inside its field of view
(``CAMERA_HALF_FOV`` either side of the heading, up to ``CAMERA_RANGE``, with a clear line of
sight); once detected, the laser keeps *tracking* it anywhere in the front half-plane -- the
paper's [0, 180] degree range -- until it leaves that range, goes farther than the Track
range's 2 m (``LASER_RANGE``), or is hidden. The camera alone sees farther, so a target seen
only from afar yields a node whose distance the off-line filter rejects. Angles use the
paper's convention: 0 deg is the robot's right, 90 straight ahead, 180 its left; distances
are metres from the robot's centre. Seeded Gaussian noise on the reported angle and distance
stands in for sensor noise (robot-to-robot teaching, section 4.1 "Learning from robots").

Readings chosen (``docs/networks.md``):

* Track's observed effect is "the target is tracked" (camera or laser); the learned
  parameters are the last observed angle and distance (section 3.2). As a goal, Track(angle,
  distance) is met when the tracked target is within ``ANGLE_TOL`` degrees and ``DIST_TOL``
  metres of them, and stays met within ``KEEP`` times those (hysteresis). Its action steers to the point from which the target is seen at that angle
  and distance, arriving along the direction of travel, so a gate is driven through smoothly.
* Our robot is a Husky (about 1 m long against the Pioneer's 0.44 m), so the arena's
  distances are larger than fig. 5's 40-50 cm and a target ahead is kept about 1.2 m from
  the centre (its reactive obstacle avoidance stops the base closer than that).
* PickUp's effect is "the object is in my gripper". Drop's effect is "I let go of the object
  within the last ``DROP_MEMORY`` seconds" (an effect that is false before the object was ever
  held, so a demonstration does not open a Drop node at its start). Push's effect is "the
  object moves in front of me"; OpenDoor's "the door panel is moved away from where it was
  closed". None of the arena tasks uses Push or OpenDoor; they are here so the repertoire of
  section 4.1 (track, open doors, pick up, drop, push) is complete.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from typing import Iterable

from reasoning.behavior_network import parse_behavior_id
from sim import navigation, robot as robot_mod
from sim.activity import Command, Sensors

CAMERA_HALF_FOV = math.radians(45.0)  # a wide-angle camera: 90 deg across
CAMERA_RANGE = 3.0
TRACK_HALF = math.radians(90.0)  # the laser's half of the [0, 180] deg range
LASER_RANGE = 2.0  # m: the laser keeps a target it was handed within the Track range
TARGET_RADIUS = 0.15  # the arena's target cylinders (sim.world adds them with this radius)
TEACHER_RADIUS = 0.25
ANGLE_TOL = 15.0  # deg
DIST_TOL = 0.15  # m
KEEP = 1.8  # a met Track goal stays met within KEEP times the tolerances
DROP_MEMORY = 4.0  # s
ARM_REACH = 1.0  # m from the base centre to a graspable object (horizontal)
CRUISE = 0.45  # m/s
ARM_HOME = list(robot_mod.ARM_HOME)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def angle_of(bearing: float) -> float:
    """Paper degrees (0 right, 90 ahead, 180 left) from a bearing in radians (+ left)."""
    return 90.0 + math.degrees(bearing)


def bearing_of(angle: float) -> float:
    return math.radians(angle - 90.0)


def _blocked(a: tuple[float, float], b: tuple[float, float],
             occluders: Iterable[tuple[tuple[float, float], float]]) -> bool:
    """Whether a circle (centre, radius) cuts the segment a-b (end-points excluded)."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    n = dx * dx + dy * dy
    if n == 0:
        return False
    for (cx, cy), r in occluders:
        t = ((cx - ax) * dx + (cy - ay) * dy) / n
        if t <= 0.05 or t >= 0.95:
            continue
        if math.hypot(ax + t * dx - cx, ay + t * dy - cy) < r:
            return True
    return False


@dataclass
class TargetPercept:
    """What the tracker reports for one target this tick."""

    name: str
    angle: float  # paper degrees
    distance: float  # m
    visible: bool  # in the camera's view
    tracked: bool  # camera or laser
    xy: tuple[float, float] = (0.0, 0.0)  # estimated world position


class TargetTracker:
    """Camera detection plus laser tracking of coloured targets (seed 002 fig. 3), per robot."""

    def __init__(self, seed: int = 0, angle_noise: float = 0.0, distance_noise: float = 0.0
                 ) -> None:
        self.rng = random.Random(seed)
        self.angle_noise, self.distance_noise = angle_noise, distance_noise
        self.tracked: set[str] = set()

    def update(self, pose: tuple[float, float, float], targets: dict[str, tuple[float, float]],
               occluders: list[tuple[tuple[float, float], float]] = ()) -> dict[str, TargetPercept]:
        x, y, yaw = pose
        out = {}
        for name, (tx, ty) in targets.items():
            d = math.hypot(tx - x, ty - y)
            b = _wrap(math.atan2(ty - y, tx - x) - yaw)
            others = [(c, r) for c, r in occluders if math.dist(c, (tx, ty)) > 1e-6]
            clear = d <= CAMERA_RANGE and not _blocked((x, y), (tx, ty), others)
            visible = clear and abs(b) <= CAMERA_HALF_FOV
            tracked = visible or (name in self.tracked and clear and abs(b) <= TRACK_HALF
                                  and d <= LASER_RANGE)
            if tracked:
                self.tracked.add(name)
            else:
                self.tracked.discard(name)
            if self.angle_noise:
                b += math.radians(self.rng.gauss(0.0, self.angle_noise))
            if self.distance_noise:
                d = max(0.0, d + self.rng.gauss(0.0, self.distance_noise))
            est = (x + d * math.cos(yaw + b), y + d * math.sin(yaw + b))
            out[name] = TargetPercept(name, angle_of(b), d, visible, tracked, est)
        return out


@dataclass
class Observation:
    """One tick of what the behaviors look at: the sensors plus target percepts and memory."""

    sensors: Sensors
    targets: dict[str, TargetPercept] = field(default_factory=dict)
    released: dict[str, float] = field(default_factory=dict)  # object -> when it was let go
    last_seen: dict[str, tuple[float, float]] = field(default_factory=dict)  # target -> xy
    initial: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    @property
    def t(self) -> float:
        return self.sensors.t


def drive_to(obs: Observation, goal: tuple[float, float], heading: float | None,
             command: Command, owner: str, speed: float = CRUISE) -> bool:
    """Drive to ``goal`` and then turn to ``heading``; True once there (and turned)."""
    x, y, yaw = obs.sensors.pose
    d = math.hypot(goal[0] - x, goal[1] - y)
    if d > 0.12:
        err = _wrap(math.atan2(goal[1] - y, goal[0] - x) - yaw)
        w = max(-robot_mod.MAX_TURN, min(robot_mod.MAX_TURN, 2.2 * err))
        v = 0.0 if abs(err) > 0.7 else min(speed, 0.1 + 0.6 * d) * math.cos(err)
        command.drive(v, w, owner)
        return False
    if heading is None:
        command.drive(0.0, 0.0, owner)
        return True
    err = _wrap(heading - yaw)
    command.drive(0.0, max(-0.8, min(0.8, 2.0 * err)), owner)
    return abs(err) < 0.05


CLEARANCE = 0.75  # m kept between the robot's centre and a post or wall when routing


class Router:
    """Waypoints to a goal around the other targets' posts and the walls (the map's segments),
    with :func:`sim.navigation.plan`; replanned when the goal moves or every second."""

    def __init__(self) -> None:
        self.goal: tuple[float, float] | None = None
        self.t = -1e9
        self.path: list[tuple[float, float]] = []

    def next(self, obs: Observation, goal: tuple[float, float], exclude: set[str]
             ) -> tuple[tuple[float, float], bool]:
        """The point to drive to now, and whether it is the goal itself."""
        x, y, _ = obs.sensors.pose
        if (self.goal is None or math.dist(goal, self.goal) > 0.2 or obs.t - self.t > 1.0):
            posts = [(pc.xy, pc.xy) for n, pc in obs.targets.items() if n not in exclude]
            posts += [((p[0], p[1]), (p[0], p[1])) for n, p in obs.sensors.objects.items()
                      if n not in obs.targets and n not in exclude and p[2] > 0.2
                      and n != obs.sensors.holding]
            self.path = navigation.plan((x, y), goal, list(obs.sensors.obstacles) + posts,
                                        CLEARANCE)
            self.goal, self.t = goal, obs.t
        while len(self.path) > 1 and math.dist(self.path[0], (x, y)) < 0.35:
            self.path.pop(0)
        return (self.path[0], len(self.path) == 1) if self.path else (goal, True)


class GoalBehavior:
    """A behavior with a goal representation; ``behavior`` is its id (``Track(green)``)."""

    type = "Behavior"
    resource: str | None = None  # "base" or "arm"

    def __init__(self, behavior: str, params: dict | None = None) -> None:
        self.behavior = behavior
        btype, target = parse_behavior_id(behavior, "behavior")
        self.target = target
        self.params = dict(params or {})
        self.goal = bool(self.params)

    @property
    def event(self) -> str:
        return self.type.lower()

    def effects(self, obs: Observation) -> bool:
        raise NotImplementedError

    def observed(self, obs: Observation) -> dict:
        """The parameter values observed this tick (what learning records while it holds)."""
        return {}

    def start(self, obs: Observation) -> None:
        """Called when the network activates this behavior (again)."""

    def act(self, obs: Observation, command: Command) -> None:
        raise NotImplementedError


class Track(GoalBehavior):
    """Track(target) with ``angle`` (paper degrees) and ``distance`` (m) to keep."""

    type = "Track"
    resource = "base"

    def __init__(self, behavior: str, params: dict | None = None) -> None:
        super().__init__(behavior, params)
        self.angle = float(self.params.get("angle", 90.0))
        self.distance = float(self.params.get("distance", 1.2))
        self._heading: float | None = None
        self.router = Router()
        self._met = False
        self._wanted = False
        self._stuck_since: float | None = None
        self._backoff_until: float | None = None

    def _percept(self, obs: Observation) -> TargetPercept | None:
        return obs.targets.get(self.target)

    def effects(self, obs: Observation) -> bool:
        p = self._percept(obs)
        if p is None or not p.tracked:
            self._met = False
            return False
        if not self.goal:
            return True
        # hysteresis: met within the tolerances, still met within KEEP times them, so a goal
        # reached at the edge of its tolerance survives the next behavior's small moves
        k = KEEP if self._met else 1.0
        self._met = (abs(p.angle - self.angle) <= ANGLE_TOL * k
                     and abs(p.distance - self.distance) <= DIST_TOL * k)
        return self._met

    def observed(self, obs: Observation) -> dict:
        p = self._percept(obs)
        return {} if p is None else {"angle": round(p.angle, 1), "distance": round(p.distance, 3)}

    def start(self, obs: Observation) -> None:
        self._heading = None
        self._wanted, self._stuck_since, self._backoff_until = False, None, None

    def goal_pose(self, obs: Observation, p: TargetPercept) -> tuple[tuple[float, float], float]:
        """Where to stand (and face) so the target is at (angle, distance): the heading is the
        direction of travel from here, found by a few fixed-point steps."""
        x, y, _ = obs.sensors.pose
        tx, ty = p.xy
        beta = bearing_of(self.angle)
        # first guess: the heading from which the target already appears at the wanted angle
        heading = (self._heading if self._heading is not None
                   else math.atan2(ty - y, tx - x) - beta)
        for _ in range(4):
            gx = tx - self.distance * math.cos(heading + beta)
            gy = ty - self.distance * math.sin(heading + beta)
            if math.hypot(gx - x, gy - y) < 0.4:
                break
            heading = math.atan2(gy - y, gx - x)
        if self._heading is None:
            self._heading = heading
        gx = tx - self.distance * math.cos(heading + beta)
        gy = ty - self.distance * math.sin(heading + beta)
        return (gx, gy), heading

    def _unstick(self, obs: Observation, command: Command) -> bool:
        """Back off for a moment when the base has been told to go but has not moved (a post
        or the reactive obstacle avoidance in the way); True while backing off."""
        t = obs.t
        if self._backoff_until is not None and t < self._backoff_until:
            command.drive(-0.2, 0.0, self.behavior)
            return True
        self._backoff_until = None
        if self._wanted and obs.sensors.speed < 0.02:
            if self._stuck_since is None:
                self._stuck_since = t
            elif t - self._stuck_since > 2.0:
                self._stuck_since, self._backoff_until = None, t + 1.2
                self.router.goal = None  # replan afterwards
                command.drive(-0.2, 0.0, self.behavior)
                return True
        else:
            self._stuck_since = None
        return False

    def act(self, obs: Observation, command: Command) -> None:
        if self._unstick(obs, command):
            return
        self._act(obs, command)
        self._wanted = command.v > 0.05

    def _act(self, obs: Observation, command: Command) -> None:
        p = self._percept(obs)
        if p is None or not p.tracked:
            # look for it: towards where it was last seen (driving closer if it is out of
            # the camera's range), else turn on the spot
            last = obs.last_seen.get(self.target)
            if last is None:  # never seen: turn towards the side it is wanted on
                side = -1.0 if bearing_of(self.angle) < -0.2 else 1.0
                command.drive(0.0, 0.7 * side, self.behavior)
                return
            x, y, yaw = obs.sensors.pose
            if math.hypot(last[0] - x, last[1] - y) > CAMERA_RANGE - 0.5:
                point, _ = self.router.next(obs, last, {self.target})  # go closer, round posts
                drive_to(obs, point, None, command, self.behavior, speed=0.3)
                return
            err = _wrap(math.atan2(last[1] - y, last[0] - x) - yaw)
            command.drive(0.0, max(-0.8, min(0.8, 2.0 * err)) if abs(err) > 0.05 else 0.7,
                          self.behavior)
            return
        goal, heading = self.goal_pose(obs, p)
        point, final = self.router.next(obs, goal, {self.target})
        if final:
            drive_to(obs, goal, heading, command, self.behavior)
        else:
            drive_to(obs, point, None, command, self.behavior)
            if command.v == 0.0 and command.w == 0.0:  # at a waypoint: keep going
                self.router.path.pop(0) if len(self.router.path) > 1 else None


class PickUp(GoalBehavior):
    """PickUp(object): reach for it with the arm and close the gripper on it."""

    type = "PickUp"
    resource = "arm"

    def effects(self, obs: Observation) -> bool:
        return obs.sensors.holding == self.target

    def act(self, obs: Observation, command: Command) -> None:
        pos = obs.sensors.objects.get(self.target)
        if pos is None:
            return
        x, y, yaw = obs.sensors.pose
        if math.hypot(pos[0] - x, pos[1] - y) > ARM_REACH:
            # out of reach: creep closer if no other behavior drives the base
            if command.base_owner is None:
                drive_to(obs, pos[:2], None, command, self.behavior, speed=0.2)
            return
        ee = obs.sensors.end_effector
        above = ee is not None and math.hypot(ee[0] - pos[0], ee[1] - pos[1]) < 0.06
        # come from above, then down onto it (a straight reach sweeps it off its stand)
        command.arm_target = (pos[0], pos[1], pos[2] + (0.07 if above else 0.3))
        if ee is not None and math.dist(ee, pos) < robot_mod.GRASP_REACH * 0.9:
            command.grasp = self.target


class Drop(GoalBehavior):
    """Drop(object): put it down in front of the robot and open the gripper."""

    type = "Drop"
    resource = "arm"

    def effects(self, obs: Observation) -> bool:
        t = obs.released.get(self.target)
        return (obs.sensors.holding != self.target and t is not None
                and obs.t - t <= DROP_MEMORY)

    def act(self, obs: Observation, command: Command) -> None:
        if obs.sensors.holding != self.target:
            return
        x, y, yaw = obs.sensors.pose
        spot = (x + 0.75 * math.cos(yaw), y + 0.75 * math.sin(yaw), 0.35)
        command.arm_target = spot
        ee = obs.sensors.end_effector
        if ee is not None and math.dist(ee, spot) < 0.12:
            command.release = True


class Push(GoalBehavior):
    """Push(object): drive into it; its effect is the object moving in front of the robot."""

    type = "Push"
    resource = "base"

    def __init__(self, behavior: str, params: dict | None = None) -> None:
        super().__init__(behavior, params)
        self._last: tuple[float, float, float] | None = None
        self._moving = False

    def effects(self, obs: Observation) -> bool:
        pos = obs.sensors.objects.get(self.target)
        if pos is None:
            return False
        moved = self._last is not None and math.dist(pos[:2], self._last[:2]) > 0.005
        self._last = pos
        x, y, yaw = obs.sensors.pose
        ahead = abs(_wrap(math.atan2(pos[1] - y, pos[0] - x) - yaw)) < 0.6
        return moved and ahead and math.hypot(pos[0] - x, pos[1] - y) < 1.2

    def act(self, obs: Observation, command: Command) -> None:
        pos = obs.sensors.objects.get(self.target)
        if pos is not None:
            drive_to(obs, pos[:2], None, command, self.behavior, speed=0.25)


class OpenDoor(GoalBehavior):
    """OpenDoor(door): push the door panel until it is away from where it was closed."""

    type = "OpenDoor"
    resource = "base"

    def effects(self, obs: Observation) -> bool:
        pos, start = obs.sensors.objects.get(self.target), obs.initial.get(self.target)
        return pos is not None and start is not None and math.dist(pos[:2], start[:2]) > 0.3

    def act(self, obs: Observation, command: Command) -> None:
        pos = obs.sensors.objects.get(self.target)
        if pos is not None:
            drive_to(obs, pos[:2], None, command, self.behavior, speed=0.25)


TYPES: dict[str, type[GoalBehavior]] = {c.type: c for c in (Track, PickUp, Drop, Push, OpenDoor)}


def make(behavior: str, params: dict | None = None) -> GoalBehavior:
    """The goal behavior for a behavior id (``Track(green)``) with goal parameters."""
    btype, _ = parse_behavior_id(behavior, "behavior")
    return TYPES[btype](behavior, params)


class Perceiver:
    """Turns a tick's :class:`Sensors` into an :class:`Observation` for one robot: target
    tracking with memory, when objects were let go, where objects started."""

    def __init__(self, targets: Iterable[str], seed: int = 0, angle_noise: float = 0.0,
                 distance_noise: float = 0.0) -> None:
        # sorted: the tracker draws its noise target by target, so the order must not depend
        # on string hashing (a set's order changes with PYTHONHASHSEED, and so did the runs)
        self.targets = tuple(sorted(set(targets)))
        self.tracker = TargetTracker(seed, angle_noise, distance_noise)
        self.released: dict[str, float] = {}
        self.initial: dict[str, tuple[float, float, float]] = {}
        self.last_seen: dict[str, tuple[float, float]] = {}
        self._held: str | None = None

    def observe(self, sensors: Sensors, pose: tuple[float, float, float] | None = None,
                extra_occluders: list[tuple[tuple[float, float], float]] = ()) -> Observation:
        for name, pos in sensors.objects.items():
            self.initial.setdefault(name, pos)
        if self._held is not None and sensors.holding != self._held:
            self.released[self._held] = sensors.t
        self._held = sensors.holding
        targets = {n: sensors.objects[n][:2] for n in self.targets if n in sensors.objects}
        occluders = [(xy, TARGET_RADIUS) for xy in targets.values()] + list(extra_occluders)
        percepts = self.tracker.update(pose or sensors.pose, targets, occluders)
        for name, pc in percepts.items():
            if pc.tracked:
                self.last_seen[name] = pc.xy
        return Observation(sensors, percepts, released=self.released, initial=self.initial,
                           last_seen=self.last_seen)
