"""``POST /run``: run a stored activity (or a primitive behavior) on the simulated robot.

Body: ``{"activity": LABEL, "world": BUILT_IN_NAME or SCENARIO (default "lab"), "max_time":
SIM_SECONDS (default 300; more than 600 is capped to 600), "params": {...} (optional, for a behavior),
"picture": true (optional)}``. Answer: ``{"status": "success" | "fail" | "timeout",
"sim_time", "transcript": [EVENT]}``, plus ``"picture"`` (a top-down PNG of the robot's
path as a ``data:image/png;base64,...`` URL) when asked for.
The simulation is :func:`sim.runner.run`; this route only checks the envelope. It reads the
KB and changes nothing in it, so it needs no token; the sim-time cap bounds its cost.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Body

from ontology.errors import ValidationError
from service.openapi import errors
from service.deps import KB
from sim.pictures import data_url
from sim.pictures.path import path_bytes
from sim.runner import DEFAULT_MAX_TIME, MAX_TIME_CAP, run

router = APIRouter(tags=["run"])

_EXAMPLE = {"activity": "give the QRIO tour",
            "world": {"world": "lab", "people": [{"name": "Kevin", "at": [10.3, 2.3],
                                                  "from": 0, "talk": 5}]},
            "max_time": 120}
FIELDS = ("activity", "world", "max_time", "params", "picture")


@router.post("/run", summary="Run an activity in a simulated world, headless",
             responses=errors(404, 422),
             description=f"`max_time` defaults to {DEFAULT_MAX_TIME:g} and is capped at "
                         f"{MAX_TIME_CAP:g} sim seconds (the answer's `max_time` is the limit "
                         "used); an activity still running then ends with status `timeout`. "
                         "Unknown activity: 404; bad world or max_time: 422.")
def post_run(kb: KB, body: Any = Body(..., examples=[_EXAMPLE])) -> dict:
    if not isinstance(body, dict):
        raise ValidationError(f"body: expected an object with 'activity', got "
                              f"{type(body).__name__}")
    unknown = [k for k in body if k not in FIELDS]
    if unknown:
        raise ValidationError(f"{unknown[0]}: unknown field (fields: {', '.join(FIELDS)})")
    label = body.get("activity")
    if label is None:
        raise ValidationError("activity: missing")
    if not isinstance(label, str) or not label.strip():
        raise ValidationError("activity: expected a non-empty label")
    params = body.get("params") or {}
    if not isinstance(params, dict):
        raise ValidationError("params: expected an object")
    picture = body.get("picture", False)
    if not isinstance(picture, bool):
        raise ValidationError("picture: expected true or false")
    result = run(kb, label, body.get("world", "lab"), body.get("max_time"), params=params)
    out = result.to_dict()
    if picture:
        out["picture"] = data_url(path_bytes(result, "png"))
    return out
