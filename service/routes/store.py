"""The SPARQL 1.1 Graph Store HTTP Protocol at ``/store``: one graph read or written whole.

``?graph=IRI`` names a graph, ``?default`` the default graph (what an update without ``GRAPH``
writes). ``GET`` answers Turtle (or N-Triples, RDF/XML, N-Quads-free formats by ``Accept``);
``PUT`` replaces the graph with the body, ``POST`` merges the body into it, ``DELETE`` removes
it. Writes need the bearer token, are atomic, and are refused with 400 (naming the line) when
the body is not well-formed RDF, so nothing is half-written. taskkb's own bookkeeping graph
(``kb:meta``) is not writable here. A structure's graph (``?graph=<root IRI>``) can be read
and written like any other; a write that breaks it shows up in ``taskkb validate``.
"""

from __future__ import annotations

import pyoxigraph as ox
from fastapi import APIRouter, HTTPException, Request, Response
from starlette.concurrency import run_in_threadpool

from kb.store import META_GRAPH
from ontology.errors import NotFoundError, SparqlError
from service.deps import KB, require_token
from service.routes.sparql import _body, negotiate

router = APIRouter(tags=["sparql"])

#: what a graph can be answered as: (Accept range, format name, media type answered)
OFFERS = [("text/turtle", "turtle", "text/turtle; charset=utf-8"),
          ("application/n-triples", "nt", "application/n-triples"),
          ("application/rdf+xml", "xml", "application/rdf+xml"),
          ("application/ld+json", "json-ld", "application/ld+json"),
          ("text/plain", "nt", "application/n-triples")]
#: what a body may be
READS = {"text/turtle", "application/n-triples", "application/rdf+xml", "application/x-turtle",
         "text/plain", "application/ld+json"}

_PARAMS = [{"name": "graph", "in": "query", "required": False, "schema": {"type": "string"},
            "description": "the IRI of the graph"},
           {"name": "default", "in": "query", "required": False,
            "schema": {"type": "string"}, "description": "present: the default graph"}]
_ERROR = {"content": {"application/json": {"schema": {
    "type": "object", "properties": {"detail": {"type": "string"}}, "required": ["detail"]}}}}
_RESPONSES = {400: {"description": "no graph named, or a malformed body", **_ERROR},
              401: {"description": "a write without the bearer token", **_ERROR},
              404: {"description": "no such graph", **_ERROR},
              406: {"description": "no format the `Accept` header allows", **_ERROR},
              415: {"description": "a body that is not an RDF format", **_ERROR}}


def _graph(request: Request) -> str | None:
    params = request.query_params
    graphs = params.getlist("graph")
    if "default" in params and graphs:
        raise SparqlError("give either ?graph=IRI or ?default, not both")
    if "default" in params:
        return None
    if len(graphs) != 1 or not graphs[0].strip():
        raise SparqlError("name the graph: ?graph=IRI (or ?default for the default graph)")
    iri = graphs[0].strip()
    if any(c in iri for c in '<>" {}|^`\\') or ":" not in iri:
        raise SparqlError(f"graph: {iri!r} is not an absolute IRI")
    return iri


def _writable(graph: str | None) -> None:
    if graph == META_GRAPH:
        raise SparqlError(f"graph <{META_GRAPH}> is taskkb's bookkeeping; it is read-only here")


async def _rdf_body(request: Request) -> tuple[bytes, str]:
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype not in READS:
        raise HTTPException(415, f"Content-Type: {ctype or 'none'!r} is not an RDF format "
                                 "this store reads (text/turtle, application/n-triples, "
                                 "application/rdf+xml, application/ld+json)")
    media = {"application/x-turtle": "text/turtle",
             "text/plain": "application/n-triples"}.get(ctype, ctype)
    return await _body(request), media


@router.get("/store", summary="Graph Store Protocol: read one graph",
            responses=_RESPONSES, response_class=Response, openapi_extra={"parameters": _PARAMS})
async def store_get(request: Request, kb: KB) -> Response:
    graph = _graph(request)
    _fmt, media = negotiate(request.headers.get("accept", ""), OFFERS, "graph")
    data = await run_in_threadpool(kb.graph_bytes, graph)
    mime = media.split(";")[0]
    if mime != "application/n-triples":
        triples = ox.parse(data, format=ox.RdfFormat.N_TRIPLES)
        data = ox.serialize(triples, format=ox.RdfFormat.from_media_type(mime))
    return Response(data, media_type=media)


async def _write(request: Request, kb, verb: str) -> Response:
    require_token(request)
    graph = _graph(request)
    _writable(graph)
    body, media = await _rdf_body(request)
    method = kb.graph_put if verb == "put" else kb.graph_post
    existed = await run_in_threadpool(method, graph, body, media)
    return Response(status_code=204 if existed else 201)


@router.put("/store", summary="Graph Store Protocol: replace one graph (needs the token)",
            responses=_RESPONSES, response_class=Response, status_code=204,
            openapi_extra={"parameters": _PARAMS})
async def store_put(request: Request, kb: KB) -> Response:
    return await _write(request, kb, "put")


@router.post("/store", summary="Graph Store Protocol: merge into one graph (needs the token)",
             responses=_RESPONSES, response_class=Response, status_code=204,
             openapi_extra={"parameters": _PARAMS})
async def store_post(request: Request, kb: KB) -> Response:
    return await _write(request, kb, "post")


@router.delete("/store", summary="Graph Store Protocol: remove one graph (needs the token)",
               responses=_RESPONSES, response_class=Response, status_code=204,
               openapi_extra={"parameters": _PARAMS})
async def store_delete(request: Request, kb: KB) -> Response:
    require_token(request)
    graph = _graph(request)
    _writable(graph)
    if not await run_in_threadpool(kb.graph_delete, graph):
        raise NotFoundError(f"no graph <{graph}> in the KB")
    return Response(status_code=204)
