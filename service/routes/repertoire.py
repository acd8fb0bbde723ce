"""``GET /repertoire?q=TEXT``: label lookup across every kind (seed 000 section III)."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse

from reasoning.repertoire import cached_repertoire, lookup, lookup_in
from service.fastpath import answer, documented, lane, query
from service.openapi import RepertoireMatch, errors

#: matched before the other routers: routes are tried in order, and a hot read should not pay for
#: trying some thirty others first (docs/performance.md, "A fast service")
ORDER = 12

router = APIRouter(tags=["repertoire"])


@router.get("/repertoire", summary="Find activities by natural-language label",
            responses={200: {"model": list[RepertoireMatch]},
                       **errors(422, e422="q missing, or limit not in 1..50")},
            openapi_extra=documented(
                {"name": "q", "required": True, "description": "e.g. 'patrol the lab'",
                 "schema": {"type": "string"}},
                {"name": "limit", "description": "at most this many matches",
                 "schema": {"type": "integer", "minimum": 1, "maximum": 50, "default": 5}}))
async def get_repertoire(request: Request) -> JSONResponse:
    """Best first: an exact (case/article-insensitive) match scores 1.0, near misses less."""
    # the parameters and the KB read by hand: FastAPI's resolution of them costs more than the
    # lookup (service/fastpath.py)
    params = request.query_params
    q, limit = query(params, "q"), query(params, "limit", 5, minimum=1, maximum=50)
    kb = request.app.state.kb
    return await answer(request, lambda: repertoire_now(kb, params),
                        lambda: [m.to_dict() for m in lookup(kb, q, limit=limit)])


@lane("/repertoire")
def repertoire_now(kb, params) -> list | None:
    """The answer from the cached repertoire, or None when it is not built or not current."""
    q, limit = query(params, "q"), query(params, "limit", 5, minimum=1, maximum=50)
    rep = cached_repertoire(kb)
    return None if rep is None else [m.to_dict() for m in lookup_in(rep, q, limit)]
