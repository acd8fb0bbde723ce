"""The ways the W3C tests reach a SPARQL engine, and the runner that drives any of them.

A surface loads graphs, runs a query against an explicit dataset, runs an update, and reads the
dataset back. The same runner (:func:`run_test`) drives every surface, so a difference in the pass
rate is a difference of the surface, not of the harness:

- ``pyoxigraph``: a bare in-memory ``pyoxigraph.Store``, the reference the harness is checked on;
- ``oxigraph-serve``: a bare ``oxigraph serve`` through the SPARQL 1.1 Protocol and the Graph Store
  Protocol, the reference for the HTTP adapter;
- ``kb``: ``KnowledgeBase.execute`` / ``graph_put`` / ``graph_get`` on any backend;
- ``http``: the app's ``/sparql`` and ``/store`` on any backend (FastAPI's TestClient).

A KB also holds its own graphs (the TBox in ``<http://taskkb.org/ontology>``) and a query without a
dataset of its own sees the union of all graphs, so a query test's default data goes into a private
named graph (:data:`DEFAULT_GRAPH`) that the request names as its default graph, with the test's named
graphs as the named graphs (SPARQL 1.1 Query 13.2; Protocol 2.1.4). A query with its own ``FROM`` or
``FROM NAMED`` gets no protocol dataset, and each file is loaded in a graph named by its IRI. Update
tests use the real default graph, as the update tests expect; the graphs a KB holds before the test
are left out of the comparison (a ``DROP ALL`` drops them too, which the comparison accepts).
"""

from __future__ import annotations

import functools
import re
from typing import Protocol

import pyoxigraph as ox
from rdflib import Graph

from tests.w3c.manifest import Source, W3CTest
from tests.w3c.results import (RDF_FORMATS, Answer, Solutions, compare, csv_cells, from_oxigraph,
                               parse_csv, parse_graph, parse_srj, parse_srx, parse_tsv,
                               read_expected, same_graph, to_ntriples)

DEFAULT_GRAPH = "urn:w3c:default"
# graphs a KB keeps for itself (the TBox, change marks, history): never compared, never dropped
KB_GRAPHS = "http://taskkb.org/"
_GRAPHS_QUERY = "SELECT DISTINCT ?g WHERE { GRAPH ?g { ?s ?p ?o } }"


class Surface(Protocol):
    name: str

    def load(self, graph: str | None, ntriples: bytes) -> None:
        """Replace ``graph`` (None: the default graph) with these N-Triples."""

    def query(self, text: str, default_graphs: list[str] | None,
              named_graphs: list[str] | None) -> Answer:
        """Run a query; ``None`` lists mean "no protocol dataset"."""

    def query_csv(self, text: str, default_graphs: list[str] | None,
                  named_graphs: list[str] | None) -> Solutions:
        """A SELECT answer as its CSV serialisation holds it (:func:`results.parse_csv`)."""

    def update(self, text: str) -> None: ...

    def dump(self) -> dict[str | None, Graph]:
        """The default graph (key None) and every non-empty named graph the test may see."""

    def reset(self) -> None:
        """Back to the state the surface started in."""


# ---------------------------------------------------------------------------------------------
# The runner

@functools.lru_cache(maxsize=None)
def ntriples(source: Source) -> bytes:
    return to_ntriples(source.read(), RDF_FORMATS[source.path.suffix], source.iri)


def _merged(sources) -> bytes:
    # Oxigraph gives each parse fresh blank node ids, so files concatenate without a clash
    return b"".join(ntriples(s) for s in sources)


def with_base(source: Source) -> str:
    """The request's text with the file's IRI as its base: relative IRIs (``FROM <data.ttl>``)
    resolve as in the suite, whichever surface runs it. A request with a BASE of its own keeps it
    alone (the grammar allows two, Virtuoso 7.2 does not)."""
    text = source.read().decode("utf-8")
    if re.search(r"(?im)^\s*BASE\s*<", text):
        return text
    return f"BASE <{source.iri}>\n" + text


def has_dataset_clause(query: str) -> bool:
    text = re.sub(r"#[^\n]*", "", re.sub(r'"(?:[^"\\\n]|\\.)*"', '""', query))
    return re.search(r"(?i)\bFROM\s+(NAMED\s+)?(<|[A-Za-z_]*:)", text) is not None


def _expected_dataset(test: W3CTest) -> dict[str | None, Graph]:
    out: dict[str | None, Graph] = {}
    out[None] = Graph()
    for s in test.result_data:
        out[None] += read_expected(s.path, s.iri)
    for name, s in test.result_graphs:
        out.setdefault(name, Graph())
        out[name] += read_expected(s.path, s.iri)
    return {k: v for k, v in out.items() if k is None or len(v)}


def run_query_test(surface: Surface, test: W3CTest) -> str | None:
    text = with_base(test.action)
    if has_dataset_clause(text):
        for s in test.data:
            surface.load(s.iri, ntriples(s))
        for name, s in test.graphs:
            surface.load(name, ntriples(s))
        default, named = None, None
    else:
        if test.data:
            surface.load(DEFAULT_GRAPH, _merged(test.data))
        for name, s in test.graphs:
            surface.load(name, ntriples(s))
        default, named = [DEFAULT_GRAPH], [name for name, _ in test.graphs]
    expected = read_expected(test.result.path, test.result.iri)
    if test.kind == "csv":
        return compare(surface.query_csv(text, default, named), expected, text)
    return compare(surface.query(text, default, named), expected, text)


def run_update_test(surface: Surface, test: W3CTest) -> str | None:
    if test.data:
        surface.load(None, _merged(test.data))
    by_graph: dict[str, list[Source]] = {}
    for name, s in test.graphs:
        by_graph.setdefault(name, []).append(s)
    for name, sources in by_graph.items():
        surface.load(name, _merged(sources))
    surface.update(with_base(test.action))
    actual, expected = surface.dump(), _expected_dataset(test)
    actual = {k: v for k, v in actual.items() if k is None or len(v)}
    problems = []
    if set(actual) != set(expected):
        problems.append(f"named graphs {sorted(map(str, set(actual) - {None}))} != expected "
                        f"{sorted(map(str, set(expected) - {None}))}")
    for name in sorted(set(actual) & set(expected), key=lambda n: n or ""):
        if not same_graph(actual[name], expected[name]):
            why = compare(actual[name], expected[name])
            problems.append(f"graph {name or 'DEFAULT'}: {why}")
    return "\n".join(problems) or None


def run_test(surface: Surface, test: W3CTest) -> str | None:
    """None if the surface passes ``test``, else what went wrong."""
    try:
        surface.reset()
        if test.kind == "update":
            return run_update_test(surface, test)
        return run_query_test(surface, test)
    except Exception as exc:  # an engine or surface error is a failed test, with its message
        return f"{type(exc).__name__}: {str(exc)[:800]}"


# ---------------------------------------------------------------------------------------------
# pyoxigraph in memory

def _ox_graph(name: str | None):
    return ox.DefaultGraph() if name is None else ox.NamedNode(name)


class PyoxigraphSurface:
    """A bare in-memory ``pyoxigraph.Store``."""

    name = "pyoxigraph"

    def __init__(self) -> None:
        self.store = ox.Store()

    def load(self, graph, ntriples):
        target = _ox_graph(graph)
        self.store.clear_graph(target) if graph is None else self.store.remove_graph(target)
        if ntriples:
            self.store.load(ntriples, format=ox.RdfFormat.N_TRIPLES, to_graph=target)

    def _run(self, text, default_graphs, named_graphs):
        kwargs = {}
        if default_graphs is not None or named_graphs is not None:
            kwargs = {"default_graph": [ox.NamedNode(g) for g in default_graphs or []],
                      "named_graphs": [ox.NamedNode(g) for g in named_graphs or []]}
        return self.store.query(text, **kwargs)

    def query(self, text, default_graphs, named_graphs):
        result = self._run(text, default_graphs, named_graphs)
        if isinstance(result, ox.QueryBoolean):
            return bool(result)
        if isinstance(result, ox.QuerySolutions):
            names = [v.value for v in result.variables]
            rows = [{n: from_oxigraph(s[n]) for n in names if s[n] is not None} for s in result]
            return Solutions(names, rows)
        g = Graph()
        for t in result:
            g.add((from_oxigraph(t.subject), from_oxigraph(t.predicate), from_oxigraph(t.object)))
        return g

    def query_csv(self, text, default_graphs, named_graphs):
        result = self._run(text, default_graphs, named_graphs)
        return parse_csv(result.serialize(format=ox.QueryResultsFormat.CSV))

    def update(self, text):
        self.store.update(text)

    def dump(self):
        out: dict[str | None, Graph] = {None: Graph()}
        for q in self.store:
            name = None if isinstance(q.graph_name, ox.DefaultGraph) else q.graph_name.value
            out.setdefault(name, Graph()).add(
                (from_oxigraph(q.subject), from_oxigraph(q.predicate), from_oxigraph(q.object)))
        return out

    def reset(self):
        self.store.clear()


# ---------------------------------------------------------------------------------------------
# The SPARQL 1.1 Protocol and Graph Store Protocol (a bare Oxigraph server, or the taskkb app)

_ACCEPT = ("application/sparql-results+json, application/n-triples;q=0.9, "
           "text/turtle;q=0.8, application/sparql-results+xml;q=0.7")
_GRAPH_TYPES = {"application/n-triples": ox.RdfFormat.N_TRIPLES, "text/turtle": ox.RdfFormat.TURTLE,
                "application/rdf+xml": ox.RdfFormat.RDF_XML, "application/n-quads": ox.RdfFormat.N_QUADS,
                "application/trig": ox.RdfFormat.TRIG, "text/plain": ox.RdfFormat.N_TRIPLES}


def parse_response(content_type: str, body: bytes) -> Answer:
    kind = content_type.split(";")[0].strip().lower()
    if kind in ("application/sparql-results+json", "application/json"):
        return parse_srj(body)
    if kind == "application/sparql-results+xml":
        return parse_srx(body)
    if kind == "text/tab-separated-values":
        return parse_tsv(body)
    if kind == "text/csv":
        return parse_csv(body)
    if kind in _GRAPH_TYPES:
        return parse_graph(body, _GRAPH_TYPES[kind])
    raise ValueError(f"unexpected content type {content_type!r}")


class ProtocolSurface:
    """SPARQL over HTTP: queries and updates by the SPARQL 1.1 Protocol (POST, form-encoded, with
    ``default-graph-uri``/``named-graph-uri``), graphs by the Graph Store Protocol.

    ``client`` is an ``httpx.Client`` (FastAPI's ``TestClient`` is one); ``query_path`` and
    ``update_path`` are ``/sparql`` for taskkb, ``/query`` and ``/update`` for ``oxigraph serve``;
    Virtuoso's Graph Store endpoint is ``/sparql-graph-crud`` with ``graph_param="graph-uri"``, and
    it has no plain default graph (``plain_default_graph=False``: the tests that write one fail).
    """

    def __init__(self, name: str, client, query_path: str = "/sparql",
                 update_path: str = "/sparql", store_path: str = "/store",
                 headers: dict | None = None, graph_param: str = "graph",
                 plain_default_graph: bool = True) -> None:
        self.name, self.client, self.graph_param = name, client, graph_param
        self.plain_default_graph = plain_default_graph
        self.query_path, self.update_path, self.store_path = query_path, update_path, store_path
        self.headers = dict(headers or {})
        self.keep = set(self._graph_names())  # what the backend held before any test
        # and the KB's own, put back if a test drops them (DROP ALL), so the KB stays whole
        self.saved = {g: self._get_bytes(g) for g in self.keep if g.startswith(KB_GRAPHS)}

    def _own(self, graph: str) -> bool:
        return graph in self.keep or graph.startswith(KB_GRAPHS)

    def _check(self, response, what: str):
        if response.status_code >= 400:
            raise RuntimeError(f"{what}: HTTP {response.status_code}: {response.text[:500]}")
        return response

    def _graph_params(self, graph):
        return {"default": ""} if graph is None else {self.graph_param: graph}

    def load(self, graph, ntriples):
        if graph is None and not self.plain_default_graph:
            raise RuntimeError(f"{self.name} has no plain default graph to load")
        if not ntriples:  # an empty file: an empty graph
            if graph is None:
                self.update("CLEAR SILENT DEFAULT")
            else:
                self.update(f"DROP SILENT GRAPH <{graph}>")
            return
        self._check(self.client.put(
            self.store_path, params=self._graph_params(graph), content=ntriples,
            headers={**self.headers, "Content-Type": "application/n-triples"}), "PUT /store")

    def _post_query(self, text, default_graphs, named_graphs, accept):
        data = {"query": text}
        if default_graphs is not None or named_graphs is not None:
            data["default-graph-uri"] = list(default_graphs or [])
            data["named-graph-uri"] = list(named_graphs or [])
        return self._check(self.client.post(self.query_path, data=data,
                                            headers={**self.headers, "Accept": accept}),
                           f"POST {self.query_path}")

    def query(self, text, default_graphs, named_graphs):
        r = self._post_query(text, default_graphs, named_graphs, _ACCEPT)
        return parse_response(r.headers.get("content-type", ""), r.content)

    def query_csv(self, text, default_graphs, named_graphs):
        r = self._post_query(text, default_graphs, named_graphs, "text/csv")
        return parse_response(r.headers.get("content-type", ""), r.content)

    def update(self, text):
        self._check(self.client.post(
            self.update_path, content=text.encode("utf-8"),
            headers={**self.headers, "Content-Type": "application/sparql-update"}),
            f"POST {self.update_path}")

    def _graph_names(self) -> list[str]:
        answer = self.query(_GRAPHS_QUERY, None, None)
        return [str(r["g"]) for r in answer.rows if "g" in r]

    def _get(self, graph):
        r = self.client.get(self.store_path, params=self._graph_params(graph),
                            headers={**self.headers, "Accept": "application/n-triples"})
        return None if r.status_code == 404 else self._check(r, "GET /store")

    def _get_bytes(self, graph) -> bytes:
        r = self._get(graph)
        if r is None:
            return b""
        answer = parse_response(r.headers.get("content-type", ""), r.content)
        return answer.serialize(format="nt", encoding="utf-8")

    def _get_graph(self, graph) -> Graph:
        r = self._get(graph)
        return Graph() if r is None else parse_response(r.headers.get("content-type", ""), r.content)

    def dump(self):
        out = {None: self._get_graph(None) if self.plain_default_graph else Graph()}
        for name in self._graph_names():
            if not self._own(name):
                out[name] = self._get_graph(name)
        return out

    def reset(self):
        names = self._graph_names()
        ops = ["DROP SILENT DEFAULT"] if self.plain_default_graph else []
        ops += [f"DROP SILENT GRAPH <{g}>" for g in names if not self._own(g)]
        if ops:
            self.update(" ;\n".join(ops))
        for g, data in self.saved.items():
            if g not in names and data:
                self.load(g, data)


# ---------------------------------------------------------------------------------------------
# The taskkb Python API

class KBSurface:
    """``KnowledgeBase.execute`` with a protocol dataset, ``graph_put`` and ``graph_get``."""

    def __init__(self, name: str, kb) -> None:
        self.name, self.kb = name, kb
        self.keep = set(self._graph_names())
        self.saved = {g: kb.graph_get(g).serialize(format="nt", encoding="utf-8")
                      for g in self.keep if g.startswith(KB_GRAPHS)}

    def _own(self, graph: str) -> bool:
        return graph in self.keep or graph.startswith(KB_GRAPHS)

    def load(self, graph, ntriples):
        if ntriples:
            self.kb.graph_put(graph, ntriples, "ntriples")
        elif graph is None:
            self.update("CLEAR SILENT DEFAULT")
        else:
            self.update(f"DROP SILENT GRAPH <{graph}>")

    def _execute(self, text, default_graphs, named_graphs):
        if default_graphs is None and named_graphs is None:
            return self.kb.execute(text)
        return self.kb.execute(text, default_graph_uri=list(default_graphs or []),
                               named_graph_uri=list(named_graphs or []))

    def query(self, text, default_graphs, named_graphs):
        r = self._execute(text, default_graphs, named_graphs)
        if r.form == "ASK":
            return bool(r.boolean)
        if r.form == "SELECT":
            names = list(r.vars)
            return Solutions(names, [{n: v for n, v in zip(names, row) if v is not None}
                                     for row in r.rows])
        if r.form in ("CONSTRUCT", "DESCRIBE"):
            return r.graph
        raise ValueError(f"a query answered as {r.form}")

    def query_csv(self, text, default_graphs, named_graphs):
        return csv_cells(self.query(text, default_graphs, named_graphs))

    def update(self, text):
        self.kb.execute(text)

    def _graph_names(self) -> list[str]:
        return [str(row[0]) for row in self.kb.execute(_GRAPHS_QUERY).rows if row[0] is not None]

    def dump(self):
        out = {None: self.kb.graph_get(None)}
        for name in self._graph_names():
            if not self._own(name):
                out[name] = self.kb.graph_get(name)
        return out

    def reset(self):
        names = self._graph_names()
        self.update(" ;\n".join(["DROP SILENT DEFAULT"] + [f"DROP SILENT GRAPH <{g}>"
                                                           for g in names if not self._own(g)]))
        for g, data in self.saved.items():
            if g not in names and data:
                self.load(g, data)
