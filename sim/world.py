"""A scenario loaded into pybullet: walls, the robot, people, targets; sensing and acting.

One :class:`World` owns one pybullet DIRECT client (so worlds never share state), steps the
physics at 240 Hz in simulated time, and offers the two halves of a control tick:
:meth:`World.sense` builds the :class:`~sim.activity.Sensors` from the simulation state, and
:meth:`World.act` applies a :class:`~sim.activity.Command`.

Perception (seed 000 sections VI-VII; readings chosen where the paper is silent):

* a person *is in the world* between their ``from`` and ``until`` sim seconds, standing at
  their ``at`` (or walking along their ``walk``, see :mod:`sim.scenario`);
* the robot *sees* a person when nothing blocks the straight line from its sensor (1 m above
  the floor) to the person and they are within ``SEE_RANGE`` (8 m; CMAssist's omnidirectional
  camera has no blind angle, so there is no field of view). Line of sight is a pybullet
  ``rayTest`` against the walls; people themselves are visual-only bodies and block nothing;
* a person *is here / there / around* when the robot sees them within ``HERE_RADIUS`` (2.5 m);
* a person asked something (Ask) talks for their ``talk`` seconds, then tells the robot they
  are finished (it appears in ``Sensors.heard``); speech takes ``SPEECH_BASE + words /
  WORDS_PER_SECOND`` seconds, during which ``Sensors.speaking`` is true.

Other engineers add bodies (task-map objects, arena boxes) with :meth:`World.add_object`; the
gripper grasps them by name (``Command.grasp``).

Doors (a SCENARIO's ``doors``): each is a panel on a vertical hinge (a pybullet revolute joint
with a little friction, so a robot pushing it swings it open: seed 002's OpenDoor). Closed,
the panel lies from the hinge to its ``to`` end, in the way of bodies and of sight, and on the
robot's map (``Sensors.obstacles``) so Goto plans around it; open, it is turned 90 degrees
counter-clockwise about the hinge. The door-state API for other layers is
:meth:`World.door_open` (``True`` once the panel has turned more than ``DOOR_OPEN_ANGLE``)
and :meth:`World.doors_open` (every door's state), also in every tick's
``Sensors.extra["doors"]`` ({name: open?}, for perception); ``Sensors.objects[name]`` is the
panel's centre, which is what OpenDoor's effect watches.
"""

from __future__ import annotations

import math
import time

import pybullet as p
import pybullet_data

from sim import robot as robot_mod
from sim.activity import Command, PersonPercept, Sensors
from sim.robot import Robot
from sim.scenario import Scenario

PHYSICS_HZ = 240
TICK = 0.1  # control period (s): 24 physics steps
SEE_RANGE = 8.0
HERE_RADIUS = 2.5
SENSOR_HEIGHT = 1.0
WALL_HEIGHT = 1.4
WALL_THICKNESS = 0.1
WORDS_PER_SECOND = 2.5
SPEECH_BASE = 0.5
RANGE_ANGLES = (-0.5, -0.25, 0.0, 0.25, 0.5)
RANGE_LENGTH = 1.5
DOOR_OPEN_ANGLE = 0.5  # rad the panel turns before the door counts as open
DOOR_THICKNESS = 0.05
DOOR_MASS = 8.0
DOOR_FRICTION = 3.0  # N m the hinge resists with
PERSON_COLORS = [(0.9, 0.3, 0.2, 1), (0.2, 0.4, 0.9, 1), (0.2, 0.7, 0.3, 1), (0.8, 0.6, 0.1, 1)]
COLORS = {"red": (0.9, 0.1, 0.1, 1), "green": (0.1, 0.7, 0.2, 1), "blue": (0.1, 0.3, 0.9, 1),
          "yellow": (0.95, 0.85, 0.1, 1), "orange": (1.0, 0.55, 0.1, 1),
          "light-green": (0.5, 0.95, 0.5, 1), "dark-green": (0.0, 0.4, 0.1, 1),
          "light-orange": (1.0, 0.75, 0.45, 1), "pink": (1.0, 0.5, 0.7, 1),
          "white": (0.95, 0.95, 0.95, 1), "black": (0.1, 0.1, 0.1, 1)}


def speech_duration(text: str) -> float:
    return SPEECH_BASE + len(text.split()) / WORDS_PER_SECOND


class _PersonState:
    def __init__(self, spec, xy, body):
        self.spec, self.xy, self.body = spec, xy, body
        self.shown = False
        self.reply_at: float | None = None


class World:
    """The scenario ``scenario`` in its own pybullet DIRECT client, at sim time 0."""

    def __init__(self, scenario: Scenario, seed: int = 0) -> None:
        self.scenario = scenario
        self.seed = seed
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(1.0 / PHYSICS_HZ, physicsClientId=c)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=c)
        self.plane = p.loadURDF("plane.urdf", physicsClientId=c)
        self.steps = 0
        #: wall and CPU seconds spent in ``stepSimulation`` (what a benchmark compares the
        #: run with; the CPU time hardly depends on how busy the machine is)
        self.physics_seconds = self.physics_cpu = 0.0
        self.locations = dict(scenario.locations)
        self.obstacles = list(scenario.obstacles)
        self.walls = [self._wall(a, b) for a, b in self.obstacles]
        x, y = scenario.position(scenario.robot_at)
        self.robot = Robot(c, (x, y), scenario.robot_yaw)
        self.people = [_PersonState(spec, scenario.position(spec.at),
                                    self._person_body(i)) for i, spec in
                       enumerate(scenario.people)]
        self.objects: dict[str, int] = {}
        for t in scenario.targets:
            self.add_object(t.name, t.at + (0.3,), shape="cylinder", size=(0.15, 0.6),
                            color=COLORS.get(t.color, (0.6, 0.6, 0.6, 1)), mass=0.0)
        for pr in scenario.props:  # loose bodies: the arena's box and stand, a box to push
            self.add_object(pr.name, pr.at, shape=pr.shape, size=pr.size, color=pr.color,
                            mass=pr.mass)
        #: the last arm target's inverse kinematics (a sim.robot.Reach), None before any
        self.reach = None
        self.speaking_until = -1.0
        self.heard: list[tuple[str, str]] = []
        self.said: list[tuple[float, str, str | None]] = []
        self.path: list[tuple[float, float, float]] = []
        self._update_people()
        if scenario.zones:  # zones of interest (seed 001): furniture, objects, zone perception
            from sim.manipulation import furnish
            furnish(self)
        #: door name -> pybullet body (a fixed post with the panel as its one link)
        self.doors: dict[str, int] = {d.name: self._door(d) for d in scenario.doors.values()}

    # ------------------------------------------------------------------ building
    def _wall(self, a, b) -> int:
        c = self.client
        length = math.dist(a, b)
        half = [max(length / 2, 0.01), WALL_THICKNESS / 2, WALL_HEIGHT / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.55, 0.5, 0.45, 1),
                                  physicsClientId=c)
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, WALL_HEIGHT / 2)
        yaw = math.atan2(b[1] - a[1], b[0] - a[0])
        return p.createMultiBody(0, col, vis, mid, p.getQuaternionFromEuler((0, 0, yaw)),
                                 physicsClientId=c)

    def _door(self, door) -> int:
        c = self.client
        length = math.dist(door.hinge, door.end)
        yaw = math.atan2(door.end[1] - door.hinge[1], door.end[0] - door.hinge[0])
        half = [length / 2 - 0.03, DOOR_THICKNESS / 2, WALL_HEIGHT / 2]
        mid = [length / 2, 0, 0]  # the panel hangs from the hinge (the link frame's origin)
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=mid,
                                     physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=mid,
                                  rgbaColor=(0.6, 0.35, 0.15, 1), physicsClientId=c)
        post = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.03, height=WALL_HEIGHT,
                                      physicsClientId=c)
        body = p.createMultiBody(
            0, post, -1, (door.hinge[0], door.hinge[1], WALL_HEIGHT / 2),
            p.getQuaternionFromEuler((0, 0, yaw)), linkMasses=[DOOR_MASS],
            linkCollisionShapeIndices=[col], linkVisualShapeIndices=[vis],
            linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[mid], linkInertialFrameOrientations=[[0, 0, 0, 1]],
            linkParentIndices=[0], linkJointTypes=[p.JOINT_REVOLUTE],
            linkJointAxis=[[0, 0, 1]], physicsClientId=c)
        p.resetJointState(body, 0, math.pi / 2 if door.open else 0.0, physicsClientId=c)
        p.setJointMotorControl2(body, 0, p.VELOCITY_CONTROL, targetVelocity=0,
                                force=DOOR_FRICTION, physicsClientId=c)
        p.changeDynamics(body, 0, jointLowerLimit=-math.pi / 2 - 0.1,
                         jointUpperLimit=math.pi / 2 + 0.1, angularDamping=0.5,
                         physicsClientId=c)
        self.walls.append(body)  # a door blocks sight like a wall (when closed, it is there)
        return body

    def door_angle(self, name: str) -> float:
        """How far door ``name``'s panel has turned from closed (rad, absolute)."""
        if name not in self.doors:
            raise KeyError(f"no door {name!r} (doors: {', '.join(sorted(self.doors)) or 'none'})")
        return abs(p.getJointState(self.doors[name], 0, physicsClientId=self.client)[0])

    def door_open(self, name: str) -> bool:
        """Whether door ``name`` is open (its panel turned more than ``DOOR_OPEN_ANGLE``)."""
        return self.door_angle(name) > DOOR_OPEN_ANGLE

    def doors_open(self) -> dict[str, bool]:
        """Every door's state, by name."""
        return {name: self.door_open(name) for name in self.doors}

    def door_panel(self, name: str, q: float | None = None
                   ) -> tuple[tuple[float, float], tuple[float, float]]:
        """The panel's segment on the floor now (hinge, free end); ``q``: its hinge angle,
        when already read this tick."""
        d = self.scenario.doors[name]
        length = math.dist(d.hinge, d.end)
        yaw = math.atan2(d.end[1] - d.hinge[1], d.end[0] - d.hinge[0])
        if q is None:
            q = p.getJointState(self.doors[name], 0, physicsClientId=self.client)[0]
        return d.hinge, (d.hinge[0] + length * math.cos(yaw + q),
                         d.hinge[1] + length * math.sin(yaw + q))

    def _person_body(self, i: int) -> int:
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=0.25, length=1.7,
                                  rgbaColor=PERSON_COLORS[i % len(PERSON_COLORS)],
                                  physicsClientId=self.client)
        return p.createMultiBody(0, -1, vis, (0, 0, -10), physicsClientId=self.client)

    def add_object(self, name: str, pos, shape: str = "box", size=(0.05, 0.05, 0.05),
                   color=(0.7, 0.7, 0.7, 1), mass: float = 0.1, urdf: str | None = None) -> int:
        """Add a named body (a URDF from pybullet_data, or a box/cylinder/sphere) and return
        its id; ``size`` is half extents (box), (radius, length) (cylinder) or (radius,)."""
        c = self.client
        if urdf is not None:
            body = p.loadURDF(urdf, pos, physicsClientId=c)
        else:
            if shape == "box":
                kw = {"halfExtents": list(size)}
            elif shape == "cylinder":
                kw = {"radius": size[0], "height": size[1]}
            else:
                kw = {"radius": size[0]}
            geom = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER}.get(shape, p.GEOM_SPHERE)
            col = p.createCollisionShape(geom, physicsClientId=c, **kw)
            if shape == "cylinder":
                kw = {"radius": size[0], "length": size[1]}
            vis = p.createVisualShape(geom, rgbaColor=color, physicsClientId=c, **kw)
            body = p.createMultiBody(mass, col, vis, pos, physicsClientId=c)
        self.objects[name] = body
        return body

    # ------------------------------------------------------------------ time
    @property
    def t(self) -> float:
        return self.steps / PHYSICS_HZ

    def step(self, seconds: float = TICK) -> None:
        """Advance the physics by ``seconds`` of simulated time."""
        n, c = max(1, round(seconds * PHYSICS_HZ)), self.client
        t0, cpu0 = time.perf_counter(), time.thread_time()
        for _ in range(n):
            p.stepSimulation(physicsClientId=c)
        self.physics_seconds += time.perf_counter() - t0
        self.physics_cpu += time.thread_time() - cpu0
        self.steps += n
        self._update_people()
        x, y, _ = self.robot.pose()
        self.path.append((self.t, x, y))

    def _update_people(self) -> None:
        t = self.t
        for ps in self.people:
            show = ps.spec.present(t)
            if ps.spec.walk:
                xy = self.scenario.person_at(ps.spec, t)
                if show and ps.shown and xy != ps.xy:
                    p.resetBasePositionAndOrientation(ps.body, (xy[0], xy[1], 0.85),
                                                      (0, 0, 0, 1), physicsClientId=self.client)
                ps.xy = xy
            if show != ps.shown:
                pos = (ps.xy[0], ps.xy[1], 0.85) if show else (0, 0, -10)
                p.resetBasePositionAndOrientation(ps.body, pos, (0, 0, 0, 1),
                                                  physicsClientId=self.client)
                ps.shown = show
                if not show:
                    ps.reply_at = None
            if ps.reply_at is not None and t >= ps.reply_at:
                self.heard.append((ps.spec.name, "I am finished"))
                ps.reply_at = None

    # ------------------------------------------------------------------ sensing
    def line_of_sight(self, frm: tuple[float, float], to: tuple[float, float]) -> bool:
        """Whether no wall blocks the view from ``frm`` to ``to`` at sensor height."""
        d = math.dist(frm, to)
        if d < 1e-6:
            return True
        ux, uy = (to[0] - frm[0]) / d, (to[1] - frm[1]) / d
        off = min(robot_mod.RADIUS, d)  # start outside the robot's own body
        start = (frm[0] + ux * off, frm[1] + uy * off, SENSOR_HEIGHT)
        hit = p.rayTest(start, (to[0], to[1], SENSOR_HEIGHT), physicsClientId=self.client)[0]
        return hit[0] < 0 or hit[0] not in self.walls

    def sense(self) -> Sensors:
        x, y, yaw = self.robot.pose()
        people = {}
        for ps in self.people:
            if not ps.shown:
                continue
            d = math.dist((x, y), ps.xy)
            if d <= SEE_RANGE and self.line_of_sight((x, y), ps.xy):
                people[ps.spec.name] = PersonPercept(ps.spec.name, ps.xy, d, d <= HERE_RADIUS,
                                                     ps.reply_at is not None)
        starts, ends = [], []
        for a in RANGE_ANGLES:
            h = yaw + a
            sx, sy = x + math.cos(h) * robot_mod.RADIUS, y + math.sin(h) * robot_mod.RADIUS
            starts.append((sx, sy, 0.3))
            ends.append((sx + math.cos(h) * RANGE_LENGTH, sy + math.sin(h) * RANGE_LENGTH, 0.3))
        ranges = []
        for a, hit in zip(RANGE_ANGLES, p.rayTestBatch(starts, ends,
                                                       physicsClientId=self.client)):
            ranges.append((a, RANGE_LENGTH if hit[0] < 0 else hit[2] * RANGE_LENGTH))
        objects = {}
        for name, body in self.objects.items():
            pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
            objects[name] = tuple(pos)
        obstacles = list(self.obstacles)
        doors = {}
        for name, body in self.doors.items():  # one joint read a door a tick
            q = p.getJointState(body, 0, physicsClientId=self.client)[0]
            a, b = self.door_panel(name, q)
            objects[name] = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, WALL_HEIGHT / 2)
            doors[name] = abs(q) > DOOR_OPEN_ANGLE  # as door_open() says
            if not doors[name]:  # a closed door is on the map
                obstacles.append((a, b))
        heard, self.heard = self.heard, []
        sensors = Sensors(t=self.t, dt=TICK, pose=(x, y, yaw), speed=self.robot.speed(),
                          people=people, heard=heard, speaking=self.t < self.speaking_until,
                          ranges=ranges, max_range=RANGE_LENGTH,
                          locations=dict(self.locations), obstacles=obstacles, objects=objects,
                          holding=self.robot.held_name,
                          end_effector=self.robot.end_effector())
        if self.doors:  # door name -> open?, for conditions such as "the door is open"
            sensors.extra["doors"] = doors
        if self.reach is not None:  # how close the last arm target's IK solution came
            sensors.extra["reach"] = self.reach
        return sensors

    # ------------------------------------------------------------------ acting
    def act(self, command: Command) -> None:
        self.robot.drive(command.v, command.w)
        if command.arm_target is not None:  # the one inverse kinematics (sim.robot)
            self.reach = self.robot.arm_ik(command.arm_target)
            self.robot.set_arm(self.reach.joints)
        elif command.arm_joints is not None:
            self.robot.set_arm(command.arm_joints)
        if command.release:
            self.robot.release()
        if command.grasp is not None and command.grasp in self.objects:
            self.robot.grasp(self.objects[command.grasp], command.grasp)
        x, y, _ = self.robot.pose()
        for u in command.speech:
            start = max(self.t, self.speaking_until)
            self.speaking_until = start + speech_duration(u.text)
            self.said.append((self.t, u.text, u.to))
            if u.to is not None:
                for ps in self.people:
                    if (ps.shown and ps.spec.name.casefold() == u.to.casefold()
                            and math.dist((x, y), ps.xy) <= HERE_RADIUS):
                        ps.reply_at = self.speaking_until + ps.spec.talk

    def close(self) -> None:
        if self.client is not None:
            try:
                p.disconnect(physicsClientId=self.client)
            except p.error:
                pass
            self.client = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
