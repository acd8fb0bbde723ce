"""The server backend: the KB kept in a SPARQL 1.1 Protocol + Graph Store Protocol server.

A fleet shares one KB this way (several ``taskkb serve`` processes, one per robot, on one
server), and ``taskkb serve`` keeps its own on-disk store in an ``oxigraph serve`` process it can
stop (:mod:`kb.store_process`), so a runaway query ends at the time limit and frees the CPU.

Tested servers: Oxigraph 0.5 (``oxigraph serve``, started *without* ``--union-default-graph``:
the union is asked for per request with the ``union-default-graph`` parameter, so a query's
``FROM`` and an update's ``WITH``/``USING`` keep their standard meaning) and OpenLink Virtuoso
7.2 (whose default graph without ``FROM`` is already the union of its graphs). :meth:`open`
checks that the server gives the union and honours ``FROM``, and says which it does not.

Every request is bounded: a query's answer must arrive whole within the time limit and under
:data:`MAX_ANSWER` bytes, or it is :class:`kb.sparql.SparqlTimeout` (503 upstream). A server
that does not answer is :class:`BackendUnavailableError` naming it; every update is one request,
which the server applies whole or not at all, so nothing is half-written.
"""

from __future__ import annotations

import http.client
import json
import threading
import time
from typing import Any
from urllib.parse import urlencode, urlsplit

import httpx
import pyoxigraph as ox
from rdflib import Graph

from kb.backend import Backend, json_plain, json_term
from kb.embedded import parse_error, rdf_format, rdflib_term
from kb.sparql import SparqlResult, SparqlTimeout, syntax_error
from ontology.errors import (BackendUnavailableError, KBFileError, NotFoundError, SparqlError)
from ontology.vocab import PREFIXES

#: the largest query answer read from the server (bytes)
MAX_ANSWER = 256 << 20
#: what Oxigraph writes at the end of a 200 answer it had to cut at its time limit
_CANCELLED = b"has been cancelled"
#: Virtuoso's own graphs, which its union default graph includes
VIRTUOSO_SYSTEM_GRAPHS = frozenset({"http://www.openlinksw.com/schemas/virtrdf#",
                                    "http://www.w3.org/ns/ldp#",
                                    "http://localuriqaserver/sparql"})
#: where an update without GRAPH writes on Virtuoso, which has no plain default graph
VIRTUOSO_DEFAULT_GRAPH = "http://taskkb.org/kb/default"
#: Virtuoso's messages for a query past its time limit (run time, or estimated cost)
_VIRTUOSO_TIMEOUT = (b"SR171", b"exceeds the limit")
_JSON = "application/sparql-results+json"


class ServerBackend(Backend):
    """A SPARQL server at ``url``. Oxigraph's layout by default (``/query``, ``/update``,
    ``/store``); a URL ending in ``/sparql`` is taken as Virtuoso's (one endpoint for queries
    and updates, the Graph Store Protocol at ``/sparql-graph-crud``).

    Virtuoso's differences, handled here (docs/service.md, "Virtuoso"): its default graph
    without ``FROM`` is the union of every graph, its own system graphs included (left out of
    counts, lists and dumps); it has no plain default graph, so an update or a Graph Store
    request for the default graph goes to :data:`VIRTUOSO_DEFAULT_GRAPH`; a long ``INSERT
    DATA`` needs ``define sql:big-data-const 1``; a query past its time limit is a 500 with
    ``SR171``, which is the time limit here too."""

    shared = True

    def __init__(self, url: str, *, query_url: str | None = None,
                 update_url: str | None = None, store_url: str | None = None,
                 timeout: float = 30.0, auth: tuple[str, str] | None = None) -> None:
        parts = urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise KBFileError(f"{url}: not an http(s) URL of a SPARQL server")
        base = url.rstrip("/")
        if base.endswith("/sparql"):
            root = base[:-len("/sparql")]
            self.query_url = query_url or base
            self.update_url = update_url or base
            self.store_url = store_url or root + ("/sparql-graph-crud-auth" if auth
                                                   else "/sparql-graph-crud")
            self.union_param: str | None = None
            self.virtuoso = True
            self.system_graphs = VIRTUOSO_SYSTEM_GRAPHS
        else:
            self.query_url = query_url or base + "/query"
            self.update_url = update_url or base + "/update"
            self.store_url = store_url or base + "/store"
            self.union_param = "union-default-graph"
            self.virtuoso = False
        self.url = self.location = base
        self.timeout = timeout
        # no TLS anywhere: skip building the CA-bundle SSL context (0.15-0.3 s of every open)
        plain = all(u.startswith("http://") for u in
                    (base, self.query_url, self.update_url, self.store_url))
        self.http = httpx.Client(timeout=timeout, headers={"User-Agent": "taskkb"},
                                 verify=not plain,
                                 auth=httpx.DigestAuth(*auth) if auth else None)
        self._closed = False
        # :meth:`peek`'s own kept-alive connection (plain HTTP without auth only)
        self._peek_conn = None
        self._peek_lock = threading.Lock()
        self._peek_ok = plain and auth is None

    def __repr__(self) -> str:
        return f"ServerBackend({self.url!r})"

    # ------------------------------------------------------------------ HTTP
    def _unavailable(self, exc: Exception) -> BackendUnavailableError:
        return BackendUnavailableError(
            f"the SPARQL server at {self.url} is not answering ({type(exc).__name__}: "
            f"{exc}); nothing was changed, retry when it is back")

    def _request(self, method: str, url: str, timeout: float | None = None, **kw) -> httpx.Response:
        try:
            r = self.http.request(method, url, timeout=timeout or self.timeout, **kw)
        except httpx.TimeoutException:
            raise
        except httpx.HTTPError as exc:
            raise self._unavailable(exc) from None
        if r.status_code >= 500 and r.status_code != 500:
            raise BackendUnavailableError(f"the SPARQL server at {self.url} answered "
                                          f"{r.status_code}: {r.text[:200]}")
        return r

    def _params(self, union: bool, default_graphs, named_graphs) -> list[tuple[str, str]]:
        if default_graphs is not None or named_graphs is not None:
            params = [("default-graph-uri", g) for g in default_graphs or ()]
            params += [("named-graph-uri", g) for g in named_graphs or ()]
            if not default_graphs:  # the protocol's empty default graph: a graph nobody has
                params.append(("default-graph-uri", "urn:taskkb:empty"))
            return params
        if union and self.union_param:
            return [(self.union_param, "true")]
        return []

    def _post_query(self, query: str, accept: str, params=(), timeout: float | None = None
                    ) -> bytes:
        """POST a query; the answer is read whole within ``timeout`` (a server streaming a huge
        result never hits a per-read timeout, so the deadline is on the whole answer) and up
        to :data:`MAX_ANSWER` bytes."""
        limit = timeout or self.timeout
        deadline = time.monotonic() + limit

        def too_slow() -> SparqlTimeout:
            return SparqlTimeout(f"the query ran longer than the time limit of {limit:g} s and "
                                 f"was stopped (the SPARQL server at {self.url}); nothing was "
                                 "changed (narrow it, e.g. with LIMIT or more bound terms)")
        try:
            with self.http.stream("POST", self.query_url, params=list(params),
                                  data={"query": query}, headers={"Accept": accept},
                                  timeout=limit) as r:
                chunks, size = [], 0
                for chunk in r.iter_bytes():
                    chunks.append(chunk)
                    size += len(chunk)
                    if time.monotonic() > deadline:
                        raise too_slow()
                    if size > MAX_ANSWER:
                        # a runaway like one past the time limit, not a malformed query: 503
                        raise SparqlTimeout(
                            f"the query was stopped: its answer passed {MAX_ANSWER >> 20} MiB "
                            f"before the time limit of {limit:g} s ran out; nothing was "
                            "changed (narrow it, e.g. with LIMIT or more bound terms)")
        except httpx.TimeoutException:
            raise too_slow() from None
        except httpx.HTTPError as exc:
            raise self._unavailable(exc) from None
        body = b"".join(chunks)
        if r.status_code >= 500 and r.status_code != 500:
            raise BackendUnavailableError(f"the SPARQL server at {self.url} answered "
                                          f"{r.status_code}: {body[:200].decode(errors='replace')}")
        if r.status_code == 500 and self.virtuoso and any(m in body for m in _VIRTUOSO_TIMEOUT):
            raise too_slow()
        if r.status_code != 200:
            raise self._refused(query, r.status_code, body, update=False)
        if _CANCELLED in body[-300:]:
            raise too_slow()
        return body

    def _refused(self, text: str, status: int, body: bytes, update: bool) -> SparqlError:
        message = body.decode(errors="replace").strip()
        if self.virtuoso and status == 400:
            import re
            m = re.search(r"SPARQL compiler, line (\d+): (.*?)(?:\s+SPARQL (?:query|update):|$)",
                          message, re.S)
            if m is not None:  # its line counts the define it is sent with (updates)
                line = int(m.group(1)) - (1 if update else 0)
                what = "update" if update else "query"
                return SparqlError(f"malformed SPARQL {what} at line {line}, column ?: "
                                   f"{' '.join(m.group(2).split())[:200]}")
        if 400 <= status < 500 and ("error at" in message or "rror" in message[:80]):
            return syntax_error(text, message, update=update)
        what = "update" if update else "query"
        return SparqlError(f"the SPARQL server refused the {what} ({status}): {message[:300]}")

    def _json(self, query: str, params=(), timeout=None) -> dict:
        body = self._post_query(query, _JSON, params, timeout)
        try:
            return json.loads(body)
        except ValueError:
            raise SparqlTimeout(f"the SPARQL server at {self.url} sent a cut-off answer (its "
                                "time limit); nothing was changed") from None

    # ------------------------------------------------------------------ queries
    def select(self, query: str) -> tuple[list[str], list[list]]:
        data = self._json(query, self._params(True, None, None))
        names = data["head"].get("vars", [])
        return names, [[json_plain(b[v]) if v in b else None for v in names]
                       for b in data["results"]["bindings"]]

    def peek(self, query: str) -> tuple[list[str], list[list]]:
        """:meth:`select` for a tiny answer asked often (the change marks a shared KB checks
        every few tens of milliseconds): one POST on a kept-alive ``http.client`` connection,
        about a tenth of httpx's CPU a request. Anything unusual (TLS, auth, a dropped
        connection, a status other than 200) goes through :meth:`select`, whose errors say
        what happened."""
        if self._peek_ok:
            with self._peek_lock:
                try:
                    data = self._peek_json(query)
                except (OSError, http.client.HTTPException, ValueError):
                    self._drop_peek()
                    data = None
            if data is not None:
                names = data["head"].get("vars", [])
                return names, [[json_plain(b[v]) if v in b else None for v in names]
                               for b in data["results"]["bindings"]]
        return self.select(query)

    def _peek_json(self, query: str) -> dict | None:
        parts = urlsplit(self.query_url)
        if self._peek_conn is None:
            self._peek_conn = http.client.HTTPConnection(parts.hostname, parts.port or 80,
                                                         timeout=self.timeout)
        params = self._params(True, None, None)
        path = (parts.path or "/") + ("?" + urlencode(params) if params else "")
        self._peek_conn.request("POST", path, body=urlencode({"query": query}),
                                headers={"Content-Type": "application/x-www-form-urlencoded",
                                         "Accept": _JSON, "User-Agent": "taskkb"})
        r = self._peek_conn.getresponse()
        body = r.read()
        if r.status != 200:
            return None
        return json.loads(body)

    def _drop_peek(self) -> None:
        if self._peek_conn is not None:
            self._peek_conn.close()
            self._peek_conn = None

    def ask(self, query: str) -> bool:
        return bool(self._json(query, self._params(True, None, None))["boolean"])

    def execute(self, query: str, form: str, *, union: bool = True, default_graphs=None,
                named_graphs=None, timeout=None) -> SparqlResult:
        params = self._params(union, default_graphs, named_graphs)
        if form in ("SELECT", "ASK"):
            data = self._json(query, params, timeout)
            if form == "ASK":
                return SparqlResult(form, boolean=bool(data["boolean"]))
            names = data["head"].get("vars", [])
            rows = [[json_term(b[v]) if v in b else None for v in names]
                    for b in data["results"]["bindings"]]
            return SparqlResult(form, names, rows)
        body = self._post_query(query, "application/n-triples", params, timeout)
        graph = Graph()
        for prefix, iri in PREFIXES.items():
            graph.bind(prefix, iri)
        try:
            for t in ox.parse(body, format=ox.RdfFormat.N_TRIPLES):
                graph.add((rdflib_term(t.subject), rdflib_term(t.predicate), rdflib_term(t.object)))
        except SyntaxError:
            raise SparqlTimeout(f"the SPARQL server at {self.url} sent a cut-off answer (its "
                                "time limit); nothing was changed") from None
        return SparqlResult(form, graph=graph)

    def serialize(self, query: str, form: str, media_type: str, *, union: bool = True,
                  default_graphs=None, named_graphs=None, timeout=None) -> bytes:
        return self._post_query(query, media_type,
                                self._params(union, default_graphs, named_graphs), timeout)

    # ------------------------------------------------------------------ updates
    def update(self, text: str, timeout: float | None = None) -> None:
        params = []
        if self.virtuoso:
            # long INSERT DATA needs the define; an update that names no graph needs one to
            # write (but the parameter also confines a GRAPH pattern's WHERE: only without one)
            import re

            from kb.sparql import blank_lexemes
            if not re.search(r"\b(GRAPH|WITH|USING)\b", blank_lexemes(text), re.IGNORECASE):
                params = [("default-graph-uri", VIRTUOSO_DEFAULT_GRAPH)]
            text = "define sql:big-data-const 1\n" + text
        try:
            r = self._request("POST", self.update_url, timeout, params=params,
                              content=text.encode(),
                              headers={"Content-Type": "application/sparql-update"})
        except httpx.TimeoutException:
            raise SparqlTimeout(f"the update ran longer than the time limit of "
                                f"{timeout or self.timeout:g} s (the SPARQL server at "
                                f"{self.url} did not answer in time); the server applies an "
                                "update whole or not at all: look before retrying") from None
        if r.status_code not in (200, 204):
            raise self._refused(text, r.status_code, r.content, update=True)

    # ------------------------------------------------------------------ graphs
    def _graph_params(self, graph: str | None) -> dict:
        if graph is None and self.virtuoso:
            return {"graph": VIRTUOSO_DEFAULT_GRAPH}
        return {"default": ""} if graph is None else {"graph": graph}

    def _gsp(self, method: str, graph: str | None, **kw) -> httpx.Response:
        try:
            return self._request(method, self.store_url, params=self._graph_params(graph), **kw)
        except httpx.TimeoutException:
            raise BackendUnavailableError(f"the SPARQL server at {self.url} did not answer "
                                          "in time") from None

    def get_graph(self, graph: str | None) -> bytes:
        r = self._gsp("GET", graph, headers={"Accept": "application/n-triples"})
        if r.status_code == 404 and graph is None:
            return b""  # the default graph always exists, empty when nothing was written
        if r.status_code == 404:
            raise NotFoundError(f"no graph <{graph}> in the KB")
        if r.status_code != 200:
            raise SparqlError(f"the SPARQL server refused to read graph <{graph}> "
                              f"({r.status_code}): {r.text[:200]}")
        return r.content

    def _check_rdf(self, data: bytes, media_type: str, graph: str | None) -> None:
        # parsed here first: a malformed document is the client's 400, never the server's
        try:
            for _ in ox.parse(data, format=rdf_format(media_type)):
                pass
        except SyntaxError as exc:
            raise parse_error(exc, f"graph <{graph or 'default'}>") from None

    def _write_graph(self, method: str, graph: str | None, data: bytes, media_type: str) -> bool:
        self._check_rdf(data, media_type, graph)
        r = self._gsp(method, graph, content=data, headers={"Content-Type": media_type})
        if r.status_code not in (200, 201, 204):
            raise SparqlError(f"the SPARQL server refused to write graph <{graph}> "
                              f"({r.status_code}): {r.text[:200]}")
        return r.status_code != 201

    def put_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        return self._write_graph("PUT", graph, data, media_type)

    def post_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        return self._write_graph("POST", graph, data, media_type)

    def delete_graph(self, graph: str | None) -> bool:
        r = self._gsp("DELETE", graph)
        if r.status_code == 404:
            return False
        if r.status_code not in (200, 204):
            raise SparqlError(f"the SPARQL server refused to delete graph <{graph}> "
                              f"({r.status_code}): {r.text[:200]}")
        return True

    def load_dataset(self, data: bytes, media_type: str) -> None:
        # as one update: the quads' graphs in one INSERT DATA, applied whole or not at all
        try:
            quads = list(ox.parse(data, format=rdf_format(media_type)))
        except SyntaxError as exc:
            raise parse_error(exc, "import") from None
        by_graph: dict[Any, list[str]] = {}
        for q in quads:
            g = q.graph_name if isinstance(q, ox.Quad) else ox.DefaultGraph()
            t = q.triple if isinstance(q, ox.Quad) else q
            by_graph.setdefault(g, []).append(f"{t.subject} {t.predicate} {t.object} .")
        parts = []
        for g, lines in by_graph.items():
            body = "\n".join(lines)
            parts.append(body if isinstance(g, ox.DefaultGraph) else f"GRAPH {g} {{\n{body}\n}}")
        if parts:
            self.update("INSERT DATA {\n" + "\n".join(parts) + "\n}")

    def dump(self) -> bytes:
        if self.virtuoso:  # no plain default graph; its union includes the system graphs
            hidden = ", ".join(f"<{g}>" for g in self.system_graphs)
            query = ("SELECT ?s ?p ?o ?g WHERE { GRAPH ?g { ?s ?p ?o } "
                     f"FILTER(?g NOT IN ({hidden})) }}")
        else:
            query = "SELECT ?s ?p ?o ?g WHERE { { ?s ?p ?o } UNION { GRAPH ?g { ?s ?p ?o } } }"
        body = self._post_query(query, _JSON, [])
        data = json.loads(body)
        out = []
        for b in data["results"]["bindings"]:
            s, p, o = (json_term(b[v]).n3() for v in ("s", "p", "o"))
            g = f" <{b['g']['value']}>" if "g" in b else ""
            out.append(f"{s} {p} {o}{g} .\n")
        return "".join(out).encode()

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.http.close()
            with self._peek_lock:
                self._drop_peek()
