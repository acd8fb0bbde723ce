"""Checking stored structures against their SHACL shapes (``ontology/shapes.ttl``).

Every structure :mod:`kb.codec` writes is a tree of individuals under one root IRI; the shapes
say what each node of the tree must hold (``docs/shapes.md``). A save always writes a valid
tree, but a raw SPARQL update can tear one (delete an item's type, point a link outside the
task, set a position to a string), and :func:`kb.codec.decode` then fails or, worse, reads
something else. This module finds such damage and names it:

* :func:`violations` -- the pure check: a structure's triples plus the ontology's classes in,
  :class:`Violation` records (shape, focus node, path, message) out; pyshacl does the work;
* :func:`check_structure`, :func:`check_kb` -- the same for structures stored in a KB, read
  through the public API only (:func:`structure_graph` is the one place that reads them);
* :func:`load`, :func:`reading` -- for the service: a structure that cannot be read back raises
  :class:`BrokenStructureError` (HTTP 422) naming the shapes it breaks, never an arbitrary
  exception.
"""

from __future__ import annotations

import logging
import weakref
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Iterator

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD

from kb.codec import IRI, KIND_CLASS, Triple
from kb.structures import Structure
from ontology.errors import BrokenStructureError, KBFileError, TaskKBError, ValidationError
from ontology.vocab import KB_NAMESPACE, NAMESPACE

log = logging.getLogger("taskkb.validation")

SHAPES_PATH = Path(__file__).resolve().parent.parent / "ontology" / "shapes.ttl"
SHAPES_NAMESPACE = "http://taskkb.org/shapes#"
#: what a message names; long IRIs are shortened with these
_PREFIXES = {SHAPES_NAMESPACE: "tks:", NAMESPACE: "tk:", "http://www.w3.org/ns/prov#": "prov:",
             str(RDFS): "rdfs:", str(RDF): "rdf:", str(OWL): "owl:", str(XSD): "xsd:"}
#: the annotation properties whose values are classes of the ontology (kb/codec.py)
_CLASS_VALUED = tuple(URIRef(NAMESPACE + p) for p in
                      ("activityClass", "propertyClass", "objectClass", "graphProperty"))
#: structure kinds by root class, most specific first (an inferred task is also a task)
_KIND_ORDER = tuple(KIND_CLASS.items())
#: which names a violation that is not a shape's: the structure could not be decoded
DECODE = "decode"


@dataclass(frozen=True)
class Violation:
    """One broken constraint: the node shape (``tks:TaskItemShape``; :data:`DECODE` when the
    shapes pass but decoding fails), the node it was checked on, the property path (None for a
    constraint on the node itself) and what is wrong."""

    shape: str
    focus: str
    path: str | None
    message: str

    def to_dict(self) -> dict:
        return {"shape": self.shape, "focus": self.focus, "path": self.path,
                "message": self.message}

    def __str__(self) -> str:
        where = self.focus + (f" {self.path}" if self.path else "")
        return f"{self.shape} at {where}: {self.message}"


@dataclass(frozen=True)
class StructureReport:
    """The outcome for one stored structure: clean when ``violations`` is empty."""

    label: str
    kind: str
    iri: str
    violations: tuple[Violation, ...]

    @property
    def ok(self) -> bool:
        return not self.violations

    @property
    def shapes(self) -> list[str]:
        """The shapes broken, each once, in the order first met."""
        return list(dict.fromkeys(v.shape for v in self.violations))

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "iri": self.iri, "ok": self.ok,
                "violations": [v.to_dict() for v in self.violations]}


# --------------------------------------------------------------------------- the pure check


@lru_cache(maxsize=1)
def shapes_graph() -> Graph:
    """The shapes, parsed once."""
    return Graph().parse(SHAPES_PATH, format="turtle")


@lru_cache(maxsize=1)
def _owning_shapes() -> dict:
    """Property shape -> the named node shape that holds it (what a violation is reported as)."""
    g = shapes_graph()
    return {ps: ns for ns, ps in g.subject_objects(SH.property)}


def short(term: Any) -> str:
    """``tk:hasItem`` for a TBox IRI, the IRI itself otherwise; paths in SHACL's syntax."""
    if isinstance(term, URIRef):
        text = str(term)
        for ns, prefix in _PREFIXES.items():
            if text.startswith(ns):
                return prefix + text[len(ns):]
        return text
    if isinstance(term, BNode):  # a complex path: ^p, p1|p2, ...
        g = shapes_graph()
        inverse = g.value(term, SH.inversePath)
        if inverse is not None:
            return "^" + short(inverse)
        alternatives = g.value(term, SH.alternativePath)
        if alternatives is not None:
            from rdflib.collection import Collection
            return "|".join(short(t) for t in Collection(g, alternatives))
    return str(term)


def class_hierarchy(tbox: Graph, data: Graph) -> Graph:
    """What the shapes need of the ontology: the tk: classes' ``rdfs:subClassOf`` (an if item is a
    task item) and, for each class IRI the structure names (a task graph's activities,
    properties, objects), whether the ontology declares it an ``owl:Class``."""
    out = Graph()
    for s, o in tbox.subject_objects(RDFS.subClassOf):
        if isinstance(s, URIRef) and isinstance(o, URIRef) and str(s).startswith(NAMESPACE):
            out.add((s, RDFS.subClassOf, o))
    for p in _CLASS_VALUED:
        for c in set(data.objects(None, p)):
            if (c, RDF.type, OWL.Class) in tbox:
                out.add((c, RDF.type, OWL.Class))
    return out


def _plain(graph: Graph) -> Graph:
    """The graph with ``xsd:string`` literals written plain: RDF 1.1 holds them equal,
    rdflib's term comparison (and so ``sh:in``) does not, and parsers differ in which they
    return."""
    out = Graph()
    for s, p, o in graph:
        if isinstance(o, Literal) and o.datatype == XSD.string:
            o = Literal(str(o))
        out.add((s, p, o))
    return out


def violations(data: Graph, tbox: Graph) -> list[Violation]:
    """Check a structure's triples (``data``: one or more stored structures, as
    :func:`structure_graph` reads them) against the shapes, with the classes of ``tbox`` (the
    TBox and its extensions, as :func:`ontology_graph` reads them); the violations found,
    sorted by focus node and shape. Pure: no KB, no I/O beyond reading the shapes once."""
    import pyshacl
    graph = _plain(data)
    graph += class_hierarchy(tbox, graph)
    conforms, results, _text = pyshacl.validate(graph, shacl_graph=shapes_graph(),
                                                inference="none", abort_on_first=False,
                                                allow_warnings=True)
    if not isinstance(results, Graph):  # pyshacl answers a broken shapes file this way
        raise RuntimeError(f"{SHAPES_PATH.name}: {results}")
    if conforms:
        return []
    owner = _owning_shapes()
    found = set()
    for r in results.subjects(RDF.type, SH.ValidationResult):
        source = results.value(r, SH.sourceShape)
        shape = owner.get(source, source)
        path = results.value(r, SH.resultPath)
        message = results.value(r, SH.resultMessage)
        found.add(Violation(short(shape), str(results.value(r, SH.focusNode)),
                            None if path is None else short(path),
                            str(message) if message is not None else "violates the shape"))
    return sorted(found, key=lambda v: (v.focus, v.shape, v.path or "", v.message))


def triples_graph(triples: Iterable[Triple]) -> Graph:
    """An rdflib graph of :mod:`kb.codec`'s plain triples (what :func:`kb.codec.encode` gives)."""
    g = Graph()
    for s, p, o in triples:
        if isinstance(o, IRI):
            obj = URIRef(o)
        elif isinstance(o, datetime):
            obj = Literal(o.isoformat(), datatype=XSD.dateTime)
        else:
            obj = Literal(o)
        g.add((URIRef(s), URIRef(p), obj))
    return g


# --------------------------------------------------------------------------- stored structures


def structure_graph(kb, iri: str) -> Graph:
    """The triples of the structure stored at root ``iri``: the root and every part below it.

    The one place this module reads a structure; through the public ``kb.sparql`` (a scan of
    the subjects: a backend with one graph per structure can answer it directly)."""
    if not iri.startswith(KB_NAMESPACE) or any(c in iri for c in '<>"\\ '):
        raise ValueError(f"{iri!r} is not the root IRI of a stored structure")
    return kb.sparql(f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ GRAPH <{iri}> {{ ?s ?p ?o }} }}")


def ontology_graph(kb) -> Graph:
    """The classes the KB knows (TBox and extensions) with their named superclasses: what
    :func:`violations` takes as ``tbox``. Kept per KB while its ``tbox_version`` stays the same
    (read once per TBox version, not once per check)."""
    version = getattr(kb, "tbox_version", None)
    try:
        cached = _ONTOLOGY_CACHE.get(kb)
    except TypeError:  # not weak-referenceable: no cache
        cached = None
    if cached is not None and version is not None and cached[0] == version:
        return cached[1]
    graph = _read_ontology_graph(kb)
    if version is not None:
        try:
            _ONTOLOGY_CACHE[kb] = (version, graph)
        except TypeError:
            pass
    return graph


_ONTOLOGY_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _read_ontology_graph(kb) -> Graph:
    return kb.sparql("CONSTRUCT { ?c rdf:type owl:Class . ?c rdfs:subClassOf ?d } WHERE { "
                     "?c rdf:type owl:Class . FILTER(isIRI(?c)) "
                     "OPTIONAL { ?c rdfs:subClassOf ?d . FILTER(isIRI(?d)) } }")


def _decode_problem(kb, label: str, kind: str) -> Violation | None:
    """Why the stored structure cannot be read back (None when it can): what the shapes miss."""
    try:
        structure = kb.load(label, kind)
        _round_trip(structure)
    except (KBFileError, ValidationError) as exc:
        return Violation(DECODE, label, None, str(exc))
    except TaskKBError:
        raise  # the backend's own failure (503, ...) is not the structure's
    except Exception as exc:  # decode met triples it cannot read: that is the finding
        return Violation(DECODE, label, None, f"cannot be read back ({type(exc).__name__}: {exc})")
    return None


def _round_trip(structure: Structure) -> None:
    """Read a decoded structure as a client would send it: its ``from_dict`` validation catches
    what decoding lets through (an activity item with no activity, a link to no item)."""
    type(structure).from_dict(structure.to_dict())


def check_structure(kb, label: str, kind: str | None = None, tbox: Graph | None = None,
                    *, iri: str | None = None) -> StructureReport:
    """Validate one stored structure (NotFoundError when there is none)."""
    if iri is None or kind is None:
        info = _info(kb, label, kind)
        iri, kind = info.iri, info.kind
    tbox = ontology_graph(kb) if tbox is None else tbox
    found = violations(structure_graph(kb, iri), tbox)
    if not found:
        problem = _decode_problem(kb, label, kind)
        found = [problem] if problem else []
    return StructureReport(label, kind, iri, tuple(found))


def _info(kb, label: str, kind: str | None):
    from kb.codec import root_iri
    from kb.structures import normalize_label
    from ontology.errors import NotFoundError
    key = normalize_label(label)
    for info in kb.structures(kind):
        if normalize_label(info.label) == key and (kind is not None or info.kind != "graph"):
            return info
    # a root whose label the update removed is still found by its IRI
    for info in kb.structures(kind):
        if info.iri == root_iri(kind or "task", label):
            return info
    what = "graph" if kind == "graph" else (kind or "activity")
    raise NotFoundError(f"no stored {what} with label {label!r}")


def check_kb(kb) -> list[StructureReport]:
    """Validate every stored structure, sorted by label; each report says what is broken."""
    tbox = ontology_graph(kb)
    return [check_structure(kb, info.label, info.kind, tbox, iri=info.iri)
            for info in kb.structures()]


def load(kb, label: str, kind: str | None = None) -> Structure:
    """``kb.load(label, kind)``, for callers that must answer a client: a stored structure that
    cannot be read back raises :class:`BrokenStructureError` (422) naming the shapes it breaks.

    The check is paid only when something is wrong: a structure that decodes and passes its
    own ``from_dict`` validation is returned as is; otherwise the shapes say why.
    """
    with reading(kb, label, kind):
        structure = kb.load(label, kind)
        _round_trip(structure)
        return structure


@contextmanager
def reading(kb, label: str, kind: str | None = None) -> Iterator[None]:
    """Run a block that reads the stored structure ``label`` (decodes it, describes it, ...):
    when it fails and the structure's own damage explains why, raise
    :class:`BrokenStructureError` naming the shapes instead; any other failure passes as is."""
    try:
        yield
    except BrokenStructureError:
        raise
    except (KBFileError, ValidationError) as exc:  # torn, or read back as something invalid
        raise broken(kb, label, kind, exc, always=True) from exc
    except TaskKBError:
        raise  # not found (404), the backend gone (503): not the structure's fault
    except Exception as exc:  # decode met triples it cannot read, or a bug above it
        err = broken(kb, label, kind, exc)
        if err is None:
            raise
        raise err from exc


def broken(kb, label: str, kind: str | None, cause: Exception,
           always: bool = False) -> BrokenStructureError | None:
    """The error for a stored structure that failed to read with ``cause``: the shapes it
    breaks, or the decoding failure when the shapes pass; None when the structure is sound
    after all (``cause`` is somebody else's bug) unless ``always``."""
    try:
        report = check_structure(kb, label, kind)
    except TaskKBError:  # it is gone, or the backend is: say what the caller met
        report = None
    if report is not None and report.violations and report.violations[0].shape != DECODE:
        found = report.violations
        head = "; ".join(str(v) for v in found[:3])
        more = f" (and {len(found) - 3} more)" if len(found) > 3 else ""
        return BrokenStructureError(
            f"stored {report.kind} {label!r} is broken ({', '.join(report.shapes)}): "
            f"{head}{more}", found)
    if report is not None and report.violations:  # decoding fails where the shapes pass
        log.warning("stored structure %r passes its shapes but cannot be read: %s", label,
                    cause)
        return BrokenStructureError(f"stored {report.kind} {label!r} is broken: "
                                    f"{report.violations[0].message}", report.violations)
    if always:
        return BrokenStructureError(f"stored structure {label!r} cannot be read back ({cause})")
    return None


# --------------------------------------------------------------------------- updates


def root_of(iri: str) -> str | None:
    """The root IRI of the stored structure ``iri`` is part of (None outside every structure)."""
    for space in ("activity/", "graph/"):
        prefix = KB_NAMESPACE + space
        if iri.startswith(prefix) and len(iri) > len(prefix):
            return prefix + iri[len(prefix):].split("/", 1)[0]
    return None


#: the most structure graphs an update guard copies into its scratch store; an update that
#: could touch more (``GRAPH ?g`` over a large KB) is let through unchecked (logged)
GUARD_MAX_GRAPHS = 300


def _graphs_named(update: str, names: list[str]) -> set[str]:
    """The KB graphs an update can touch: those it names by IRI, or every one when it reaches
    graphs through a variable or ``ALL``/``NAMED``."""
    import re

    from kb.sparql import blank_lexemes
    bare = blank_lexemes(update)
    if re.search(r"\bGRAPH\s*[?$]|\b(ALL|NAMED)\b", bare, re.IGNORECASE):
        return set(names)
    return {g for g in names if f"<{g}>" in update}


def check_update(kb, update: str, timeout: float | None = None,
                 dataset: dict | None = None) -> list[StructureReport] | None:
    """The stored structures ``update`` would break, each with the violations it would add
    (those already there do not count, so a broken structure can be repaired step by step);
    [] when it breaks none. Nothing is changed: the update runs first on a scratch in-memory
    Oxigraph store holding the default graph, the TBox and the graphs the update can reach
    (the same engine, so the same answer), and each structure graph it changed is checked.
    None when it cannot be checked that way (it could reach more than
    :data:`GUARD_MAX_GRAPHS` graphs, or the scratch store refuses it: the KB gives the reason)."""
    import pyoxigraph as ox

    from kb.sparql import with_prefixes, with_using
    from kb.store import META_GRAPH, TBOX_GRAPH
    names = [g for g in kb.graph_names() if g != META_GRAPH]
    reach = _graphs_named(update, names)
    structures = sorted(g for g in reach if root_of(g) == g)
    if len(reach) > GUARD_MAX_GRAPHS:
        log.info("update not checked against the shapes: it can reach %d graphs", len(reach))
        return None
    if not structures:
        return []
    scratch = ox.Store()
    for g in [None, TBOX_GRAPH] + sorted(reach):
        try:
            data = kb.graph_bytes(g)
        except TaskKBError:
            continue
        if data:
            scratch.load(data, format=ox.RdfFormat.N_TRIPLES,
                         to_graph=ox.DefaultGraph() if g is None else ox.NamedNode(g))
    before = {g: _scratch_graph(scratch, g) for g in structures}
    text, _ = with_prefixes(update)
    dataset = dataset or {}
    text = with_using(text, dataset.get("using_graph_uri", ()),
                      dataset.get("using_named_graph_uri", ()))
    try:
        scratch.update(text)
    except (SyntaxError, OSError, RuntimeError, ValueError) as exc:
        log.info("update not checked (%s)", exc)
        return None
    tbox = ontology_graph(kb)
    out = []
    for root in structures:
        after = _scratch_graph(scratch, root)
        if set(after) == set(before[root]) or not before[root]:
            continue  # unchanged, or a graph that held no structure
        new = violations(after, tbox)
        if new:
            new = sorted(set(new) - set(violations(before[root], tbox)),
                         key=lambda v: (v.focus, v.shape, v.path or "", v.message))
        if new:
            r = URIRef(root)
            label = after.value(r, RDFS.label) or before[root].value(r, RDFS.label) or root
            kinds = {t for g in (after, before[root]) for t in g.objects(r, RDF.type)}
            kind = next((k for k, c in _KIND_ORDER if URIRef(c) in kinds), "structure")
            out.append(StructureReport(str(label), kind, root, tuple(new)))
    return out


def _scratch_graph(store, graph: str) -> Graph:
    import pyoxigraph as ox
    out = Graph()
    data = store.dump(format=ox.RdfFormat.N_TRIPLES, from_graph=ox.NamedNode(graph))
    if data:
        out.parse(data=data, format="nt")
    return _plain(out)


def refuse_breaking_update(kb, update: str, timeout: float | None = None,
                           dataset: dict | None = None) -> None:
    """Raise :class:`BrokenStructureError` (422) when ``update`` would break a stored structure,
    naming the structure and the shapes; nothing is changed. An update that cannot be checked
    (see :func:`check_update`, or one whose dry run outlasts ``timeout``) is let through."""
    reports = check_update(kb, update, timeout, dataset)
    if not reports:
        return
    parts = []
    for r in reports:
        shown = "; ".join(str(v) for v in r.violations[:3])
        more = f" (and {len(r.violations) - 3} more)" if len(r.violations) > 3 else ""
        parts.append(f"the stored {r.kind} {r.label!r} ({', '.join(r.shapes)}): {shown}{more}")
    raise BrokenStructureError("update refused, nothing was changed: it would break "
                               + " and ".join(parts),
                               tuple(v for r in reports for v in r.violations))


__all__ = ["Violation", "StructureReport", "violations", "triples_graph", "structure_graph",
           "ontology_graph", "check_structure", "check_kb", "load", "reading", "broken", "shapes_graph",
           "class_hierarchy", "root_of", "check_update", "refuse_breaking_update",
           "SHAPES_PATH", "DECODE"]
