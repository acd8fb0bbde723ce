"""Export and import of the whole KB as Turtle or RDF/XML.

Export writes every triple of the World: the TBox, extension ontologies and all stored
structures. Import merges a file into the KB with these rules (docs/ontology.md, "Import"):

* a structure in the file (a root individual of a kind class in the KB namespace) replaces the
  stored structure with the same root IRI, so re-importing an export never tears a structure;
* a term the KB already defines (any IRI subject outside the KB namespace that has triples)
  keeps its stored definition, together with the blank nodes that hang from it; new terms --
  e.g. the classes of an extension ontology in the file -- are added;
* a free-standing blank-node axiom (``owl:AllDisjointClasses``) is added only when it mentions a
  term that was new.

This module belongs to ``kb/`` and may use the store's owlready2 World.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import owlready2
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF

from kb.codec import CLASS_KIND
from ontology.errors import ValidationError
from ontology.vocab import KB_NAMESPACE, PREFIXES

if TYPE_CHECKING:
    from kb.store import KnowledgeBase

FORMATS = {"turtle": "turtle", "ttl": "turtle", "xml": "pretty-xml", "rdfxml": "pretty-xml",
           "rdf/xml": "pretty-xml"}


def export_graph(kb: KnowledgeBase, fmt: str) -> bytes:
    if fmt not in FORMATS:
        raise ValidationError(f"format: {fmt!r} is not one of turtle, xml")
    out = Graph()
    for prefix, iri in PREFIXES.items():
        out.bind(prefix, iri)
    # owlready2 names blank nodes by number, which RDF/XML rejects as nodeIDs: rename them
    blanks: dict = {}

    def fresh(term):
        if isinstance(term, BNode):
            if term not in blanks:
                blanks[term] = BNode()
            return blanks[term]
        return term

    for s, p, o in kb.rdflib_graph().triples((None, None, None)):
        out.add((fresh(s), p, fresh(o)))
    rdflib_fmt = FORMATS[fmt]
    if rdflib_fmt == "pretty-xml":
        rdflib_fmt = "xml"  # pretty-xml drops list-valued blank nodes' extra triples
    return out.serialize(format=rdflib_fmt, encoding="utf-8")


def import_plan(graph: Graph, defined: Callable[[list[str]], set[str]]
                ) -> tuple[set[URIRef], list[tuple]]:
    """What importing ``graph`` does, decided apart from any store: the structure roots it
    replaces, and the triples it adds (module docstring: the merge rules).

    ``defined(iris)`` answers which of the given non-KB IRIs the KB already has triples for.
    """
    kind_classes = {URIRef(c) for c in CLASS_KIND}
    roots = {s for s, o in graph.subject_objects(RDF.type)
             if o in kind_classes and isinstance(s, URIRef) and str(s).startswith(KB_NAMESPACE)}
    subjects = [s for s in set(graph.subjects()) if isinstance(s, URIRef)]
    known = defined([str(s) for s in subjects if not str(s).startswith(KB_NAMESPACE)])
    keep_subject = {s: str(s).startswith(KB_NAMESPACE) or str(s) not in known for s in subjects}
    # blank nodes follow the node that holds them; a free-standing one (and what hangs from it)
    # is kept when it mentions a term that this import adds
    parent: dict = {}
    for s, _p, o in graph:
        if isinstance(o, BNode) and o != s:
            if o not in parent or not isinstance(parent[o], BNode):
                parent.setdefault(o, s)

    def top(b: BNode):
        seen = set()
        while isinstance(b, BNode) and b in parent and b not in seen:
            seen.add(b)
            b = parent[b]
        return b

    def mentions_new(b: BNode, seen: set) -> bool:
        seen.add(b)
        for _p, o in graph.predicate_objects(b):
            if isinstance(o, URIRef) and keep_subject.get(o, False):
                return True
            if isinstance(o, BNode) and o not in seen and mentions_new(o, seen):
                return True
        return False

    keep_blank: dict = {}
    decided: dict = {}
    for b in {t for t in graph.all_nodes() if isinstance(t, BNode)}:
        root = top(b)
        if root not in decided:
            decided[root] = (mentions_new(root, set()) if isinstance(root, BNode)
                             else keep_subject.get(root, False))
        keep_blank[b] = decided[root]
    kept = [(s, p, o) for s, p, o in graph
            if (keep_blank.get(s, False) if isinstance(s, BNode) else keep_subject.get(s, False))]
    return roots, kept


def import_graph(kb: KnowledgeBase, graph: Graph,
                 progress: Callable[[int, int], None] | None = None) -> int:
    world = kb.world
    abox = kb._subgraph()
    ab = world._abbreviate

    def defined(iris: list[str]) -> set[str]:
        out = set()
        for iri in iris:
            sid = ab(iri, False)
            if sid is not None and (next(iter(world._get_obj_triples_s_po(sid)), None)
                                    or next(iter(world._get_data_triples_s_pod(sid)), None)):
                out.add(iri)
        return out

    roots, kept = import_plan(graph, defined)
    for root in roots:  # structures in the file replace stored ones
        kb._delete_subjects(kb._structure_subjects(str(root)))
    blank_ids: dict = {}

    def node_id(term) -> int:
        if isinstance(term, BNode):
            if term not in blank_ids:
                blank_ids[term] = world.graph.new_blank_node()
            return blank_ids[term]
        return ab(str(term))

    total = len(kept)
    for n, (s, p, o) in enumerate(kept):
        sid, pid = node_id(s), ab(str(p))
        if isinstance(o, Literal):
            value, datatype = _literal(world, o)
            abox._add_data_triple_raw_spod(sid, pid, value, datatype)
        else:
            abox._add_obj_triple_raw_spo(sid, pid, node_id(o))
        if progress is not None and (n % 2000 == 0 or n == total - 1):
            progress(n + 1, total)
    return total


def _literal(world: owlready2.World, lit: Literal):
    if lit.language:
        return world._to_rdf(owlready2.locstr(str(lit), lit.language))
    py = lit.toPython()
    if not isinstance(py, Literal) and lit.datatype is not None:
        try:
            return world._to_rdf(py)
        except ValueError:  # a Python type owlready2 does not store (e.g. Decimal)
            pass
    datatype = world._abbreviate(str(lit.datatype)) if lit.datatype else 0
    return str(lit), datatype
