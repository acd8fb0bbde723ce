"""The embedded backend: an on-disk ``pyoxigraph.Store`` in this process.

The KB's place on disk is a directory that Oxigraph (RocksDB) owns; it is the same format
``oxigraph serve --location DIR`` reads, so ``taskkb serve`` can hand the directory to a store
process of its own (:mod:`kb.store_process`) and every other command reaches it through that.

One process at a time can hold the directory (RocksDB takes a lock). Who holds it is written
in ``DIR/taskkb.holder`` (pid, command, and the URL of the store process's SPARQL endpoint
when there is one), so a second opener gets through the server or a one-line answer naming
the process -- never RocksDB's raw lock error. Within one process, opening the same directory
twice shares one Store.

pyoxigraph cannot stop a running query, so :meth:`EmbeddedBackend.execute` has no time limit;
the HTTP service, which must bound a client's query, keeps its store in a process it can stop
(docs/decisions.md, "One engine").
"""

from __future__ import annotations

import json
import os
import sys
import threading
from pathlib import Path
from typing import Any

import pyoxigraph as ox
from rdflib import BNode, Graph, URIRef

from kb.backend import Backend, plain_literal, rdflib_literal
from kb.codec import IRI
from kb.sparql import SparqlResult, syntax_error
from ontology.errors import (KBFileError, MalformedRDFError, NotFoundError, SparqlError,
                             ValidationError)
from ontology.vocab import PREFIXES

HOLDER = "taskkb.holder"
_SQLITE = b"SQLite format 3\x00"

_registry_lock = threading.Lock()
_registry: dict[str, list] = {}  # resolved path -> [Store, open count, openings so far]


class StoreHeld(KBFileError):
    """The directory is held by another process; ``holder`` is what it wrote about itself."""

    def __init__(self, message: str, holder: dict | None) -> None:
        super().__init__(message)
        self.holder = holder or {}


def held_here(path: Path) -> bool:
    """Whether this process has the KB directory ``path`` open."""
    with _registry_lock:
        return str(path.resolve()) in _registry


def check_location(path: Path) -> None:
    """Refuse what is not (or cannot become) a taskkb KB directory, before touching it."""
    if path.is_file() or path.is_symlink() and not path.is_dir():
        try:
            with open(path, "rb") as fh:
                head = fh.read(16)
        except OSError as exc:
            raise KBFileError(f"{path}: cannot read ({exc.strerror})") from None
        if head == _SQLITE:
            if is_old_kb(path):
                raise KBFileError(f"{path}: a knowledge base in the earlier owlready2/SQLite "
                                  f"format; convert it with `taskkb migrate {path} NEW`, then "
                                  "open NEW")
            raise KBFileError(f"{path}: an SQLite file, but not a taskkb knowledge base")
        if path.stat().st_size == 0:
            raise KBFileError(f"{path}: an empty file, not a taskkb knowledge base (a KB is a "
                              "directory; remove the file or choose another path)")
        raise KBFileError(f"{path}: not a taskkb knowledge base (a file; a KB is a directory "
                          "that Oxigraph keeps)")
    if path.is_dir():
        names = {p.name for p in path.iterdir()}
        if names - {HOLDER} and "CURRENT" not in names:
            raise KBFileError(f"{path}: a directory that is not a taskkb knowledge base (no "
                              "Oxigraph store in it)")
    elif not path.parent.exists():
        raise KBFileError(f"{path}: directory {path.parent} does not exist")


def is_old_kb(path: Path) -> bool:
    """Whether an SQLite file is a KB of the earlier format (owlready2 quadstore tables and
    a ``taskkb_meta`` table); read-only, so a file that is not ours is never written."""
    import sqlite3
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True)
        try:
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master")}
        finally:
            con.close()
    except sqlite3.DatabaseError:
        return False
    return {"quads", "objs", "datas", "taskkb_meta"} <= tables


def read_holder(path: Path) -> dict | None:
    try:
        return json.loads((path / HOLDER).read_text())
    except (OSError, ValueError):
        return None


def write_holder(path: Path, url: str | None = None, pid: int | None = None) -> None:
    """Record who holds the directory: ``pid`` (a store process, else this one), the command
    that started it, the URL of its SPARQL endpoint, and the process it serves."""
    info = {"pid": pid or os.getpid(), "command": " ".join(sys.argv)[:300] or "python",
            "url": url, "parent": os.getpid()}
    tmp = path / (HOLDER + ".tmp")
    tmp.write_text(json.dumps(info))
    os.replace(tmp, path / HOLDER)


def remove_holder(path: Path, pid: int | None = None) -> None:
    info = read_holder(path)
    if info is not None and info.get("pid") == (pid or os.getpid()):
        (path / HOLDER).unlink(missing_ok=True)


def pid_alive(pid: Any) -> bool:
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def held_message(path: Path, holder: dict | None) -> str:
    if holder and pid_alive(holder.get("pid")):
        what = f"process {holder['pid']} ({holder.get('command') or 'unknown command'})"
        hint = (f"use --kb {holder['url']} (its store server) or stop it" if holder.get("url")
                else "stop it, or run this through its `taskkb serve` (--kb URL)")
        return f"{path}: the knowledge base is in use by {what}; {hint}"
    return (f"{path}: the knowledge base is in use by another process; stop it, or run this "
            "through its `taskkb serve` (--kb URL)")


def _node(iri: str | None):
    return ox.DefaultGraph() if iri is None else ox.NamedNode(iri)


def _plain(t: Any) -> Any:
    if t is None:
        return None
    cls = type(t)
    if cls is ox.NamedNode:
        return IRI(t.value)
    if cls is ox.BlankNode:
        return IRI("_:" + t.value)
    if cls is ox.Literal:
        return plain_literal(t.value, t.datatype.value, t.language)
    return None  # an RDF-star triple term


def rdflib_term(t: Any) -> Any:
    """A pyoxigraph term as an rdflib term (None stays None)."""
    if t is None:
        return None
    cls = type(t)
    if cls is ox.NamedNode:
        return URIRef(t.value)
    if cls is ox.BlankNode:
        return BNode(t.value)
    if cls is ox.Literal:
        return rdflib_literal(t.value, t.datatype.value, t.language)
    return None


def rdf_format(media_type: str) -> ox.RdfFormat:
    fmt = ox.RdfFormat.from_media_type(media_type.split(";")[0].strip())
    if fmt is None:
        raise ValidationError(f"media type {media_type!r} is not an RDF format taskkb reads "
                              "(Turtle, N-Triples, RDF/XML, TriG, N-Quads)")
    return fmt


def parse_error(exc: Exception, what: str) -> MalformedRDFError:
    text = " ".join(str(exc).split())[:300]
    return MalformedRDFError(f"{what}: malformed RDF ({text})")


class EmbeddedBackend(Backend):
    """The KB's directory opened in this process."""

    shared = False

    def __init__(self, path: Path) -> None:
        self.path = path
        self.location = str(path)
        key = str(path.resolve())
        with _registry_lock:
            entry = _registry.get(key)
            if entry is None:
                created = not path.exists()
                try:
                    store = ox.Store(str(path))
                except (OSError, RuntimeError) as exc:
                    if isinstance(exc, OSError) and "lock" in str(exc).lower():
                        holder = read_holder(path)
                        raise StoreHeld(held_message(path, holder), holder) from None
                    if created:
                        _remove_tree(path)
                    raise KBFileError(f"{path}: cannot open the store ({_first(exc)})") from None
                entry = _registry[key] = [store, 0, 0]
                try:
                    write_holder(path)
                except OSError:
                    pass  # a read-only medium: nobody else can write it either
            entry[1] += 1
            entry[2] += 1
        self._key, self.store, self._entry = key, entry[0], entry
        self._closed = False

    def sole_writer(self) -> int | None:
        """See :meth:`Backend.sole_writer`: this is the only open connection to the store in
        this process (and no other process can open the directory while it is held), and the
        number of connections opened so far, which any other opening changes."""
        entry = self._entry
        return entry[2] if entry is not None and entry[1] == 1 else None

    # ------------------------------------------------------------------ queries
    def _query(self, query: str, union: bool = True, default_graphs=None, named_graphs=None):
        kw: dict[str, Any] = {}
        if default_graphs is not None or named_graphs is not None:
            kw["default_graph"] = [ox.NamedNode(g) for g in default_graphs or ()]
            kw["named_graphs"] = [ox.NamedNode(g) for g in named_graphs or ()]
        elif union:
            kw["use_default_graph_as_union"] = True
        try:
            return self.store.query(query, **kw)
        except SyntaxError as exc:
            raise syntax_error(query, str(exc), update=False) from None
        except (OSError, RuntimeError, ValueError) as exc:
            raise SparqlError(f"SPARQL evaluation failed: {_first(exc)}") from None

    def select(self, query: str) -> tuple[list[str], list[list]]:
        result = self._query(query)
        names = [v.value for v in result.variables]
        n = len(names)
        return names, [[_plain(row[i]) for i in range(n)] for row in result]

    def ask(self, query: str) -> bool:
        return bool(self._query(query))

    def execute(self, query: str, form: str, *, union: bool = True, default_graphs=None,
                named_graphs=None, timeout=None) -> SparqlResult:
        result = self._query(query, union, default_graphs, named_graphs)
        if form == "SELECT":
            names = [v.value for v in result.variables]
            n = len(names)
            return SparqlResult(form, names, [[rdflib_term(row[i]) for i in range(n)] for row in result])
        if form == "ASK":
            return SparqlResult(form, boolean=bool(result))
        graph = Graph()
        for prefix, iri in PREFIXES.items():
            graph.bind(prefix, iri)
        for t in result:
            graph.add((rdflib_term(t.subject), rdflib_term(t.predicate), rdflib_term(t.object)))
        return SparqlResult(form, graph=graph)

    def serialize(self, query: str, form: str, media_type: str, *, union: bool = True,
                  default_graphs=None, named_graphs=None, timeout=None) -> bytes:
        result = self._query(query, union, default_graphs, named_graphs)
        if form in ("SELECT", "ASK"):
            fmt = ox.QueryResultsFormat.from_media_type(media_type)
        else:
            fmt = ox.RdfFormat.from_media_type(media_type)
        if fmt is None:
            raise ValidationError(f"cannot serialise a {form} answer as {media_type}")
        return result.serialize(format=fmt)

    # ------------------------------------------------------------------ updates
    def update(self, text: str, timeout=None) -> None:
        try:
            self.store.update(text)
        except SyntaxError as exc:
            raise syntax_error(text, str(exc), update=True) from None
        except (OSError, RuntimeError, ValueError) as exc:
            raise SparqlError(f"the update failed and changed nothing: {_first(exc)}") from None

    # ------------------------------------------------------------------ graphs
    def _exists(self, graph: str | None) -> bool:
        return graph is None or self.store.contains_named_graph(ox.NamedNode(graph))

    def get_graph(self, graph: str | None) -> bytes:
        if not self._exists(graph):
            raise NotFoundError(f"no graph <{graph}> in the KB")
        return self.store.dump(format=ox.RdfFormat.N_TRIPLES, from_graph=_node(graph))

    def _triples_text(self, data: bytes, media_type: str, what: str) -> str:
        try:
            triples = list(ox.parse(data, format=rdf_format(media_type), base_iri=None))
        except SyntaxError as exc:
            raise parse_error(exc, what) from None
        out = []
        for t in triples:
            if isinstance(t, ox.Quad):
                t = t.triple
            out.append(f"{t.subject} {t.predicate} {t.object} .")
        return "\n".join(out)

    def put_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        existed = self._exists(graph) and (graph is not None or len(self.store) > 0)
        body = self._triples_text(data, media_type, f"graph <{graph or 'default'}>")
        target = "DEFAULT" if graph is None else f"GRAPH <{graph}>"
        ops = [f"DROP SILENT {target}"]
        if body:
            ops.append(_insert_data(graph, body))
        elif graph is not None:
            ops.append(f"CREATE SILENT GRAPH <{graph}>")
        self.update(" ;\n".join(ops))
        return existed

    def load_graph(self, graph: str, data: bytes) -> None:
        # Oxigraph's bulk loader: WordNet's 249k triples in ~4 s, where one INSERT DATA takes
        # ~40 s and a transactional load ~11 s
        self.store.remove_graph(ox.NamedNode(graph))
        try:
            self.store.bulk_load(data, format=ox.RdfFormat.N_TRIPLES,
                                 to_graph=ox.NamedNode(graph))
        except SyntaxError as exc:
            raise parse_error(exc, f"graph <{graph}>") from None

    def post_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        existed = self._exists(graph)
        body = self._triples_text(data, media_type, f"graph <{graph or 'default'}>")
        if body:
            self.update(_insert_data(graph, body))
        elif graph is not None:
            self.update(f"CREATE SILENT GRAPH <{graph}>")
        return existed

    def delete_graph(self, graph: str | None) -> bool:
        if not self._exists(graph):
            return False
        self.update("DROP DEFAULT" if graph is None else f"DROP GRAPH <{graph}>")
        return True

    def load_dataset(self, data: bytes, media_type: str) -> None:
        try:
            self.store.load(data, format=rdf_format(media_type))
        except SyntaxError as exc:
            raise parse_error(exc, "import") from None

    def dump(self) -> bytes:
        return self.store.dump(format=ox.RdfFormat.N_QUADS)

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        # RocksDB lets go of its lock when the last reference goes (the entry holds one too)
        self.store = self._entry = None
        with _registry_lock:
            entry = _registry.get(self._key)
            if entry is None:
                return
            entry[1] -= 1
            if entry[1] > 0:
                return
            del _registry[self._key]
            try:
                entry[0].flush()
            except OSError:
                pass
            remove_holder(self.path)
        del entry


def _insert_data(graph: str | None, body: str) -> str:
    if graph is None:
        return f"INSERT DATA {{\n{body}\n}}"
    return f"INSERT DATA {{ GRAPH <{graph}> {{\n{body}\n}} }}"


def _first(exc: Exception) -> str:
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return lines[0][:200] if lines else type(exc).__name__


def _remove_tree(path: Path) -> None:
    import shutil
    shutil.rmtree(path, ignore_errors=True)
