"""``POST /networks``: learn a behavior network from one demonstration and store it.

The demonstration is either a TRACE (``"trace"``) or a robot teacher (``"teacher": {"network":
LABEL, "world": SCENARIO (default "arena"), "seed": N}``): a teacher robot runs the stored
network in that world while a learner robot follows it and records the trace
(:func:`sim.robot_teacher.learn_from_robot`, seed 002 section 5); the answer then also has
``"trace"`` (what the learner recorded), ``"reproduces"`` (whether the learned network has the
teacher network's steps in the same order and the teacher completed its task),
``"teacher_status"`` and ``"sim_time"``.
The algorithm is :func:`reasoning.behavior_network.learn_network` (seed 002 section 3.2); this
route only validates the envelope, calls it, and saves the network (kind ``network``). Options
and their defaults: ``epsilon`` 1 s (merge window), ``min_duration`` 2 s and ``max_distance``
2 m (the paper's filter thresholds). Running a stored network goes through ``POST /run`` with
the ``network`` executor (``sim/network_executor.py``).
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body

from ontology.errors import ValidationError
from reasoning.behavior_network import (DEFAULT_EPSILON, DEFAULT_MAX_DISTANCE,
                                        DEFAULT_MIN_DURATION, learn_network)
from service.openapi import errors
from service.deps import KB, Writer
from service.limits import MAX_NETWORK_NODES, MAX_TRACE_FRAMES  # noqa: F401 (the limits of a TRACE)
from service.schemas import NetworkRequest, plain

router = APIRouter(tags=["networks"])

TEACHER_FIELDS = ("network", "world", "seed", "max_time")
DEFAULT_TEACHER_TIME = 200.0  # sim seconds the teacher has to complete its task
MAX_TEACHER_TIME = 600.0

_TEACHER_EXAMPLE = {"label": "visit the targets (from a robot)",
                    "teacher": {"network": "visit the targets", "world": "visiting", "seed": 1}}


def _from_teacher(kb, body: dict) -> dict:
    from sim.scenario import scenario_from, seed_from
    from sim.robot_teacher import learn_from_robot

    label = body["label"]
    if not isinstance(label, str) or not label.strip():
        raise ValidationError("label: expected a non-empty label")
    teacher = body["teacher"]
    if not isinstance(teacher, dict):
        raise ValidationError(f"teacher: expected {{\"network\": LABEL, \"world\", "
                              f"\"seed\"}}, got {type(teacher).__name__}")
    unknown = [k for k in teacher if k not in TEACHER_FIELDS]
    if unknown:
        raise ValidationError(f"teacher.{unknown[0]}: unknown field (fields: "
                              f"{', '.join(TEACHER_FIELDS)})")
    name = teacher.get("network")
    if not isinstance(name, str) or not name.strip():
        raise ValidationError("teacher.network: expected the label of a stored behavior "
                              "network")
    network = kb.load(name)  # NotFoundError: 404
    if network.kind != "network":
        raise ValidationError(f"teacher.network: {name!r} is a {network.kind}, not a behavior "
                              "network")
    scenario = scenario_from(teacher.get("world", "arena"), "teacher.world")
    seed = seed_from(teacher.get("seed", 0), "teacher.seed")
    max_time = teacher.get("max_time", DEFAULT_TEACHER_TIME)
    if isinstance(max_time, bool) or not isinstance(max_time, (int, float)) or max_time <= 0:
        raise ValidationError("teacher.max_time: expected a positive number of sim seconds")
    episode, reproduces = learn_from_robot(network, scenario, label.strip(), seed,
                                           min(float(max_time), MAX_TEACHER_TIME))
    kb.save(episode.network)
    out = episode.learned.to_dict()
    out.update(trace=episode.trace, reproduces=reproduces, teacher_status=episode.status,
               sim_time=round(episode.sim_time, 2),
               teacher_transcript=episode.transcript)
    return out

_EXAMPLE = {
    "label": "deliver the box",
    "trace": {"dt": 1.0, "frames": [
        {"t": 0, "effects": {"Track(light-green)": True},
         "params": {"Track(light-green)": {"angle": 90, "distance": 0.4}}, "salient": True},
        {"t": 1, "effects": {"Track(light-green)": True, "PickUp(box)": True}, "salient": True},
    ]},
    "min_duration": 0.5,
}


@router.post("/networks", dependencies=[Writer], responses=errors(401, 409, 422),
             summary="Learn a behavior network from one demonstration and store it",
             description=f"Body: `{{\"label\", \"trace\": TRACE, \"epsilon\" (default "
                         f"{DEFAULT_EPSILON:g} s), \"min_duration\" (default "
                         f"{DEFAULT_MIN_DURATION:g} s), \"max_distance\" (default "
                         f"{DEFAULT_MAX_DISTANCE:g} m)}}`. Answers the network; `dropped` lists "
                         "what the off-line filter removed and why.")
def post_network(kb: KB, body: Annotated[NetworkRequest,
                                          Body(examples=[_EXAMPLE, _TEACHER_EXAMPLE])]) -> dict:
    given = plain(body)
    if body.teacher is not None:
        if body.trace is not None:
            raise ValidationError("teacher: give a trace or a teacher, not both")
        return _from_teacher(kb, given)
    if body.trace is None:
        raise ValidationError("trace: missing (or give a 'teacher' instead)")
    learned = learn_network(given["trace"], body.label, body.epsilon, body.min_duration,
                            body.max_distance, max_nodes=MAX_NETWORK_NODES)
    kb.save(learned.network)
    return learned.to_dict()
