"""Zones of interest, the objects on them, their perception and the manipulation faults, in
pybullet (seed 001 sections II, III eq. 2 and V).

:func:`furnish` turns a scenario's ZONE STATE into bodies in a :class:`~sim.world.World`: each
zone of interest is a piece of furniture (a table top on four legs, so the robot's bumper fits
under its edge and its range finder sees between the legs) at the zone's pose ``[x, y, yaw]``,
and each object a rigid body with mass (a bowl, a glass, a plate, a cup ... simple cylinders)
resting on it at its zone-frame position. Positions are always in the zone's own frame
(eq. 2): moving a zone's pose moves its furniture and everything on it, and the learned task
map still applies (the paper's markers on the sink and table give the same independence).

The returned :class:`ZoneLayer` hangs on the world (``world.zone_layer``) and extends its two
halves of a tick, per instance:

* ``sense()`` adds each zone's outline to the robot's map (``sensors.obstacles``, so Goto
  plans around the furniture) and fills ``sensors.extra["zones"]`` -- the perceived ZONE STATE, read from the
  simulation state (not from pixels): an object belongs to the zone whose top it rests on
  (inside the top's outline, at most ``ON_TOP`` above it); the object in the gripper belongs
  to none -- and ``sensors.extra["zone_geometry"]`` (pose, half extents and height of every
  zone), ``sensors.extra["faults"]`` (the faults injected since the last tick);
* ``act()`` injects the faults the paper reports (section V-B), from a generator seeded with
  the world's seed, so a run is reproducible:

  - **crowded grasp**: "if the objects are placed too close" recognition misplaces them; here a
    grasp of an object whose nearest neighbour on the zone is closer than ``CROWDED`` fails
    with probability ``faults["crowded_grasp"]``, and the fingers push the object ``NUDGE``
    away from its neighbour (so a retry sees it apart);
  - **drop** (a manipulation fault, which the planner is expected to catch): as the arm
    lifts a freshly grasped object it slips out with probability ``faults["drop"]`` and
    falls back onto the zone it came from;
  - **slip**: "objects can be lost on the path" when the base moves roughly; here when the
    base starts moving with an object in the gripper it slips out with probability
    ``faults["slip"]`` and falls beside the robot, on no zone: the object is lost and a run
    that needs it fails naming it (the paper reports these faults, it does not repair them).

  Fault rates come from ``scenario.faults`` when the scenario carries that attribute, else
  :data:`DEFAULT_FAULTS` (all zero: faults are opt-in, so a plain run is the ideal one).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import pybullet as p

from kb.structures import ObjectState, ZoneState

#: the shapes of known object types: (radius, height, mass, rgba)
SHAPES: dict[str, tuple[float, float, float, tuple]] = {
    "bowl": (0.045, 0.05, 0.20, (0.9, 0.9, 0.85, 1)),
    "glass": (0.032, 0.09, 0.15, (0.6, 0.8, 0.95, 1)),
    "plate": (0.085, 0.02, 0.30, (0.95, 0.95, 0.95, 1)),
    "cup": (0.04, 0.08, 0.15, (0.8, 0.3, 0.2, 1)),
    "mug": (0.04, 0.09, 0.20, (0.2, 0.4, 0.8, 1)),
}
DEFAULT_SHAPE = (0.035, 0.06, 0.15, (0.7, 0.6, 0.3, 1))

#: furniture: half extents of the top (m, zone frame x and y) and its height
TOP_HALF = (0.25, 0.45)
TOP_HEIGHT = 0.55
TOP_THICKNESS = 0.04
LEG = 0.03
FURNITURE_COLOR = {"table": (0.55, 0.38, 0.22, 1), "sink": (0.65, 0.68, 0.72, 1)}

ON_TOP = 0.15  # m above the top an object still counts as on it
CROWDED = 0.10  # m between centres below which a grasp may fail
NUDGE = 0.05  # m the fingers push an object whose grasp failed

DEFAULT_FAULTS = {"crowded_grasp": 0.0, "drop": 0.0, "slip": 0.0}


def shape_of(type_: str) -> tuple[float, float, float, tuple]:
    return SHAPES.get(type_.casefold(), DEFAULT_SHAPE)


@dataclass(frozen=True)
class ZoneGeometry:
    """Where a zone of interest is: pose in the world, half extents of its top, its height."""

    name: str
    x: float
    y: float
    yaw: float
    half: tuple[float, float] = TOP_HALF
    height: float = TOP_HEIGHT

    def to_world(self, local) -> tuple[float, float, float]:
        """A zone-frame point (x, y, z above the top) in the world frame (eq. 2, inverted)."""
        lx, ly, lz = local
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (self.x + c * lx - s * ly, self.y + s * lx + c * ly, self.height + lz)

    def to_zone(self, world) -> tuple[float, float, float]:
        """A world point in the zone's frame: x, y in the top's plane, z above the top."""
        wx, wy, wz = world
        dx, dy = wx - self.x, wy - self.y
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (c * dx + s * dy, -s * dx + c * dy, wz - self.height)

    def contains(self, local) -> bool:
        lx, ly, lz = local
        return (abs(lx) <= self.half[0] + 0.01 and abs(ly) <= self.half[1] + 0.01
                and -0.05 <= lz <= ON_TOP)

    def outline(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The four edges of the top in the world: map obstacles for path planning."""
        hx, hy = self.half
        c = [self.to_world(v)[:2] for v in ((-hx, -hy, 0), (hx, -hy, 0), (hx, hy, 0),
                                            (-hx, hy, 0))]
        return [(c[i], c[(i + 1) % 4]) for i in range(4)]

    def to_dict(self) -> dict:
        return {"pose": [self.x, self.y, self.yaw], "half": list(self.half),
                "height": self.height}


def geometry_from(zone: str, state: ZoneState, index: int = 0) -> ZoneGeometry:
    """A zone's geometry from its ZONE STATE entry (a zone without a pose is set 3 m apart)."""
    if state.pose is not None:
        x, y, yaw = state.pose
    else:
        x, y, yaw = 2.5 + 3.0 * index, 0.0, 0.0
    return ZoneGeometry(zone, x, y, yaw)


class ZoneLayer:
    """The zones, their furniture and objects in one world, with perception and faults."""

    def __init__(self, world, zones: dict[str, ZoneState], faults: dict | None = None) -> None:
        self.world = world
        self.client = world.client
        self.geometry: dict[str, ZoneGeometry] = {}
        self.types: dict[str, str] = {}
        self.faults = dict(DEFAULT_FAULTS, **(faults or {}))
        self.rng = random.Random(getattr(world, "seed", 0))
        self.injected: list[dict] = []
        self._carry_from: str | None = None
        self._lift_checked = True
        self._moving = False
        self.furniture: list[int] = []
        for i, (zone, state) in enumerate(zones.items()):
            geo = geometry_from(zone, state, i)
            self.geometry[zone] = geo
            self.furniture.append(self._furniture(geo))
            for obj in state.objects:
                self.add(zone, obj)
        #: the furniture's edges on the robot's map (the zones do not move during a run)
        self.outlines = [seg for zone in self.geometry for seg in self.outline(zone)]
        self._sense, self._act = world.sense, world.act
        world.sense, world.act = self.sense, self.act
        world.zone_layer = self

    # ------------------------------------------------------------------ building
    def _furniture(self, geo: ZoneGeometry) -> int:
        c = self.client
        hx, hy = geo.half
        color = FURNITURE_COLOR.get(geo.name.casefold(), (0.5, 0.5, 0.5, 1))
        top = [hx, hy, TOP_THICKNESS / 2]
        leg = [LEG, LEG, (geo.height - TOP_THICKNESS) / 2]
        shapes = [top] + [leg] * 4
        offsets = [[0, 0, geo.height - TOP_THICKNESS / 2]] + [
            [sx * (hx - LEG), sy * (hy - LEG), (geo.height - TOP_THICKNESS) / 2]
            for sx in (-1, 1) for sy in (-1, 1)]
        col = p.createCollisionShapeArray([p.GEOM_BOX] * 5, halfExtents=shapes,
                                          collisionFramePositions=offsets, physicsClientId=c)
        vis = p.createVisualShapeArray([p.GEOM_BOX] * 5, halfExtents=shapes,
                                       visualFramePositions=offsets,
                                       rgbaColors=[color] * 5, physicsClientId=c)
        return p.createMultiBody(0, col, vis, [geo.x, geo.y, 0.0],
                                 p.getQuaternionFromEuler((0, 0, geo.yaw)), physicsClientId=c)

    def add(self, zone: str, obj: ObjectState) -> int:
        """Put ``obj`` on ``zone`` at its zone-frame position (resting on the top)."""
        radius, height, mass, color = shape_of(obj.type)
        x, y, z = self.geometry[zone].to_world((obj.pos[0], obj.pos[1], 0.0))
        self.types[obj.id] = obj.type
        body = self.world.add_object(obj.id, (x, y, z + height / 2 + 0.002), shape="cylinder",
                                     size=(radius, height), color=color, mass=mass)
        p.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=0.002,
                         spinningFriction=0.002, physicsClientId=self.client)
        return body

    def body(self, oid: str) -> int:
        return self.world.objects[oid]

    def move(self, oid: str, zone: str | None, pos=None) -> None:
        """Teleport an object onto ``zone`` at ``pos`` (zone frame), or off every zone
        (``zone=None``: onto the floor beside the furniture) -- how a person's demonstration
        changes the scene."""
        radius, height, _, _ = shape_of(self.types[oid])
        if zone is None:
            world = (-3.0 - 0.3 * len(self.types), -3.0, height / 2)
        else:
            x, y, z = self.geometry[zone].to_world((pos[0], pos[1], 0.0))
            world = (x, y, z + height / 2 + 0.002)
        p.resetBasePositionAndOrientation(self.body(oid), world, (0, 0, 0, 1),
                                          physicsClientId=self.client)
        p.resetBaseVelocity(self.body(oid), (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    # ------------------------------------------------------------------ perception (eq. 2)
    def perceive(self, holding: str | None = None, positions: dict | None = None
                 ) -> dict[str, ZoneState]:
        """The ZONE STATE of every zone, from the simulation state, in each zone's frame
        (``positions``: the objects' centres already read this tick, by id)."""
        out = {z: ZoneState([], (g.x, g.y, g.yaw)) for z, g in self.geometry.items()}
        held = self.world.robot.held_name
        for oid, otype in self.types.items():
            if oid == holding or oid == held:
                continue
            pos = positions.get(oid) if positions is not None else None
            if pos is None:
                pos, _ = p.getBasePositionAndOrientation(self.body(oid),
                                                         physicsClientId=self.client)
            bottom = (pos[0], pos[1], pos[2] - shape_of(otype)[1] / 2)
            for zone, geo in self.geometry.items():
                local = geo.to_zone(bottom)
                if geo.contains(local):
                    out[zone].objects.append(ObjectState(
                        oid, otype, tuple(round(v, 4) for v in local)))
                    break
        for state in out.values():
            state.objects.sort(key=lambda o: o.id)
        return out

    def zone_of(self, oid: str) -> str | None:
        for zone, state in self.perceive().items():
            if any(o.id == oid for o in state.objects):
                return zone
        return None

    # ------------------------------------------------------------------ the tick hooks
    def outline(self, zone: str) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        return self.geometry[zone].outline()

    def sense(self):
        sensors = self._sense()
        # the furniture is on the robot's map, so Goto plans around it (it is not a wall)
        sensors.obstacles = list(sensors.obstacles) + self.outlines
        sensors.extra["zones"] = self.perceive(sensors.holding, sensors.objects)
        sensors.extra["zone_geometry"] = dict(self.geometry)
        sensors.extra["object_types"] = dict(self.types)
        sensors.extra["faults"], self.injected = self.injected, []
        return sensors

    def act(self, command) -> None:
        robot = self.world.robot
        reach = command.arm_target  # the world's act solves it (Robot.arm_ik)
        if command.grasp is not None and robot.held is None and command.grasp in self.types:
            self._carry_from = self.zone_of(command.grasp)
            self._lift_checked = False
            if self._crowded_grasp_fails(command.grasp):
                command.grasp = None
        moving = abs(command.v) > 1e-3 or abs(command.w) > 1e-3
        held = robot.held_name
        if held is not None and reach is not None and not self._lift_checked:
            ee = robot.end_effector()
            if reach[2] > ee[2] + 0.005:  # the first lift after the grasp
                self._lift_checked = True
                if self.faults["drop"] > 0 and self.rng.random() < self.faults["drop"]:
                    robot.release()
                    self.injected.append({"fault": "drop", "object": held,
                                          "zone": self._carry_from})
        held = robot.held_name
        if held is not None and moving and not self._moving:
            if self.faults["slip"] > 0 and self.rng.random() < self.faults["slip"]:
                robot.release()
                self.injected.append({"fault": "slip", "object": held,
                                      "zone": self._carry_from})
        self._moving = moving
        self._act(command)

    def _crowded_grasp_fails(self, oid: str) -> bool:
        zones = self.perceive()
        for zone, state in zones.items():
            mine = next((o for o in state.objects if o.id == oid), None)
            if mine is None:
                continue
            others = [o for o in state.objects if o.id != oid]
            if not others:
                return False
            near = min(others, key=lambda o: math.dist(o.pos[:2], mine.pos[:2]))
            gap = math.dist(near.pos[:2], mine.pos[:2])
            if gap >= CROWDED or self.faults["crowded_grasp"] <= 0:
                return False
            if self.rng.random() >= self.faults["crowded_grasp"]:
                return False
            dx, dy = mine.pos[0] - near.pos[0], mine.pos[1] - near.pos[1]
            n = math.hypot(dx, dy) or 1.0
            self.move(oid, zone, (mine.pos[0] + NUDGE * dx / n, mine.pos[1] + NUDGE * dy / n))
            self.injected.append({"fault": "crowded_grasp", "object": oid, "zone": zone,
                                  "neighbour": near.id, "gap": round(gap, 3)})
            return True
        return False


def furnish(world, zones: dict[str, ZoneState] | None = None,
            faults: dict | None = None) -> ZoneLayer:
    """Build the scenario's zones and objects in ``world`` and hook perception and faults."""
    scenario = world.scenario
    zones = zones if zones is not None else scenario.zones
    if faults is None:
        faults = getattr(scenario, "faults", None)
    return ZoneLayer(world, zones, faults)


# --------------------------------------------------------------------------- a demonstration


def watch_demonstration(world, label: str, changes, settle: float = 0.5):
    """Seed 001 section V-A in the simulator: a person shows ``label`` once.

    ``changes`` is a list of groups of ``(object id, zone or None, (x, y))`` moves; the person
    makes one group, then says "Watch" and the robot perceives the zones (from the simulation
    state). The commands go through :class:`reasoning.demonstration.DemonstrationSession`.
    Returns ``(task_map, session)`` (``session.log`` is the dialogue).
    """
    from reasoning.demonstration import DemonstrationSession
    layer = world.zone_layer
    session = DemonstrationSession(label)
    session.command("Hello")
    for zone in layer.geometry:
        session.command("Follow me")
        session.command("Stop")
        session.snapshot({zone: layer.perceive()[zone]})
    for group in changes:
        for oid, zone, pos in group:
            layer.move(oid, zone, pos)
        world.step(settle)
        session.command("Watch")
        session.snapshot(layer.perceive())
    session.command("Completed")
    return session.result(), session

