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
  closed" (a SCENARIO's door, :mod:`sim.world`). Both drive into what they act on, so they
  tell the reactive obstacle avoidance to let them (``command.extra["contact"]``). The
  built-in ``storeroom`` world and its task "clear the way" use both.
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
#: m from the base centre (horizontal) within which the arm puts its hand over an object at a
#: stand's height: measured with ``Robot.arm_ik``, the hand gets there up to 0.9 m and misses by
#: 7-8 cm at 1.0 m (the figure used before). Nothing on the floor is in reach: the hand stops
#: about 0.28 m above it wherever the base can stand
ARM_REACH = 0.9
HAND_SPEED = 0.4  # m/s: PickUp moves its hand's target in a straight line at this speed
STALL = 1.5  # s the hand may get no closer to the object before the base moves closer
NEAREST_REACH = 0.6  # m: PickUp moves no closer than this to the object it reaches for
CRUISE = 0.45  # m/s
#: the nearest our robot's body lets a tracked target be, ahead and beside it (m): a Husky is
#: about 1 m long and 0.67 m wide, seed 002's Pioneer 0.44 m long, so fig. 5's 40-50 cm goals
#: are raised to these (what a Husky learns from its own observations is never below them)
NEAREST_AHEAD, NEAREST_BESIDE = 1.0, 0.6
SEARCH_TURN = 0.7  # rad/s turning on the spot while looking for a target
LOOK_AROUND = 2 * math.pi / SEARCH_TURN + 1.0  # s: one full turn, and a little more
EXPLORE_SPACING = 2.4  # m between exploration points (the camera sees 3 m)
EXPLORE_LEG = 20.0  # s the drive to one exploration point may take before it is skipped
EXPLORE_MARGIN = 1.0  # m kept from the map's outer bounds
MAX_EXPLORE_POINTS = 40
APPROACH = 1.0  # m behind a gate's joint pose from where the robot drives in
#: s a gate's Tracks first try their own goals, one after the other, as a robot passing the
#: posts one by one does (how the demonstrations went, and what a robot teacher shows its
#: learner); only after that long unachieved do they steer to the joint pose
JOINT_AFTER = 60.0
ARM_HOME = list(robot_mod.ARM_HOME)
BACKOFF_SPEED, BACKOFF_TIME = 0.3, 2.0  # m/s, s: how a stuck behavior backs off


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
                                        CLEARANCE, relax_near_only=True)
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

    _wanted = False
    _stuck_since: float | None = None
    _backoff_until: float | None = None
    router: Router | None = None

    _turning = False
    _turn_ref: tuple[float, float] | None = None

    def _unstick(self, obs: Observation, command: Command) -> bool:
        """Back off for a moment when the base has been told to go but has not moved (a post
        or the reactive obstacle avoidance in the way), or told to turn but has not turned
        (wedged against a wall); True while backing off."""
        t = obs.t
        if self._backoff_until is not None and t < self._backoff_until:
            command.drive(-BACKOFF_SPEED, 0.0, self.behavior)
            return True
        self._backoff_until = None
        stuck = False
        if self._wanted and obs.sensors.speed < 0.02:
            if self._stuck_since is None:
                self._stuck_since = t
            elif t - self._stuck_since > 2.0:
                stuck = True
        else:
            self._stuck_since = None
        yaw = obs.sensors.pose[2]
        if self._turning:
            if self._turn_ref is None or abs(_wrap(yaw - self._turn_ref[1])) > 0.15:
                self._turn_ref = (t, yaw)
            elif t - self._turn_ref[0] > 2.5:
                stuck = True
        else:
            self._turn_ref = None
        if stuck:
            self._stuck_since, self._turn_ref = None, None
            self._backoff_until = t + BACKOFF_TIME
            if self.router is not None:
                self.router.goal = None  # replan afterwards
            command.drive(-BACKOFF_SPEED, 0.0, self.behavior)
            return True
        return False

    def _wants(self, command: Command) -> None:
        """Note what the base was told this tick (for :meth:`_unstick`)."""
        self._wanted = command.v > 0.05
        self._turning = abs(command.v) <= 0.05 and abs(command.w) > 0.3

    def act(self, obs: Observation, command: Command) -> None:
        raise NotImplementedError


class Track(GoalBehavior):
    """Track(target) with ``angle`` (paper degrees) and ``distance`` (m) to keep."""

    type = "Track"
    resource = "base"

    def __init__(self, behavior: str, params: dict | None = None) -> None:
        super().__init__(behavior, params)
        self.angle = float(self.params.get("angle", 90.0))
        beside = abs(math.sin(bearing_of(self.angle)))
        nearest = NEAREST_AHEAD + (NEAREST_BESIDE - NEAREST_AHEAD) * beside
        self.distance = max(float(self.params.get("distance", 1.2)), nearest)
        self.search = Search()
        #: Tracks learned as the same step (a gate's posts), set by the network executor
        self.companions: list[Track] = []
        self._entering = False
        self._first_start: float | None = None  # when this node first acted (kept over starts)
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
        self.search = Search()
        self._entering = False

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

    def act(self, obs: Observation, command: Command) -> None:
        if self._unstick(obs, command):
            return
        self._act(obs, command)
        self._wants(command)

    def joint_pose(self, obs: Observation) -> tuple[tuple[float, float], float] | None:
        """The one pose that puts this target and every companion's at their goal angles and
        distances (a gate's two posts, learned as one step), used once the node has tried its
        own goal for ``JOINT_AFTER`` seconds: the rigid fit (2-D Kabsch) of
        the goals' points in the robot's frame onto where the targets were last seen. None
        without companions, or while one of them has not been seen yet."""
        if not self.companions:
            return None
        pairs = []
        for tr in [self, *self.companions]:
            seen = obs.last_seen.get(tr.target)
            if seen is None:
                return None
            b = bearing_of(tr.angle)
            pairs.append(((tr.distance * math.cos(b), tr.distance * math.sin(b)), seen))
        n = len(pairs)
        pcx = sum(p[0] for p, _ in pairs) / n
        pcy = sum(p[1] for p, _ in pairs) / n
        qcx = sum(q[0] for _, q in pairs) / n
        qcy = sum(q[1] for _, q in pairs) / n
        dot = sum((p[0] - pcx) * (q[0] - qcx) + (p[1] - pcy) * (q[1] - qcy) for p, q in pairs)
        cross = sum((p[0] - pcx) * (q[1] - qcy) - (p[1] - pcy) * (q[0] - qcx) for p, q in pairs)
        theta = math.atan2(cross, dot)
        c, s_ = math.cos(theta), math.sin(theta)
        return (qcx - (c * pcx - s_ * pcy), qcy - (s_ * pcx + c * pcy)), theta

    def _act(self, obs: Observation, command: Command) -> None:
        p = self._percept(obs)
        if self._first_start is None:
            self._first_start = obs.t
        joint = (self.joint_pose(obs) if obs.t - self._first_start > JOINT_AFTER or
                 self._entering else None)
        if joint is not None and (p is not None and (p.tracked or self._entering)):
            self.search.found()
            self._act_joint(obs, command, *joint)
            return
        if p is None or not p.tracked:
            self.search.act(self, obs, command)
            return
        self.search.found()
        goal, heading = self.goal_pose(obs, p)
        point, final = self.router.next(obs, goal, {self.target})
        if final:
            drive_to(obs, goal, heading, command, self.behavior)
        else:
            drive_to(obs, point, None, command, self.behavior)
            if command.v == 0.0 and command.w == 0.0:  # at a waypoint: keep going
                self.router.path.pop(0) if len(self.router.path) > 1 else None


    def _act_joint(self, obs: Observation, command: Command, goal, heading: float) -> None:
        """Drive to a gate's joint pose: first to a point ``APPROACH`` behind it (round the
        posts), then straight in along its heading, so the robot passes between the posts
        the way the pose faces and never turns on the spot between them."""
        x, y, yaw = obs.sensors.pose
        pre = (goal[0] - APPROACH * math.cos(heading), goal[1] - APPROACH * math.sin(heading))
        if not self._entering:
            point, final = self.router.next(obs, pre, set())
            if final and drive_to(obs, pre, heading, command, self.behavior):
                self._entering = True
            elif not final:
                drive_to(obs, point, None, command, self.behavior)
            return
        if math.dist(pre, (x, y)) > APPROACH + 1.0:  # pushed far off the line: start over
            self._entering = False
            return
        drive_to(obs, goal, heading, command, self.behavior, speed=0.3)


class Search:
    """How Track looks for a target it does not track (issue #14; seed 002 section 4.1 says
    only that the robot "has to wander around searching"). In order:

    1. where it was last seen, if anywhere: drive closer (round the posts) until it is within
       the camera's range, then face that place; if it is not found there within
       ``LOOK_AROUND`` seconds, that memory is given up;
    2. turn on the spot, one full turn, towards the side the goal wants it on;
    3. explore: drive to points ``EXPLORE_SPACING`` apart over the map's extent (the bounding
       box of its walls, ``EXPLORE_MARGIN`` in), the nearest not yet visited first, turning a
       full turn at each (a point not reached within ``EXPLORE_LEG`` seconds is looked
       around from where the robot got to); when all are visited, start over.

    It stops the moment the target is tracked again (:meth:`found`)."""

    def __init__(self) -> None:
        self.phase = "last"  # "last", "turn", "explore"
        self.since: float | None = None  # when the current look began
        self.given_up: tuple[float, float] | None = None
        self.points: list[tuple[float, float]] | None = None
        self.visited: set[int] = set()
        self.aim: int | None = None
        self.turning_since: float | None = None

    def found(self) -> None:
        self.phase, self.since, self.turning_since = "last", None, None

    def act(self, track: Track, obs: Observation, command: Command) -> None:
        x, y, yaw = obs.sensors.pose
        t, owner = obs.t, track.behavior
        last = obs.last_seen.get(track.target)
        if self.phase == "last":
            if last is None or last == self.given_up:
                self.phase, self.since = "turn", t
            else:
                if math.hypot(last[0] - x, last[1] - y) > CAMERA_RANGE - 0.5:
                    point, _ = track.router.next(obs, last, {track.target})
                    drive_to(obs, point, None, command, owner, speed=0.3)
                    self.since = None
                    return
                if self.since is None:
                    self.since = t
                if t - self.since > LOOK_AROUND:
                    self.given_up, self.phase, self.since = last, "turn", t
                else:
                    err = _wrap(math.atan2(last[1] - y, last[0] - x) - yaw)
                    command.drive(0.0, max(-0.8, min(0.8, 2.0 * err)) if abs(err) > 0.05
                                  else SEARCH_TURN, owner)
                    return
        if self.phase == "turn":
            if t - self.since <= LOOK_AROUND:
                side = -1.0 if bearing_of(track.angle) < -0.2 else 1.0
                command.drive(0.0, SEARCH_TURN * side, owner)
                return
            self.phase, self.aim = "explore", None
        self._explore(track, obs, command)

    def _explore(self, track: Track, obs: Observation, command: Command) -> None:
        x, y, _ = obs.sensors.pose
        if self.points is None:
            posts = [p[:2] for n, p in obs.sensors.objects.items()
                     if p[2] > 0.2 and n != obs.sensors.holding]
            self.points = explore_points(obs.sensors.obstacles, (x, y), posts=posts)
        if not self.points:
            command.drive(0.0, SEARCH_TURN, track.behavior)
            return
        if self.aim is None:
            left = [i for i in range(len(self.points)) if i not in self.visited]
            if not left:
                self.visited.clear()
                left = list(range(len(self.points)))
            self.aim = min(left, key=lambda i: math.dist(self.points[i], (x, y)))
            self.turning_since, self.leg_since = None, obs.t
        goal = self.points[self.aim]
        if self.turning_since is None:
            if obs.t - self.leg_since > EXPLORE_LEG:  # cannot get there: look from here
                self.turning_since = obs.t
            elif math.dist(goal, (x, y)) > 0.4:
                point, _ = track.router.next(obs, goal, set())
                drive_to(obs, point, None, command, track.behavior, speed=CRUISE)
                if track.router.path and math.dist(track.router.path[0], (x, y)) < 0.35:
                    self.turning_since = obs.t  # as near as the plan gets
                return
            self.turning_since = obs.t
        if obs.t - self.turning_since <= LOOK_AROUND:
            command.drive(0.0, SEARCH_TURN, track.behavior)
            return
        self.visited.add(self.aim)
        self.aim = None


def explore_points(walls, start: tuple[float, float], spacing: float = EXPLORE_SPACING,
                   margin: float = EXPLORE_MARGIN, posts=()) -> list[tuple[float, float]]:
    """Points ``spacing`` apart over the bounding box of ``walls`` (``margin`` in), at least
    ``CLEARANCE`` from every wall and a robot's length (``CLEARANCE + 0.35``) from every post
    (a target or a prop); none when there are no walls (an open world: Track then only turns).
    At most ``MAX_EXPLORE_POINTS``, the spacing grown to fit.

    A point too near a post is moved straight away from it to that distance, not dropped: in
    the arena two of the four points fall 1.06 m from the gate's posts, and dropping them left
    the half of the arena beyond the gate unexplored (a robot that met the gate's goals short
    of the gate then never found the destination). A point that cannot be cleared so is
    dropped."""
    ends = [pt for seg in walls for pt in seg]
    if len(ends) < 2:
        return []
    x0, x1 = min(p[0] for p in ends) + margin, max(p[0] for p in ends) - margin
    y0, y1 = min(p[1] for p in ends) + margin, max(p[1] for p in ends) - margin
    if x1 < x0 or y1 < y0:
        return []
    while True:
        nx, ny = int((x1 - x0) // spacing) + 1, int((y1 - y0) // spacing) + 1
        if nx * ny <= MAX_EXPLORE_POINTS:
            break
        spacing *= 1.25
    xs = [x0 + (x1 - x0) * (i + 0.5) / nx for i in range(nx)]
    ys = [y0 + (y1 - y0) * (j + 0.5) / ny for j in range(ny)]
    room = CLEARANCE + 0.35

    def clear(pt) -> bool:
        return (all(navigation.point_segment_distance(pt, seg) >= CLEARANCE for seg in walls)
                and all(math.dist(pt, post) >= room - 1e-9 for post in posts))

    out = []
    for pt in ((px, py) for px in xs for py in ys):
        for post in posts:
            d = math.dist(pt, post)
            if d < room:
                if d < 1e-6:
                    break
                pt = (post[0] + (pt[0] - post[0]) * room / d,
                      post[1] + (pt[1] - post[1]) * room / d)
        if clear(pt):
            out.append(pt)
    return out


class PickUp(GoalBehavior):
    """PickUp(object): reach for it with the arm and close the gripper on it.

    Out of reach (farther than ``ARM_REACH``, horizontally) it drives closer while no other
    behavior drives the base. In reach, the hand goes over the object and then down onto it,
    its target moved in a straight line at ``HAND_SPEED`` from where the hand is: a joint-space
    swing to the final pose passes the arm's links through the object's height and knocks it
    off its stand. If the hand gets no closer to the object for ``STALL`` seconds the object
    is out of the arm's workspace from here (reached for at the edge of the arm's range): the
    reach is shortened by 0.15 m, down to ``NEAREST_REACH``, and the base moves closer."""

    type = "PickUp"
    resource = "arm"

    def effects(self, obs: Observation) -> bool:
        return obs.sensors.holding == self.target

    def __init__(self, behavior: str, params: dict | None = None) -> None:
        super().__init__(behavior, params)
        self.router = Router()
        self._goal: tuple[float, float] | None = None
        self.start(None)

    def start(self, obs: Observation | None) -> None:
        self.reach = ARM_REACH
        self._goal = None
        self._hand: tuple[float, float, float] | None = None  # the hand's target now
        self._hand_t = 0.0
        self._descending = False  # over the object, going down onto it
        self._best: tuple[float, float] | None = None  # (since, the hand's least distance)

    def _approach(self, obs: Observation, pos, under: set[str]) -> tuple[float, float]:
        """Where to stand to reach the object: 0.1 m inside the reach from it, on the side
        nearest the robot that keeps clear of the posts and the walls (kept once chosen)."""
        if self._goal is not None:
            return self._goal
        x, y, _ = obs.sensors.pose
        near = self.reach - 0.1
        posts = [q[:2] for n, q in obs.sensors.objects.items()
                 if q[2] > 0.2 and n not in under and n != self.target]
        best, best_cost = None, math.inf
        for k in range(24):
            a = 2 * math.pi * k / 24
            c = (pos[0] + near * math.cos(a), pos[1] + near * math.sin(a))
            room = min([math.dist(c, q) for q in posts]
                       + [navigation.point_segment_distance(c, w)
                          for w in obs.sensors.obstacles] + [9.0])
            if room < CLEARANCE:
                continue
            cost = math.dist(c, (x, y))
            if cost < best_cost:
                best, best_cost = c, cost
        if best is None:
            best = (pos[0] + (x - pos[0]) * near / max(math.dist(pos[:2], (x, y)), 1e-6),
                    pos[1] + (y - pos[1]) * near / max(math.dist(pos[:2], (x, y)), 1e-6))
        self._goal = best
        return best

    def _hand_towards(self, obs: Observation, ee, want) -> tuple[float, float, float]:
        """The hand's next target on the straight line to ``want`` (up first if it is lower
        than ``want`` and not yet over it)."""
        if self._hand is None:
            self._hand, self._hand_t = tuple(ee), obs.t
        hx, hy, hz = self._hand
        step = HAND_SPEED * max(obs.t - self._hand_t, 0.0)
        self._hand_t = obs.t
        aim = want
        if hz < want[2] - 0.02 and math.hypot(want[0] - hx, want[1] - hy) > 0.06:
            aim = (hx, hy, want[2])
        gap = math.dist(aim, self._hand)
        if gap <= step:
            self._hand = tuple(aim)
        else:
            self._hand = tuple(h + (a - h) * step / gap for h, a in zip(self._hand, aim))
        return self._hand

    def _stalled(self, obs: Observation, ee, pos) -> bool:
        """Whether the hand has come no closer than 1 cm to the object for ``STALL`` s."""
        d = math.dist(ee, pos)
        if self._best is None or d < self._best[1] - 0.01:
            self._best = (obs.t, d)
            return False
        return obs.t - self._best[0] > STALL

    def act(self, obs: Observation, command: Command) -> None:
        pos = obs.sensors.objects.get(self.target)
        if pos is None:
            return
        x, y, yaw = obs.sensors.pose
        d = math.hypot(pos[0] - x, pos[1] - y)
        if d > self.reach:
            self._hand, self._best, self._descending = None, None, False
            # out of reach: creep closer if no other behavior drives the base, round the
            # posts in between (what the object stands on is not one of them)
            if command.base_owner is None:
                under = {n for n, q in obs.sensors.objects.items()
                         if math.dist(q[:2], pos[:2]) < 0.15}
                goal = self._approach(obs, pos, under)
                if self._unstick(obs, command):
                    return
                point, final = self.router.next(obs, goal, under | {self.target})
                if final:
                    drive_to(obs, pos[:2], None, command, self.behavior, speed=0.2)
                else:
                    drive_to(obs, point, None, command, self.behavior, speed=0.25)
                self._wants(command)
            return
        ee = obs.sensors.end_effector
        if ee is None:
            return
        off = math.hypot(ee[0] - pos[0], ee[1] - pos[1])
        self._descending = off < (0.12 if self._descending else 0.06)
        self._goal = None
        # come from above, then down onto it
        want = (pos[0], pos[1], pos[2] + (0.07 if self._descending else 0.3))
        command.arm_target = self._hand_towards(obs, ee, want)
        if math.dist(ee, pos) < robot_mod.GRASP_REACH * 0.9:
            command.grasp = self.target
        elif self._stalled(obs, ee, pos) and self.reach > NEAREST_REACH:
            self.reach = max(NEAREST_REACH, min(self.reach, d) - 0.15)
            self._hand, self._best, self._goal = None, None, None
            self._descending = False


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
            command.extra["contact"] = True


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
            command.extra["contact"] = True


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
