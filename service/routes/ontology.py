"""The TBox as seen by clients: ``GET /ontology/classes/{name}`` and ``GET /similarity``."""

from __future__ import annotations

from fastapi import APIRouter, Query, Request

from reasoning import similarity, taxonomy
from reasoning.similarity import similarity_in
from reasoning.taxonomy import cached_taxonomy
from service.fastpath import answer
from service.deps import KB
from service.openapi import ClassOut, SimilarityOut, errors

router = APIRouter(tags=["ontology"])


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


@router.get("/similarity", summary="Wu-Palmer similarity of two classes (seed 003 eq. 1)",
            responses={200: {"model": SimilarityOut},
                       **errors(404, 422, e404="a or b names no class",
                                e422="a or b missing")})
async def get_similarity(request: Request, kb: KB,
                         a: str = Query(..., description="a class name, e.g. Sweep"),
                         b: str = Query(..., description="a class name, e.g. Wipe")) -> dict:
    def fast():
        tax = cached_taxonomy(kb)
        return None if tax is None else similarity_in(tax, a, b).to_dict()
    return await answer(request, fast, lambda: similarity(kb, a, b).to_dict())
