"""Export and import of the whole KB.

Export writes every graph but the meta graph's bookkeeping: the TBox, extension ontologies and
all stored structures, merged into one graph (Turtle, RDF/XML: what Protégé opens) or with the
named graphs kept (TriG, N-Quads: an exact copy of the dataset).

Import merges a file into the KB, all or nothing (docs/ontology.md, "Import"):

* the file is parsed whole first; a malformed one is refused with the reason and the line, and
  nothing changes;
* a structure in the file (a root individual of a kind class in the KB namespace) replaces the
  stored structure with the same root IRI, so re-importing an export never tears a structure;
  other KB individuals go to their own graphs (:func:`kb.store.graph_of`);
* a term the KB already defines (an IRI outside the KB namespace with triples) keeps its stored
  definition, with the blank nodes that hang from it; new terms -- e.g. the classes of an
  extension ontology in the file -- go to the graph ``kb:imported``;
* a free-standing blank-node structure (``owl:AllDisjointClasses``, say) lands in
  ``kb:imported`` unless the KB already holds the same one (re-importing an export);
* in TriG and N-Quads, each named graph lands in the graph of that name (a structure's graph
  replacing the stored one), and the default graph follows the rules above.
"""

from __future__ import annotations

import collections
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import pyoxigraph as ox
from rdflib import Dataset, Graph

from kb.codec import CLASS_KIND
from kb.store import META_GRAPH, graph_of
from ontology.errors import OntologyError, ValidationError
from ontology.vocab import KB_NAMESPACE, PREFIXES

if TYPE_CHECKING:
    from kb.store import KnowledgeBase

#: export formats: (rdflib serialiser, keeps named graphs)
FORMATS = {"turtle": ("turtle", False), "ttl": ("turtle", False), "xml": ("xml", False),
           "rdfxml": ("xml", False), "rdf/xml": ("xml", False), "trig": ("trig", True),
           "nquads": ("nquads", True), "nq": ("nquads", True), "ntriples": ("nt", False),
           "nt": ("nt", False)}
#: import formats by file extension
_BY_SUFFIX = {".ttl": ox.RdfFormat.TURTLE, ".turtle": ox.RdfFormat.TURTLE,
              ".nt": ox.RdfFormat.N_TRIPLES, ".owl": ox.RdfFormat.RDF_XML,
              ".rdf": ox.RdfFormat.RDF_XML, ".xml": ox.RdfFormat.RDF_XML,
              ".trig": ox.RdfFormat.TRIG, ".nq": ox.RdfFormat.N_QUADS,
              ".nquads": ox.RdfFormat.N_QUADS}
IMPORTED = KB_NAMESPACE + "imported"
_RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"


def export_graph(kb: KnowledgeBase, fmt: str) -> bytes:
    if fmt not in FORMATS:
        raise ValidationError(f"format: {fmt!r} is not one of turtle, xml, trig, nquads")
    name, keeps_graphs = FORMATS[fmt]
    data = kb.rdflib_dataset(merged=not keeps_graphs)
    return data.serialize(format=name, encoding="utf-8")


def _file_format(path: Path, head: bytes) -> ox.RdfFormat:
    fmt = _BY_SUFFIX.get(path.suffix.lower())
    if fmt is not None:
        return fmt
    return ox.RdfFormat.RDF_XML if head.lstrip().startswith(b"<") else ox.RdfFormat.TURTLE


def read_quads(path: Path) -> list:
    """Every quad (or triple, as a default-graph quad) of an RDF file, or OntologyError with
    the file, line and reason."""
    from ontology.loader import read_bytes
    data = read_bytes(path)
    fmt = _file_format(path, data[:256])
    try:
        quads = list(ox.parse(data, format=fmt, base_iri=path.resolve().as_uri()))
    except SyntaxError as exc:
        if fmt in (ox.RdfFormat.RDF_XML, ox.RdfFormat.TURTLE, ox.RdfFormat.N_TRIPLES):
            from ontology.loader import parse_ontology_file
            parse_ontology_file(path)  # rdflib's message names the line; raises OntologyError
        text = " ".join(str(exc).split())
        raise OntologyError(f"{path}: malformed {fmt.name}: {text[:300]}") from None
    if not quads:
        raise OntologyError(f"{path}: holds no RDF triples")
    return [q if isinstance(q, ox.Quad) else ox.Quad(q.subject, q.predicate, q.object,
                                                     ox.DefaultGraph()) for q in quads]


def _signature(node, edges: dict, seen: frozenset = frozenset()) -> tuple:
    """A blank-node tree's content, blank nodes by their own content: equal for the same
    structure written with other labels."""
    out = []
    for p, o in edges.get(node, ()):
        if isinstance(o, ox.BlankNode) and o not in seen:
            out.append((p, _signature(o, edges, seen | {node})))
        else:
            out.append((p, str(o) if not isinstance(o, ox.BlankNode) else "_"))
    return tuple(sorted(out))


def import_plan(kb: KnowledgeBase, path: Path,
                progress: Callable[[int, int], None] | None = None) -> tuple[list[str], int]:
    """The update operations that add the file's quads to ``kb`` by the rules of this module's
    docstring (the caller applies them as one write), and how many triples they add."""
    quads = read_quads(path)
    kind_classes = set(CLASS_KIND)
    by_graph: dict[str, list] = collections.defaultdict(list)
    default: list = []
    for q in quads:
        if isinstance(q.graph_name, ox.DefaultGraph):
            default.append(q)
        else:
            by_graph[q.graph_name.value].append(q)
    by_graph.pop(META_GRAPH, None)  # another KB's bookkeeping is not knowledge
    replaced = {g for g, qs in by_graph.items()
                if any(q.predicate.value == _RDF_TYPE and q.object.value in kind_classes
                       and q.subject == ox.NamedNode(g) for q in qs)}
    roots = {q.subject.value for q in default
             if isinstance(q.subject, ox.NamedNode) and q.predicate.value == _RDF_TYPE
             and q.object.value in kind_classes and q.subject.value.startswith(KB_NAMESPACE)}
    # the default graph: where each triple goes, by the rules
    subjects = {q.subject.value for q in default if isinstance(q.subject, ox.NamedNode)}
    known = kb.defined(sorted(s for s in subjects if not s.startswith(KB_NAMESPACE)))
    edges: dict = collections.defaultdict(list)
    parent: dict = {}
    for q in default:
        edges[q.subject].append((q.predicate.value, q.object))
        if isinstance(q.object, ox.BlankNode) and q.object != q.subject:
            parent.setdefault(q.object, q.subject)

    def top(node):
        seen = set()
        while isinstance(node, ox.BlankNode) and node in parent and node not in seen:
            seen.add(node)
            node = parent[node]
        return node

    existing: set | None = None

    def kept_free(node) -> bool:
        nonlocal existing
        if existing is None:
            existing = _free_signatures(kb)
        return _signature(node, edges) not in existing

    decided: dict = {}

    def target(node) -> str | None:
        root = top(node)
        if root in decided:
            return decided[root]
        if isinstance(root, ox.BlankNode):
            where = IMPORTED if kept_free(root) else None
        elif root.value.startswith(KB_NAMESPACE):
            where = graph_of(root.value)
        else:
            where = None if root.value in known else IMPORTED
        decided[root] = where
        return where

    for q in default:
        g = target(q.subject)
        if g is not None:
            by_graph[g].append(q)
    for root in roots:
        replaced.add(root)
    total = sum(len(qs) for qs in by_graph.values())
    if not total:
        return [], 0
    ops = [f"DROP SILENT GRAPH <{g}>" for g in sorted(replaced)]
    parts, done = [], 0
    for g, qs in by_graph.items():
        lines = [f"{q.subject} {q.predicate} {q.object} ." for q in qs]
        parts.append(f"GRAPH <{g}> {{\n" + "\n".join(lines) + "\n}")
        done += len(qs)
        if progress is not None:
            progress(done, total)
    # one INSERT DATA: a blank node shared by two graphs stays one node
    ops.append("INSERT DATA {\n" + "\n".join(parts) + "\n}")
    return ops, total


def _free_signatures(kb: KnowledgeBase) -> set:
    """The signatures of the KB's free-standing blank-node structures (blank subjects no
    triple points to)."""
    rows = kb.values("SELECT ?s ?p ?o WHERE { ?s ?p ?o FILTER(isBlank(?s)) }")
    edges: dict = collections.defaultdict(list)
    pointed = set()
    for s, p, o in rows:
        s_node = ox.BlankNode(str(s)[2:])
        o_node = ox.BlankNode(str(o)[2:]) if isinstance(o, str) and str(o).startswith("_:") \
            and type(o).__name__ == "IRI" else (ox.NamedNode(o) if type(o).__name__ == "IRI"
                                                else ox.Literal(str(o)))
        edges[s_node].append((str(p), o_node))
        if isinstance(o_node, ox.BlankNode):
            pointed.add(o_node)
    pointed_by_iri = {ox.BlankNode(str(r[0])[2:]) for r in kb.values(
        "SELECT DISTINCT ?o WHERE { ?s ?p ?o FILTER(isBlank(?o) && isIRI(?s)) }")}
    return {_signature(n, edges) for n in edges if n not in pointed and n not in pointed_by_iri}


__all__ = ["export_graph", "import_plan", "read_quads", "FORMATS", "Dataset", "Graph",
           "PREFIXES"]
