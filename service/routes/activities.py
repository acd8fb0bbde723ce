"""Stored activities: ``GET /activities``, ``GET/DELETE /activities/{label}``."""

from __future__ import annotations

from fastapi import APIRouter, Response

from kb.structures import PUBLIC_KIND
from service.deps import KB, Writer
from service.openapi import ActivityOut, ActivitySummary, errors

router = APIRouter(tags=["activities"])


@router.get("/activities", summary="Every stored activity (label and kind)",
            responses={200: {"model": list[ActivitySummary]}})
def list_activities(kb: KB) -> list[dict]:
    return [{"label": a.label, "kind": PUBLIC_KIND.get(a.kind, a.kind), "iri": a.iri}
            for a in kb.structures() if a.kind != "graph"]


@router.get("/activities/{label:path}", summary="A stored activity with its structure",
            responses={200: {"model": ActivityOut}, **errors(404, 422)})
def get_activity(label: str, kb: KB) -> dict:
    structure = kb.load(label)
    return structure.to_dict()


@router.delete("/activities/{label:path}", status_code=204, dependencies=[Writer],
               summary="Forget a stored activity", responses=errors(401, 404, 422))
def delete_activity(label: str, kb: KB) -> Response:
    kb.load(label)  # 404 names the label when there is none
    kb.delete(label)
    return Response(status_code=204)
