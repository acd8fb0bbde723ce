"""``POST /run``: run a stored activity (or a primitive behavior) on the simulated robot.

Body: ``{"activity": LABEL, "world": BUILT_IN_NAME or SCENARIO (default "lab"), "max_time":
SIM_SECONDS (default 300; more than 600 is capped to 600), "params": {...} (optional, for a behavior),
"picture": true (optional)}``. Answer: ``{"status": "success" | "fail" | "timeout",
"sim_time", "transcript": [EVENT]}``, plus ``"picture"`` (a top-down PNG of the robot's
path as a ``data:image/png;base64,...`` URL) when asked for.
The simulation is :func:`sim.runner.run`; the body's shape is
:class:`service.schemas.RunRequest` (the world is passed on as the client gave it, for
``sim/scenario.py`` to read). It reads the
KB and changes nothing in it, so it needs no token; the sim-time cap bounds its cost.
"""

from __future__ import annotations

import base64
from typing import Annotated

from fastapi import APIRouter, Body

from service.openapi import RunOut, errors
from service.schemas import RunRequest, plain
from service.deps import KB
from sim.picture import path_image, png_bytes
from sim.runner import DEFAULT_MAX_TIME, MAX_TIME_CAP, run

router = APIRouter(tags=["run"])

_EXAMPLE = {"activity": "give the QRIO tour",
            "world": {"world": "lab", "people": [{"name": "Kevin", "at": [10.3, 2.3],
                                                  "from": 0, "talk": 5}]},
            "max_time": 120}


@router.post("/run", summary="Run an activity in a simulated world, headless",
             responses={200: {"model": RunOut}, **errors(404, 422)},
             description=f"`max_time` defaults to {DEFAULT_MAX_TIME:g} and is capped at "
                         f"{MAX_TIME_CAP:g} sim seconds (the answer's `max_time` is the limit "
                         "used); an activity still running then ends with status `timeout`. "
                         "Unknown activity: 404; bad world or max_time: 422.")
def post_run(kb: KB, body: Annotated[RunRequest, Body(examples=[_EXAMPLE])]) -> dict:
    given = plain(body)
    world = given.get("world", "lab")
    result = run(kb, body.activity, world, body.max_time, params=body.params or {})
    out = result.to_dict()
    if body.picture:
        png = png_bytes(path_image(result))
        out["picture"] = "data:image/png;base64," + base64.b64encode(png).decode()
    return out
