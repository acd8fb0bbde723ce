"""The embedded knowledge base: one owlready2 World in a SQLite quadstore file.

This is the only module that imports owlready2. It hands plain data upward (dataclasses from
``kb/structures.py``, IRIs as strings, Python literals), never owlready2 entities, and does all
writes under one lock, each as one SQLite transaction: a structure is stored whole or not at all,
and a crash before the commit leaves the previous state on disk.

The TBox (``ontology/taskkb.owl``) is loaded into the World when the KB is created and reloaded
when the shipped file changes; an extra ontology given at open time is loaded beside it (and
kept, so the KB remembers the vocabulary its structures use). Both are parsed with rdflib first,
so a malformed file is reported with its name and line before anything is touched.
"""

from __future__ import annotations

import collections
import functools
import hashlib
import io
import shutil
import sqlite3
import tempfile
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import owlready2
from rdflib import Graph

from kb.codec import CLASS_KIND, IRI, KIND_CLASS, Triple, decode, encode, root_iri
from kb.structures import KINDS, Structure, normalize_label
from ontology import TBOX_PATH
from ontology.errors import (ConflictError, KBFileError, NotFoundError, OntologyError,
                             UnknownTermError)
from ontology.loader import ontology_iri, parse_ontology_file
from ontology.vocab import (KB_NAMESPACE, NAMESPACE, ONTOLOGY_IRI, OWL_CLASS, OWL_THING,
                            RDF_TYPE, RDFS_COMMENT, RDFS_LABEL, RDFS_SUBCLASSOF)

FORMAT_MARK = "taskkb-kb-1"
_OWLREADY_TABLES = {"quads", "objs", "datas", "resources", "ontologies", "store"}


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


def _check_kb_file(path: Path) -> dict[str, str] | None:
    """The ``taskkb_meta`` of the existing taskkb KB at ``path`` (None when there is none yet);
    raise :class:`KBFileError` if the file is foreign or corrupt.

    Opened read-only, so a file that is not ours is never written to.
    """
    if not path.exists():
        return None
    if path.is_dir():
        raise KBFileError(f"{path}: is a directory, not a knowledge-base file")
    size = path.stat().st_size
    if size == 0:
        return None
    with open(path, "rb") as fh:
        head = fh.read(16)
    if head != b"SQLite format 3\x00":
        raise KBFileError(f"{path}: not a taskkb knowledge base (not an SQLite file)")
    try:
        # immutable: do not leave -wal/-shm files beside a file we refuse; only when there is
        # no -wal of a crashed session whose content must be read
        wal = path.with_name(path.name + "-wal").exists()
        con = sqlite3.connect(f"file:{path}?mode=ro" + ("" if wal else "&immutable=1"),
                              uri=True)
        try:
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}
            if not _OWLREADY_TABLES <= tables:
                raise KBFileError(f"{path}: an SQLite file, but not a taskkb knowledge base "
                                  "(no owlready2 quadstore tables)")
            if "taskkb_meta" not in tables:
                raise KBFileError(f"{path}: an owlready2 quadstore, but not a taskkb knowledge "
                                  "base (no taskkb_meta table)")
            meta = dict(con.execute("SELECT key, value FROM taskkb_meta").fetchall())
            if meta.get("format") != FORMAT_MARK:
                raise KBFileError(f"{path}: unknown taskkb KB format {meta.get('format')!r}")
            # no PRAGMA quick_check: it reads the whole file (0.5 s at 100k tasks); damage
            # found later surfaces as KBFileError from the queries that meet it
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        raise KBFileError(f"{path}: corrupt knowledge base ({exc})") from None
    return meta


def _file_hash(path: Path) -> str:
    """What decides whether a stored ontology is current: the source file's bytes (a parsed
    graph's blank nodes get new ids on every parse, so its serialisation would never match)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class KnowledgeBase:
    """The embedded store. Open with :meth:`open`; use as a context manager.

    >>> with KnowledgeBase.open() as kb:
    ...     kb.sparql("ASK { tk:Wipe rdfs:subClassOf tk:Clean }")
    True
    """

    def __init__(self, world: owlready2.World, path: Path, tmpdir: str | None) -> None:
        self._world = world
        self.path = path
        self._tmpdir = tmpdir
        self._lock = threading.RLock()
        self._tbox_version = 0
        self._data_version = 0
        # label changes for the repertoire's incremental index: (version, op, label, kind)
        self._label_version = 0
        self._label_log: collections.deque = collections.deque(maxlen=10000)
        self._pending_labels: list[tuple[str, str, str]] = []
        self._classes: dict[str, ClassInfo] | None = None
        self._class_by_iri: dict[str, ClassInfo] = {}
        self._abox = world.get_ontology(KB_NAMESPACE)
        self._rdflib_graph = None
        self._closed = False
        from kb.sparql import SparqlEngine  # late import: sparql.py needs this class's world
        self._sparql = SparqlEngine(self)

    # ------------------------------------------------------------------ opening and closing
    @classmethod
    def open(cls, path: str | Path | None = None,
             ontology: str | Path | None = None) -> KnowledgeBase:
        """Open (creating if needed) the KB at ``path``; ``None`` gives a private temporary one.

        A ``path`` that is an ``http://`` or ``https://`` URL opens the remote backend instead
        (:class:`kb.remote.RemoteKnowledgeBase`): the KB kept in a SPARQL 1.1 server.

        ``ontology`` is an extra OWL file (RDF/XML or Turtle) that extends the TBox. Raises
        :class:`KBFileError` for a corrupt or foreign KB file and :class:`OntologyError` for a
        malformed or inconsistent OWL file; in both cases nothing on disk is modified.
        """
        if isinstance(path, str) and path.startswith(("http://", "https://")):
            from kb.remote import RemoteKnowledgeBase  # the fleet backend (docs/service.md)
            return RemoteKnowledgeBase.open(path, ontology=ontology)
        tmpdir = None
        if path is None:
            tmpdir = tempfile.mkdtemp(prefix="taskkb-")
            path = Path(tmpdir) / "kb.sqlite3"
        path = Path(path).expanduser()
        meta = _check_kb_file(path)
        existing = meta is not None
        tbox_cache: list[Graph] = []

        def tbox() -> Graph:  # parsed only when needed: a current KB skips it
            if not tbox_cache:
                tbox_cache.append(parse_ontology_file(TBOX_PATH))
            return tbox_cache[0]
        extra = None
        if ontology is not None:
            ext_path = Path(ontology)
            extra = (ext_path, parse_ontology_file(ext_path))
        if not existing and not path.parent.exists():
            raise KBFileError(f"{path}: directory {path.parent} does not exist")
        if extra is not None and (meta or {}).get(f"ontology:extra:{extra[0].name}") != \
                _file_hash(extra[0]):  # a file already checked and loaded is not classified again
            _check_consistent(tbox(), *extra)
        try:
            world = owlready2.World(filename=str(path), exclusive=False)
        except sqlite3.DatabaseError as exc:
            raise KBFileError(f"{path}: cannot open ({exc})") from None
        # WAL with synchronous=NORMAL: a commit survives a crash of the process (kill -9) and
        # costs ~1.5 ms instead of ~20 ms of fsync; a power cut may lose the last commits but
        # never tears one (docs/decisions.md)
        try:
            world.graph.db.commit()
            world.graph.db.execute("PRAGMA journal_mode=WAL")
            world.graph.db.execute("PRAGMA synchronous=NORMAL")
        except sqlite3.DatabaseError as exc:
            world.close()
            raise KBFileError(f"{path}: cannot open ({exc})") from None
        kb = cls(world, path, tmpdir)
        try:
            with kb._write():
                kb._ensure_meta()
                kb._load_ontology(ONTOLOGY_IRI, "tbox", tbox, _file_hash(TBOX_PATH))
                if extra is not None:
                    kb._load_ontology(ontology_iri(extra[1], extra[0]), f"extra:{extra[0].name}",
                                      lambda: extra[1], _file_hash(extra[0]))
        except BaseException:
            kb.close()
            if not existing:  # do not leave a half-made new KB behind
                path.unlink(missing_ok=True)
            raise
        return kb

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        with self._lock:
            try:
                self._world.close()
            except Exception:  # already closed by owlready2
                pass
        if self._tmpdir:
            shutil.rmtree(self._tmpdir, ignore_errors=True)

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ transactions
    @contextmanager
    def _write(self) -> Iterator[None]:
        """One serialized, atomic write: commit on success, roll back on any error."""
        with self._lock:
            try:
                yield
            except BaseException:
                self._world.graph.db.rollback()
                self._pending_labels.clear()
                self._invalidate()
                raise
            else:
                self._world.graph.commit()
                self._data_version += 1
                for op, label, kind in self._pending_labels:
                    self._label_version += 1
                    self._label_log.append((self._label_version, op, label, kind))
                self._pending_labels.clear()

    @contextmanager
    def _read(self) -> Iterator[None]:
        with self._lock:
            yield

    def _invalidate(self, tbox: bool = True) -> None:
        if tbox:
            self._tbox_version += 1
            self._classes = None

    @property
    def tbox_version(self) -> int:
        """Grows whenever the TBox may have changed (open, import, SPARQL update); caches key on it."""
        return self._tbox_version

    @property
    def label_version(self) -> int:
        """Grows whenever an activity label is added or removed (see :meth:`label_changes`)."""
        return self._label_version

    def label_changes(self, since: int) -> list[tuple[str, str, str]] | None:
        """``(op, label, kind)`` for every label change after version ``since`` (op ``add`` or
        ``remove``), or None when they are not all known (too old, or an import or SPARQL
        update changed the KB wholesale): the caller rebuilds then."""
        if since == self._label_version:
            return []
        entries = [e for e in self._label_log if e[0] > since]
        if not entries or entries[0][0] != since + 1 or any(e[1] == "reset" for e in entries):
            return None
        return [(op, label, kind) for _v, op, label, kind in entries]

    @property
    def data_version(self) -> int:
        """Grows with every committed write; caches of stored structures key on it."""
        return self._data_version

    def _ensure_meta(self) -> None:
        db = self._world.graph.db
        db.execute("CREATE TABLE IF NOT EXISTS taskkb_meta (key TEXT PRIMARY KEY, value TEXT)")
        db.execute("INSERT OR IGNORE INTO taskkb_meta VALUES ('format', ?)", (FORMAT_MARK,))

    def _meta(self, key: str) -> str | None:
        row = self._world.graph.db.execute("SELECT value FROM taskkb_meta WHERE key=?",
                                           (key,)).fetchone()
        return row[0] if row else None

    def _set_meta(self, key: str, value: str) -> None:
        self._world.graph.db.execute("INSERT OR REPLACE INTO taskkb_meta VALUES (?, ?)",
                                     (key, value))

    def _load_ontology(self, iri: str, key: str, graph: Callable[[], Graph],
                       digest: str) -> None:
        """Load ``graph()`` as ontology ``iri`` unless the same file content is already
        stored."""
        base = iri if iri.endswith(("#", "/")) else iri + "#"
        stored = base in set(self._world.graph.ontologies_iris())
        if stored and self._meta(f"ontology:{key}") == digest:
            self._invalidate()
            return
        onto = self._world.get_ontology(base)
        if stored:
            onto.destroy()
            onto = self._world.get_ontology(base)
        nt = graph().serialize(format="nt", encoding="utf-8")
        onto.load(fileobj=io.BytesIO(nt), format="ntriples", reload=True)
        self._set_meta(f"ontology:{key}", digest)
        self._invalidate()

    # ------------------------------------------------------------------ low-level triples
    def _abbrev(self, iri: str, create: bool = True) -> int | None:
        return self._world._abbreviate(iri, create)

    def _subgraph(self):
        return self._abox.graph

    def _insert(self, triples: list[Triple]) -> None:
        """Insert into the KB's own graph in two batched statements (owlready2's per-triple
        path also re-runs ANALYZE every thousand triples)."""
        c = self._subgraph().c
        ab = self._world._abbreviate
        to_rdf = self._world._to_rdf
        ids: dict[str, int] = {}

        def sid_of(iri: str) -> int:
            sid = ids.get(iri)
            if sid is None:
                sid = ids[iri] = ab(iri)
            return sid

        objs, datas = [], []
        for s, p, o in triples:
            if isinstance(o, IRI):
                objs.append((c, sid_of(s), sid_of(p), sid_of(o)))
            else:
                value, datatype = to_rdf(o)
                datas.append((c, sid_of(s), sid_of(p), value, datatype))
        db = self._world.graph.db
        db.executemany("INSERT OR IGNORE INTO objs VALUES (?, ?, ?, ?)", objs)
        db.executemany("INSERT OR IGNORE INTO datas VALUES (?, ?, ?, ?, ?)", datas)

    def _subject_triples(self, sid: int) -> list[tuple[str, Any]]:
        w = self._world
        out: list[tuple[str, Any]] = []
        for p, o in w._get_obj_triples_s_po(sid):
            out.append((w._unabbreviate(p), IRI(w._unabbreviate(o)) if o > 0 else IRI(f"_:b{-o}")))
        for p, o, d in w._get_data_triples_s_pod(sid):
            out.append((w._unabbreviate(p), w._to_python(o, d)))
        return out

    def _structure_subjects(self, root: str) -> list[int]:
        """The storids of ``root`` and every part reachable from it inside the KB namespace."""
        rid = self._abbrev(root, create=False)
        if rid is None:
            return []
        w = self._world
        seen, todo = {rid}, [rid]
        while todo:
            sid = todo.pop()
            for _p, o in w._get_obj_triples_s_po(sid):
                if o > 0 and o not in seen and w._unabbreviate(o).startswith(root + "/"):
                    seen.add(o)
                    todo.append(o)
        return list(seen)

    def _delete_subjects(self, sids: list[int]) -> None:
        db = self._world.graph.db
        for sid in sids:
            db.execute("DELETE FROM objs WHERE s=?", (sid,))
            db.execute("DELETE FROM datas WHERE s=?", (sid,))

    def _triples_of(self, root: str) -> list[Triple]:
        w = self._world
        out: list[Triple] = []
        for sid in self._structure_subjects(root):
            s = w._unabbreviate(sid)
            out.extend((s, p, o) for p, o in self._subject_triples(sid))
        return out

    def _kind_at(self, root: str) -> str | None:
        rid = self._abbrev(root, create=False)
        if rid is None:
            return None
        types = {self._world._unabbreviate(o) for o in
                 self._world._get_obj_triples_sp_o(rid, self._abbrev(RDF_TYPE))}
        for t, kind in CLASS_KIND.items():
            if t in types:
                return kind
        return None

    # ------------------------------------------------------------------ structures
    def save(self, structure: Structure) -> str:
        """Store ``structure`` whole, replacing one of the same kind and label; return its IRI.

        Raises :class:`ConflictError` when the label belongs to a structure of another kind
        (activities share one label space), :class:`UnknownTermError` when a task graph names
        a class the TBox does not have. On any error nothing is written.
        """
        with self._write():
            root, triples = encode(structure, functools.lru_cache(maxsize=None)(self.class_iri))
            existing = self._kind_at(root)
            if existing is not None and existing != structure.kind:
                raise ConflictError(f"label {structure.label!r} is already used by a stored "
                                    f"{existing}; delete it first or choose another label")
            if existing is not None:
                self._pending_labels.append(("remove", self._label_at(root), existing))
                self._archive(root, "replaced")  # the old version stays retrievable
            self._delete_subjects(self._structure_subjects(root))
            self._insert(triples)
            self._pending_labels.append(("add", structure.label, structure.kind))
            return root

    def _label_at(self, root: str) -> str:
        w = self._world
        rid, lp = self._abbrev(root, False), self._abbrev(RDFS_LABEL)
        for o, d in (w._get_data_triples_sp_od(rid, lp) if rid is not None else ()):
            return str(w._to_python(o, d))
        return ""

    def update_graph(self, graph, vertices=(), transitions=(), weights=()) -> str:
        """Store a task graph incrementally: rewrite only the named vertices and transition
        indices (plus the graph's own counts), so learning one demonstration into a large graph
        costs what the demonstration touched (seed 003, Algorithm 1 updates edges in place).
        ``weights`` are transitions whose weight alone changed: one UPDATE each. Falls back
        to a whole save when the graph is not stored yet."""
        from kb import codec
        root = root_iri("graph", graph.name)
        class_iri = functools.lru_cache(maxsize=None)(self.class_iri)
        with self._write():
            found = self._kind_at(root)
            if found is None:
                _, triples = encode(graph, class_iri)
                self._insert(triples)
                return root
            if found != "graph":  # pragma: no cover - graphs have their own label space
                raise ConflictError(f"{root} is not a task graph")
            db = self._world.graph.db
            rid = self._abbrev(root)
            stored = db.execute("SELECT o FROM datas WHERE s=? AND p=?",
                                (rid, self._abbrev(codec.TK.demonstrations))).fetchone()
            for pred in (codec.TK.demonstrations, codec.TK.graphProperty):
                pid = self._abbrev(pred)
                db.execute("DELETE FROM datas WHERE s=? AND p=?", (rid, pid))
                db.execute("DELETE FROM objs WHERE s=? AND p=?", (rid, pid))
            w = codec._Writer()
            # demonstration records only for the demonstrations this update adds
            codec.graph_root_triples(w, root, graph, class_iri,
                                     since=int(stored[0]) if stored else 0)
            position = {name: n for n, name in enumerate(graph.vertices)}
            for name in vertices:
                self._delete_subjects(self._structure_subjects(codec.vertex_iri(root, name)))
                codec.graph_vertex_triples(w, root, position[name], name, class_iri)
            for n in transitions:
                self._delete_subjects(self._structure_subjects(codec.transition_iri(root, n)))
                codec.graph_transition_triples(w, root, n, graph.transitions[n], class_iri)
            weight_p = self._abbrev(codec.TK.weight)
            for n in weights:
                tid = self._abbrev(codec.transition_iri(root, n), False)
                if tid is None:  # not stored yet after all: write it whole
                    codec.graph_transition_triples(w, root, n, graph.transitions[n], class_iri)
                    continue
                db.execute("UPDATE datas SET o=? WHERE s=? AND p=?",
                           (graph.transitions[n].weight, tid, weight_p))
            self._insert(w.triples)
            return root

    def load(self, label: str, kind: str | None = None) -> Structure:
        """The stored structure with ``label`` (any activity kind, or ``kind='graph'``)."""
        with self._read():
            root, found = self._find(label, kind)
            return decode(root, self._triples_of(root), self.class_name)

    def _find(self, label: str, kind: str | None) -> tuple[str, str]:
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = root_iri(kind or "task", label)
        found = self._kind_at(root)
        if found is None or (kind is not None and found != kind):
            what = "graph" if kind == "graph" else (kind or "activity")
            raise NotFoundError(f"no stored {what} with label {label!r}")
        return root, found

    def exists(self, label: str, kind: str | None = None) -> bool:
        with self._read():
            try:
                self._find(label, kind)
                return True
            except NotFoundError:
                return False

    def delete(self, label: str, kind: str | None = None) -> None:
        """Remove a stored structure and all its parts (NotFoundError if there is none)."""
        with self._write():
            root, found = self._find(label, kind)
            self._pending_labels.append(("remove", self._label_at(root), found))
            self._archive(root, "deleted")  # kept as an earlier version (versions())
            self._delete_subjects(self._structure_subjects(root))

    def structures(self, kind: str | None = None) -> list[ActivityInfo]:
        """Every stored structure (optionally of one kind), sorted by label."""
        kinds = [kind] if kind else list(KIND_CLASS)
        out = []
        with self._read():
            w = self._world
            rdf_type, label_p = self._abbrev(RDF_TYPE), self._abbrev(RDFS_LABEL)
            for k in kinds:
                cid = self._abbrev(KIND_CLASS[k], create=False)
                if cid is None:
                    continue
                for sid in w._get_obj_triples_po_s(rdf_type, cid):
                    iri = w._unabbreviate(sid)
                    if not iri.startswith(KB_NAMESPACE) or self._kind_at(iri) != k:
                        continue  # e.g. an inferred task is also typed tk:Task
                    labels = [w._to_python(o, d) for o, d in w._get_data_triples_sp_od(sid, label_p)]
                    out.append(ActivityInfo(str(labels[0]) if labels else iri, k, iri))
        return sorted(out, key=lambda a: normalize_label(a.label))

    # ------------------------------------------------------------------ the TBox as plain data
    def classes(self) -> dict[str, ClassInfo]:
        """Every named class of every ontology in the KB, by local name (rebuilt on TBox change).

        Local names of tk: classes win over same-named classes of extension ontologies, which
        stay reachable by full IRI.
        """
        with self._read():
            if self._classes is None:
                self._classes = self._read_classes()
                self._class_by_iri = {c.iri: c for c in self._classes.values()}
            return self._classes

    def _class_table(self) -> dict[str, ClassInfo]:
        """Every named class by IRI, parents as IRIs (the backend-specific half of
        :meth:`_read_classes`)."""
        w = self._world
        rdf_type, owl_class = self._abbrev(RDF_TYPE), self._abbrev(OWL_CLASS)
        sub, thing = self._abbrev(RDFS_SUBCLASSOF), self._abbrev(OWL_THING)
        label_p, comment_p = self._abbrev(RDFS_LABEL), self._abbrev(RDFS_COMMENT)
        by_iri: dict[str, ClassInfo] = {}
        for sid in set(w._get_obj_triples_po_s(rdf_type, owl_class)):
            if sid < 0:
                continue
            iri = w._unabbreviate(sid)
            parents = tuple(sorted(w._unabbreviate(o) for o in w._get_obj_triples_sp_o(sid, sub)
                                   if o > 0 and o != thing))
            label = next((str(w._to_python(o, d)) for o, d in w._get_data_triples_sp_od(sid, label_p)), "")
            comment = next((str(w._to_python(o, d)) for o, d in w._get_data_triples_sp_od(sid, comment_p)), "")
            by_iri[iri] = ClassInfo(_local_name(iri), iri, parents, label, comment)
        return by_iri

    def _read_classes(self) -> dict[str, ClassInfo]:
        by_iri = self._class_table()
        # parents as local names, resolved through the same table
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
        info = self.class_info(name)
        with self._read():
            w = self._world
            sid, pid = self._abbrev(info.iri, False), self._abbrev(prop, False)
            if sid is None or pid is None:
                return []
            return sorted(self.class_name(w._unabbreviate(o))
                          for o in w._get_obj_triples_sp_o(sid, pid) if o > 0)

    def individual_class(self, name: str) -> str | None:
        """The class of the individual named ``name`` (``kb:<name>``, or by ``rdfs:label``), if
        the KB has one outside its stored structures; None otherwise."""
        classes = self.classes()
        by_iri = {c.iri: c.name for c in classes.values()}
        with self._read():
            w = self._world
            rdf_type = self._abbrev(RDF_TYPE)
            sids = []
            sid = self._abbrev(KB_NAMESPACE + name, False)
            if sid is not None:
                sids.append(sid)
            label_p = self._abbrev(RDFS_LABEL)
            sids += [r[0] for r in w.graph.db.execute(
                "SELECT s FROM datas WHERE p=? AND o=? LIMIT 20", (label_p, name))]
            for sid in sids:
                iri = w._unabbreviate(sid)
                if _is_structure_part(iri):
                    continue
                for oid in w._get_obj_triples_sp_o(sid, rdf_type):
                    cls = by_iri.get(w._unabbreviate(oid)) if oid > 0 else None
                    if cls and w._unabbreviate(oid) not in CLASS_KIND:
                        return cls
        return None

    def instances_of(self, class_names) -> dict[str, str]:
        """Named individuals (outside stored structures) typed with one of ``class_names``
        exactly, as ``name -> class``; callers pass a whole subtree to get its members."""
        out: dict[str, str] = {}
        with self._read():
            w = self._world
            rdf_type = self._abbrev(RDF_TYPE)
            for name in class_names:
                cid = self._abbrev(self.class_iri(name), False)
                if cid is None:
                    continue
                for sid in w._get_obj_triples_po_s(rdf_type, cid):
                    if sid > 0:
                        iri = w._unabbreviate(sid)
                        if not _is_structure_part(iri):
                            out[_local_name(iri)] = name
        return out

    def class_iri(self, name: str) -> str:
        """The IRI of a class given by local name, ``tk:Name`` or full IRI (UnknownTermError)."""
        return self.class_info(name).iri

    def class_info(self, name: str) -> ClassInfo:
        classes = self.classes()
        key = name[3:] if name.startswith("tk:") else name
        if key in classes:
            return classes[key]
        if name in self._class_by_iri:
            return self._class_by_iri[name]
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
        return info.name if named is info else iri

    # ------------------------------------------------------------------ SPARQL
    def sparql(self, query: str) -> Any:
        """Run a SPARQL 1.1 query or update.

        SELECT answers a list of rows (lists of values: IRIs as :class:`kb.codec.IRI`, a ``str``
        subclass, literals as Python values), ASK a bool, CONSTRUCT/DESCRIBE an rdflib Graph;
        an update is applied and committed, and answers None. The prefixes ``tk:``, ``kb:``,
        ``rdf:``, ``rdfs:``, ``owl:``, ``xsd:`` need no declaration.
        """
        return self._sparql.run(query)

    def sparql_select(self, query: str) -> tuple[list[str], list[list]]:
        """A SELECT's variable names and rows (what the CLI and the HTTP endpoint print)."""
        return self._sparql.select(query)

    def execute(self, query: str, timeout: float | None = None):
        """Any SPARQL 1.1 query or update with results as rdflib terms, within ``timeout`` s
        (what the SPARQL 1.1 Protocol endpoint serves): :func:`kb.sparql.execute`."""
        from kb.sparql import execute
        return execute(self, query, timeout)

    # ------------------------------------------------------------------ import / export
    def triple_count(self) -> int:
        with self._read():
            db = self._world.graph.db
            return (db.execute("SELECT COUNT(*) FROM objs").fetchone()[0]
                    + db.execute("SELECT COUNT(*) FROM datas").fetchone()[0])

    def rdflib_graph(self):
        """An rdflib view of the whole World (owlready2's store adapter); read under the lock."""
        if self._rdflib_graph is None:
            self._rdflib_graph = self._world.as_rdflib_graph()
        return self._rdflib_graph

    def export(self, fmt: str = "turtle") -> bytes:
        """The whole KB (TBox, extensions, everything learned) as Turtle or RDF/XML."""
        from kb.transfer import export_graph
        with self._read():
            return export_graph(self, fmt)

    def import_file(self, path: str | Path,
                    progress: Callable[[int, int], None] | None = None) -> int:
        """Merge an RDF file (e.g. an export) into the KB; return the number of triples added.

        Structures in the file replace stored ones with the same root IRI. The file is parsed
        before anything is written, so a malformed file changes nothing.
        """
        from kb.transfer import import_graph
        graph = parse_ontology_file(path)
        with self._write():
            added = import_graph(self, graph, progress)
            self._pending_labels.append(("reset", "", ""))
            self._invalidate()
            return added

    # hooks for kb.sparql / kb.transfer (same package, so allowed to reach inside)
    @property
    def world(self) -> owlready2.World:
        return self._world

    # ------------------------------------------------------------------ provenance and history
    # (kb/provenance.py and kb/history.py hold the triple-level logic every backend shares)
    def provenance(self, label: str, kind: str | None = None):
        """Who taught the stored structure ``label``, when, how and from what, as a
        :class:`kb.provenance.Provenance` (None when it was stored without provenance)."""
        from kb import provenance
        with self._read():
            root, _found = self._find(label, kind)
            return provenance.read(root, self._triples_of(root))

    def versions(self, label: str, kind: str | None = None) -> list:
        """Every version of the structure with ``label``, oldest first, as
        :class:`kb.history.Version`: the archived ones (``reason`` replaced or deleted) and the
        live one last (``reason`` current). ``kind`` picks the graph label space
        (``'graph'``) or one kind. NotFoundError when there is neither."""
        from kb import history, provenance
        if kind is not None and kind not in KINDS:
            raise NotFoundError(f"unknown kind {kind!r}; one of {', '.join(KINDS)}")
        root = self._root_of_versions(label, kind)
        with self._read():
            out = [history.read_version(rec, triples)
                   for rec, triples in self._archive_records(root)]
            live_number = history.next_number(v.number for v in out)
            if kind is not None:
                out = [v for v in out if v.kind == kind]
            live = self._kind_at(root)
            if live is not None and (kind is None or live == kind):
                prov = provenance.read(root, self._triples_of(root))
                out.append(history.current_version(live_number, live, prov))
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
        root = self._root_of_versions(label, kind)
        with self._read():
            rec = history.record_iri(root, number)
            triples = self._record_triples(rec)
            if triples:
                root, snap = history.structure_triples(triples)
                structure = decode(root, snap, self.class_name)
                if kind is None or structure.kind == kind:
                    return structure
        versions = self.versions(label, kind)
        match = next((v for v in versions if v.number == number), None)
        if match is None or match.iri is not None:
            raise NotFoundError(f"no version {number} of {label!r}; versions are "
                                f"{', '.join(str(v.number) for v in versions)}")
        return self.load(label, kind)

    @staticmethod
    def _root_of_versions(label: str, kind: str | None) -> str:
        return root_iri(kind or "task", label)

    # The three readers below go to the quadstore directly in this class and through
    # sparql() in a backend without one (kb/remote.py inherits them that way).
    def _has_quadstore(self) -> bool:
        return isinstance(getattr(self, "_world", None), owlready2.World)

    def _record_triples(self, rec: str) -> list[Triple]:
        """The triples of one archive record (empty when there is none)."""
        if self._has_quadstore():
            sid = self._abbrev(rec, create=False)
            return [] if sid is None else [(rec, p, o) for p, o in self._subject_triples(sid)]
        rows = self.sparql("SELECT ?p ?o WHERE { <%s> ?p ?o }" % rec)
        return [(rec, str(p), o) for p, o in rows]

    def _archive_records(self, root: str) -> list[tuple[str, list[Triple]]]:
        """Each archive record of ``root`` with its own triples."""
        from ontology.vocab import TK
        if self._has_quadstore():
            rid, pid = self._abbrev(root, create=False), self._abbrev(TK.versionOf, create=False)
            if rid is None or pid is None:
                return []
            recs = [self._world._unabbreviate(sid)
                    for sid in self._world._get_obj_triples_po_s(pid, rid)]
            return sorted((rec, self._record_triples(rec)) for rec in recs)
        rows = self.sparql("SELECT ?rec ?p ?o WHERE { ?rec tk:versionOf <%s> . ?rec ?p ?o }"
                           % root)
        out: dict[str, list[Triple]] = {}
        for rec, p, o in rows:
            out.setdefault(str(rec), []).append((str(rec), str(p), o))
        return sorted(out.items())

    def _version_numbers(self, root: str) -> list[int]:
        """The numbers of ``root``'s archived versions (without reading their snapshots)."""
        from ontology.vocab import TK
        if self._has_quadstore():
            w = self._world
            rid, pid = self._abbrev(root, create=False), self._abbrev(TK.versionOf, create=False)
            nid = self._abbrev(TK.versionNumber, create=False)
            if rid is None or pid is None or nid is None:
                return []
            return [int(w._to_python(o, d)) for sid in w._get_obj_triples_po_s(pid, rid)
                    for o, d in w._get_data_triples_sp_od(sid, nid)]
        rows = self.sparql("SELECT ?n WHERE { ?rec tk:versionOf <%s> ; tk:versionNumber ?n }"
                           % root)
        return [int(r[0]) for r in rows]

    def _archive(self, root: str, reason: str) -> None:
        """Store the structure now at ``root`` as its next archived version (inside a write)."""
        from kb import history
        old = self._triples_of(root)
        if not old:
            return
        number = history.next_number(self._version_numbers(root))
        _rec, triples = history.archive_triples(root, old, number, reason)
        self._insert(triples)

def _is_structure_part(iri: str) -> bool:
    rest = iri[len(KB_NAMESPACE):] if iri.startswith(KB_NAMESPACE) else ""
    return rest.split("/")[0] in ("activity", "graph")


def _local_name(iri: str) -> str:
    for sep in ("#", "/"):
        if sep in iri:
            iri = iri.rsplit(sep, 1)[1] or iri
    return iri


def _check_consistent(tbox: Graph, path: Path, extra: Graph) -> None:
    """Classify TBox + ``extra`` with HermiT in a scratch World; OntologyError if inconsistent.

    Only classes that become unsatisfiable or an inconsistent ABox count; the KB file is never
    touched. Needs Java (owlready2 ships HermiT); without it the check is skipped.
    """
    if shutil.which("java") is None:
        return
    scratch = owlready2.World()
    try:
        onto = scratch.get_ontology(ONTOLOGY_IRI + "#")
        onto.load(fileobj=io.BytesIO(tbox.serialize(format="nt", encoding="utf-8")),
                  format="ntriples")
        ext = scratch.get_ontology(ontology_iri(extra, path) + "#extension")
        ext.load(fileobj=io.BytesIO(extra.serialize(format="nt", encoding="utf-8")),
                 format="ntriples")
        try:
            with ext:
                owlready2.sync_reasoner_hermit(scratch, infer_property_values=False, debug=0)
        except owlready2.OwlReadyInconsistentOntologyError:
            raise OntologyError(f"{path}: inconsistent with the taskkb TBox "
                                "(HermiT found a contradiction)") from None
        except Exception as exc:  # the Java side failed for another reason: report, don't crash
            raise OntologyError(f"{path}: HermiT could not classify it ({_first(exc)})") from None
        bad = [c.iri for c in scratch.inconsistent_classes() if c is not owlready2.Nothing]
        if bad:
            raise OntologyError(f"{path}: makes these classes unsatisfiable: "
                                f"{', '.join(_local_name(b) for b in bad[:5])}")
    finally:
        scratch.close()


def _first(exc: Exception) -> str:
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1][:200] if lines else type(exc).__name__
