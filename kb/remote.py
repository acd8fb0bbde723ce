"""The remote backend: the KB kept in an existing SPARQL 1.1 server, shared by a fleet.

Several ``taskkb serve`` processes (one per robot) open the same server and see each other's
activities at once: every read goes to the server, and the caches the layers above keep
(taxonomy, repertoire index, task-graph index) are keyed on version counters that follow the
server's change marks.

Layout on the server (docs/service.md, "The remote backend"):

* each stored structure in its own named graph, named by its root IRI
  (``GRAPH <http://taskkb.org/kb/activity/patrol-the-lab> { ... }``); other KB individuals
  (e.g. version records) in a graph per their first two IRI segments;
* the TBox in the graph ``<http://taskkb.org/ontology>``, an extension ontology in the graph
  named by its ontology IRI, both written with the Graph Store Protocol (``PUT``);
* change marks in ``<http://taskkb.org/kb/meta>``: a random id per write and per TBox change.

Every write is one SPARQL 1.1 Update request (``DROP SILENT GRAPH``, ``INSERT DATA``, the change
mark), which the server applies as one transaction, so a structure is stored whole or not at all,
and a server that goes away mid-request leaves the previous state. Queries over the KB expect the
server's default graph to be the union of its named graphs (Oxigraph ``--union-default-graph``,
Fuseki ``unionDefaultGraph``, Virtuoso's default); :meth:`RemoteKnowledgeBase.open` checks it.

The subclass keeps the embedded store's public API and its behaviour (the shared test suite in
``tests/kb/test_backends.py`` runs against both); what it overrides is how triples get to and from
the server.
"""

from __future__ import annotations

import collections
import re
import threading
import time
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator
from urllib.parse import quote, urlsplit

import httpx
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import XSD

from kb.codec import CLASS_KIND, IRI, KIND_CLASS, Triple, decode, root_iri
from kb.sparql import (_LEXEMES, _PROLOGUE, SparqlResult, SparqlTimeout, _plain,
                       _raise_parse_error, _with_prefixes, query_form)
from kb.store import (FORMAT_MARK, ActivityInfo, ClassInfo, KnowledgeBase, _check_consistent,
                      _file_hash, _is_structure_part, _local_name)
from kb.structures import KINDS, Structure, normalize_label
from ontology import TBOX_PATH
from ontology.errors import (BackendUnavailableError, ConflictError, KBFileError, NotFoundError,
                             SparqlError)
from ontology.loader import ontology_iri, parse_ontology_file
from ontology.vocab import (KB_NAMESPACE, ONTOLOGY_IRI, OWL_CLASS, OWL_THING, RDF_TYPE,
                            RDFS_COMMENT, RDFS_LABEL, RDFS_SUBCLASSOF)

META_GRAPH = KB_NAMESPACE + "meta"
_M = KB_NAMESPACE + "meta#"
TBOX_GRAPH = ONTOLOGY_IRI
#: how long a version counter may trust the last look at the server's change marks (seconds):
#: reads of structures always go to the server; this bounds only how stale a cache may be
FRESHNESS = 0.05
#: the largest query answer read from the server (bytes)
MAX_ANSWER = 256 << 20
#: the most solutions an update's WHERE pattern may have when the update has a time limit
MAX_UPDATE_SOLUTIONS = 1_000_000


def graph_of(iri: str) -> str:
    """The named graph a KB subject lives in: its structure's root for a structure part (the
    root IRI itself), else the first two segments below the KB namespace."""
    if not iri.startswith(KB_NAMESPACE):
        return KB_NAMESPACE + "data"
    parts = iri[len(KB_NAMESPACE):].split("/")
    return KB_NAMESPACE + "/".join(parts[:2])


def _term_text(value: Any) -> str:
    """A triple's object as SPARQL/N-Triples text."""
    if isinstance(value, IRI):
        return value if value.startswith("_:") else f"<{value}>"
    if isinstance(value, (URIRef, BNode, Literal)):
        return value.n3()
    return Literal(value).n3()


def _rdf_term(t: dict):
    """A SPARQL JSON results binding as an rdflib term."""
    kind = t["type"]
    if kind == "uri":
        return URIRef(t["value"])
    if kind == "bnode":
        return BNode(t["value"])
    if kind in ("literal", "typed-literal"):
        if "xml:lang" in t:
            return Literal(t["value"], lang=t["xml:lang"])
        dt = t.get("datatype")
        return Literal(t["value"], datatype=URIRef(dt) if dt and dt != str(XSD.string) else None)
    return None  # an RDF-star triple term: not in taskkb's data


def _value(t: dict) -> Any:
    """A binding as the plain Python value the codec reads (IRIs as :class:`IRI`)."""
    if t["type"] == "uri":
        return IRI(t["value"])
    if t["type"] == "bnode":
        return IRI("_:" + t["value"])
    return _plain(_rdf_term(t))


def where_patterns(update: str) -> list[str]:
    """The ``WHERE { ... }`` group patterns of a SPARQL update (and the pattern of each
    ``DELETE WHERE { ... }``), as text; strings, IRIs and comments cannot confuse the scan."""
    blank = _LEXEMES.sub(lambda m: " " * len(m.group(0)) if m.group(1) is not None
                         or m.group(2) is not None else m.group(0), update)
    out = []
    for m in re.finditer(r"\bWHERE\s*\{", blank, re.IGNORECASE):
        start = m.end() - 1
        depth = 0
        for i in range(start, len(blank)):
            if blank[i] == "{":
                depth += 1
            elif blank[i] == "}":
                depth -= 1
                if depth == 0:
                    out.append(update[start:i + 1])
                    break
    return out


class RemoteKnowledgeBase(KnowledgeBase):
    """The KB in a SPARQL 1.1 server. Open with ``KnowledgeBase.open("http://host:port")``.

    ``url`` is the server's base: queries go to ``<url>/query``, updates to ``<url>/update``,
    Graph Store Protocol requests to ``<url>/store`` (Oxigraph's layout; Fuseki's dataset URL
    ``http://host:3030/ds`` fits the first two, give ``store_url=.../ds/data``).
    """

    def __init__(self, url: str, query_url: str, update_url: str, store_url: str,
                 timeout: float) -> None:  # noqa: D107 - no embedded World: not super().__init__
        self.url = url.rstrip("/")
        self.path = None
        self._query_url, self._update_url, self._store_url = query_url, update_url, store_url
        # no TLS to any of the endpoints (and redirects are not followed): skip building the
        # CA-bundle SSL context, 0.15-0.3 s of every open on this machine
        plain = all(u.startswith("http://") for u in (url, query_url, update_url, store_url))
        self._http = httpx.Client(timeout=timeout, headers={"User-Agent": "taskkb"},
                                  verify=not plain)
        self._timeout = timeout
        self._lock = threading.RLock()
        self._tbox_version = self._data_version = self._label_version = 0
        self._label_log: collections.deque = collections.deque(maxlen=10000)
        self._pending_labels: list[tuple[str, str, str]] = []
        self._ops: list[str] | None = None  # the update being built inside _write
        self._tbox_changed = False
        self._classes: dict[str, ClassInfo] | None = None
        self._class_by_iri: dict[str, ClassInfo] = {}
        self._seen: tuple[str | None, str | None] = (None, None)  # (change id, tbox id)
        self._synced_at = 0.0
        self._closed = False
        self._tmpdir = None

    def __repr__(self) -> str:
        return f"RemoteKnowledgeBase({self.url!r})"

    # ------------------------------------------------------------------ opening and closing
    @classmethod
    def open(cls, url: str, ontology: str | Path | None = None, *, query_url: str | None = None,
             update_url: str | None = None, store_url: str | None = None,
             timeout: float = 30.0) -> RemoteKnowledgeBase:
        """Connect to the server at ``url``, putting the TBox (and ``ontology``) there unless
        the same files are already stored. Raises :class:`BackendUnavailableError` when the
        server does not answer, :class:`KBFileError` when it is not usable as a taskkb KB, and
        :class:`OntologyError` for a malformed or inconsistent ``ontology``."""
        parts = urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise KBFileError(f"{url}: not an http(s) URL of a SPARQL server")
        base = url.rstrip("/")
        kb = cls(base, query_url or base + "/query", update_url or base + "/update",
                 store_url or base + "/store", timeout)
        extra = None
        if ontology is not None:
            ext_path = Path(ontology)
            extra = (ext_path, parse_ontology_file(ext_path))  # malformed: nothing sent
        try:
            meta = kb._read_meta()
            if meta.get("format") not in (None, FORMAT_MARK):
                raise KBFileError(f"{base}: holds a taskkb KB of unknown format "
                                  f"{meta.get('format')!r}")
            if extra is not None and meta.get(f"ontology:extra:{extra[0].name}") != \
                    _file_hash(extra[0]):
                _check_consistent(parse_ontology_file(TBOX_PATH), *extra)
            with kb._write(tbox=False):
                if "format" not in meta:
                    kb._ops.append(kb._meta_insert("format", FORMAT_MARK))
            kb._put_ontology(TBOX_GRAPH, "tbox", lambda: parse_ontology_file(TBOX_PATH),
                             _file_hash(TBOX_PATH), meta)
            if extra is not None:
                kb._put_ontology(ontology_iri(extra[1], extra[0]), f"extra:{extra[0].name}",
                                 lambda: extra[1], _file_hash(extra[0]), meta)
            if not kb._ask(f"ASK {{ <{META_GRAPH}> <{_M}format> ?f }}"):
                raise KBFileError(
                    f"{base}: the server's default graph is not the union of its named graphs, "
                    "which taskkb's queries need; start Oxigraph with --union-default-graph "
                    "(Fuseki: tdb2:unionDefaultGraph true)")
        except BaseException:
            kb.close()
            raise
        kb._sync(force=True)
        return kb

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._http.close()

    # ------------------------------------------------------------------ HTTP
    def _request(self, method: str, url: str, timeout: float | None = None, **kw) -> httpx.Response:
        try:
            r = self._http.request(method, url, timeout=timeout or self._timeout, **kw)
        except httpx.TimeoutException:
            raise
        except httpx.HTTPError as exc:
            raise self._unavailable(exc) from None
        if r.status_code >= 500 and r.status_code != 500:
            raise BackendUnavailableError(f"the SPARQL server at {self.url} answered "
                                          f"{r.status_code}: {r.text[:200]}")
        return r

    def _post_query(self, query: str, accept: str, timeout: float | None = None) -> httpx.Response:
        """POST a query; the answer is read whole within ``timeout`` (a server streaming a huge
        result never hits a per-read timeout, so the deadline is on the whole answer) and up
        to :data:`MAX_ANSWER` bytes."""
        limit = timeout or self._timeout
        deadline = time.monotonic() + limit

        def too_slow() -> SparqlTimeout:
            return SparqlTimeout(f"the query ran longer than the time limit of {limit:g} s (the "
                                 f"SPARQL server at {self.url} did not answer in time); nothing "
                                 "was changed (narrow it, e.g. with LIMIT or more bound terms)")
        try:
            with self._http.stream("POST", self._query_url, data={"query": query},
                                   headers={"Accept": accept}, timeout=limit) as r:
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
        answer = httpx.Response(r.status_code, headers=r.headers, content=b"".join(chunks))
        if answer.status_code >= 500 and answer.status_code != 500:
            raise BackendUnavailableError(f"the SPARQL server at {self.url} answered "
                                          f"{answer.status_code}: {answer.text[:200]}")
        if answer.status_code != 200:
            self._server_error(query, answer, update=False)
        return answer

    def _unavailable(self, exc: Exception) -> BackendUnavailableError:
        return BackendUnavailableError(
            f"the SPARQL server at {self.url} is not answering ({type(exc).__name__}: "
            f"{exc}); nothing was changed, retry when it is back")

    def _server_error(self, text: str, r: httpx.Response, update: bool) -> None:
        if 400 <= r.status_code < 500:
            _raise_parse_error(text, update=update)  # rdflib's positioned message, if it fails
        raise SparqlError(f"the SPARQL server refused the {'update' if update else 'query'} "
                          f"({r.status_code}): {r.text.strip()[:300]}")

    def _select(self, query: str, timeout: float | None = None) -> tuple[list[str], list[dict]]:
        r = self._post_query(query, "application/sparql-results+json", timeout)
        data = r.json()
        return data["head"].get("vars", []), data["results"]["bindings"]

    def _ask(self, query: str) -> bool:
        return bool(self._post_query(query, "application/sparql-results+json").json()["boolean"])

    def _post_update(self, update: str, timeout: float | None = None) -> None:
        try:
            r = self._request("POST", self._update_url, timeout, content=update.encode(),
                              headers={"Content-Type": "application/sparql-update"})
        except httpx.TimeoutException:
            raise SparqlTimeout(f"the update ran longer than the time limit of "
                                f"{timeout or self._timeout:g} s (the SPARQL server at "
                                f"{self.url} did not answer in time); the server applies an "
                                "update whole or not at all: look before retrying") from None
        if r.status_code not in (200, 204):
            self._server_error(update, r, update=True)

    # ------------------------------------------------------------------ change marks
    def _read_meta(self) -> dict[str, str]:
        _, rows = self._select(f"SELECT ?p ?o WHERE {{ GRAPH <{META_GRAPH}> "
                               f"{{ <{META_GRAPH}> ?p ?o }} }}")
        return {r["p"]["value"][len(_M):]: r["o"]["value"] for r in rows
                if r["p"]["value"].startswith(_M)}

    def _meta_insert(self, key: str, value: str) -> str:
        p = f"<{_M}{quote(key, safe=':')}>"
        return (f"DELETE WHERE {{ GRAPH <{META_GRAPH}> {{ <{META_GRAPH}> {p} ?o }} }};\n"
                f"INSERT DATA {{ GRAPH <{META_GRAPH}> {{ <{META_GRAPH}> {p} "
                f"{Literal(value).n3()} }} }}")

    def _sync(self, force: bool = False) -> None:
        """Follow writes by other processes: when the server's change marks differ from the
        last ones seen (or written) here, bump the version counters the caches key on."""
        now = time.monotonic()
        if not force and now - self._synced_at < FRESHNESS:
            return
        with self._lock:
            if not force and time.monotonic() - self._synced_at < FRESHNESS:
                return  # another thread looked while this one waited: one round trip, not one each
            meta = self._read_meta()
            self._synced_at = time.monotonic()
            seen = (meta.get("change"), meta.get("tbox"))
            if seen == self._seen:
                return
            if seen[1] != self._seen[1]:
                self._invalidate()
            if seen[0] != self._seen[0]:
                self._data_version += 1
                self._label_version += 1
                self._label_log.append((self._label_version, "reset", "", ""))
            self._seen = seen

    @property
    def tbox_version(self) -> int:
        self._sync()
        return self._tbox_version

    @property
    def label_version(self) -> int:
        self._sync()
        return self._label_version

    @property
    def data_version(self) -> int:
        self._sync()
        return self._data_version

    # ------------------------------------------------------------------ transactions
    @contextmanager
    def _write(self, tbox: bool = False) -> Iterator[None]:
        """Collect the body's operations and send them as one update request (one transaction
        on the server), with a new change mark; nothing is sent when the body fails."""
        with self._lock:
            if self._ops is not None:  # nested: part of the enclosing request
                yield
                return
            self._ops, self._tbox_changed = [], tbox
            try:
                yield
                ops = self._ops
                if ops:
                    change = uuid.uuid4().hex
                    ops.append(self._meta_insert("change", change))
                    tbox_id = uuid.uuid4().hex if self._tbox_changed else self._seen[1]
                    if self._tbox_changed:
                        ops.append(self._meta_insert("tbox", tbox_id))
                    self._post_update(" ;\n".join(ops))
                    self._seen = (change, tbox_id)
                    if self._tbox_changed:
                        self._invalidate()
            except BaseException:
                self._pending_labels.clear()
                raise
            finally:
                self._ops = None
            if ops:
                self._data_version += 1
                for op, label, kind in self._pending_labels:
                    self._label_version += 1
                    self._label_log.append((self._label_version, op, label, kind))
            self._pending_labels.clear()

    def _put_ontology(self, graph: str, key: str, source: Callable[[], Graph], digest: str,
                      meta: dict[str, str]) -> None:
        """Store an ontology in its own graph with the Graph Store Protocol, unless the same
        file is there already; then record its hash (a crash between the two reloads it next
        time, which is harmless)."""
        if meta.get(f"ontology:{key}") == digest:
            return
        body = source().serialize(format="nt", encoding="utf-8")
        r = self._request("PUT", self._store_url, params={"graph": graph}, content=body,
                          headers={"Content-Type": "application/n-triples"})
        if r.status_code not in (200, 201, 204):
            raise KBFileError(f"{self.url}: the server refused the ontology graph <{graph}> "
                              f"({r.status_code}: {r.text.strip()[:200]})")
        with self._write(tbox=True):
            self._ops.append(self._meta_insert(f"ontology:{key}", digest))

    # ------------------------------------------------------------------ low-level triples
    def _insert(self, triples: Iterable[Triple]) -> None:
        by_graph: dict[str, list[str]] = collections.defaultdict(list)
        for s, p, o in triples:
            by_graph[graph_of(s)].append(f"<{s}> <{p}> {_term_text(o)} .")
        for g, lines in by_graph.items():
            self._ops.append(f"INSERT DATA {{ GRAPH <{g}> {{\n" + "\n".join(lines) + "\n} }")

    def _structure_subjects(self, root: str) -> list[str]:
        """The graphs to drop for ``root``: its own (dropping a missing graph is silent)."""
        return [root]

    def _delete_subjects(self, graphs: list[str]) -> None:
        for g in graphs:
            self._ops.append(f"DROP SILENT GRAPH <{g}>")

    def _triples_of(self, root: str) -> list[Triple]:
        _, rows = self._select(f"SELECT ?s ?p ?o WHERE {{ GRAPH <{root}> {{ ?s ?p ?o }} }}")
        return [(r["s"]["value"], r["p"]["value"], _value(r["o"])) for r in rows]

    def _kind_at(self, root: str) -> str | None:
        _, rows = self._select(f"SELECT ?t WHERE {{ GRAPH <{root}> {{ <{root}> a ?t }} }}")
        types = {r["t"]["value"] for r in rows}
        return next((kind for t, kind in CLASS_KIND.items() if t in types), None)

    def _label_at(self, root: str) -> str:
        _, rows = self._select(f"SELECT ?l WHERE {{ GRAPH <{root}> {{ <{root}> <{RDFS_LABEL}> "
                               "?l } } LIMIT 1")
        return rows[0]["l"]["value"] if rows else ""

    # ------------------------------------------------------------------ structures
    def _stored(self, label: str, kind: str | None) -> tuple[str, list[Triple]]:
        """The root and triples of the structure with ``label`` in one query, its kind read
        from them rather than asked for first (NotFoundError as the embedded store's)."""
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = root_iri(kind or "task", label)
        triples = self._triples_of(root)
        types = {o for s, p, o in triples if s == root and p == RDF_TYPE}
        found = next((k for t, k in CLASS_KIND.items() if t in types), None)
        if found is None or (kind is not None and found != kind):
            what = "graph" if kind == "graph" else (kind or "activity")
            raise NotFoundError(f"no stored {what} with label {label!r}")
        return root, triples

    def load(self, label: str, kind: str | None = None) -> Structure:
        """The stored structure with ``label``: one query for the whole of its graph."""
        return decode(*self._stored(label, kind), self.class_name)

    def provenance(self, label: str, kind: str | None = None):
        """As the embedded store's, in one query (see :meth:`_stored`)."""
        from kb import provenance
        return provenance.read(*self._stored(label, kind))

    @contextmanager
    def _read(self) -> Iterator[None]:
        """No lock around reads: each is one request the server answers from a consistent
        state, other robots write between any two of them anyway, and holding the lock over a
        round trip would queue every concurrent request of the service behind it."""
        yield

    def update_graph(self, graph, vertices=(), transitions=(), weights=()) -> str:
        """The embedded store's incremental graph update as SPARQL: the named vertices and
        transitions rewritten, weights changed in place, all in one request."""
        from kb import codec
        from kb.codec import encode
        root = root_iri("graph", graph.name)
        class_iri = self.class_iri
        with self._write():
            _, rows = self._select(f"SELECT ?t ?n WHERE {{ GRAPH <{root}> {{ <{root}> a ?t "
                                   f"OPTIONAL {{ <{root}> <{codec.TK.demonstrations}> ?n }} }} }}")
            types = {r["t"]["value"] for r in rows}
            found = next((kind for t, kind in CLASS_KIND.items() if t in types), None)
            if found is None:
                self._insert(encode(graph, class_iri)[1])
                return root
            if found != "graph":  # pragma: no cover - graphs have their own label space
                raise ConflictError(f"{root} is not a task graph")
            stored = next((int(r["n"]["value"]) for r in rows if "n" in r), 0)
            for pred in (codec.TK.demonstrations, codec.TK.graphProperty):
                self._ops.append(f"DELETE WHERE {{ GRAPH <{root}> {{ <{root}> <{pred}> ?o }} }}")
            w = codec._Writer()
            # demonstration records only for the demonstrations this update adds
            codec.graph_root_triples(w, root, graph, class_iri, since=stored)
            position = {name: n for n, name in enumerate(graph.vertices)}
            parts = [codec.vertex_iri(root, name) for name in vertices]
            parts += [codec.transition_iri(root, n) for n in transitions]
            for name in vertices:
                codec.graph_vertex_triples(w, root, position[name], name, class_iri)
            for n in transitions:
                codec.graph_transition_triples(w, root, n, graph.transitions[n], class_iri)
            if parts:  # each rewritten part and everything below it
                listed = ", ".join(f"<{p}>" for p in parts)
                below = " || ".join(f'STRSTARTS(STR(?s), "{p}/")' for p in parts)
                self._ops.append(
                    f"DELETE {{ GRAPH <{root}> {{ ?s ?p ?o }} }} WHERE {{ GRAPH <{root}> "
                    f"{{ ?s ?p ?o FILTER(?s IN ({listed}) || {below}) }} }}")
            for n in weights:
                t = codec.transition_iri(root, n)
                self._ops.append(f"DELETE WHERE {{ GRAPH <{root}> {{ <{t}> <{codec.TK.weight}> "
                                 "?w } }")
                w.add(t, codec.TK.weight, graph.transitions[n].weight)
            self._insert(w.triples)
            return root

    def structures(self, kind: str | None = None) -> list[ActivityInfo]:
        """Every stored structure (optionally of one kind), sorted by label: one query."""
        kinds = [kind] if kind else list(KIND_CLASS)
        values = " ".join(f"<{KIND_CLASS[k]}>" for k in kinds)
        _, rows = self._select(
            f"SELECT ?g ?t ?l WHERE {{ GRAPH ?g {{ ?g a ?t . OPTIONAL {{ ?g <{RDFS_LABEL}> ?l }} "
            f"}} VALUES ?t {{ {values} }} }}")
        types: dict[str, set] = collections.defaultdict(set)
        labels: dict[str, str] = {}
        all_types = self._root_types([r["g"]["value"] for r in rows]) if kind else None
        for r in rows:
            g = r["g"]["value"]
            types[g].add(r["t"]["value"])
            if "l" in r:
                labels.setdefault(g, r["l"]["value"])
        out = []
        for g, ts in types.items():
            if not _is_structure_part(g):
                continue
            ts = all_types.get(g, ts) if all_types is not None else ts
            found = next((k for t, k in CLASS_KIND.items() if t in ts), None)
            if found in kinds:
                out.append(ActivityInfo(labels.get(g, g), found, g))
        return sorted(out, key=lambda a: normalize_label(a.label))

    def _root_types(self, roots: list[str]) -> dict[str, set]:
        """All kind types of the given roots (an inferred task is also a tk:Task)."""
        if not roots:
            return {}
        values = " ".join(f"<{r}>" for r in set(roots))
        kinds = " ".join(f"<{c}>" for c in CLASS_KIND)
        _, rows = self._select(f"SELECT ?g ?t WHERE {{ VALUES ?g {{ {values} }} VALUES ?t "
                               f"{{ {kinds} }} GRAPH ?g {{ ?g a ?t }} }}")
        out: dict[str, set] = collections.defaultdict(set)
        for r in rows:
            out[r["g"]["value"]].add(r["t"]["value"])
        return out

    # ------------------------------------------------------------------ the TBox as plain data
    def _read_classes(self) -> dict[str, ClassInfo]:
        with self._lock:
            return super()._read_classes()

    def _class_table(self) -> dict[str, ClassInfo]:
        _, rows = self._select(
            f"SELECT ?c ?p ?l ?m WHERE {{ ?c a <{OWL_CLASS}> FILTER(isIRI(?c)) "
            f"OPTIONAL {{ ?c <{RDFS_SUBCLASSOF}> ?p FILTER(isIRI(?p) && ?p != <{OWL_THING}>) }} "
            f"OPTIONAL {{ ?c <{RDFS_LABEL}> ?l }} OPTIONAL {{ ?c <{RDFS_COMMENT}> ?m }} }}")
        parents: dict[str, set] = collections.defaultdict(set)
        label: dict[str, str] = {}
        comment: dict[str, str] = {}
        for r in rows:
            c = r["c"]["value"]
            parents[c]
            if "p" in r:
                parents[c].add(r["p"]["value"])
            if "l" in r:
                label.setdefault(c, r["l"]["value"])
            if "m" in r:
                comment.setdefault(c, r["m"]["value"])
        return {c: ClassInfo(_local_name(c), c, tuple(sorted(ps)), label.get(c, ""),
                             comment.get(c, "")) for c, ps in parents.items()}

    def class_annotations(self, name: str, prop: str) -> list[str]:
        iri = self.class_info(name).iri
        _, rows = self._select(f"SELECT DISTINCT ?o WHERE {{ <{iri}> <{prop}> ?o FILTER isIRI(?o) }}")
        return sorted(self.class_name(r["o"]["value"]) for r in rows)

    def individual_class(self, name: str) -> str | None:
        classes = self.classes()
        by_iri = {c.iri: c.name for c in classes.values()}
        lit = Literal(name).n3()
        _, rows = self._select(
            f"SELECT ?s ?t WHERE {{ {{ BIND(<{KB_NAMESPACE}{quote(name, safe='')}> AS ?s) "
            f"?s a ?t }} UNION {{ ?s <{RDFS_LABEL}> {lit} . ?s a ?t }} }} LIMIT 200")
        for r in rows:
            s, t = r["s"]["value"], r["t"]["value"]
            if r["s"]["type"] == "uri" and not _is_structure_part(s) and t in by_iri \
                    and t not in CLASS_KIND:
                return by_iri[t]
        return None

    def instances_of(self, class_names) -> dict[str, str]:
        iris = {self.class_iri(n): n for n in class_names}
        if not iris:
            return {}
        values = " ".join(f"<{i}>" for i in iris)
        _, rows = self._select(f"SELECT DISTINCT ?s ?t WHERE {{ VALUES ?t {{ {values} }} "
                               "?s a ?t FILTER isIRI(?s) }")
        out: dict[str, str] = {}
        for r in sorted(rows, key=lambda r: list(iris).index(r["t"]["value"])):
            s = r["s"]["value"]
            if not _is_structure_part(s):
                out[_local_name(s)] = iris[r["t"]["value"]]
        return out

    # ------------------------------------------------------------------ SPARQL
    def sparql(self, query: str) -> Any:
        result = self.execute(query)
        if result.form == "SELECT":
            return [[_plain(t) for t in row] for row in result.rows]
        if result.form == "ASK":
            return result.boolean
        if result.form == "UPDATE":
            return None
        return result.graph

    def sparql_select(self, query: str) -> tuple[list[str], list[list]]:
        result = self.execute(query)
        if result.form != "SELECT":
            raise SparqlError(f"expected a SELECT query, got {result.form}")
        return result.vars, [[_plain(t) for t in row] for row in result.rows]

    def execute(self, query: str, timeout: float | None = None) -> SparqlResult:
        """Forward a query or update to the server (the KB's prefixes added), results as
        rdflib terms. An update changes anything, so it gets a new change and TBox mark in
        the same request and the caches here start over."""
        form = query_form(query)
        text = _with_prefixes(query)
        if form == "UPDATE":
            if timeout is not None:
                self._bound_update(text, timeout)
            with self._write(tbox=True):
                self._ops.append(text.rstrip().rstrip(";") + "\n")
                self._pending_labels.append(("reset", "", ""))
            return SparqlResult(form)
        if form in ("SELECT", "ASK"):
            data = self._post_query(text, "application/sparql-results+json", timeout).json()
            if form == "ASK":
                return SparqlResult(form, boolean=bool(data["boolean"]))
            names = data["head"].get("vars", [])
            rows = [[_rdf_term(b[v]) if v in b else None for v in names]
                    for b in data["results"]["bindings"]]
            return SparqlResult(form, names, rows)
        r = self._post_query(text, "application/n-triples", timeout)
        graph = Graph()
        from ontology.vocab import PREFIXES
        for prefix, iri in PREFIXES.items():
            graph.bind(prefix, iri)
        graph.parse(data=r.text, format="nt")
        return SparqlResult(form, graph=graph)

    def _bound_update(self, text: str, timeout: float) -> None:
        """Refuse an update whose WHERE patterns would run past ``timeout`` or match more than
        :data:`MAX_UPDATE_SOLUTIONS` solutions, before sending it: a SPARQL server cannot be
        told to give up on an update (Oxigraph's time limit is for queries), and a runaway one
        would hold it for every robot of the fleet. Each pattern is counted as a query under
        the time limit first; nothing is changed when one is refused."""
        prologue = text[:_PROLOGUE.match(text).end()]
        for pattern in where_patterns(text):
            try:
                _, rows = self._select(f"{prologue} SELECT (COUNT(*) AS ?n) WHERE {pattern}",
                                       timeout)
            except SparqlTimeout:
                raise SparqlTimeout(f"the update ran longer than the time limit of {timeout:g} s "
                                    "(its WHERE pattern alone did) and was not applied; nothing "
                                    "was changed") from None
            n = int(rows[0]["n"]["value"]) if rows else 0
            if n > MAX_UPDATE_SOLUTIONS:
                raise SparqlError(f"the update's WHERE pattern has {n} solutions, over the "
                                  f"limit of {MAX_UPDATE_SOLUTIONS}; nothing was changed")

    # ------------------------------------------------------------------ import / export
    def triple_count(self) -> int:
        _, rows = self._select("SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }")
        return int(rows[0]["n"]["value"])

    def rdflib_graph(self) -> Graph:
        """A snapshot of the whole KB (every graph merged) as an rdflib Graph; the meta graph's
        change marks are the store's bookkeeping, not knowledge, and stay out of it."""
        r = self._post_query(f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ ?s ?p ?o "
                             f"FILTER(?s != <{META_GRAPH}>) }}", "application/n-triples")
        g = Graph()
        g.parse(data=r.text, format="nt")
        return g

    def export(self, fmt: str = "turtle") -> bytes:
        from kb.transfer import export_graph
        return export_graph(self, fmt)

    def import_file(self, path: str | Path,
                    progress: Callable[[int, int], None] | None = None) -> int:
        """Merge an RDF file into the KB with the embedded store's rules, in one request:
        structures into their own graphs (replacing stored ones), other new terms into the
        graph ``kb:imported``."""
        from kb.transfer import import_plan
        graph = parse_ontology_file(path)
        roots, kept = import_plan(graph, self._defined)
        with self._write(tbox=True):
            self._delete_subjects([str(r) for r in roots])
            by_graph: dict[str, list[str]] = collections.defaultdict(list)
            for n, (s, p, o) in enumerate(kept):
                g = graph_of(str(s)) if isinstance(s, URIRef) and \
                    str(s).startswith(KB_NAMESPACE) else KB_NAMESPACE + "imported"
                by_graph[g].append(f"{s.n3()} {p.n3()} {o.n3()} .")
                if progress is not None and (n % 2000 == 0 or n == len(kept) - 1):
                    progress(n + 1, len(kept))
            for g, lines in by_graph.items():
                self._ops.append(f"INSERT DATA {{ GRAPH <{g}> {{\n" + "\n".join(lines) + "\n} }")
            self._pending_labels.append(("reset", "", ""))
        return len(kept)

    def _defined(self, iris: list[str]) -> set[str]:
        out: set[str] = set()
        for i in range(0, len(iris), 400):
            values = " ".join(f"<{x}>" for x in iris[i:i + 400])
            _, rows = self._select(f"SELECT DISTINCT ?s WHERE {{ VALUES ?s {{ {values} }} "
                                   "?s ?p ?o }")
            out.update(r["s"]["value"] for r in rows)
        return out

    @property
    def world(self):
        raise AttributeError("the remote backend has no owlready2 World")
