"""Training in dialog-and-observation mode on the robot: TaskTrain(f) with f true (seed 000
section VI, section V-A, figs. 7-8).

"The Follow behavior is simultaneously executed if f is true causing the robot to follow the
teacher and learn the task based on both the spoken utterances as well as the locations of
the teacher." :func:`train_following` runs exactly that in simulated time: the teacher is a
person of the scenario who walks along their ``walk``; the robot runs Follow(teacher) at
~1 m; at each scripted time the teacher's utterance goes to a teaching dialog
(:class:`reasoning.dialog.Session`) together with where the teacher stands (so "come here"
grounds to the nearest map label), and what the session stores is saved to the KB.

Reading chosen: the session only reads the KB; this function applies each turn's saves and
deletes at once (what ``POST /dialog`` does), so an activity taught on the fly is usable by
the next utterance. Transcript events: ``hear`` (``text``, ``teacher_at``, ``replies``) plus
Follow's own.
"""

from __future__ import annotations

import time
from typing import Any

from sim.activity import ActivitySelector
from sim.behaviors import AvoidObstacles, Follow
from sim.runner import RunResult, check_max_time
from sim.scenario import scenario_from
from sim.world import TICK, World


def train_following(kb, script: list[tuple[float, str]], world: Any, teacher: str,
                    max_time: float | None = None) -> RunResult:
    """Run the training ``script`` ([(sim time, utterance)]) while the robot follows
    ``teacher``; return the run (status ``success`` when every utterance was heard)."""
    from reasoning.dialog import Session, apply_turn

    limit = check_max_time(max_time if max_time is not None else
                           (max((t for t, _ in script), default=0.0) + 5.0))
    scenario = scenario_from(world)
    session = Session(kb, locations={k: list(v) for k, v in scenario.locations.items()})
    pending = sorted(script, key=lambda s: s[0])
    transcript: list[dict] = []
    wall = time.perf_counter()
    with World(scenario) as w:
        selector = ActivitySelector()
        selector.start(Follow("follow", {"person": teacher}), priority=0)
        selector.start(AvoidObstacles(), priority=10)
        while w.t < limit - 1e-9 and pending:
            sensors = w.sense()
            command = selector.tick(sensors)
            for ev in command.events:
                transcript.append({"t": round(sensors.t, 1), **ev})
            while pending and pending[0][0] <= sensors.t + 1e-9:
                _, text = pending.pop(0)
                who = next((ps for ps in w.people if ps.spec.name == teacher and ps.shown),
                           None)
                at = [round(who.xy[0], 2), round(who.xy[1], 2)] if who else None
                turn = session.hear(text, teacher_at=at)
                apply_turn(kb, turn)
                transcript.append({"t": round(sensors.t, 1), "event": "hear", "text": text,
                                   "teacher_at": at, "replies": turn.replies})
                for reply in turn.replies:
                    command.say(reply)
            if not selector.running([e.activity for e in selector.current
                                     if isinstance(e.activity, Follow)]):
                selector.start(Follow("follow", {"person": teacher}), priority=0)
            w.act(command)
            w.step(TICK)
        status = "success" if not pending else "timeout"
        path, said, sim_time = list(w.path), list(w.said), w.t
    return RunResult(status, sim_time, transcript, f"training with {teacher}", path, scenario,
                     time.perf_counter() - wall, said, None, limit)
