"""Running an inferred task on the mobile manipulator (seed 003, section IV; issue: grounded
on the robot).

An inferred task (``tk:InferredTask``, repertoire kind ``graph``) is a sequence of observed
activity classes with the values the user chose. Each class is grounded on the robot's
primitives, reusing the task-map executor's motions (drive and dock at a zone, straight-line
arm moves, grasp, release):

=========================  ===================================================================
``Reach``                  choose the object (the item's ``object``: an id, or a class whose
                           lower-case name is an object type; else the first object seen) and
                           drive to the zone it is on
``Take``                   Pick it (one retry when the grasp fails)
``PutSomethingSomewhere``  carry it to the destination: a zone named after the value
                           (``Box`` -> ``box``, ``SqueezeArea`` -> ``squeeze_area``), or the
                           zone holding an object of that type (``Plate``); followed by
                           ``Release`` it is a Place at the zone's free spot nearest its
                           centre, otherwise the object is held above the destination
``Release``                open the gripper (if a Place has not already)
``Wipe``                   rub the held object over the destination in three strokes
``Squeeze``                press the held object: it succeeds when the texture felt is the
                           ``HasTexture`` value the task was taught with (an orange is soft
                           when its id says ``bad`` or ``soft``, rigid otherwise), so
                           "identify the good orange" fails on a bad one
anything else              nothing to do on this robot: reported and skipped
=========================  ===================================================================

Transcript events: ``task_start`` (kind ``graph``), ``reach``, ``pick``/``pick_end``,
``place``/``place_end``, ``carry``, ``release``, ``wipe``/``wipe_end``, ``squeeze``,
``retry``, ``skip`` and ``task_end`` with the status (and ``reason`` on failure).
"""

from __future__ import annotations

import re
from typing import Generator

from kb.structures import InferredTask, Step, TaskMap
from reasoning.execution_map import free_spot
from sim.executors import register
from sim.manipulation import shape_of
from sim.status import Status
from sim.taskmap_executor import ABOVE, TaskMapActivity, reachable_area


def _key(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.casefold())


def texture_of(object_id: str) -> str:
    """How an object feels when squeezed in the built-in worlds."""
    return "soft" if re.search(r"bad|soft", object_id.casefold()) else "rigid"


class InferredTaskActivity(TaskMapActivity):
    """Run a :class:`~kb.structures.InferredTask` by grounding each activity class."""

    name = "graph"

    def __init__(self, task: InferredTask, params: dict | None = None) -> None:
        super().__init__(TaskMap(task.label), params)
        self.task = task
        self.object = (params or {}).get("object")

    def _run(self) -> Generator[None, None, Status]:
        cmd = self.command
        cmd.emit("task_start", label=self.label, kind="graph")
        self.geometry = self.sensors.extra.get("zone_geometry") or {}
        self.types = self.sensors.extra.get("object_types", {})
        if not self.geometry:
            return self._end("fail", "this world has no zones of interest")
        items = self.task.items
        obj = zone = None
        placed = False
        for i, item in enumerate(items):
            cls = item.params.get("class", item.activity or "")
            nxt = items[i + 1].params.get("class") if i + 1 < len(items) else None
            if cls == "Reach":
                found = self._choose(item.params.get("object") or self.object)
                if found is None:
                    return self._end("fail", "no object to reach in this world")
                obj, zone, pos = found
                placed = False
                self.command.emit("reach", object=obj, zone=zone)
                yield from self._approach(self.geometry[zone], pos[0], pos[1])
            elif cls == "Take":
                if obj is None:
                    return self._end("fail", "Take before anything was reached")
                for attempt in range(2):
                    yield from self._pick(Step("pick", obj, self._zone_of(obj) or zone))
                    if self.sensors.holding == obj:
                        break
                    self.command.emit("retry", object=obj, attempt=attempt + 1)
                if self.sensors.holding != obj:
                    return self._end("fail", f"could not take {obj}")
            elif cls == "PutSomethingSomewhere":
                dest = item.params.get("HasDestination")
                where = self._destination(dest)
                if where is None:
                    return self._end("fail", f"no destination {dest!r} in this world")
                dzone, above_obj = where
                if self.sensors.holding != obj:
                    return self._end("fail", f"{obj} is not in the gripper")
                if nxt == "Release":
                    spot = free_spot(self._seen(), dzone,
                                     extent=reachable_area(self.geometry[dzone]))
                    if spot is None:
                        return self._end("fail", f"no free space in {dzone}")
                    yield from self._place(Step("place", obj, dzone, spot))
                    if self._zone_of(obj) != dzone:
                        return self._end("fail", f"{obj} did not end up in {dzone}")
                    placed, zone = True, dzone
                else:
                    yield from self._carry(obj, dzone, above_obj)
                    zone = dzone
            elif cls == "Release":
                if not placed and self.sensors.holding is not None:
                    self.command.release = True
                    for _ in range(5):
                        yield
                    yield from self._arm_home()
                self.command.emit("release", object=obj, zone=zone)
            elif cls == "Wipe":
                target = self._destination(item.params.get("HasDestination") or "plate")
                wzone, wobj = target if target else (zone, None)
                yield from self._wipe(obj, wzone, wobj)
            elif cls == "Squeeze":
                felt = texture_of(obj or "")
                wanted = item.params.get("HasTexture")
                self.command.emit("squeeze", object=obj, texture=felt)
                if wanted is not None and felt != wanted:
                    yield from self._back_out()
                    return self._end("fail", f"{obj} feels {felt}, not {wanted}")
            else:
                self.command.emit("skip", activity=cls)
        yield from self._back_out()
        return self._end("success")

    def _end(self, status: str, reason: str | None = None) -> Status:
        extra = {"reason": reason} if reason else {}
        self.command.emit("task_end", label=self.label, status=status, **extra)
        return Status.SUCCESS if status == "success" else Status.FAILURE

    # ------------------------------------------------------------------ grounding
    def _seen(self):
        return self.sensors.extra.get("zones", {})

    def _choose(self, wanted: str | None):
        """(object id, zone, zone-frame position) of the object to act on."""
        seen = [(o, z) for z, st in sorted(self._seen().items()) for o in st.objects]
        if wanted:
            for o, z in seen:
                if o.id == wanted:
                    return o.id, z, o.pos
            for o, z in sorted(seen, key=lambda oz: oz[0].id):
                if _key(o.type) == _key(wanted):
                    return o.id, z, o.pos
            return None
        return (seen[0][0].id, seen[0][1], seen[0][0].pos) if seen else None

    def _zone_of(self, oid: str) -> str | None:
        for z, st in self._seen().items():
            if any(o.id == oid for o in st.objects):
                return z
        return None

    def _destination(self, value) -> tuple[str, object] | None:
        """The zone a destination value names, and the object to work over (or None)."""
        if not isinstance(value, str):
            return None
        for z in self.geometry:
            if _key(z) == _key(value):
                return z, None
        for z, st in sorted(self._seen().items()):
            for o in st.objects:
                if o.id == value or _key(o.type) == _key(value):
                    return z, o
        return None

    def _carry(self, obj: str, zone: str, over):
        geo = self.geometry[zone]
        lx, ly = (over.pos[0], over.pos[1]) if over is not None else (0.0, 0.0)
        self.command.emit("carry", object=obj, zone=zone,
                          over=getattr(over, "id", None))
        yield from self._approach(geo, lx, ly, carrying=obj)
        height = shape_of(over.type)[1] if over is not None else 0.0
        yield from self._arm_to(geo.to_world((lx, ly, height + ABOVE)))

    def _wipe(self, obj: str | None, zone: str, over):
        geo = self.geometry[zone]
        lx, ly = (over.pos[0], over.pos[1]) if over is not None else (0.0, 0.0)
        surface = shape_of(over.type)[1] if over is not None else 0.0
        target = getattr(over, "id", zone)
        self.command.emit("wipe", object=target, zone=zone, tool=obj)
        yield from self._approach(geo, lx, ly, carrying=obj)
        low = surface + 0.07  # the held sponge just touches the surface
        for stroke in range(3):
            for dy in (-0.06, 0.06):
                yield from self._arm_to(geo.to_world((lx - 0.03 + 0.03 * stroke, ly + dy, low)))
        yield from self._arm_to(geo.to_world((lx, ly, surface + ABOVE)))
        ok = obj is None or self.sensors.holding == obj
        self.command.emit("wipe_end", object=target, zone=zone,
                          status="success" if ok else "fail")


def _factory(structure, params, resolve) -> InferredTaskActivity:
    return InferredTaskActivity(structure, params)


register("inferred", _factory)
