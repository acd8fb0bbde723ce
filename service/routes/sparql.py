"""The SPARQL 1.1 Protocol endpoint: ``GET /sparql`` and ``POST /sparql`` (issue 6, part 1).

Follows the W3C SPARQL 1.1 Protocol (query and update operations) over the embedded store:

* query by ``GET /sparql?query=...``, by ``POST`` with an ``application/x-www-form-urlencoded``
  body (``query=...``) or with an ``application/sparql-query`` body;
* update by ``POST`` with ``update=...`` (form) or an ``application/sparql-update`` body; an
  update needs ``Authorization: Bearer <token>`` when the service has a token (401 without)
  and answers 204;
* SELECT/ASK results as ``application/sparql-results+json`` (default), ``+xml``, ``text/csv``
  or ``text/tab-separated-values``; CONSTRUCT/DESCRIBE as ``text/turtle`` (default),
  ``application/rdf+xml``, ``application/n-triples`` or ``application/ld+json`` -- chosen by
  ``Accept`` (q-values honoured, ties go to the order above); nothing acceptable: 406;
* ``GET /sparql`` without ``query``: the SPARQL 1.1 Service Description (Turtle, or another
  RDF format by ``Accept``).

Readings chosen (docs/service.md has the user's view):

* errors are ``{"detail": ...}`` like every other endpoint; a malformed query is 400 with the
  parser's line and column (``ontology.errors.SparqlError``), a protocol mistake (no query, two
  queries, an update sent as a query, dataset parameters) is 400 too, a body other than the
  three protocol media types 415, a body over :data:`MAX_BODY` bytes 413;
* ``SERVICE`` and ``LOAD`` are refused with 400: they would make the server fetch another
  resource (any URL) on a client's behalf;
* a query without a dataset of its own sees the union of all graphs; ``FROM``/``FROM NAMED``,
  ``default-graph-uri``/``named-graph-uri`` on queries and ``using-graph-uri``/
  ``using-named-graph-uri`` on updates keep the protocol's meaning (docs/service.md);
* answers are serialised by the engine (Oxigraph's SPARQL results and RDF writers), not here;
* the per-query time limit is ``app.state.sparql_timeout`` (``create_app(sparql_timeout=)``,
  ``taskkb serve --sparql-timeout``, else ``$TASKKB_SPARQL_TIMEOUT``, else 10 s); a ``timeout``
  parameter (seconds) may lower it for one request, never raise it. The KB's store process
  stops a query past it and frees its CPU, and the answer is 503 with a ``detail`` saying so
  -- 503 because the request may well be right and succeed on a less loaded server;
* evaluation runs in the thread pool (``run_in_threadpool``), so the event loop keeps
  answering other requests while a query runs; requests that need the KB wait for its lock,
  at most the time limit;
* an update that would break a stored structure (``ontology/shapes.ttl``) is refused with 422
  naming the structure and the shapes, and nothing changes: it first runs on a scratch
  in-memory Oxigraph store holding the graphs it can reach, and each structure graph it
  changed is checked (``kb.validation.check_update``); an update that could reach more than
  ``GUARD_MAX_GRAPHS`` graphs is not checked;
* ASK as CSV/TSV (the specs define none) is the word ``true`` or ``false`` (Oxigraph's form).

The prefixes ``tk:``, ``kb:``, ``rdf:``, ``rdfs:``, ``owl:``, ``xsd:`` need no declaration.
"""

from __future__ import annotations

import os
import re
from urllib.parse import parse_qs

from fastapi import APIRouter, HTTPException, Request, Response
from rdflib import BNode, Graph, Literal, Namespace, URIRef
from rdflib.namespace import RDF, RDFS
from starlette.concurrency import run_in_threadpool

from kb import validation
from kb.sparql import query_form, strip_comments
from ontology.errors import SparqlError
from ontology.vocab import PREFIXES
from service.deps import KB, require_token

router = APIRouter(tags=["sparql"])

#: seconds a query may run unless the app or the request says less
DEFAULT_TIMEOUT = 10.0
#: the largest query or update body accepted, in bytes
MAX_BODY = 1_000_000

# (media type a client may ask for, serialisation, media type answered), in preference order
RESULT_TYPES = [
    ("application/sparql-results+json", "json", "application/sparql-results+json"),
    ("application/sparql-results+xml", "xml", "application/sparql-results+xml"),
    ("text/csv", "csv", "text/csv; charset=utf-8"),
    ("text/tab-separated-values", "tsv", "text/tab-separated-values; charset=utf-8"),
    ("application/json", "json", "application/sparql-results+json"),
    ("application/xml", "xml", "application/sparql-results+xml"),
    ("text/xml", "xml", "application/sparql-results+xml"),
]
GRAPH_TYPES = [
    ("text/turtle", "turtle", "text/turtle; charset=utf-8"),
    ("application/rdf+xml", "xml", "application/rdf+xml"),
    ("application/n-triples", "nt", "application/n-triples"),
    ("application/ld+json", "json-ld", "application/ld+json"),
    ("application/x-turtle", "turtle", "text/turtle; charset=utf-8"),
    ("application/turtle", "turtle", "text/turtle; charset=utf-8"),
    ("text/plain", "nt", "application/n-triples"),
    ("application/xml", "xml", "application/rdf+xml"),
]
# strings and IRIs blanked before looking for keywords, so "FROM" in a label is not one
_STRINGS_AND_IRIS = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r'|<[^<>"{}|^`\\\s]*>')
_REMOTE = re.compile(r"(?<![?$\w:.-])(SERVICE|LOAD)\b", re.IGNORECASE)
_QUERY_DATASET = ("default-graph-uri", "named-graph-uri")
_UPDATE_DATASET = ("using-graph-uri", "using-named-graph-uri")

SD = Namespace("http://www.w3.org/ns/sparql-service-description#")
FORMATS = Namespace("http://www.w3.org/ns/formats/")
VOID = Namespace("http://rdfs.org/ns/void#")

_ERROR = {"content": {"application/json": {"schema": {
    "type": "object", "properties": {"detail": {"type": "string"}}, "required": ["detail"]}}}}
_EXAMPLE_SELECT = {"head": {"vars": ["c"]}, "results": {"bindings": [
    {"c": {"type": "uri", "value": "http://taskkb.org/ontology#Sweep"}},
    {"c": {"type": "uri", "value": "http://taskkb.org/ontology#Wipe"}}]}}
_QUERY_RESPONSES = {
    200: {"description": "SELECT/ASK results or a CONSTRUCT/DESCRIBE graph, by `Accept`",
          "content": {
              "application/sparql-results+json": {"example": _EXAMPLE_SELECT},
              "application/sparql-results+xml": {"schema": {"type": "string"}},
              "text/csv": {"example": "c\r\nhttp://taskkb.org/ontology#Sweep\r\n"},
              "text/tab-separated-values": {"example": "?c\n<http://taskkb.org/ontology#Sweep>\n"},
              "text/turtle": {"example": "tk:Wipe rdfs:subClassOf tk:Clean ."},
              "application/rdf+xml": {"schema": {"type": "string"}},
              "application/n-triples": {"schema": {"type": "string"}},
              "application/ld+json": {"schema": {"type": "object"}}}},
    204: {"description": "an update was applied"},
    400: {"description": "malformed query (the detail names line and column) or a protocol "
                         "mistake (no query, an update sent as a query, ...)", **_ERROR},
    401: {"description": "an update without the bearer token", **_ERROR},
    406: {"description": "no result format the `Accept` header allows", **_ERROR},
    413: {"description": f"body larger than {MAX_BODY} bytes", **_ERROR},
    415: {"description": "a body that is not one of the protocol's media types", **_ERROR},
    503: {"description": "the query ran past its time limit and was stopped", **_ERROR},
}
# declared by hand (not as FastAPI parameters): the route reads them itself, so a protocol
# mistake answers 400 as the SPARQL protocol says, and the document shows no 422
_GET_PARAMS = [
    {"name": "query", "in": "query", "required": False, "schema": {"type": "string"},
     "description": "a SPARQL 1.1 query (SELECT, ASK, CONSTRUCT, DESCRIBE); the prefixes tk:, "
                    "kb:, rdf:, rdfs:, owl:, xsd: need no declaration",
     "example": "SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean }"},
    {"name": "timeout", "in": "query", "required": False, "schema": {"type": "number"},
     "description": "seconds; lowers the server's time limit for this query (never raises it)"},
]
_POST_BODY = {"parameters": [_GET_PARAMS[1]], "requestBody": {"required": True, "content": {
    "application/x-www-form-urlencoded": {"schema": {"type": "object", "properties": {
        "query": {"type": "string"}, "update": {"type": "string"},
        "timeout": {"type": "number"}}},
        "example": {"query": "SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean }"}},
    "application/sparql-query": {"schema": {"type": "string"},
                                 "example": "ASK { tk:Wipe rdfs:subClassOf tk:Clean }"},
    "application/sparql-update": {"schema": {"type": "string"},
                                  "example": 'INSERT DATA { kb:kevin a tk:Person ; '
                                             'rdfs:label "Kevin" }'},
}}}


# ------------------------------------------------------------------------------- routes
@router.get("/sparql", summary="SPARQL 1.1 query (or, without `query`, the service description)",
            description="Without `query`: the SPARQL 1.1 Service Description of this endpoint "
                        "(Turtle, or RDF/XML, N-Triples, JSON-LD by `Accept`).",
            responses={k: v for k, v in _QUERY_RESPONSES.items() if k not in (204, 401, 413, 415)},
            response_class=Response, openapi_extra={"parameters": _GET_PARAMS})
async def sparql_get(request: Request, kb: KB) -> Response:
    params = request.query_params
    if "update" in params:
        raise SparqlError("update: an update must be sent with POST (update=... or an "
                          "application/sparql-update body), not GET")
    queries = params.getlist("query")
    if not queries:
        return await run_in_threadpool(_service_description, request, kb)  # counts triples
    return await _query(request, kb, _one(queries, "query"), params.get("timeout"),
                        _dataset(params, _QUERY_DATASET))


@router.post("/sparql", summary="SPARQL 1.1 query or update",
             description="A query as `query=` (form) or an `application/sparql-query` body; an "
                         "update as `update=` (form) or an `application/sparql-update` body, "
                         "with the bearer token. Answers as `GET /sparql` does; an update 204.",
             responses={**_QUERY_RESPONSES, 422: {
                 "description": "an update that would break a stored structure (the detail "
                                "names it and the SHACL shapes); nothing was changed",
                 **_ERROR}},
             response_class=Response, openapi_extra=_POST_BODY)
async def sparql_post(request: Request, kb: KB) -> Response:
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype not in ("application/x-www-form-urlencoded", "application/sparql-query",
                     "application/sparql-update"):
        raise HTTPException(415, f"Content-Type: {ctype or 'none'!r} is not a SPARQL protocol "
                                 "body; send application/x-www-form-urlencoded (query= or "
                                 "update=), application/sparql-query or "
                                 "application/sparql-update")
    text = _decode(await _body(request), "body")
    url = request.query_params
    timeout = url.get("timeout")
    if ctype == "application/sparql-query":
        return await _query(request, kb, text, timeout, _dataset(url, _QUERY_DATASET))
    if ctype == "application/sparql-update":
        return await _update(request, kb, text, timeout, _dataset(url, _UPDATE_DATASET))
    form = parse_qs(text, keep_blank_values=True)
    timeout = _one(form["timeout"], "timeout") if "timeout" in form else timeout
    if "query" in form and "update" in form:
        raise SparqlError("body: send either query= or update=, not both")
    if "update" in form:
        return await _update(request, kb, _one(form["update"], "update"), timeout,
                             _dataset(form, _UPDATE_DATASET))
    if "query" in form:
        return await _query(request, kb, _one(form["query"], "query"), timeout,
                            _dataset(form, _QUERY_DATASET))
    raise SparqlError("body: no query= or update= parameter")


# ------------------------------------------------------------------------------- helpers
def _dataset(params, names: tuple[str, str]) -> dict:
    """The protocol's dataset parameters among ``params`` (a query string or a form), as the
    keywords of :meth:`kb.KnowledgeBase.execute`; the other operation's parameters are a
    mistake the protocol calls out."""
    def values(name):
        return params.getlist(name) if hasattr(params, "getlist") else params.get(name, [])
    wrong = _UPDATE_DATASET if names == _QUERY_DATASET else _QUERY_DATASET
    for name in wrong:
        if values(name):
            kind = "an update" if names == _QUERY_DATASET else "a query"
            raise SparqlError(f"{name}: a parameter for {kind}, not for this request")
    out = {}
    for name in names:
        given = values(name)
        for g in given:
            if not g.strip() or any(c in g for c in '<>" {}|^`\\'):
                raise SparqlError(f"{name}: {g!r} is not an IRI")
        if given:
            out[name.replace("-", "_")] = given
    if names == _QUERY_DATASET and out:
        out.setdefault("default_graph_uri", [])
        out.setdefault("named_graph_uri", [])
    return out


async def _query(request: Request, kb, text: str, timeout: str | None, dataset: dict
                 ) -> Response:
    if not text.strip():
        raise SparqlError("query: empty; send a SPARQL 1.1 query")
    form = query_form(text)
    _refuse_remote(text)
    if form == "UPDATE":
        raise SparqlError("query: this is an update; send it with POST as update=... or an "
                          "application/sparql-update body")
    offers = GRAPH_TYPES if form in ("CONSTRUCT", "DESCRIBE") else RESULT_TYPES
    _fmt, media = negotiate(request.headers.get("accept", ""), offers, form)
    limit = _time_limit(request, timeout)
    # evaluated by the store and serialised by its engine, off the event loop
    body = await run_in_threadpool(lambda: kb.execute_serialized(
        text, media.split(";")[0], limit, **dataset))
    return Response(body, media_type=media)


async def _update(request: Request, kb, text: str, timeout: str | None, dataset: dict
                  ) -> Response:
    require_token(request)
    if not text.strip():
        raise SparqlError("update: empty; send a SPARQL 1.1 update")
    form = query_form(text)
    _refuse_remote(text)
    if form != "UPDATE":
        raise SparqlError(f"update: this is a {form} query; send it as query=... or an "
                          "application/sparql-query body")
    limit = _time_limit(request, timeout)
    # 422 naming the shape when the update would break a stored structure: nothing changes
    await run_in_threadpool(validation.refuse_breaking_update, kb, text, limit, dataset)
    await run_in_threadpool(lambda: kb.execute(text, limit, **dataset))
    return Response(status_code=204)


def _refuse_remote(text: str) -> None:
    """400 for SERVICE and LOAD: they would make the server fetch another resource (any URL)
    for whoever sent the request."""
    bare = _STRINGS_AND_IRIS.sub(" ", strip_comments(text))
    m = _REMOTE.search(bare)
    if m is not None:
        word = " ".join(m.group(0).upper().split())
        raise SparqlError(f"{word}: not supported by this endpoint (it would make the server "
                          "fetch another resource); the KB answers from its own data only")


def _one(values: list[str], name: str) -> str:
    if len(values) != 1:
        raise SparqlError(f"{name}: given {len(values)} times; send exactly one")
    return values[0]


def _decode(raw: bytes, where: str) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SparqlError(f"{where}: not UTF-8 (byte {exc.start})") from None


async def _body(request: Request) -> bytes:
    length = request.headers.get("content-length")
    if length is not None and length.isdigit() and int(length) > MAX_BODY:
        raise HTTPException(413, f"body: {length} bytes is more than the {MAX_BODY} allowed")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > MAX_BODY:
            raise HTTPException(413, f"body: more than the {MAX_BODY} bytes allowed")
        chunks.append(chunk)
    return b"".join(chunks)


def _time_limit(request: Request, asked: str | None) -> float:
    """The server's limit, lowered by the request's ``timeout`` parameter if it asks less."""
    limit = getattr(request.app.state, "sparql_timeout", None)
    if limit is None:
        env = os.environ.get("TASKKB_SPARQL_TIMEOUT")
        try:
            limit = float(env) if env else DEFAULT_TIMEOUT
        except ValueError:
            limit = DEFAULT_TIMEOUT
    if asked is None or asked == "":
        return limit
    try:
        value = float(asked)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise SparqlError(f"timeout: {asked!r} is not a positive number of seconds")
    return min(value, limit)


def negotiate(accept: str, offers: list[tuple[str, str, str]], form: str) -> tuple[str, str]:
    """(serialisation, media type) for an ``Accept`` header; 406 if nothing offered fits."""
    if not accept.strip():
        return offers[0][1], offers[0][2]
    ranges = []
    for part in accept.split(","):
        bits = [b.strip() for b in part.split(";")]
        if not bits[0]:
            continue
        q = 1.0
        for b in bits[1:]:
            key, _, value = b.partition("=")
            if key.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        ranges.append((bits[0].lower(), q))
    best = None
    for mime, fmt, media in offers:
        kind = mime.split("/")[0]
        found = [(3 if r == mime else 2 if r == f"{kind}/*" else 1, q) for r, q in ranges
                 if r in (mime, f"{kind}/*", "*/*")]
        if not found:
            continue
        q = max(found)[1]
        if q > 0 and (best is None or q > best[0]):
            best = (q, fmt, media)
    if best is None:
        offered = ", ".join(dict.fromkeys(m.split(";")[0] for _, _, m in offers))
        raise HTTPException(406, f"Accept: {accept!r} allows no format for a {form} result; "
                                 f"offered: {offered}")
    return best[1], best[2]


# ------------------------------------------------------------------------------- description
def _service_description(request: Request, kb) -> Response:
    """SPARQL 1.1 Service Description of this endpoint (sd: vocabulary)."""
    fmt, media = negotiate(request.headers.get("accept", ""), GRAPH_TYPES, "service description")
    endpoint = URIRef(str(request.url.replace(query="", fragment="")))
    g = Graph()
    g.bind("sd", SD)
    g.bind("formats", FORMATS)
    g.bind("void", VOID)
    g.add((endpoint, RDF.type, SD.Service))
    g.add((endpoint, SD.endpoint, endpoint))
    for language in (SD.SPARQL11Query, SD.SPARQL11Update):
        g.add((endpoint, SD.supportedLanguage, language))
    for name in ("SPARQL_Results_JSON", "SPARQL_Results_XML", "SPARQL_Results_CSV",
                 "SPARQL_Results_TSV", "Turtle", "RDF_XML", "N-Triples", "JSON-LD"):
        g.add((endpoint, SD.resultFormat, FORMATS[name]))
    g.add((endpoint, SD.feature, SD.UnionDefaultGraph))  # without a dataset: every graph
    g.add((endpoint, SD.defaultEntailmentRegime,
           URIRef("http://www.w3.org/ns/entailment/Simple")))
    dataset, default = BNode(), BNode()
    g.add((endpoint, SD.defaultDataset, dataset))
    g.add((dataset, RDF.type, SD.Dataset))
    g.add((dataset, SD.defaultGraph, default))
    g.add((default, RDF.type, SD.Graph))
    g.add((default, VOID.triples, Literal(kb.triple_count())))
    limit = _time_limit(request, None)
    prefixes = " ".join(f"{p}: <{iri}>" for p, iri in PREFIXES.items())
    g.add((endpoint, RDFS.comment, Literal(
        f"taskkb knowledge base. Predeclared prefixes: {prefixes}. Time limit per query: "
        f"{limit:g} s (a 'timeout' parameter may lower it). Updates need "
        "'Authorization: Bearer <token>' when the service has a token. Dataset parameters "
        "(default-graph-uri, named-graph-uri, using-graph-uri, using-named-graph-uri) and "
        "the Graph Store Protocol at /store are supported; SERVICE and LOAD are not.")))
    return Response(g.serialize(format=fmt, encoding="utf-8"), media_type=media)
