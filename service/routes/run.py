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

With ``Accept: text/event-stream`` the run streams as it goes (``service/live_run.py``: the
EVENTs as they happen, the robot's place, the result last) and ``DELETE /run/{ID}`` stops it.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Request, Response
from fastapi.responses import StreamingResponse

from service.openapi import RunOut, errors
from service.schemas import RunRequest, plain
from service.deps import KB
from sim.pictures import data_url
from sim.pictures.path import path_bytes
from service.live_run import LiveRun, running, stop_run
from sim.runner import DEFAULT_MAX_TIME, MAX_TIME_CAP, check_max_time, run
from sim.scenario import scenario_from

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
                         "Unknown activity: 404; bad world or max_time: 422. With "
                         "`Accept: text/event-stream` the run streams as Server-Sent Events: "
                         "`run` (its id and map), each EVENT as it happens (unnamed), "
                         "`progress` (`t`, `x`, `y` every half sim second), `result` last; "
                         "`DELETE /run/{id}` stops it.")
def post_run(kb: KB, request: Request,
             body: Annotated[RunRequest, Body(examples=[_EXAMPLE])]):
    given = plain(body)
    label, picture = body.activity, body.picture
    params = body.params or {}
    world = given.get("world", "lab")

    def answer(result) -> dict:
        out = result.to_dict()
        if picture:
            out["picture"] = data_url(path_bytes(result, "png"))
        return out

    if "text/event-stream" in request.headers.get("accept", ""):
        return _stream(kb, label, world, body.max_time, params, answer)
    return answer(run(kb, label, world, body.max_time, params=params))


def _stream(kb, label, world, max_time, params, answer) -> StreamingResponse:
    """The run as Server-Sent Events; a bad label, world or time fails before the stream."""
    limit = check_max_time(max_time)
    scenario = scenario_from(world)
    d = scenario.to_dict()
    head = {"activity": label, "max_time": limit,
            "world": {k: d.get(k) for k in ("world", "locations", "obstacles", "people",
                                             "targets", "robot")}}
    live = LiveRun(lambda **watch: run(kb, label, scenario, limit, params=params, **watch),
                   answer, head).start()
    return StreamingResponse(live.stream(), media_type="text/event-stream",
                             headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no",
                                      "X-Run": live.id})


@router.get("/run", summary="The ids of the runs streaming now")
def list_runs() -> list[str]:
    return running()


@router.delete("/run/{run_id}", status_code=204, responses=errors(404),
               summary="Stop a run that is streaming (its result then has reason 'stopped')")
def delete_run(run_id: str) -> Response:
    stop_run(run_id)
    return Response(status_code=204)
