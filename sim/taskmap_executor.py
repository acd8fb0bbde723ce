"""Executing a task map on the mobile manipulator (seed 001 section IV and V-B).

:class:`TaskMapActivity` is the executor of kind ``taskmap`` (registered with
:mod:`sim.executors`). On its first tick it reads the zone states the robot perceives
(``sensors.extra["zones"]``, filled by :mod:`sim.manipulation`), plans the execution map
(:func:`reasoning.execution_map.plan`), and then runs it step by step under the
:class:`~reasoning.execution_map.Monitor`: after every Pick or Place it perceives again, and the
monitor decides whether to go on, ``retry`` the step or ``replan`` the rest.

A Pick drives to the zone (the :class:`~sim.behaviors.Goto` behavior to a staging point in
front of one of its edges, then a short docking leg that stops with the bumper under that
edge, facing the zone), moves the end effector above the object with inverse kinematics,
lowers it, closes the gripper, lifts and folds the arm. A Place drives to the target zone the
same way and lowers the object onto its zone-frame position, correcting for where in the
gripper the object sits. Before the next drive the robot backs out of the zone. A Pick whose
object has no later Place in the execution map (an obstruction with nowhere to go, fig. 4)
ends with the object held; the next Pick first sets it aside on the floor beside the robot,
outside every zone.

Transcript events: ``task_start`` (``label``, ``kind``), ``plan`` (the execution map with what
was pruned and added), ``pick`` / ``place`` (``object``, ``zone``) and ``pick_end`` /
``place_end`` (``object``, ``zone``, ``status``), ``goto`` / ``goto_end`` from the drives,
``fault`` (an injected fault, :mod:`sim.manipulation`), ``retry``, ``replan``, ``set_aside``,
``task_end`` (``status``, and ``reason`` on failure: an unreachable final state names the
object). The activity never blocks: its script is a generator advanced one tick per call.
"""

from __future__ import annotations

import math
from typing import Generator

from kb.structures import Step, TaskMap
from ontology.errors import ValidationError
from reasoning.execution_map import Monitor, final_reached
from sim import robot as robot_mod
from sim.activity import Activity, Command, Sensors
from sim.behaviors import Goto, _wrap
from sim.executors import register
from sim.manipulation import ZoneGeometry, shape_of
from sim.status import Status

STAGING = 1.0  # m in front of the zone's edge where Goto brings the robot
DOCK = 0.45  # m from the robot's centre to the zone's edge when docked
FORWARD = 0.62  # m ahead of the arm's base where the arm reaches down best
DOCK_SIDE = 0.08  # m the docking line may shift sideways (the body must pass between the legs)
BACK_OUT = 0.7  # m the robot reverses out of a zone before driving on
ABOVE = 0.22  # m above the object's top for the approach of the gripper
#: m between the end effector and the object's top when grasping (clears a taller neighbour)
GRIP = 0.06
ARM_TOL = 0.02  # m
ARM_TICKS = 20  # ticks (2 s) an arm motion may take to settle at its target
ARM_SPEED = 0.3  # m/s of the gripper along a straight line
REACH = 0.05  # m beyond the zone's centre (x) up to which the arm works from the -x edge


def reachable_area(geo: ZoneGeometry) -> tuple[float, float, float, float]:
    """The part of a zone's top the arm reaches, docked at one edge or the other (zone
    frame): all of it but a margin along the edges."""
    hx, hy = geo.half
    return (-hx + 0.04, hx - 0.04, -hy + 0.1, hy - 0.1)


class TaskMapActivity(Activity):
    """Run a :class:`~kb.structures.TaskMap` with planning, monitoring and repair."""

    name = "taskmap"
    resource = "base"

    def __init__(self, task_map: TaskMap, params: dict | None = None) -> None:
        super().__init__(task_map.label)
        self.task_map = task_map
        params = params or {}
        self.max_retries = _count(params.get("max_retries"), 2)
        self.max_replans = _count(params.get("max_replans"), 3)
        self.execution: list[Step] = []

    # ------------------------------------------------------------------ lifecycle
    def initialise(self) -> None:
        self.script = self._run()
        self.sensors: Sensors | None = None
        self.command: Command | None = None
        self.docked_at: tuple[float, float] | None = None
        self.monitor: Monitor | None = None
        self.blocked: str | None = None  # a zone the robot could not drive to

    def update(self, sensors: Sensors, command: Command) -> Status:
        self.sensors, self.command = sensors, command
        for fault in sensors.extra.get("faults", []):
            command.emit("fault", **fault)
        try:
            next(self.script)
        except StopIteration as stop:
            return stop.value
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.command is not None:
            self.command.drive(0.0, 0.0, self.label)

    # ------------------------------------------------------------------ the script
    def _run(self) -> Generator[None, None, Status]:
        cmd = self.command
        zones = self.sensors.extra.get("zones")
        cmd.emit("task_start", label=self.label, kind="taskmap")
        if not zones:
            cmd.emit("task_end", label=self.label, status="fail",
                     reason="this world has no zones of interest to perceive")
            return Status.FAILURE
        self.geometry: dict[str, ZoneGeometry] = self.sensors.extra["zone_geometry"]
        self.types: dict[str, str] = self.sensors.extra.get("object_types", {})
        missing = sorted({s.zone for s in self.task_map.steps} - set(self.geometry))
        if missing:
            cmd.emit("task_end", label=self.label, status="fail",
                     reason=f"the task map works on zone {missing[0]!r}, which this world "
                            f"does not have (zones: {', '.join(sorted(self.geometry))})")
            return Status.FAILURE
        known = set(self.task_map.final) | set(self.task_map.initial) | {
            s.zone for s in self.task_map.steps}
        zones = {z: s for z, s in zones.items() if z in known}
        areas = {z: reachable_area(g) for z, g in self.geometry.items()}
        try:
            self.monitor = Monitor(self.task_map, zones, max_retries=self.max_retries,
                                   max_replans=self.max_replans, extents=areas)
        except ValidationError as exc:
            cmd.emit("task_end", label=self.label, status="fail", reason=str(exc))
            return Status.FAILURE
        m = self.monitor
        self.execution = list(m.steps)
        cmd.emit("plan", steps=[s.to_dict() for s in m.steps], **{
            k: v for k, v in m.execution.to_dict().items() if k in ("pruned", "added")})
        seen_events = 0
        while True:
            step = m.current
            if step is None:
                zones = self._zones(known)
                if final_reached(self.task_map, zones):
                    yield from self._back_out()
                    self.command.emit("task_end", label=self.label, status="success",
                                      final={z: st.to_dict() for z, st in zones.items()})
                    return Status.SUCCESS
                decision = m.report_final(zones, self.sensors.holding)
                for ev in m.events[seen_events:]:
                    self.command.emit(**ev)
                seen_events = len(m.events)
                if decision in ("fail", "done"):
                    self.command.emit("task_end", label=self.label, status="fail",
                                      reason=m.reason or "the final state was not reached")
                    return Status.FAILURE
                continue
            if step.primitive == "pick":
                yield from self._pick(step)
            else:
                yield from self._place(step)
            if self.blocked is not None:
                self.command.emit("task_end", label=self.label, status="fail",
                                  reason=f"cannot drive to zone {self.blocked!r}: the way is "
                                         "blocked")
                return Status.FAILURE
            decision = m.report(self._zones(known), self.sensors.holding)
            for ev in m.events[seen_events:]:
                self.command.emit(**ev)
            seen_events = len(m.events)
            if decision == "fail":
                self.command.emit("task_end", label=self.label, status="fail", reason=m.reason)
                return Status.FAILURE

    def _zones(self, known: set[str]):
        zones = self.sensors.extra.get("zones", {})
        return {z: s for z, s in zones.items() if z in known}

    # ------------------------------------------------------------------ primitives
    def _pick(self, step: Step):
        cmd = self.command
        if self.sensors.holding is not None and self.sensors.holding != step.object:
            yield from self._set_aside()
        cmd = self.command
        cmd.emit("pick", object=step.object, zone=step.zone)
        geo = self.geometry[step.zone]
        here = next((o for o in self.sensors.extra["zones"].get(step.zone, _EMPTY).objects
                     if o.id == step.object), None)
        if here is None:
            self.command.emit("pick_end", object=step.object, zone=step.zone, status="fail",
                              reason=f"{step.object} is not in {step.zone}")
            return
        if not (yield from self._approach(geo, here.pos[0], here.pos[1])):
            self.command.emit("pick_end", object=step.object, zone=step.zone, status="fail",
                              reason=f"cannot drive to the {step.zone}")
            return
        height = shape_of(here.type)[1]
        above = geo.to_world((here.pos[0], here.pos[1], height + ABOVE))
        yield from self._arm_to(above)
        yield from self._arm_to(geo.to_world((here.pos[0], here.pos[1], height + GRIP)))
        self.command.grasp = step.object
        yield
        yield from self._arm_to(above)
        yield from self._arm_home()
        ok = self.sensors.holding == step.object
        self.command.emit("pick_end", object=step.object, zone=step.zone,
                          status="success" if ok else "fail")

    def _place(self, step: Step):
        self.command.emit("place", object=step.object, zone=step.zone)
        if self.sensors.holding != step.object:
            self.command.emit("place_end", object=step.object, zone=step.zone, status="fail",
                              reason=f"the gripper does not hold {step.object}")
            return
        geo = self.geometry[step.zone]
        reached = yield from self._approach(geo, step.pos[0], step.pos[1], carrying=step.object)
        if self.blocked is not None and not reached:
            self.command.emit("place_end", object=step.object, zone=step.zone, status="fail",
                              reason=f"cannot drive to the {step.zone}")
            return
        if self.sensors.holding != step.object:
            self.command.emit("place_end", object=step.object, zone=step.zone, status="fail",
                              reason=f"{step.object} slipped out of the gripper")
            return
        height = shape_of(self.types.get(step.object, step.object))[1]
        obj = self.sensors.objects.get(step.object)
        ee = self.sensors.end_effector
        off = (obj[0] - ee[0], obj[1] - ee[1]) if obj and ee else (0.0, 0.0)
        target = geo.to_world((step.pos[0], step.pos[1], height + GRIP + 0.01))
        target = (target[0] - off[0], target[1] - off[1], target[2])
        above = (target[0], target[1], target[2] + ABOVE)
        yield from self._arm_to(above)
        yield from self._arm_to(target)
        self.command.release = True
        for _ in range(5):
            yield
        yield from self._arm_to(above)
        yield from self._arm_home()
        placed = next((o for o in self.sensors.extra["zones"].get(step.zone, _EMPTY).objects
                       if o.id == step.object), None)
        ok = placed is not None and math.dist(placed.pos[:2], step.pos[:2]) <= 0.03
        self.command.emit("place_end", object=step.object, zone=step.zone,
                          status="success" if ok else "fail")

    def _set_aside(self):
        held = self.sensors.holding
        yield from self._back_out()
        x, y, yaw = self.sensors.pose
        side = (x + 0.55 * math.cos(yaw + math.pi / 2), y + 0.55 * math.sin(yaw + math.pi / 2),
                0.55)
        yield from self._arm_to(side)
        self.command.release = True
        for _ in range(5):
            yield
        yield from self._arm_home()
        self.command.emit("set_aside", object=held)

    # ------------------------------------------------------------------ motions
    def _back_out(self):
        if self.docked_at is None:
            return
        start = self.sensors.pose[:2]
        for _ in range(60):
            if math.dist(self.sensors.pose[:2], start) >= BACK_OUT:
                break
            self.command.drive(-0.4, 0.0, self.label)
            yield
        self.command.drive(0.0, 0.0, self.label)
        self.docked_at = None
        yield

    def _approach(self, geo: ZoneGeometry, lx: float, ly: float, carrying: str | None = None):
        """Drive to ``geo`` and dock (True), or stop (False) when Goto fails -- the zone's
        name is then in ``self.blocked`` -- or when the carried object is lost on the way.

        ``(lx, ly)`` (zone frame) is where the arm will work. The robot works from the zone's
        -x edge, or from its +x edge when the point lies beyond the arm's reach from there
        (``REACH``): Goto a staging point ``STAGING`` out from that edge, line up on it, turn
        to face the zone and creep straight in until the bumper is under the edge. The line
        shifts sideways towards the point as far as the legs allow, and the robot stops short
        of the edge when the point is so near that the arm would fold too tightly.
        """
        hx, hy = geo.half
        side = 1.0 if lx > REACH else -1.0  # the edge the robot works from
        face = _wrap(geo.yaw + (math.pi if side > 0 else 0.0))
        ly = max(-DOCK_SIDE, min(DOCK_SIDE, ly))
        stop_x = (max(hx + DOCK, lx + FORWARD) if side > 0
                  else min(-(hx + DOCK), lx - FORWARD))
        dock = geo.to_world((stop_x, ly, 0.0))[:2]
        if self.docked_at is not None and math.dist(self.docked_at, dock) < 0.05:
            return True
        yield from self._back_out()
        staging = geo.to_world((side * (hx + STAGING), ly, 0.0))[:2]
        goto = Goto("go to", {"location": [round(staging[0], 3), round(staging[1], 3)]})
        while True:
            if carrying is not None and self.sensors.holding != carrying:
                self.command.drive(0.0, 0.0, self.label)
                return False
            status, _ = goto(self.sensors, self.command)
            if status == Status.FAILURE:  # the way is blocked: no point docking
                self.command.drive(0.0, 0.0, self.label)
                self.blocked = geo.name
                return False
            if status != Status.RUNNING:
                break
            yield
        for _ in range(100):  # line up on the staging point
            x, y, yaw = self.sensors.pose
            d = math.dist((x, y), staging)
            if d < 0.06:
                break
            err = _wrap(math.atan2(staging[1] - y, staging[0] - x) - yaw)
            if abs(err) > math.pi / 2 and d < 0.3:  # just past it: back up
                self.command.drive(-0.15, 0.0, self.label)
            elif abs(err) > 0.3:
                self.command.drive(0.0, max(-1.0, min(1.0, 2.5 * err)), self.label)
            else:
                self.command.drive(min(0.3, 0.08 + 0.6 * d), 2.0 * err, self.label)
            yield
        yield from self._face(face)
        best, best_t = math.inf, self.sensors.t
        for _ in range(150):  # creep in along the zone's x axis
            rx, ry, _ = geo.to_zone((*self.sensors.pose[:2], geo.height))
            gap = (rx - stop_x) if side > 0 else (stop_x - rx)
            if gap <= 0.005:
                break
            if gap < best - 0.01:
                best, best_t = gap, self.sensors.t
            elif self.sensors.t - best_t > 3.0:  # blocked: stop where it is
                break
            head = _wrap(face - self.sensors.pose[2])
            # facing -x the robot's left is the zone's -y: the lateral correction flips
            w = max(-0.5, min(0.5, 2.0 * head + 2.0 * side * (ry - ly)))
            self.command.drive(min(0.3, 0.05 + 1.0 * gap), w, self.label)
            yield
        yield from self._face(face)
        self.command.drive(0.0, 0.0, self.label)
        self.docked_at = dock
        yield
        return True

    def _face(self, yaw: float):
        for _ in range(60):
            err = _wrap(yaw - self.sensors.pose[2])
            if abs(err) < 0.03:
                break
            self.command.drive(0.0, max(-0.8, min(0.8, 3.0 * err)), self.label)
            yield
        self.command.drive(0.0, 0.0, self.label)

    def _arm_to(self, target):
        """Move the gripper to ``target`` (world) along a straight line at ``ARM_SPEED``, so
        the arm neither overshoots into the zone's top nor sweeps through neighbours."""
        start = self.sensors.end_effector or target
        n = max(1, math.ceil(math.dist(start, target) / (ARM_SPEED * 0.1)))
        for i in range(1, n + 1):
            f = i / n
            self.command.drive(0.0, 0.0, self.label)
            self.command.arm_target = tuple(a + (b - a) * f for a, b in zip(start, target))
            yield
        corr = [0.0, 0.0, 0.0]
        for _ in range(ARM_TICKS):  # settle, integrating away what the IK leaves (sag, limits)
            ee = self.sensors.end_effector
            if ee is None or math.dist(ee, target) < ARM_TOL:
                break
            corr = [max(-0.06, min(0.06, c + 0.3 * (t - e))) for c, t, e in zip(corr, target, ee)]
            self.command.drive(0.0, 0.0, self.label)
            self.command.arm_target = tuple(t + c for t, c in zip(target, corr))
            yield

    def _arm_home(self):
        for _ in range(12):
            self.command.arm_joints = list(robot_mod.ARM_HOME)
            yield


def _count(value, default: int) -> int:
    """A non-negative count from a caller's parameter; the default when it is not one."""
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 20:
        return value
    return default


class _Empty:
    objects: list = []


_EMPTY = _Empty()


def _factory(structure, params, resolve) -> TaskMapActivity:
    return TaskMapActivity(structure, params)


register("taskmap", _factory)
