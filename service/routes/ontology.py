"""The TBox as seen by clients: ``GET /ontology/classes/{name}`` and ``GET /similarity``."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse

from reasoning import similarity, taxonomy
from reasoning.similarity import similarity_in
from reasoning.taxonomy import cached_taxonomy
from service.fastpath import answer, documented, lane, query
from service.deps import KB
from service.openapi import ClassOut, SimilarityOut, errors

#: matched before the other routers: routes are tried in order, and /similarity is a hot read should not pay for
#: trying some thirty others first (docs/performance.md, "A fast service")
ORDER = 11

router = APIRouter(tags=["ontology"])


@router.get("/similarity", summary="Wu-Palmer similarity of two classes (seed 003 eq. 1)",
            responses={200: {"model": SimilarityOut},
                       **errors(404, 422, e404="a or b names no class",
                                e422="a or b missing")},
            openapi_extra=documented(
                {"name": "a", "required": True, "description": "a class name, e.g. Sweep",
                 "schema": {"type": "string"}},
                {"name": "b", "required": True, "description": "a class name, e.g. Wipe",
                 "schema": {"type": "string"}}))
async def get_similarity(request: Request) -> JSONResponse:
    # the parameters and the KB read by hand: FastAPI's resolution of them costs more than the
    # lookup (service/fastpath.py)
    params = request.query_params
    a, b = query(params, "a"), query(params, "b")
    kb = request.app.state.kb
    return await answer(request, lambda: similarity_now(kb, params),
                        lambda: similarity(kb, a, b).to_dict())


@lane("/similarity")
def similarity_now(kb, params) -> dict | None:
    """The answer from the cached taxonomy, or None when it is not built or not current."""
    a, b = query(params, "a"), query(params, "b")
    tax = cached_taxonomy(kb)
    return None if tax is None else similarity_in(tax, a, b).to_dict()


@router.get("/ontology/classes/{name}", summary="A class with its place in the taxonomy",
            responses={200: {"model": ClassOut},
                       **errors(404, 422, e404="no class of that name (the detail suggests "
                                               "near names)")})
def get_class(name: str, kb: KB) -> dict:
    """Parents, children, siblings and depth (edges below its root, seed 003 eq. 1)."""
    info = kb.class_info(name)
    tax = taxonomy(kb)
    return {"name": info.name, "iri": info.iri, "label": info.label, "comment": info.comment,
            "parents": list(tax.parents[info.name]), "children": list(tax.children[info.name]),
            "siblings": list(tax.siblings(info.name)), "depth": tax.depth[info.name],
            "root": tax.root_of(info.name)}
