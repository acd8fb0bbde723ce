"""``GET /repertoire?q=TEXT``: label lookup across every kind (seed 000 section III)."""

from __future__ import annotations

from fastapi import APIRouter, Query, Request

from reasoning.repertoire import cached_repertoire, lookup, lookup_in
from service.fastpath import answer
from service.deps import KB
from service.openapi import RepertoireMatch, errors

router = APIRouter(tags=["repertoire"])


@router.get("/repertoire", summary="Find activities by natural-language label",
            responses={200: {"model": list[RepertoireMatch]},
                       **errors(422, e422="q missing, or limit not in 1..50")})
async def get_repertoire(request: Request, kb: KB,
                         q: str = Query(..., description="e.g. 'patrol the lab'"),
                         limit: int = Query(5, ge=1, le=50)) -> list[dict]:
    """Best first: an exact (case/article-insensitive) match scores 1.0, near misses less."""
    def fast():
        rep = cached_repertoire(kb)
        return None if rep is None else [m.to_dict() for m in lookup_in(rep, q, limit)]
    return await answer(request, fast, lambda: [m.to_dict() for m in lookup(kb, q, limit=limit)])
