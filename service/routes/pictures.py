"""Pictures of stored structures: ``GET /pictures/activities/{label}`` and
``GET /pictures/graphs/{name}`` answer SVG (``?format=svg``, the default) or PNG
(``?format=png``), drawn by ``sim.pictures.structure`` (Graphviz's ``dot`` layout).

An activity's picture may be of an earlier version (``?version=N``, the numbers of
``GET /activities/{label}/versions``); a task graph's may highlight an inferred path
(``?highlight=Reach,Take,Release``). The console's Browse tab shows these pictures. Reading
only, so no token.
"""

from __future__ import annotations

from typing import Literal, Optional

from fastapi import APIRouter, Query, Response

from ontology.errors import ValidationError
from service.deps import KB
from service.openapi import errors
from sim.pictures.structure import structure_bytes

router = APIRouter(tags=["pictures"])

MEDIA = {"svg": "image/svg+xml", "png": "image/png"}
PICTURE = {200: {"content": {m: {} for m in MEDIA.values()},
                 "description": "the picture, SVG or PNG by `format`"}}
Format = Query("svg", description="svg or png")


def _picture(structure, fmt: str, highlight: list[str] | None = None) -> Response:
    if fmt not in MEDIA:
        raise ValidationError(f"format: expected svg or png, got {fmt!r}")
    return Response(structure_bytes(structure, fmt, highlight), media_type=MEDIA[fmt],
                    headers={"Cache-Control": "no-cache"})


@router.get("/pictures/activities/{label:path}", summary="A stored activity drawn as a graph",
            response_class=Response, responses={**PICTURE, **errors(404, 422)})
def activity_picture(label: str, kb: KB, format: Literal["svg", "png"] = Format,
                     version: Optional[int] = Query(None, ge=1, description="an earlier "
                                                    "version's number")) -> Response:
    structure = kb.load(label) if version is None else kb.load_version(label, version)
    return _picture(structure, format)


@router.get("/pictures/graphs/{name}", summary="A task graph drawn with its weights",
            response_class=Response, responses={**PICTURE, **errors(404, 422)})
def graph_picture(name: str, kb: KB, format: Literal["svg", "png"] = Format,
                  highlight: Optional[str] = Query(None, description="a path to draw in red: "
                                                   "activity classes, comma-separated")
                  ) -> Response:
    graph = kb.load(name, kind="graph")
    path = [v.strip() for v in highlight.split(",")] if highlight else None
    return _picture(graph, format, path)
