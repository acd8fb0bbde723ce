"""The web console (issue 6 part 3): ``GET /`` serves the page, ``GET /console/{file}`` its
static files, ``GET /console/api/worlds/{name}`` a built-in world's map for the Teach tab.

The console is plain HTML/CSS/JavaScript in ``service/console/`` (no build step, no framework,
nothing fetched from elsewhere); it talks to the same public endpoints as any other client.
Only the files listed in that folder are served: the file name is looked up in a fixed set,
so no path (``../``, ``%2e%2e``, a subfolder) can reach anything else. Everything here is
read-only, so nothing needs the token.

The tabs follow the seeds where they have a user interface: Teach is seed 000's dialog with the
"come here" grounding (section V-A; a map click gives [x, y], grounded by the service to the
nearest label), Infer is seed 003's request form (fig. 5: key and stop activity, then one
choice per variable from its candidates). The rest (the drawings, the run view, the SPARQL box)
the seeds leave open; the readings chosen are in ``docs/service.md``, "Web console".
"""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import FileResponse

from ontology.errors import NotFoundError
from service.openapi import errors
from sim import worlds
from sim.scenario import scenario_from

router = APIRouter(tags=["console"])

FOLDER = Path(__file__).resolve().parent.parent / "console"
TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
         ".css": "text/css; charset=utf-8"}


def _files() -> dict[str, Path]:
    return {p.name: p for p in FOLDER.iterdir() if p.is_file() and p.suffix in TYPES}


@router.get("/", include_in_schema=False)
def index() -> FileResponse:
    return console_file("index.html")


@router.get("/console/api/worlds", summary="The built-in worlds' names (for the console)")
def world_names() -> list[str]:
    return sorted(worlds.names())


@router.get("/console/api/worlds/{name}",
            summary="A built-in world's map: locations, obstacles, robot, targets, people",
            responses=errors(404, e404="no built-in world of that name"))
def world_map(name: str) -> dict:
    if name not in worlds.names():
        raise NotFoundError(f"name: {name!r} is not a built-in world (built-in: "
                            f"{', '.join(worlds.names())})")
    sc = scenario_from(name, "name")
    d = sc.to_dict()
    return {"world": name, "locations": d["locations"], "obstacles": d["obstacles"],
            "robot": d["robot"], "targets": d["targets"],
            "people": [{"name": p["name"], "at": p["at"]} for p in d["people"]]}


@router.get("/console/{file}", include_in_schema=False)
def console_file(file: str) -> FileResponse:
    path = _files().get(file)
    if path is None:
        raise NotFoundError(f"file: {file!r} is not a console file")
    return FileResponse(path, media_type=TYPES[path.suffix],
                        headers={"Cache-Control": "no-cache"})
