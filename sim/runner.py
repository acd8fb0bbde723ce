"""Running one activity in one world, headless, in simulated time: what ``POST /run`` does.

:func:`run` resolves the label (primitive behavior or stored activity), loads the scenario
into a fresh :class:`~sim.world.World`, and ticks the top-level loop of seed 000 fig. 1 at
10 Hz: sense, let the :class:`~sim.activity.ActivitySelector` run the Current Activity List
(the activity, then reactive obstacle avoidance at a higher priority), act, step the physics
0.1 s. It stops when the activity ends or ``max_time`` sim seconds have passed ("timeout").
The transcript is the activities' events stamped with the sim time (rounded to 0.1 s).

A caller that watches a run as it goes (``POST /run`` streaming to the console) passes
``on_event`` (each transcript EVENT the moment it happens), ``on_pose`` (the robot's place
every half sim second, and once before the first tick) and ``stop`` (asked every tick: when it
answers true, the activity is halted and the run ends with status ``fail``, reason
``stopped``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ontology.errors import ValidationError
from sim.activity import ActivitySelector
from sim.behaviors import AvoidObstacles
from sim.executors import Resolver
from sim.scenario import Scenario, scenario_from
from sim.world import TICK, World

DEFAULT_MAX_TIME = 300.0
MAX_TIME_CAP = 600.0  # a longer max_time is capped to this


@dataclass
class RunResult:
    """The outcome of a run: ``status`` is ``success``, ``fail`` or ``timeout``."""

    status: str
    sim_time: float
    transcript: list[dict]
    activity: str
    path: list[tuple[float, float, float]] = field(default_factory=list)
    scenario: Scenario | None = None
    wall_time: float = 0.0
    said: list[tuple[float, str, str | None]] = field(default_factory=list)
    snapshot: Any = None  # an (h, w, 3) render of the final scene when asked for

    max_time: float = DEFAULT_MAX_TIME
    stopped: bool = False  # ended by the caller's ``stop``
    reason: str | None = None  # why it did not succeed (None on success)
    physics_time: float = 0.0  # wall seconds of the run spent stepping the physics
    physics_cpu: float = 0.0  # CPU seconds of them

    def to_dict(self) -> dict:
        out = {"activity": self.activity, "status": self.status,
               "sim_time": round(self.sim_time, 2), "max_time": self.max_time,
               "transcript": self.transcript}
        if self.stopped:
            out["reason"] = "stopped"
        elif self.status != "success":
            out["reason"] = self.reason or f"{self.activity!r} ended with {self.status}"
        return out

    def events(self, name: str) -> list[dict]:
        return [e for e in self.transcript if e["event"] == name]


def check_max_time(value: Any, where: str = "max_time") -> float:
    if value is None:
        return DEFAULT_MAX_TIME
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValidationError(f"{where}: expected a number of sim seconds, got "
                              f"{type(value).__name__}")
    if not math.isfinite(value) and value > 0:
        return MAX_TIME_CAP
    if not value > 0:
        raise ValidationError(f"{where}: must be more than 0 sim seconds, got {value}")
    return min(float(value), MAX_TIME_CAP)  # longer asks are capped, not refused


def run(kb, activity: str | Any, world: Any = "lab", max_time: float | None = None,
        params: dict | None = None, seed: int = 0,
        progress: Callable[[float, float], None] | None = None,
        snapshot: bool = False, on_event: Callable[[dict], None] | None = None,
        on_pose: Callable[[float, float, float], None] | None = None,
        stop: Callable[[], bool] | None = None,
        world_hook: Callable[[World], None] | None = None) -> RunResult:
    """Run ``activity`` (a label, or a structure at hand) in ``world`` (a built-in world's
    name, a SCENARIO dict or a :class:`Scenario`) for at most ``max_time`` sim seconds.

    Raises :class:`NotFoundError` for an unknown label and :class:`ValidationError` for a
    bad world or time limit, before anything runs. ``progress(sim_time, max_time)`` is called
    about once per simulated second. ``snapshot`` renders the final scene (TinyRenderer).
    ``on_event``, ``on_pose`` and ``stop`` watch and end a run as it goes (module docstring);
    ``world_hook(world)`` is called after every tick's physics (a benchmark measures the
    world's physics with it).
    """
    limit = check_max_time(max_time)
    scenario = world if isinstance(world, Scenario) else scenario_from(world)
    resolver = Resolver(kb)
    if isinstance(activity, str):
        top = resolver(activity, params)
        label = activity
        if resolver.behavior_class(activity) is None and kb is not None:
            check_calls(resolver, kb.load(activity))
    else:
        top = resolver.build(activity, params)
        label = activity.label
        check_calls(resolver, activity)
    wall = time.perf_counter()
    transcript: list[dict] = []
    if scenario.seed is not None:  # the scenario's own seed wins: same scenario, same run
        seed = scenario.seed
    if getattr(top, "name", None) == "network":  # its tracker's noise draws follow the seed
        top.params.setdefault("seed", seed)
    with World(scenario, seed=seed) as w:
        selector = ActivitySelector()
        selector.start(top, priority=0)
        selector.start(AvoidObstacles(), priority=10)
        status = "timeout"
        stopped = False
        next_progress = 1.0
        next_pose = 0.0
        while True:
            sensors = w.sense()
            if on_pose is not None and sensors.t >= next_pose - 1e-9:
                on_pose(round(sensors.t, 1), sensors.pose[0], sensors.pose[1])
                next_pose += 0.5
            command = selector.tick(sensors)
            for ev in command.events:
                transcript.append({"t": round(sensors.t, 1), **ev})
                if on_event is not None:
                    on_event(transcript[-1])
            w.act(command)
            ended = [s for a, s in selector.finished if a is top]
            if ended:
                status = ended[0].word
                break
            if w.t >= limit - 1e-9:
                top.halt()
                break
            if stop is not None and stop():
                top.halt()
                status, stopped = "fail", True
                break
            w.step(TICK)
            if world_hook is not None:
                world_hook(w)
            if progress is not None and w.t >= next_progress:
                progress(w.t, limit)
                next_progress += 1.0
        sim_time = w.t
        path, said = list(w.path), list(w.said)
        physics = w.physics_seconds, w.physics_cpu
        image = None
        if snapshot:
            from sim.pictures.scene import scene_image
            image = scene_image(w)
    reason = None if status == "success" else end_reason(status, transcript, label, limit)
    if status == "timeout":
        for ev in close_open_tasks(transcript, round(sim_time, 1), reason):
            if on_event is not None:
                on_event(ev)
    return RunResult(status, sim_time, transcript, label, path, scenario,
                     time.perf_counter() - wall, said, image, limit, stopped, reason, *physics)



def check_calls(resolver: Resolver, structure, seen: set | None = None) -> None:
    """Refuse, before anything runs, a stored task or todolist that calls a primitive
    behavior without what it needs ("say" with no text, "go to" with no place:
    :data:`sim.behaviors.NEEDS`), with a ValidationError naming the activity, the item and
    the parameter. Stored sub-activities are checked too. Parameters that are given but
    wrong still fail their item at run time (a status, seed 000)."""
    seen = set() if seen is None else seen
    if structure.label in seen:
        return
    seen.add(structure.label)
    from sim.behaviors import missing_params
    calls = [(f"item {getattr(it, 'id', i + 1)}", it.activity, getattr(it, "params", {}))
             for i, it in enumerate(getattr(structure, "items", []))
             if getattr(it, "activity", None)]
    calls += [(f"contingency {i}", c.activity, c.params)
              for i, c in enumerate(getattr(structure, "contingencies", []) or [])
              if getattr(c, "activity", None)]
    for where, label, params in calls:
        cls = resolver.behavior_class(label)
        if cls is not None:
            missing = missing_params(cls, params)
            if missing is not None:
                raise ValidationError(f"activity {structure.label!r}, {where}: {label!r} is "
                                      f"called without {missing}, which it needs")
        elif resolver.kb is not None and resolver.kb.exists(label):
            check_calls(resolver, resolver.kb.load(label), seen)


def close_open_tasks(transcript: list[dict], t: float, reason: str) -> list[dict]:
    """At a timeout, end every task still running (innermost first) with a ``task_end`` of
    status ``timeout`` and the run's reason, so that each ``task_start`` has its end and every
    end that did not succeed says why (issue #14, clear ends). Answers the events added."""
    open_tasks: list[dict] = []
    for e in transcript:
        if e["event"] == "task_start":
            open_tasks.append(e)
        elif e["event"] == "task_end":
            k = next((k for k in range(len(open_tasks) - 1, -1, -1)
                      if open_tasks[k].get("label") == e.get("label")), None)
            if k is not None:
                del open_tasks[k]
    added = []
    for start in reversed(open_tasks):
        ev = {"t": t, "event": "task_end", "label": start.get("label"), "status": "timeout",
              "reason": reason}
        if "kind" in start:
            ev["kind"] = start["kind"]
        transcript.append(ev)
        added.append(ev)
    return added


def end_reason(status: str, transcript: list[dict], label: str, limit: float) -> str:
    """Why a run did not succeed, for every fail and timeout (DESIGN.md: ``reason`` unless
    success). A fail takes the reason of the top activity's ``task_end``, else of the last
    event that failed with one; a timeout names the limit and what was still running. A
    ``task_end`` that failed without a reason is given this one, so the transcript says it
    too."""
    if status == "timeout":
        started = [e for e in transcript if not e["event"].endswith("_end")
                   and e["event"] not in ("plan", "signal", "fault")]
        doing = f"; still doing {started[-1]['event']}" if started else ""
        return f"still running after max_time {limit:g} sim seconds{doing}"
    failed = [e for e in transcript if e.get("status") == "fail"]
    reason = next((e["reason"] for e in reversed(failed) if e.get("reason")), None)
    if reason is None:
        inner = [e for e in failed if not (e["event"] == "task_end" and e.get("label") == label)]
        if inner:
            last = inner[-1]
            what = last["event"][:-4] if last["event"].endswith("_end") else last["event"]
            about = "".join(f" {last[k]}" for k in ("label", "location", "person", "object",
                                                     "node") if k in last)
            reason = f"{what}{about} failed"
        else:
            reason = f"{label!r} ended with fail"
    for e in failed:
        if e["event"] == "task_end" and not e.get("reason"):
            e["reason"] = reason
    return reason


