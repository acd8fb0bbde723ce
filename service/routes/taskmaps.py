"""Task maps learned from one demonstration (seed 001): ``POST /taskmaps`` and
``POST /taskmaps/{label}/plan``. Thin: the bodies' shapes are ``service/schemas.py``'s, the algorithms (and what
needs the demonstration as a whole: unknown zones, an object in two zones) ``reasoning/``'s."""

from __future__ import annotations

from fastapi import APIRouter

from kb.structures import TaskMap, zones_from_dict
from reasoning.execution_map import plan
from reasoning.task_map import learn_from_json
from service.openapi import errors
from service.deps import KB, Writer
from service.schemas import PlanOut, PlanRequest, TaskMapOut, TaskMapRequest, plain

router = APIRouter(tags=["taskmaps"])


def _public(tm: TaskMap) -> dict:
    out = tm.to_dict()
    return {"label": out["label"], "kind": out["kind"], "steps": out["steps"],
            "final": out["final"], "initial": out["initial"]}


@router.post("/taskmaps", dependencies=[Writer], responses={200: {"model": TaskMapOut}, **errors(401, 409, 422)}, summary="Learn and store a task map from one "
             "demonstration (seed 001 section III)")
def learn(kb: KB, body: TaskMapRequest) -> dict:
    given = plain(body)
    tm = learn_from_json(given["label"], given["snapshots"])
    kb.save(tm)
    return _public(tm)


@router.post("/taskmaps/{label}/plan", responses={200: {"model": PlanOut}, **errors(404, 422)}, summary="The execution map from an observed initial "
             "state (seed 001 section IV); changes nothing")
def plan_execution(label: str, kb: KB, body: PlanRequest) -> dict:
    initial = zones_from_dict(plain(body)["initial"], "initial")
    tm = kb.load(label, kind="taskmap")
    em = plan(tm, initial)
    return em.to_dict()
