"""Task maps learned from one demonstration (seed 001): ``POST /taskmaps`` and
``POST /taskmaps/{label}/plan``. Thin: validation and algorithms live in ``reasoning/``."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Body

from kb.structures import TaskMap, _kind, zones_from_dict
from ontology.errors import ValidationError
from reasoning.execution_map import plan
from reasoning.task_map import learn_from_json
from service.openapi import errors
from service.deps import KB, Writer

router = APIRouter(tags=["taskmaps"])


def _body(body: Any, *keys: str) -> dict:
    if not isinstance(body, dict):
        raise ValidationError(f"body: expected a JSON object, got {_kind(body)}")
    for key in keys:
        if key not in body:
            raise ValidationError(f"{key}: missing")
    return body


def _public(tm: TaskMap) -> dict:
    out = tm.to_dict()
    return {"label": out["label"], "kind": out["kind"], "steps": out["steps"],
            "final": out["final"], "initial": out["initial"]}


@router.post("/taskmaps", dependencies=[Writer], responses=errors(401, 409, 422), summary="Learn and store a task map from one "
             "demonstration (seed 001 section III)")
def learn(kb: KB, body: Any = Body(...)) -> dict:
    body = _body(body, "label", "snapshots")
    tm = learn_from_json(body["label"], body["snapshots"])
    kb.save(tm)
    return _public(tm)


@router.post("/taskmaps/{label}/plan", responses=errors(404, 422), summary="The execution map from an observed initial "
             "state (seed 001 section IV); changes nothing")
def plan_execution(label: str, kb: KB, body: Any = Body(...)) -> dict:
    body = _body(body, "initial")
    initial = zones_from_dict(body["initial"], "initial")
    tm = kb.load(label, kind="taskmap")
    em = plan(tm, initial)
    return em.to_dict()
