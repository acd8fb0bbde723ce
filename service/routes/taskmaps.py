"""Task maps learned from one demonstration (seed 001): ``POST /taskmaps`` and
``POST /taskmaps/{label}/plan``. Thin: the bodies' shapes are ``service/schemas.py``'s, the algorithms (and what
needs the demonstration as a whole: unknown zones, an object in two zones) ``reasoning/``'s."""

from __future__ import annotations

from fastapi import APIRouter

from kb.structures import TaskMap, zones_from_dict
from ontology.errors import ValidationError
from reasoning.execution_map import plan
from reasoning.task_map import learn_from_json
from service.limits import MAX_STATE_OBJECTS, MAX_TASKMAP_STEPS
from service.openapi import errors
from service.deps import KB, Writer
from service.schemas import PlanOut, PlanRequest, TaskMapOut, TaskMapRequest, plain

router = APIRouter(tags=["taskmaps"])


def _public(tm: TaskMap) -> dict:
    out = tm.to_dict()
    return {"label": out["label"], "kind": out["kind"], "steps": out["steps"],
            "final": out["final"], "initial": out["initial"]}


def check_size(tm: TaskMap) -> None:
    """A learned map within the limits that only learning reveals (``service/limits.py``):
    each snapshot is bounded, but many snapshots can make many steps, and a final state put
    together from snapshots of one zone each can hold more objects than any one of them."""
    if len(tm.steps) > MAX_TASKMAP_STEPS:
        raise ValidationError(f"snapshots: at most {MAX_TASKMAP_STEPS} steps allowed in a task "
                              f"map, the demonstration makes {len(tm.steps)}")
    final = sum(len(z.objects) for z in tm.final.values())
    if final > MAX_STATE_OBJECTS:
        raise ValidationError(f"snapshots: at most {MAX_STATE_OBJECTS} objects allowed in a "
                              f"task map's final state, the demonstration leaves {final}")


@router.post("/taskmaps", dependencies=[Writer], responses={200: {"model": TaskMapOut}, **errors(401, 409, 422)}, summary="Learn and store a task map from one "
             "demonstration (seed 001 section III)")
def learn(kb: KB, body: TaskMapRequest) -> dict:
    given = plain(body)
    tm = learn_from_json(given["label"], given["snapshots"])
    check_size(tm)
    kb.save(tm)
    return _public(tm)


@router.post("/taskmaps/{label}/plan", responses={200: {"model": PlanOut}, **errors(404, 422)}, summary="The execution map from an observed initial "
             "state (seed 001 section IV); changes nothing")
def plan_execution(label: str, kb: KB, body: PlanRequest) -> dict:
    initial = zones_from_dict(plain(body)["initial"], "initial")
    tm = kb.load(label, kind="taskmap")
    em = plan(tm, initial)
    return em.to_dict()
