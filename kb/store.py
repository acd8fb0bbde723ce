"""The knowledge base: one implementation over a small backend (:mod:`kb.backend`).

Everything the robot learns is kept in one RDF dataset, laid out the same on every backend
(docs/ontology.md, "The dataset"):

* the TBox in the named graph ``<http://taskkb.org/ontology>``, each extension ontology in the
  graph named by its ontology IRI;
* each stored structure in its own named graph, named by its root IRI
  (``<http://taskkb.org/kb/activity/patrol-the-lab>``), so a save, replace or delete is one
  atomic write (``DROP SILENT GRAPH`` + ``INSERT DATA`` in one update request);
* other KB individuals (version records, agents) in a graph per their first two IRI segments;
* bookkeeping -- the format mark, which ontology files are loaded, change marks -- in
  ``<http://taskkb.org/kb/meta>``.

A query with no dataset of its own sees the union of all graphs; ``FROM``, ``FROM NAMED``, the
protocol's ``default-graph-uri``/``named-graph-uri`` and an update's ``WITH``/``USING`` keep
their standard meaning, and an update without ``GRAPH``/``WITH`` writes the default graph.

The backend is an on-disk Oxigraph store in this process (:mod:`kb.embedded`) or a SPARQL 1.1
server (:mod:`kb.remote`), which is also how a KB directory held by a running ``taskkb serve``
is reached (:mod:`kb.store_process`). Nothing above ``kb/`` sees which.
"""

from __future__ import annotations

import collections
import functools
import shutil
import tempfile
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator
from urllib.parse import quote

from kb.backend import RDF_MEDIA, Backend, term_text
from kb.codec import CLASS_KIND, IRI, KIND_CLASS, Triple, decode, encode, root_iri
from kb.sparql import (SparqlResult, SparqlTimeout, has_dataset, query_form, where_patterns,
                       with_prefixes, with_using)
from kb.structures import KINDS, Structure, normalize_label
from ontology import TBOX_PATH
from ontology.errors import (ConflictError, KBFileError, NotFoundError, SparqlError,
                             UnknownTermError, ValidationError)
from ontology.loader import file_digest, ontology_document
from ontology.vocab import (KB_NAMESPACE, NAMESPACE, ONTOLOGY_IRI, OWL_CLASS, OWL_THING,
                            RDF_TYPE, RDFS_COMMENT, RDFS_LABEL, RDFS_SUBCLASSOF)

FORMAT_MARK = "taskkb-kb-2"
META_GRAPH = KB_NAMESPACE + "meta"
_M = KB_NAMESPACE + "meta#"
TBOX_GRAPH = ONTOLOGY_IRI
#: the most solutions an update's WHERE pattern may have when the update has a time limit
MAX_UPDATE_SOLUTIONS = 1_000_000
#: how long a version counter may trust the last look at a shared server's change marks (s):
#: reads of structures always go to the store; this bounds only how stale a cache may be
FRESHNESS = 0.05
#: how long past FRESHNESS a caller that must not wait may still use the marks it has while
#: they are read again in the background (:attr:`KnowledgeBase.fresh`)
GRACE = 0.2


@dataclass(frozen=True)
class ClassInfo:
    """A named class of the KB's TBox (shipped or extension), as plain data."""

    name: str
    iri: str
    parents: tuple[str, ...]
    label: str
    comment: str


@dataclass(frozen=True)
class ActivityInfo:
    """A stored structure's identity: its label, kind and root IRI."""

    label: str
    kind: str
    iri: str


@functools.lru_cache(maxsize=1 << 16)  # called for every triple of every save: IRIs repeat
def graph_of(iri: str) -> str:
    """The named graph a KB subject lives in: its structure's root for a structure part (the
    root IRI itself), else the first two segments below the KB namespace."""
    if not iri.startswith(KB_NAMESPACE):
        return KB_NAMESPACE + "data"
    parts = iri[len(KB_NAMESPACE):].split("/")
    return KB_NAMESPACE + "/".join(parts[:2])


def is_structure_part(iri: str) -> bool:
    rest = iri[len(KB_NAMESPACE):] if iri.startswith(KB_NAMESPACE) else ""
    return rest.split("/")[0] in ("activity", "graph")


def local_name(iri: str) -> str:
    for sep in ("#", "/"):
        if sep in iri:
            iri = iri.rsplit(sep, 1)[1] or iri
    return iri


def _meta_op(key: str, value: str) -> str:
    p = f"<{_M}{quote(key, safe=':')}>"
    return (f"DELETE WHERE {{ GRAPH <{META_GRAPH}> {{ <{META_GRAPH}> {p} ?o }} }};\n"
            f"INSERT DATA {{ GRAPH <{META_GRAPH}> {{ <{META_GRAPH}> {p} "
            f"{term_text(value)} }} }}")


#: the most triples one INSERT DATA operation carries (Virtuoso's parser gives up near 5,000)
INSERT_CHUNK = 1000


def _insert_ops(triples: Iterable[Triple], graph_for: Callable[[str], str] = graph_of
                ) -> list[str]:
    """INSERT DATA operations for ``triples``, each in its subject's graph, at most
    :data:`INSERT_CHUNK` triples an operation (the codec writes no blank nodes, so a chunk
    boundary cannot split one)."""
    by_graph: dict[str, list[str]] = collections.defaultdict(list)
    for s, p, o in triples:
        by_graph[graph_for(s)].append(f"<{s}> <{p}> {term_text(o)} .")
    return [f"INSERT DATA {{ GRAPH <{g}> {{\n" + "\n".join(lines[i:i + INSERT_CHUNK]) + "\n} }"
            for g, lines in by_graph.items() for i in range(0, len(lines), INSERT_CHUNK)]


def _by_pair(triples: Iterable[Triple]) -> dict[tuple[str, str], set]:
    """``triples`` as (subject, predicate) -> the set of their objects, each with its type
    (True == 1, yet they are not the same term)."""
    out: dict[tuple[str, str], set] = collections.defaultdict(set)
    for s, p, o in triples:
        out[(s, p)].add((type(o), o))
    return out


class KnowledgeBase:
    """Everything the robot learns, in one RDF dataset. Open with :meth:`open`; use as a
    context manager.

    >>> with KnowledgeBase.open() as kb:
    ...     kb.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Clean }")
    True
    """

    def __init__(self, backend: Backend, path: Path | None = None,
                 tmpdir: str | None = None, owner: Any = None) -> None:
        self._backend = backend
        self.path = path
        self.url = getattr(backend, "url", None)
        self._tmpdir = tmpdir
        self._owner = owner  # a store process this KB started and stops at close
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
        self._refreshing = False  # a background read of the change marks is under way
        #: (root, data version, change mark, sole-writer token, triples) of the last save
        #: (:meth:`_stored_triples`)
        self._written: tuple | None = None
        self._refresher: threading.Thread | None = None
        self._wake = threading.Event()
        self._closed = False

    def __repr__(self) -> str:
        return f"KnowledgeBase({self._backend.location!r})"

    @property
    def backend(self) -> Backend:
        """The engine under this KB (read-only use: its ``location``, ``shared``)."""
        return self._backend

    # ------------------------------------------------------------------ opening and closing
    @classmethod
    def open(cls, path: str | Path | None = None, ontology: str | Path | None = None, *,
             timeout: float = 30.0, **server: Any) -> KnowledgeBase:
        """Open (creating if needed) the KB at ``path``; ``None`` gives a private temporary one.

        ``path`` is a directory (an Oxigraph store); an ``http://``/``https://`` URL opens the
        KB kept in that SPARQL 1.1 server instead (``server`` keywords: ``query_url``,
        ``update_url``, ``store_url``, ``auth``). A directory that a running ``taskkb serve``
        holds is reached through its store server.

        ``ontology`` is an extra OWL file (RDF/XML, OWL/XML or Turtle) that extends the TBox;
        HermiT checks it first. Raises :class:`KBFileError` for what is not a taskkb KB (an
        earlier-format file names ``taskkb migrate``; a directory in use names its process)
        and :class:`OntologyError` for a malformed or inconsistent OWL file; in both cases
        nothing is modified.
        """
        extra = None
        if ontology is not None:
            ext_path = Path(ontology)
            extra = (ext_path,) + ontology_document(ext_path)[:2]  # malformed: nothing touched
        if isinstance(path, str) and path.startswith(("http://", "https://")):
            from kb.remote import ServerBackend
            backend: Backend = ServerBackend(path, timeout=timeout, **server)
            return cls._start(backend, None, None, extra, created=False)
        from kb import embedded
        tmpdir = None
        if path is None:
            tmpdir = tempfile.mkdtemp(prefix="taskkb-")
            path = Path(tmpdir) / "kb"
        path = Path(path).expanduser()
        embedded.check_location(path)
        created = not path.exists()
        try:
            backend = embedded.EmbeddedBackend(path)
        except embedded.StoreHeld as held:
            url = held.holder.get("url")
            if url and embedded.pid_alive(held.holder.get("pid")):
                from kb.remote import ServerBackend
                try:
                    return cls._start(ServerBackend(url, timeout=timeout), path, None, extra,
                                      created=False)
                except KBFileError:
                    raise
                except Exception:
                    pass
            raise KBFileError(str(held)) from None
        return cls._start(backend, path, tmpdir, extra, created)

    @classmethod
    def serve(cls, path: str | Path | None = None, ontology: str | Path | None = None, *,
              timeout_s: float = 10.0) -> KnowledgeBase:
        """Open the KB directory ``path`` (None: a private temporary one) through a store
        process of its own (:mod:`kb.store_process`), so a query can be stopped at its time
        limit (``timeout_s``, whole seconds) and its CPU freed; other processes reach the
        directory through that process meanwhile. Closing the KB stops the process.
        What ``taskkb serve`` and :func:`service.app.create_app` use."""
        from kb.remote import ServerBackend
        from kb.store_process import serve_directory
        extra = None
        if ontology is not None:
            ext_path = Path(ontology)
            extra = (ext_path,) + ontology_document(ext_path)[:2]
        tmpdir = None
        if path is None:
            tmpdir = tempfile.mkdtemp(prefix="taskkb-")
            path = Path(tmpdir) / "kb"
        path = Path(path).expanduser()
        from kb import embedded
        if embedded.held_here(path):
            # this process holds the directory already (a program that opened the KB and then
            # builds the app over it): share its store; queries then run to their end
            return cls.open(path, ontology)
        created = not path.exists()
        server = serve_directory(path, timeout_s)
        try:
            backend = ServerBackend(server.url, timeout=max(30.0, timeout_s * 3))
            return cls._start(backend, path, tmpdir, extra, created, owner=server)
        except BaseException:
            server.stop()
            if tmpdir:
                shutil.rmtree(tmpdir, ignore_errors=True)
            raise

    @classmethod
    def _start(cls, backend: Backend, path: Path | None, tmpdir: str | None, extra,
               created: bool, owner: Any = None) -> KnowledgeBase:
        kb = cls(backend, path, tmpdir, owner)
        try:
            kb._prepare(extra)
        except BaseException:
            kb.close()
            if owner is not None:
                owner.stop()
            if created and path is not None and tmpdir is None:
                shutil.rmtree(path, ignore_errors=True)  # do not leave a half-made KB behind
            raise
        return kb

    def _prepare(self, extra) -> None:
        """Check the dataset is a taskkb KB (or make it one) and load the ontologies unless
        the same files are loaded already."""
        meta = self._read_meta()
        fmt = meta.get("format")
        if fmt is None and self._has_data():
            raise KBFileError(f"{self._backend.location}: holds RDF data but not a taskkb "
                              "knowledge base (no taskkb format mark); open an empty store, or "
                              "import the data into a KB with `taskkb import`")
        if fmt not in (None, FORMAT_MARK):
            raise KBFileError(f"{self._backend.location}: holds a taskkb KB of unknown format "
                              f"{fmt!r}")
        if extra is not None:
            ext_path, ext_iri, ext_nt = extra
            if meta.get(f"ontology:extra:{ext_path.name}") != file_digest(ext_path):
                from ontology.consistency import check_consistent
                check_consistent(ontology_document(TBOX_PATH)[1], ext_path, ext_iri, ext_nt)
        with self._write(tbox=fmt is None):
            if fmt is None:
                self._ops.append(_meta_op("format", FORMAT_MARK))
            self._load_ontology(TBOX_GRAPH, "tbox", TBOX_PATH, meta)
            if extra is not None:
                self._load_ontology(extra[1], f"extra:{extra[0].name}", extra[0], meta)
        if self._backend.shared:
            self._check_server()
        self._sync(force=True)
        self._invalidate()

    def _has_data(self) -> bool:
        hidden = self._backend.system_graphs
        if hidden:
            listed = ", ".join(f"<{g}>" for g in hidden)
            return self._backend.ask(f"ASK {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(?g NOT IN ({listed})) }}")
        return self._backend.ask("ASK { ?s ?p ?o }")

    def _check_server(self) -> None:
        """A shared server must give the union default graph (taskkb's reads need it) and keep
        ``FROM`` (users' queries need it); say which it does not."""
        probe = f"ASK {{ <{META_GRAPH}> <{_M}format> ?f }}"
        if not self._backend.ask(probe):
            raise KBFileError(
                f"{self._backend.location}: the server's default graph is not the union of its "
                "named graphs, which taskkb's queries need (Oxigraph gives it per request; for "
                "Fuseki set tdb2:unionDefaultGraph true)")
        ignored = self._backend.execute(
            f"ASK FROM <urn:taskkb:nothing> {{ <{META_GRAPH}> ?p ?o }}", "ASK", union=False)
        if ignored.boolean:
            raise KBFileError(
                f"{self._backend.location}: the server ignores FROM (an Oxigraph server "
                "started with --union-default-graph, which also refuses WITH and USING); "
                "restart it without that flag: taskkb asks for the union per request")

    def _load_ontology(self, graph: str, key: str, source: Path, meta: dict[str, str]) -> None:
        """Replace ``graph`` with the ontology file ``source`` unless the same file content is
        loaded already (inside the opening write, so a crash leaves the previous one)."""
        digest = file_digest(source)
        if meta.get(f"ontology:{key}") == digest:
            return
        _iri, nt, _n = ontology_document(source)
        # loaded as fast as the backend can (a bulk load embedded, the Graph Store Protocol on
        # a server); the hash follows in the opening update, so a crash between the two only
        # loads the file again next time
        self._backend.load_graph(graph, nt)
        self._ops.append(_meta_op(f"ontology:{key}", digest))
        self._tbox_changed = True

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._wake.set()  # the background reader of the change marks ends
        with self._lock:
            self._backend.close()
        if self._owner is not None:
            self._owner.stop()
        if self._tmpdir:
            shutil.rmtree(self._tmpdir, ignore_errors=True)

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ change marks
    def _read_meta(self) -> dict[str, str]:
        _, rows = self._backend.peek(f"SELECT ?p ?o WHERE {{ GRAPH <{META_GRAPH}> "
                                       f"{{ <{META_GRAPH}> ?p ?o }} }}")
        return {str(p)[len(_M):]: str(o) for p, o in rows if str(p).startswith(_M)}

    def _sync(self, force: bool = False) -> None:
        """Follow writes by other processes on a shared server: when its change marks differ
        from the last ones seen (or written) here, bump the counters the caches key on."""
        if not self._backend.shared:
            return
        now = time.monotonic()
        if not force and (now - self._synced_at < FRESHNESS or (
                self._refreshing and now - self._synced_at < FRESHNESS + GRACE)):
            return  # fresh, or being read in the background (stale-while-revalidate)
        with self._lock:
            if not force and time.monotonic() - self._synced_at < FRESHNESS:
                return  # another thread looked while this one waited: one round trip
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

    def _invalidate(self) -> None:
        self._tbox_version += 1
        self._classes = None

    @property
    def fresh(self) -> bool:
        """True when the versions below can be read without waiting for a shared server:
        nobody else writes, or its change marks were read less than :data:`FRESHNESS`
        seconds ago, or less than ``FRESHNESS + GRACE`` ago while they are read again in a
        background thread (started here; stale-while-revalidate, so a caller that must not
        wait, the service's event loop, never queues behind the round trip). Past that it
        is False, and the caller takes the path that may wait."""
        if not self._backend.shared:
            return True
        age = time.monotonic() - self._synced_at
        if age < FRESHNESS:
            return True
        if age >= FRESHNESS + GRACE or self._closed:
            return False
        if not self._refreshing:
            self._refreshing = True
            if self._refresher is None:  # one thread per KB, woken (never started) per read
                self._refresher = threading.Thread(target=self._refresh_loop, daemon=True,
                                                   name="taskkb-marks")
                self._refresher.start()
            self._wake.set()
        return True

    def _refresh_loop(self) -> None:
        while True:
            self._wake.wait()
            self._wake.clear()
            if self._closed:
                return
            try:
                with self._lock:
                    if time.monotonic() - self._synced_at >= FRESHNESS:
                        self._sync(force=True)
            except Exception:  # noqa: BLE001 - the next read that waits reports the error
                pass
            finally:
                self._refreshing = False

    @property
    def tbox_version(self) -> int:
        """Grows whenever the TBox may have changed (open, import, SPARQL update); caches key on it."""
        self._sync()
        return self._tbox_version

    @property
    def label_version(self) -> int:
        """Grows whenever an activity label is added or removed (see :meth:`label_changes`)."""
        self._sync()
        return self._label_version

    def label_changes(self, since: int) -> list[tuple[str, str, str]] | None:
        """``(op, label, kind)`` for every label change after version ``since`` (op ``add`` or
        ``remove``), or None when they are not all known (too old, or an import or SPARQL
        update changed the KB wholesale): the caller rebuilds then."""
        if since == self._label_version:
            return []
        entries = []
        for e in reversed(self._label_log):  # newest first: the log holds up to 10,000
            if e[0] <= since:
                break
            entries.append(e)
        entries.reverse()
        if not entries or entries[0][0] != since + 1 or any(e[1] == "reset" for e in entries):
            return None
        return [(op, label, kind) for _v, op, label, kind in entries]

    @property
    def data_version(self) -> int:
        """Grows with every committed write; caches of stored structures key on it."""
        self._sync()
        return self._data_version

    # ------------------------------------------------------------------ transactions
    @contextmanager
    def _write(self, tbox: bool = False) -> Iterator[None]:
        """Collect the body's operations and apply them as one update request (one
        transaction on every backend), with a new change mark on a shared server; nothing is
        written when the body fails."""
        with self._lock:
            if self._ops is not None:  # nested: part of the enclosing request
                if tbox:
                    self._tbox_changed = True
                yield
                return
            self._ops, self._tbox_changed = [], tbox
            ops: list[str] = []
            try:
                yield
                ops = self._ops
                if ops:
                    tbox_id = self._seen[1]
                    if self._backend.shared:
                        change = uuid.uuid4().hex
                        ops.append(_meta_op("change", change))
                        if self._tbox_changed:
                            tbox_id = uuid.uuid4().hex
                            ops.append(_meta_op("tbox", tbox_id))
                    self._backend.update(" ;\n".join(ops))
                    if self._backend.shared:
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

    # ------------------------------------------------------------------ low-level triples
    def _select(self, query: str) -> list[list]:
        return self._backend.select(query)[1]

    def _insert(self, triples: Iterable[Triple]) -> None:
        self._ops.extend(_insert_ops(triples))

    def _drop(self, root: str) -> None:
        self._ops.append(f"DROP SILENT GRAPH <{root}>")

    def _triples_of(self, root: str) -> list[Triple]:
        rows = self._select(f"SELECT ?s ?p ?o WHERE {{ GRAPH <{root}> {{ ?s ?p ?o }} }}")
        return [(str(s), str(p), o) for s, p, o in rows]

    def _kind_at(self, root: str) -> str | None:
        rows = self._select(f"SELECT ?t WHERE {{ GRAPH <{root}> {{ <{root}> a ?t }} }}")
        types = {str(r[0]) for r in rows}
        return next((kind for t, kind in CLASS_KIND.items() if t in types), None)

    def _label_at(self, root: str) -> str:
        rows = self._select(f"SELECT ?l WHERE {{ GRAPH <{root}> {{ <{root}> <{RDFS_LABEL}> ?l "
                            "} } LIMIT 1")
        return str(rows[0][0]) if rows else ""

    def _stored(self, label: str, kind: str | None) -> tuple[str, list[Triple]]:
        """The root and triples of the structure with ``label`` in one query, its kind read
        from them rather than asked for first."""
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

    # ------------------------------------------------------------------ structures
    def save(self, structure: Structure, *, archive: bool = True) -> str:
        """Store ``structure`` whole, replacing one of the same kind and label; return its IRI.

        The one it replaces is kept as an earlier version (:meth:`versions`) unless
        ``archive`` is False: a dialog saving a draft over its own previous draft of the same
        training (one version per time a task is taught, not per sentence).

        Raises :class:`ConflictError` when the label belongs to a structure of another kind
        (activities share one label space), :class:`UnknownTermError` when a task graph names
        a class the TBox does not have. On any error nothing is written.
        """
        with self._lock:  # the record at the end is of this write
            nested = self._ops is not None  # a part of an enclosing write, committed later
            with self._write():
                root, triples = encode(structure,
                                       functools.lru_cache(maxsize=None)(self.class_iri))
                old, old_pairs = self._stored_triples(root)
                types = {o for s, p, o in old if s == root and p == RDF_TYPE}
                existing = next((k for t, k in CLASS_KIND.items() if t in types), None)
                if existing is not None and existing != structure.kind:
                    raise ConflictError(f"label {structure.label!r} is already used by a "
                                        f"stored {existing}; delete it first or choose another "
                                        "label")
                if existing is not None:
                    label = next((str(o) for s, p, o in old if s == root and p == RDFS_LABEL),
                                 "")
                    self._pending_labels.append(("remove", label, existing))
                    if archive:
                        self._archive(root, "replaced", old)  # the old version stays retrievable
                pairs = self._rewrite(root, old, triples, old_pairs)
                self._pending_labels.append(("add", structure.label, structure.kind))
                self._written = None
            if not nested:
                # what the graph holds now, for the next save of the same structure (a dialog
                # saves its draft after every utterance): valid while nothing else is written
                self._written = (root, self._data_version, self._seen[0],
                                 self._backend.sole_writer(),
                                 [t for t in triples if graph_of(t[0]) == root], pairs)
            return root

    def _stored_triples(self, root: str) -> tuple[list[Triple], dict | None]:
        """The triples of the graph ``root``: read from the store, or, when this KB wrote
        them last and nothing has been written since, the ones it wrote (and their
        :func:`_by_pair` index, else None). Nothing since: not by this KB (its data
        version), not by another connection to an embedded store (the backend's
        :meth:`~kb.backend.Backend.sole_writer` token), not by anyone on a shared server (one
        look at its change marks)."""
        w = self._written
        if w is None or w[0] != root or w[1] != self._data_version:
            return self._triples_of(root), None
        if self._backend.shared:
            trusted = self._read_meta().get("change") == w[2]
        else:
            trusted = w[3] is not None and self._backend.sole_writer() == w[3]
        return (list(w[4]), w[5]) if trusted else (self._triples_of(root), None)

    def _rewrite(self, root: str, old: list[Triple], new: list[Triple],
                 before: dict | None = None) -> dict:
        """Make the graph ``root`` hold the ``new`` triples where it held ``old`` (inside a
        write), rewriting only the (subject, predicate) pairs whose objects changed.

        A task taught by dialog is saved after every utterance that changed it and an
        utterance changes a few of its triples; dropping and inserting the whole graph made
        the write grow with the task (~0.06 ms a triple on Oxigraph). The pairs are deleted
        by pattern, not by their old values, so what the store holds is replaced whatever
        form its values come back in (a value that reads back in another type or form only
        makes its pair rewritten). When most pairs changed, the graph is written whole.
        ``before`` is ``old`` indexed by :func:`_by_pair` when this KB wrote it itself (the
        store holds exactly those terms): then a pair that only gained objects -- a task's
        ``hasItem`` as items are taught -- gets its new objects inserted and keeps the old
        ones, so a save does not grow with the task (Oxigraph inserts ~12 us a triple).
        Returns ``new``'s index in the graph (the next save's ``before``).
        """
        written = before is not None
        if before is None:
            before = _by_pair(old)
        after = _by_pair(t for t in new if graph_of(t[0]) == root)
        changed = {sp for sp in before.keys() | after.keys() if before.get(sp) != after.get(sp)}
        if not before or 2 * len(changed) > len(after):
            self._drop(root)
            self._insert(new)
            return after
        grown = {sp for sp in changed if sp in before and sp in after
                 and before[sp] <= after[sp]} if written else set()
        gone = sorted((changed - grown) & before.keys())
        if gone:  # one operation: each DELETE WHERE is a query of its own (~0.5 ms on Oxigraph)
            pairs = " ".join(f"(<{s}> <{p}>)" for s, p in gone)
            self._ops.append(f"DELETE {{ GRAPH <{root}> {{ ?s ?p ?o }} }} WHERE {{ GRAPH "
                             f"<{root}> {{ VALUES (?s ?p) {{ {pairs} }} ?s ?p ?o }} }}")
        self._insert(t for t in new if graph_of(t[0]) != root or (
            (t[0], t[1]) in changed
            and ((t[0], t[1]) not in grown or (type(t[2]), t[2]) not in before[(t[0], t[1])])))
        return after

    def update_graph(self, graph, vertices=(), transitions=(), weights=()) -> str:
        """Store a task graph incrementally: rewrite only the named vertices and transition
        indices (plus the graph's own counts), so learning one demonstration into a large graph
        costs what the demonstration touched (seed 003, Algorithm 1 updates edges in place).
        ``weights`` are transitions whose weight alone changed. Falls back to a whole save when
        the graph is not stored yet. One update request."""
        from kb import codec
        root = root_iri("graph", graph.name)
        class_iri = functools.lru_cache(maxsize=None)(self.class_iri)
        with self._write():
            rows = self._select(f"SELECT ?t ?n WHERE {{ GRAPH <{root}> {{ <{root}> a ?t "
                                f"OPTIONAL {{ <{root}> <{codec.TK.demonstrations}> ?n }} }} }}")
            types = {str(r[0]) for r in rows}
            found = next((kind for t, kind in CLASS_KIND.items() if t in types), None)
            if found is None:
                self._insert(encode(graph, class_iri)[1])
                self._pending_labels.append(("add", graph.name, "graph"))
                return root
            if found != "graph":  # pragma: no cover - graphs have their own label space
                raise ConflictError(f"{root} is not a task graph")
            stored = next((int(r[1]) for r in rows if r[1] is not None), 0)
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

    def load(self, label: str, kind: str | None = None) -> Structure:
        """The stored structure with ``label`` (any activity kind, or ``kind='graph'``)."""
        return decode(*self._stored(label, kind), self.class_name)

    def structure_triples(self, label: str, kind: str | None = None) -> tuple[str, list[Triple]]:
        """The root IRI and every triple of the stored structure ``label`` (its named graph),
        as plain values: what shape checks and tools that read the raw layout need."""
        return self._stored(label, kind)

    def exists(self, label: str, kind: str | None = None) -> bool:
        try:
            root = root_iri(kind or "task", label)
            if kind is not None and kind not in KINDS:
                return False
            found = self._kind_at(root)
            return found is not None and (kind is None or found == kind)
        except NotFoundError:
            return False

    def delete(self, label: str, kind: str | None = None, *, archive: bool = True) -> None:
        """Remove a stored structure and all its parts (NotFoundError if there is none); it
        is kept as an earlier version unless ``archive`` is False (see :meth:`save`)."""
        with self._write():
            root, old = self._stored(label, kind)
            types = {o for s, p, o in old if s == root and p == RDF_TYPE}
            found = next(k for t, k in CLASS_KIND.items() if t in types)
            label_now = next((str(o) for s, p, o in old if s == root and p == RDFS_LABEL), label)
            self._pending_labels.append(("remove", label_now, found))
            if archive:
                self._archive(root, "deleted", old)  # kept as an earlier version (versions())
            self._drop(root)

    def structures(self, kind: str | None = None) -> list[ActivityInfo]:
        """Every stored structure (optionally of one kind), sorted by label: one query."""
        kinds = [kind] if kind else list(KIND_CLASS)
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        values = " ".join(f"<{c}>" for c in CLASS_KIND)
        rows = self._select(
            f"SELECT ?g ?t ?l WHERE {{ GRAPH ?g {{ ?g a ?t . OPTIONAL {{ ?g <{RDFS_LABEL}> ?l }} "
            f"}} VALUES ?t {{ {values} }} }}")
        types: dict[str, set] = collections.defaultdict(set)
        labels: dict[str, str] = {}
        for g, t, lab in rows:
            types[str(g)].add(str(t))
            if lab is not None:
                labels.setdefault(str(g), str(lab))
        out = []
        for g, ts in types.items():
            if not is_structure_part(g):
                continue
            found = next((k for t, k in CLASS_KIND.items() if t in ts), None)
            if found in kinds:
                out.append(ActivityInfo(labels.get(g, g), found, g))
        return sorted(out, key=lambda a: normalize_label(a.label))

    # ------------------------------------------------------------------ the TBox as plain data
    def classes(self) -> dict[str, ClassInfo]:
        """Every named class of every ontology in the KB, by local name; read once per TBox
        version (one query), whatever the backend.

        Local names of tk: classes win over same-named classes of extension ontologies, which
        stay reachable by full IRI.
        """
        self._sync()
        classes = self._classes
        if classes is None:
            with self._lock:
                if self._classes is None:
                    by_iri = self._class_table()
                    self._classes = self._named(by_iri)
                    self._class_by_iri = {c.iri: c for c in self._classes.values()}
                    self._class_by_iri.update({i: c for i, c in by_iri.items()
                                               if i not in self._class_by_iri})
                classes = self._classes
        return classes

    def _class_table(self) -> dict[str, ClassInfo]:
        rows = self._select(
            f"SELECT ?c ?p ?l ?m WHERE {{ ?c a <{OWL_CLASS}> FILTER(isIRI(?c)) "
            f"OPTIONAL {{ ?c <{RDFS_SUBCLASSOF}> ?p FILTER(isIRI(?p) && ?p != <{OWL_THING}>) }} "
            f"OPTIONAL {{ ?c <{RDFS_LABEL}> ?l }} OPTIONAL {{ ?c <{RDFS_COMMENT}> ?m }} }}")
        parents: dict[str, set] = collections.defaultdict(set)
        label: dict[str, str] = {}
        comment: dict[str, str] = {}
        for c, p, lab, m in rows:
            c = str(c)
            parents[c]
            if p is not None:
                parents[c].add(str(p))
            if lab is not None:
                label.setdefault(c, str(lab))
            if m is not None:
                comment.setdefault(c, str(m))
        return {c: ClassInfo(local_name(c), c, tuple(sorted(ps)), label.get(c, ""),
                             comment.get(c, "")) for c, ps in parents.items()}

    @staticmethod
    def _named(by_iri: dict[str, ClassInfo]) -> dict[str, ClassInfo]:
        names: dict[str, ClassInfo] = {}
        order = sorted(by_iri.values(), key=lambda c: (not c.iri.startswith(NAMESPACE), c.iri))
        for c in order:
            names.setdefault(c.name, c)
        result = {}
        for name, c in names.items():
            parents = tuple(by_iri[p].name if p in by_iri and names.get(by_iri[p].name) is by_iri[p]
                            else p for p in c.parents)
            result[name] = ClassInfo(c.name, c.iri, parents, c.label, c.comment)
        return result

    def class_annotations(self, name: str, prop: str) -> list[str]:
        """Class names (or IRIs) a class points to through annotation ``prop`` (e.g.
        ``tk:valueClass``)."""
        iri = self.class_info(name).iri
        rows = self._select(f"SELECT DISTINCT ?o WHERE {{ <{iri}> <{prop}> ?o FILTER isIRI(?o) }}")
        return sorted(self.class_name(str(r[0])) for r in rows)

    def individual_class(self, name: str) -> str | None:
        """The class of the individual named ``name`` (``kb:<name>``, or by ``rdfs:label``), if
        the KB has one outside its stored structures; None otherwise."""
        classes = self.classes()
        by_iri = {c.iri: c.name for c in classes.values()}
        rows = self._select(
            f"SELECT ?s ?t WHERE {{ {{ BIND(<{KB_NAMESPACE}{quote(name, safe='')}> AS ?s) "
            f"?s a ?t }} UNION {{ ?s <{RDFS_LABEL}> {term_text(name)} . ?s a ?t }} }} LIMIT 200")
        for s, t in rows:
            s, t = str(s), str(t)
            if not s.startswith("_:") and not is_structure_part(s) and t in by_iri \
                    and t not in CLASS_KIND:
                return by_iri[t]
        return None

    def instances_of(self, class_names) -> dict[str, str]:
        """Named individuals (outside stored structures) typed with one of ``class_names``
        exactly, as ``name -> class``; callers pass a whole subtree to get its members."""
        iris = {self.class_iri(n): n for n in class_names}
        if not iris:
            return {}
        values = " ".join(f"<{i}>" for i in iris)
        rows = self._select(f"SELECT DISTINCT ?s ?t WHERE {{ VALUES ?t {{ {values} }} "
                            "?s a ?t FILTER isIRI(?s) }")
        order = list(iris)
        out: dict[str, str] = {}
        for s, t in sorted(rows, key=lambda r: order.index(str(r[1]))):
            s = str(s)
            if not is_structure_part(s):
                out[local_name(s)] = iris[str(t)]
        return out

    def class_iri(self, name: str) -> str:
        """The IRI of a class given by local name, ``tk:Name`` or full IRI (UnknownTermError)."""
        return self.class_info(name).iri

    def class_info(self, name: str) -> ClassInfo:
        classes = self.classes()
        key = name[3:] if name.startswith("tk:") else name
        if key in classes:
            return classes[key]
        info = self._class_by_iri.get(name)
        if info is not None:
            return info
        import difflib
        near = difflib.get_close_matches(key, list(classes), n=3)
        hint = f"; did you mean {', '.join(near)}?" if near else ""
        raise UnknownTermError(f"unknown class {name!r}{hint}")

    def class_name(self, iri: str) -> str:
        """The name :meth:`classes` uses for the class ``iri`` (its IRI if it has none)."""
        classes = self.classes()  # kept: another thread may invalidate self._classes meanwhile
        info = self._class_by_iri.get(iri)
        if info is None:
            return iri
        named = classes.get(info.name)
        return info.name if named is not None and named.iri == iri else iri

    # ------------------------------------------------------------------ SPARQL
    def sparql(self, query: str, *, default_graph_uri: Iterable[str] | None = None,
               named_graph_uri: Iterable[str] | None = None,
               using_graph_uri: Iterable[str] = (), using_named_graph_uri: Iterable[str] = ()
               ) -> Any:
        """Run a SPARQL 1.1 query or update with standard semantics.

        SELECT answers a list of rows, each a list of rdflib terms (``URIRef``, ``BNode``,
        ``Literal`` with datatype and language kept; None where unbound; ``term.toPython()``
        for the plain value); ASK a bool; CONSTRUCT/DESCRIBE an rdflib Graph; an update is
        applied atomically and persisted, and answers None. A query without a dataset of its
        own sees the union of all graphs; the keywords are the SPARQL 1.1 Protocol's dataset
        parameters. The prefixes ``tk:``, ``kb:``, ``rdf:``, ``rdfs:``, ``owl:``, ``xsd:``,
        ``prov:`` need no declaration.
        """
        result = self.execute(query, default_graph_uri=default_graph_uri,
                              named_graph_uri=named_graph_uri, using_graph_uri=using_graph_uri,
                              using_named_graph_uri=using_named_graph_uri)
        if result.form == "SELECT":
            return result.rows
        if result.form == "ASK":
            return result.boolean
        if result.form == "UPDATE":
            return None
        return result.graph

    def values(self, query: str, **dataset: Any) -> list[list]:
        """A SELECT's rows as plain Python values (the plain view beside :meth:`sparql`): IRIs
        and blank nodes as :class:`kb.codec.IRI` (a ``str``), literals as ``toPython()``
        values (str, int, float, bool, datetime)."""
        result = self.execute(query, **dataset)
        if result.form != "SELECT":
            raise SparqlError(f"expected a SELECT query, got {result.form}")
        return [[_plain(t) for t in row] for row in result.rows]

    def sparql_select(self, query: str) -> tuple[list[str], list[list]]:
        """A SELECT's variable names and rows of plain Python values (what the CLI prints)."""
        result = self.execute(query)
        if result.form != "SELECT":
            raise SparqlError(f"expected a SELECT query, got {result.form}")
        return result.vars, [[_plain(t) for t in row] for row in result.rows]

    def _dataset(self, query: str, default_graph_uri, named_graph_uri) -> dict:
        default = list(default_graph_uri) if default_graph_uri is not None else None
        named = list(named_graph_uri) if named_graph_uri is not None else None
        if default is not None or named is not None:
            if has_dataset(query):
                raise SparqlError("the query names its own dataset (FROM); it cannot also take "
                                  "default-graph-uri or named-graph-uri")
        return {"union": default is None and named is None and not has_dataset(query),
                "default_graphs": default, "named_graphs": named}

    def execute(self, query: str, timeout: float | None = None, *,
                default_graph_uri: Iterable[str] | None = None,
                named_graph_uri: Iterable[str] | None = None,
                using_graph_uri: Iterable[str] = (),
                using_named_graph_uri: Iterable[str] = ()) -> SparqlResult:
        """Any SPARQL 1.1 query or update, results as rdflib terms (:class:`SparqlResult`),
        within ``timeout`` s where the backend can stop a query (a server; the service keeps its
        store in one). An update changes anything, so the caches start over after it."""
        form = query_form(query)
        text, added = with_prefixes(query)
        try:
            if form == "UPDATE":
                if default_graph_uri or named_graph_uri:
                    raise SparqlError("default-graph-uri and named-graph-uri are for queries; an "
                                      "update takes using-graph-uri and using-named-graph-uri")
                text = with_using(text, using_graph_uri, using_named_graph_uri)
                if timeout is not None:
                    self._bound_update(text, timeout)
                if getattr(self._backend, "virtuoso", False):
                    # alone: Virtuoso needs a default graph named for an update without GRAPH,
                    # and naming one would confine the change marks' GRAPH patterns
                    with self._lock:
                        self._backend.update(text, timeout)
                    self._after_bulk_change()
                    return SparqlResult(form)
                with self._write(tbox=True):
                    self._ops.append(text.rstrip().rstrip(";") + "\n")
                    self._pending_labels.append(("reset", "", ""))
                return SparqlResult(form)
            if using_graph_uri or using_named_graph_uri:
                raise SparqlError("using-graph-uri and using-named-graph-uri are for updates; a "
                                  "query takes default-graph-uri and named-graph-uri")
            return self._backend.execute(text, form, timeout=timeout,
                                         **self._dataset(query, default_graph_uri,
                                                         named_graph_uri))
        except SparqlError as exc:
            raise _shift(exc, added) from None

    def _bound_update(self, text: str, timeout: float) -> None:
        """Refuse an update whose WHERE patterns would run past ``timeout`` or match more than
        :data:`MAX_UPDATE_SOLUTIONS` solutions, before it is applied: a store applies an update
        whole and cannot be told to give up on one (Oxigraph's time limit is for queries), and a
        runaway would hold the store for every client. Each pattern is counted as a query
        under the time limit first; nothing is changed when one is refused. Only where a
        query can be stopped (a store process or a server): in process, it would run to its
        end."""
        if not self._backend.shared:
            return
        from kb.sparql import prologue_end, update_dataset
        prologue = text[:prologue_end(text)]
        dataset = update_dataset(text)  # what the WHERE reads: FROM for USING and WITH
        for pattern in where_patterns(text):
            try:
                result = self._backend.execute(
                    f"{prologue} SELECT (COUNT(*) AS ?n) {dataset} WHERE {pattern}", "SELECT",
                    union=False, timeout=timeout)
            except SparqlTimeout:
                raise SparqlTimeout(f"the update ran longer than the time limit of {timeout:g} s "
                                    "(its WHERE pattern alone did) and was not applied; nothing "
                                    "was changed") from None
            n = int(result.rows[0][0]) if result.rows and result.rows[0][0] is not None else 0
            if n > MAX_UPDATE_SOLUTIONS:
                raise SparqlError(f"the update's WHERE pattern has {n} solutions, over the "
                                  f"limit of {MAX_UPDATE_SOLUTIONS}; nothing was changed")

    def execute_serialized(self, query: str, media_type: str, timeout: float | None = None, *,
                           default_graph_uri: Iterable[str] | None = None,
                           named_graph_uri: Iterable[str] | None = None) -> bytes:
        """A query's answer serialised by the engine as ``media_type`` (SPARQL results JSON,
        XML, CSV or TSV; Turtle, N-Triples, RDF/XML for graphs): what the Protocol endpoint
        sends."""
        form = query_form(query)
        if form == "UPDATE":
            raise SparqlError("an update has no answer to serialise")
        text, added = with_prefixes(query)
        try:
            return self._backend.serialize(text, form, media_type, timeout=timeout,
                                           **self._dataset(query, default_graph_uri,
                                                           named_graph_uri))
        except SparqlError as exc:
            raise _shift(exc, added) from None

    # ------------------------------------------------------------------ the Graph Store Protocol
    def graph_get(self, graph: str | None = None) -> Any:
        """One graph (None: the default graph) as an rdflib Graph (NotFoundError if absent)."""
        from rdflib import Graph
        data = self._backend.get_graph(graph)
        g = Graph()
        g.parse(data=data, format="nt")
        return g

    def graph_bytes(self, graph: str | None = None) -> bytes:
        """One graph (None: the default graph) as N-Triples (NotFoundError if absent)."""
        return self._backend.get_graph(graph)

    def graph_put(self, graph: str | None, data: bytes, fmt: str = "turtle") -> bool:
        """Replace one graph with an RDF document (``fmt``: turtle, ntriples, rdfxml or a media
        type); True when it existed before. Atomic; the caches start over."""
        return self._graph_write("put", graph, data, fmt)

    def graph_post(self, graph: str | None, data: bytes, fmt: str = "turtle") -> bool:
        """Merge an RDF document into one graph; True when it existed before."""
        return self._graph_write("post", graph, data, fmt)

    def graph_delete(self, graph: str | None) -> bool:
        """Remove one graph (the default graph: empty it); False when there was none."""
        with self._lock:
            existed = self._backend.delete_graph(graph)
            self._after_bulk_change()
        return existed

    def _graph_write(self, verb: str, graph: str | None, data: bytes, fmt: str) -> bool:
        media = RDF_MEDIA.get(fmt, fmt)
        if isinstance(data, str):
            data = data.encode()
        with self._lock:
            write = self._backend.put_graph if verb == "put" else self._backend.post_graph
            existed = write(graph, data, media)
            self._after_bulk_change()
        return existed

    def _after_bulk_change(self) -> None:
        """After a write that did not go through :meth:`_write`: a change mark for the fleet,
        and every cache starts over."""
        with self._write(tbox=True):
            if self._backend.shared:
                self._ops.append(_meta_op("bulk", uuid.uuid4().hex))
            self._pending_labels.append(("reset", "", ""))
        self._invalidate()
        self._data_version += 1
        self._label_version += 1
        self._label_log.append((self._label_version, "reset", "", ""))

    def graph_names(self) -> list[str]:
        """The names of the dataset's named graphs, sorted."""
        hidden = self._backend.system_graphs
        if hidden:  # Virtuoso: GRAPH ?g {} is not answered, DISTINCT ?g is slow
            rows = self._select("SELECT ?g WHERE { GRAPH ?g { ?s ?p ?o } } GROUP BY ?g")
        else:
            rows = self._select("SELECT DISTINCT ?g WHERE { GRAPH ?g { } }")
        return sorted(str(r[0]) for r in rows if r[0] is not None and str(r[0]) not in hidden)

    # ------------------------------------------------------------------ import / export
    def triple_count(self) -> int:
        """The number of distinct triples in the union of all graphs (the RDF merge: a triple
        that two ontologies both state counts once), the meta graph's bookkeeping left out."""
        hidden = self._backend.system_graphs
        if hidden:
            listed = ", ".join(f"<{g}>" for g in hidden | {META_GRAPH})
            where = f"GRAPH ?g {{ ?s ?p ?o }} FILTER(?g NOT IN ({listed}))"
        else:
            where = f"?s ?p ?o FILTER(?s != <{META_GRAPH}>)"
        rows = self._select("SELECT (COUNT(*) AS ?n) WHERE { SELECT DISTINCT ?s ?p ?o "
                            f"WHERE {{ {where} }} }}")
        return int(rows[0][0]) if rows else 0

    def rdflib_graph(self):
        """A snapshot of the whole KB (every graph merged, the meta graph's bookkeeping left
        out) as an rdflib Graph."""
        return self.rdflib_dataset(merged=True)

    def rdflib_dataset(self, merged: bool = False):
        """A snapshot of every graph but the meta graph: an rdflib Dataset (named graphs
        kept), or one merged Graph."""
        import pyoxigraph as ox
        from rdflib import Dataset, Graph, URIRef

        from kb.embedded import rdflib_term
        from ontology.vocab import PREFIXES
        out = Graph() if merged else Dataset()
        for prefix, iri in PREFIXES.items():
            out.bind(prefix, iri)
        for q in ox.parse(self._backend.dump(), format=ox.RdfFormat.N_QUADS):
            g = q.graph_name
            if isinstance(g, ox.NamedNode) and g.value == META_GRAPH:
                continue
            triple = (rdflib_term(q.subject), rdflib_term(q.predicate), rdflib_term(q.object))
            if merged:
                out.add(triple)
            else:
                ctx = None if isinstance(g, ox.DefaultGraph) else URIRef(g.value)
                out.add(triple + ((ctx,) if ctx is not None else ()))
        return out

    def export(self, fmt: str = "turtle") -> bytes:
        """The whole KB (TBox, extensions, everything learned) as Turtle or RDF/XML (one graph),
        or TriG/N-Quads (the named graphs kept)."""
        from kb.transfer import export_graph
        return export_graph(self, fmt)

    def import_file(self, path: str | Path,
                    progress: Callable[[int, int], None] | None = None) -> int:
        """Merge an RDF file (Turtle, N-Triples, RDF/XML, TriG, N-Quads) into the KB; return
        the number of triples added. Every triple lands, blank nodes and named graphs
        included, or nothing does (docs/ontology.md, "Import")."""
        from kb.transfer import import_plan
        with self._write(tbox=True):
            ops, added = import_plan(self, Path(path), progress)
            self._ops.extend(ops)
            self._pending_labels.append(("reset", "", ""))
        return added

    def load_graphs(self, graphs: dict[str, list[str]],
                    progress: Callable[[int, int], None] | None = None) -> int:
        """Add N-Triples lines to named graphs (``{graph IRI: [line, ...]}``) in one write, at
        most :data:`INSERT_CHUNK` triples an operation unless the graph has blank nodes (a
        chunk boundary could split one, so such a graph is one operation): what ``taskkb
        migrate`` writes. Returns the number of lines written; nothing is written when any
        fails."""
        total = sum(len(lines) for lines in graphs.values())
        done = 0
        with self._write(tbox=True):
            for graph, lines in graphs.items():
                step = len(lines) or 1 if any("_:" in ln for ln in lines) else INSERT_CHUNK
                for i in range(0, len(lines), step):
                    chunk = lines[i:i + step]
                    self._ops.append(f"INSERT DATA {{ GRAPH <{graph}> {{\n" + "\n".join(chunk)
                                     + "\n} }")
                    done += len(chunk)
                    if progress is not None:
                        progress(done, total)
            self._pending_labels.append(("reset", "", ""))
        return done

    def defined(self, iris: list[str]) -> set[str]:
        """Which of ``iris`` are subjects of some triple in the KB."""
        out: set[str] = set()
        for i in range(0, len(iris), 400):
            values = " ".join(f"<{x}>" for x in iris[i:i + 400])
            rows = self._select(f"SELECT DISTINCT ?s WHERE {{ VALUES ?s {{ {values} }} ?s ?p ?o }}")
            out.update(str(r[0]) for r in rows)
        return out

    # ------------------------------------------------------------------ provenance and history
    # (kb/provenance.py and kb/history.py hold the triple-level logic)
    def provenance(self, label: str, kind: str | None = None):
        """Who taught the stored structure ``label``, when, how and from what, as a
        :class:`kb.provenance.Provenance` (None when it was stored without provenance)."""
        from kb import provenance
        from kb.provenance import WAS_DERIVED_FROM
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = root_iri(kind or "task", label)
        # the root and what it was derived from, not the whole structure (a task map's states)
        rows = self._select(
            f"SELECT ?s ?p ?o WHERE {{ GRAPH <{root}> {{ {{ BIND(<{root}> AS ?s) ?s ?p ?o }} "
            f"UNION {{ <{root}> <{WAS_DERIVED_FROM}> ?s . ?s ?p ?o }} }} }}")
        triples = [(str(s), str(p), o) for s, p, o in rows]
        types = {o for s, p, o in triples if s == root and p == RDF_TYPE}
        found = next((k for t, k in CLASS_KIND.items() if t in types), None)
        if found is None or (kind is not None and found != kind):
            what = "graph" if kind == "graph" else (kind or "activity")
            raise NotFoundError(f"no stored {what} with label {label!r}")
        return provenance.read(root, triples)

    def versions(self, label: str, kind: str | None = None) -> list:
        """Every version of the structure with ``label``, oldest first, as
        :class:`kb.history.Version`: the archived ones (``reason`` replaced or deleted) and the
        live one last (``reason`` current). ``kind`` picks the graph label space
        (``'graph'``) or one kind. NotFoundError when there is neither."""
        from kb import history, provenance
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = root_iri(kind or "task", label)
        out = [history.read_version(rec, triples) for rec, triples in self._archive_records(root)]
        live_number = history.next_number(v.number for v in out)
        if kind is not None:
            out = [v for v in out if v.kind == kind]
        triples = self._triples_of(root)
        types = {o for s, p, o in triples if s == root and p == RDF_TYPE}
        live = next((k for t, k in CLASS_KIND.items() if t in types), None)
        if live is not None and (kind is None or live == kind):
            out.append(history.current_version(live_number, live,
                                               provenance.read(root, triples)))
        if not out:
            what = "graph" if kind == "graph" else (kind or "activity")
            raise NotFoundError(f"no stored {what} and no earlier version with label {label!r}")
        return sorted(out, key=lambda v: v.number)

    def load_version(self, label: str, number: int, kind: str | None = None) -> Structure:
        """Version ``number`` of the structure with ``label`` (see :meth:`versions`): an
        archived one rebuilt from its snapshot, or the live one. NotFoundError if none."""
        from kb import history
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = root_iri(kind or "task", label)
        rec = history.record_iri(root, number)
        rows = self._select(f"SELECT ?p ?o WHERE {{ <{rec}> ?p ?o }}")
        if rows:
            old_root, snap = history.structure_triples([(rec, str(p), o) for p, o in rows])
            structure = decode(old_root, snap, self.class_name)
            if kind is None or structure.kind == kind:
                return structure
        versions = self.versions(label, kind)
        match = next((v for v in versions if v.number == number), None)
        if match is None or match.iri is not None:
            raise NotFoundError(f"no version {number} of {label!r}; versions are "
                                f"{', '.join(str(v.number) for v in versions)}")
        return self.load(label, kind)

    def _archive_records(self, root: str) -> list[tuple[str, list[Triple]]]:
        from ontology.vocab import TK
        rows = self._select(f"SELECT ?rec ?p ?o WHERE {{ ?rec <{TK.versionOf}> <{root}> . "
                            "?rec ?p ?o }")
        out: dict[str, list[Triple]] = {}
        for rec, p, o in rows:
            out.setdefault(str(rec), []).append((str(rec), str(p), o))
        return sorted(out.items())

    def _archive(self, root: str, reason: str, old: list[Triple]) -> None:
        """Store ``old`` (the structure now at ``root``) as its next archived version (inside
        a write)."""
        from kb import history
        from ontology.vocab import TK
        if not old:
            return
        rows = self._select(f"SELECT ?n WHERE {{ ?rec <{TK.versionOf}> <{root}> ; "
                            f"<{TK.versionNumber}> ?n }}")
        number = history.next_number(int(r[0]) for r in rows)
        _rec, triples = history.archive_triples(root, old, number, reason)
        self._insert(triples)


def _plain(term: Any) -> Any:
    """An rdflib term as a plain Python value (IRIs as :class:`kb.codec.IRI`)."""
    from rdflib import BNode, Literal, URIRef
    if term is None:
        return None
    if isinstance(term, URIRef):
        return IRI(str(term))
    if isinstance(term, BNode):
        return IRI(f"_:{term}")
    if isinstance(term, Literal):
        py = term.toPython()
        if isinstance(py, Literal):
            return str(py)
        from decimal import Decimal
        return float(py) if isinstance(py, Decimal) else py
    return term


def _shift(exc: SparqlError, added: int) -> SparqlError:
    """An engine error whose line counts the prefix lines taskkb put in front, counted in the
    user's own text instead."""
    import re
    msg = str(exc)
    m = re.search(r"at line (\d+), column", msg)
    if m is None or not added:
        return exc
    line = max(1, int(m.group(1)) - added)
    new = type(exc)(msg[:m.start(1)] + str(line) + msg[m.end(1):])
    return new


__all__ = ["KnowledgeBase", "ClassInfo", "ActivityInfo", "graph_of", "is_structure_part",
           "local_name", "META_GRAPH", "TBOX_GRAPH", "FORMAT_MARK", "ValidationError",
           "UnknownTermError"]
