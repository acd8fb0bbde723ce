"""HermiT's verdict on an extension ontology, before the KB accepts it (owlready2 runs HermiT).

The TBox and the extension are loaded into a scratch owlready2 World, never the KB's store,
and classified; an inconsistent ABox or a class made unsatisfiable is an :class:`OntologyError`
naming the file. A Java reasoner failure becomes a named error at this boundary too. Without
Java (HermiT is a Java program) the check is skipped.

HermiT is run only when the extension could contradict anything (:func:`reasoner_needed`). An
extension that is a *taxonomy* -- new named classes, each ``rdfs:subClassOf`` named classes,
plus annotations (labels, comments) and declarations -- over the shipped TBox (consistent with
every class satisfiable: ``tests/ontology/test_hermit.py``) is consistent, and each new class
satisfiable as long as the TBox classes it reaches lie on one told chain (all are superclasses
of one of them), by this model: take a model of the TBox in which that most specific class t
is non-empty, give the new class and every new class above it t's extension, and every other
new class the empty set; each subclass axiom then holds (a new class's TBox superclasses
contain t by the told hierarchy, which the TBox entails), and annotations have no meaning in
OWL 2's direct semantics. Anything else -- a blank node (restrictions, lists), disjointness,
complements, property axioms, an individual, an import, a TBox class given a new superclass,
or a new class below two TBox classes off one chain (the inconsistent fixture's case) -- goes
to HermiT as before. WordNet's 82k-class noun hierarchy is such a taxonomy: screened in well
under a second, where HermiT takes much longer (docs/performance.md, "The store").
"""

from __future__ import annotations

import io
import shutil
from pathlib import Path

from ontology.errors import OntologyError
from ontology.vocab import ONTOLOGY_IRI


_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
_RDFS = "http://www.w3.org/2000/01/rdf-schema#"
_OWL = "http://www.w3.org/2002/07/owl#"
_TYPE, _SUB = _RDF + "type", _RDFS + "subClassOf"
#: the annotation properties OWL 2 and common vocabularies define
_ANNOTATIONS = {_RDFS + "label", _RDFS + "comment", _RDFS + "seeAlso", _RDFS + "isDefinedBy",
                _OWL + "versionInfo", _OWL + "deprecated", _OWL + "priorVersion",
                _OWL + "backwardCompatibleWith", _OWL + "incompatibleWith"}
_ANNOTATION_NS = ("http://www.w3.org/2004/02/skos/core#", "http://purl.org/dc/elements/1.1/",
                  "http://purl.org/dc/terms/")
#: rdf:type objects that only declare
_DECLARATIONS = {_OWL + "Class", _OWL + "Ontology", _OWL + "AnnotationProperty", _RDFS + "Class"}


def reasoner_needed(tbox_nt: bytes, extra_nt: bytes) -> str | None:
    """Why the extension (N-Triples) needs HermiT, or None when it is a taxonomy that cannot
    contradict the TBox (the argument is in this module's docstring)."""
    import pyoxigraph as ox
    tbox = list(ox.parse(tbox_nt, format=ox.RdfFormat.N_TRIPLES))
    ext = list(ox.parse(extra_nt, format=ox.RdfFormat.N_TRIPLES))
    tbox_classes, told, annotation = set(), {}, set(_ANNOTATIONS)
    for t in tbox:
        s, p, o = t.subject, t.predicate.value, t.object
        if p == _TYPE and isinstance(o, ox.NamedNode):
            if o.value == _OWL + "Class" and isinstance(s, ox.NamedNode):
                tbox_classes.add(s.value)
            elif o.value == _OWL + "AnnotationProperty" and isinstance(s, ox.NamedNode):
                annotation.add(s.value)
        elif p == _SUB and isinstance(s, ox.NamedNode) and isinstance(o, ox.NamedNode):
            told.setdefault(s.value, set()).add(o.value)
    tbox_subjects = {t.subject.value for t in tbox if isinstance(t.subject, ox.NamedNode)}
    annotation_property = ox.NamedNode(_OWL + "AnnotationProperty")
    for t in ext:
        if t.object == annotation_property and t.predicate.value == _TYPE:
            if t.subject.value in tbox_subjects and t.subject.value not in annotation:
                return f"it redeclares <{t.subject.value}> of the TBox as an annotation property"
            annotation.add(t.subject.value)
    new: set[str] = set()
    edges: dict[str, set[str]] = {}
    for t in ext:
        s, p, o = t.subject, t.predicate.value, t.object
        if isinstance(s, ox.BlankNode) or isinstance(o, ox.BlankNode):
            return "it has blank nodes (class expressions or lists)"
        if p == _TYPE:
            if o.value not in _DECLARATIONS:
                return f"it asserts a type <{o.value}> of <{s.value}>"
            if o.value in (_OWL + "Class", _RDFS + "Class") and s.value not in tbox_classes:
                new.add(s.value)
        elif p == _SUB:
            if not isinstance(o, ox.NamedNode) or o.value == _OWL + "Nothing":
                return f"<{s.value}> is declared empty"
            edges.setdefault(s.value, set()).add(o.value)
        elif p in annotation or p.startswith(_ANNOTATION_NS):
            continue
        else:
            return f"it uses <{p}>"
    for sub in edges:
        if sub not in new:
            return f"it gives <{sub}>, not a class of its own, a superclass"
    told_up: dict[str, frozenset] = {}

    def above(c: str) -> frozenset:  # the TBox's told superclasses of c, c included
        got = told_up.get(c)
        if got is None:
            out, todo = {c}, [c]
            while todo:
                for p in told.get(todo.pop(), ()):
                    if p not in out:
                        out.add(p)
                        todo.append(p)
            got = told_up[c] = frozenset(out)
        return got

    reach: dict[str, frozenset] = {}  # new class -> the TBox classes it reaches
    for c in sorted(new):  # a post-order walk up the extension's edges, each class once
        if c in reach:
            continue
        acc: dict[str, set] = {c: set()}
        stack = [(c, iter(sorted(edges.get(c, ()))))]
        while stack:
            node, parents = stack[-1]
            p = next(parents, None)
            if p is None:
                stack.pop()
                hits = frozenset(acc.pop(node))
                lowest = [h for h in hits if all(o in above(h) for o in hits)]
                if hits and not lowest:
                    return (f"<{node}> is below TBox classes that are not on one chain: "
                            + ", ".join(f"<{h}>" for h in sorted(hits)[:3]))
                reach[node] = hits
                if stack:
                    acc[stack[-1][0]] |= hits
            elif p in new:
                if p in reach:
                    acc[node] |= reach[p]
                elif p in acc:  # on the walk's stack: a cycle, beyond this screen
                    return f"its classes <{p}> and <{node}> are each other's subclasses"
                else:
                    acc[p] = set()
                    stack.append((p, iter(sorted(edges.get(p, ())))))
            elif p != _OWL + "Thing":
                if p not in tbox_classes:
                    return f"<{node}> is below <{p}>, a class neither ontology declares"
                acc[node].add(p)
    return None


def check_consistent(tbox_nt: bytes, path: Path, extra_iri: str, extra_nt: bytes, *,
                     force_reasoner: bool = False) -> None:
    """Classify TBox + extension (both as N-Triples) with HermiT; OntologyError if the
    extension contradicts the TBox or makes a class unsatisfiable. A taxonomy extension that
    :func:`reasoner_needed` clears is accepted without HermiT (``force_reasoner`` runs it
    anyway: the benchmark's comparison)."""
    if shutil.which("java") is None:
        return
    if not force_reasoner and reasoner_needed(tbox_nt, extra_nt) is None:
        return
    import owlready2
    scratch = owlready2.World()
    try:
        onto = scratch.get_ontology(ONTOLOGY_IRI + "#")
        onto.load(fileobj=io.BytesIO(tbox_nt), format="ntriples")
        ext = scratch.get_ontology(extra_iri + "#extension")
        ext.load(fileobj=io.BytesIO(extra_nt), format="ntriples")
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
            names = ", ".join(b.rsplit("#", 1)[-1].rsplit("/", 1)[-1] for b in bad[:5])
            raise OntologyError(f"{path}: makes these classes unsatisfiable: {names}")
    finally:
        scratch.close()


def _first(exc: Exception) -> str:
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1][:200] if lines else type(exc).__name__
