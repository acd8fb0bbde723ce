"""``taskkb migrate OLD NEW``: a KB of the earlier format (one owlready2 SQLite quadstore file)
converted into a KB directory, nothing lost.

The old file is copied first and only the copy is opened (owlready2 writes to a file it opens),
so the original is never touched. Every triple of the ABox ontology (``http://taskkb.org/kb/``)
comes across -- stored structures, archived versions, provenance, agents, and what SPARQL
updates wrote -- and lands in the graph the new layout gives its subject
(:func:`kb.store.graph_of`: a structure in its own graph). Extension ontologies come across in a
graph named by their IRI. The shipped TBox is not copied: the new KB loads the current file, as
opening any KB does. The whole conversion is one write, so a failed one leaves NEW without a
half-made KB.
"""

from __future__ import annotations

import shutil
import sqlite3
import tempfile
from pathlib import Path
from typing import Callable

from kb.backend import XSD, term_text
from kb.store import KnowledgeBase, graph_of
from ontology.errors import KBFileError
from ontology.vocab import KB_NAMESPACE, ONTOLOGY_IRI

ABOX = KB_NAMESPACE  # the old store's ABox ontology (owlready2 keeps its IRI with the slash)


def _literal(value, datatype: str | None, lang: str | None) -> str:
    if lang:
        return f'{term_text(str(value))}@{lang}'
    if datatype is None:
        return term_text(str(value))
    if datatype == XSD + "boolean" and isinstance(value, int):
        value = "true" if value else "false"
    elif isinstance(value, float):
        value = repr(value)
    return f"{term_text(str(value))}^^<{datatype}>"


def read_old(old: Path) -> dict[str, list[str]]:
    """The triples of an earlier-format KB file as N-Triples lines, by the graph they go to
    in the new layout. KBFileError when the file is not such a KB."""
    from kb.embedded import is_old_kb
    if not old.is_file() or not is_old_kb(old):
        raise KBFileError(f"{old}: not a taskkb knowledge base of the earlier (owlready2/SQLite) "
                          "format")
    with tempfile.TemporaryDirectory(prefix="taskkb-migrate-") as tmp:
        copy = Path(tmp) / "old.sqlite3"
        shutil.copyfile(old, copy)
        for suffix in ("-wal", "-shm"):  # a crashed session's log holds committed writes
            side = old.with_name(old.name + suffix)
            if side.exists():
                shutil.copyfile(side, copy.with_name(copy.name + suffix))
        con = sqlite3.connect(copy)
        try:
            return _read(con)
        except sqlite3.DatabaseError as exc:
            raise KBFileError(f"{old}: cannot read the earlier-format KB ({exc})") from None
        finally:
            con.close()


def _read(con: sqlite3.Connection) -> dict[str, list[str]]:
    iri = dict(con.execute("SELECT storid, iri FROM resources"))
    ontologies = dict(con.execute("SELECT c, iri FROM ontologies"))
    # owlready2 abbreviates well-known IRIs (rdf:type, xsd:integer, ...) without rows
    iri.update({k: v for k, v in _builtin_iris().items() if k not in iri})

    def node(storid: int) -> str:
        if storid < 0:
            return f"_:b{-storid}"
        name = iri.get(storid)
        if name is None:
            raise KBFileError(f"the earlier-format KB names a resource {storid} it does not "
                              "define; it is damaged")
        return f"<{name}>"

    out: dict[str, list[str]] = {}
    tbox = {c for c, i in ontologies.items() if i.rstrip("#/") == ONTOLOGY_IRI}
    for c, s, p, o in con.execute("SELECT c, s, p, o FROM objs"):
        _add(out, ontologies, tbox, c, s, node(s), f"{node(p)} {node(o)}", iri)
    for c, s, p, o, d in con.execute("SELECT c, s, p, o, d FROM datas"):
        lang = d[1:] if isinstance(d, str) and d.startswith("@") else None
        datatype = iri.get(d) if isinstance(d, int) and d else None
        _add(out, ontologies, tbox, c, s, node(s), f"{node(p)} {_literal(o, datatype, lang)}", iri)
    return out


def _add(out, ontologies, tbox, c, s, subject, rest, iri) -> None:
    if c in tbox:
        return  # the current TBox file is loaded by the new KB itself
    onto = ontologies.get(c, "")
    if onto.rstrip("/") == ABOX.rstrip("/"):
        graph = graph_of(iri[s]) if s > 0 else KB_NAMESPACE + "imported"
    elif onto in ("", "http://anonymous/"):
        graph = KB_NAMESPACE + "imported"
    else:
        graph = onto.rstrip("#")
    out.setdefault(graph, []).append(f"{subject} {rest} .")


def _builtin_iris() -> dict[int, str]:
    """owlready2's fixed abbreviations (rdf:type is 6, xsd:integer 43, ...), which it keeps in
    code rather than in the file's resources table."""
    import owlready2
    world = owlready2.World()
    try:
        out = {}
        for storid in range(1, 300):
            name = world._unabbreviate(storid)
            if name and not name.startswith("_"):
                out[storid] = name
        return out
    except Exception:
        return {}
    finally:
        world.close()


def migrate(old: str | Path, new: str | Path,
            progress: Callable[[int, int], None] | None = None) -> dict[str, int]:
    """Convert the earlier-format KB file ``old`` into the new KB ``new`` (a directory that
    must not hold a KB yet); return counts (``triples``, ``structures``, ``versions``)."""
    old, new = Path(old).expanduser(), Path(new).expanduser()
    if new.exists() and any(new.iterdir()) if new.is_dir() else new.exists():
        raise KBFileError(f"{new}: already exists; migrate into a new path")
    graphs = read_old(old)
    total = sum(len(lines) for lines in graphs.values())
    with KnowledgeBase.open(new) as kb:
        try:
            kb.load_graphs(graphs, progress)
        except BaseException:
            kb.close()
            shutil.rmtree(new, ignore_errors=True)
            raise
        versions = kb.values("SELECT (COUNT(*) AS ?n) WHERE { ?v a tk:ArchivedVersion }")[0][0]
        return {"triples": total, "structures": len(kb.structures()), "versions": int(versions)}
