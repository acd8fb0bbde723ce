"""What a SPARQL update would change, worked out without changing anything.

:func:`update_delta` runs the update with rdflib's SPARQL 1.1 Update engine over a
copy-on-write view of the KB (:class:`Overlay`): reads go to the KB through the public
``kb.sparql`` (one ``CONSTRUCT`` per triple pattern rdflib asks for), writes land in the view's
own added and removed sets. Operations of a multi-operation update see the effect of the ones
before them, as they would in the store. The result is the exact triple-level delta, which
:func:`kb.validation.check_update` applies to copies of the affected structures to see whether
the update would break one.

Readings chosen (``docs/shapes.md``):

* the view is one graph: the union of what the KB holds, as a query without a dataset sees it;
  an update that names graphs (``GRAPH``, ``WITH``, ``USING``) is not modelled, and
  :func:`update_delta` answers None for it (the caller lets the real update decide);
* ``xsd:string`` literals are compared as plain strings (:func:`plain`), as the store does;
* blank nodes read from the KB get fresh labels on every read, so deleting a triple with a
  blank node is not seen exactly; stored structures hold none.
"""

from __future__ import annotations

import re
import time
from typing import Iterator

from rdflib import Graph, Literal, URIRef
from rdflib.namespace import XSD
from rdflib.store import Store
from rdflib.term import Node

from ontology.vocab import PREFIXES

#: graph-naming update keywords the single-graph view cannot model (outside strings and IRIs)
_NAMED = re.compile(r"\b(GRAPH|WITH|USING|ADD|COPY|MOVE|DROP|CLEAR|CREATE|LOAD)\b", re.I)
_STRINGS_AND_IRIS = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:[^"\\\n]|\\.)*"'
                               r"|'(?:[^'\\\n]|\\.)*'|<[^<>\"{}|^`\\\s]*>|#[^\n]*")


def plain(term: Node) -> Node:
    """An ``xsd:string`` literal written plain: RDF 1.1 holds the two equal, rdflib's terms do
    not, and a backend may return either."""
    if isinstance(term, Literal) and term.datatype == XSD.string:
        return Literal(str(term))
    return term


class Overlay(Store):
    """A copy-on-write rdflib store over a KB: reads through ``kb.sparql``, writes kept here."""

    context_aware = False
    formula_aware = False
    transaction_aware = False
    graph_aware = False

    def __init__(self, kb, deadline: float | None = None) -> None:
        super().__init__()
        self.kb = kb
        self.deadline = deadline
        self._ticks = 0
        self.added: set[tuple[Node, Node, Node]] = set()
        self.removed: set[tuple[Node, Node, Node]] = set()
        self._read: dict[tuple, frozenset] = {}

    def _tick(self) -> None:
        self._ticks += 1
        if self.deadline is not None and self._ticks % 256 == 0 and \
                time.monotonic() > self.deadline:
            raise DryRunTooLong("the update's dry run ran past its time limit")

    def _base(self, pattern: tuple) -> frozenset:
        self._tick()
        if pattern not in self._read:
            terms = [t.n3() if isinstance(t, (URIRef, Literal)) else f"?v{n}"
                     for n, t in enumerate(pattern)]
            triple = " ".join(terms)
            found = self.kb.sparql(f"CONSTRUCT {{ {triple} }} WHERE {{ {triple} }}")
            self._read[pattern] = frozenset((s, p, plain(o)) for s, p, o in found)
        return self._read[pattern]

    def triples(self, pattern, context=None) -> Iterator:
        s, p, o = pattern
        seen = set()
        for t in self._base((s, p, o)):
            if t not in self.removed:
                seen.add(t)
                self._tick()
                yield t, iter(())
        for t in list(self.added):
            if t not in seen and (s is None or t[0] == s) and (p is None or t[1] == p) and \
                    (o is None or t[2] == o):
                yield t, iter(())

    def add(self, triple, context=None, quoted=False) -> None:
        if triple in self.removed:  # removed earlier in this update: it is back
            self.removed.discard(triple)
        else:  # may already be in the KB: harmless, the delta is applied as a set union
            self.added.add(triple)

    def remove(self, pattern, context=None) -> None:
        base = self._base(tuple(pattern))
        for t, _ in list(self.triples(pattern)):
            self.added.discard(t)
            if t in base:
                self.removed.add(t)

    def __len__(self, context=None) -> int:  # only rdflib's bookkeeping asks
        return len(self.added)

    def contexts(self, triple=None):
        return iter(())

    def bind(self, prefix, namespace, override=True) -> None:
        pass

    def namespace(self, prefix):
        return None

    def prefix(self, namespace):
        return None

    def namespaces(self):
        return iter(())


class DryRunTooLong(Exception):
    """The dry run of an update took longer than it was given (the caller decides what then)."""


def names_graphs(update: str) -> bool:
    """Whether the update names graphs (outside strings and IRIs)."""
    return bool(_NAMED.search(_STRINGS_AND_IRIS.sub(" ", update)))


def update_delta(kb, update: str, timeout: float | None = None) -> tuple[set, set] | None:
    """``(added, removed)``: the triples ``update`` would add to and remove from the KB, as
    rdflib terms; None when it names graphs (not modelled). Raises :class:`DryRunTooLong` past
    ``timeout`` seconds, and what rdflib raises for an update it cannot parse or run."""
    if names_graphs(update):
        return None
    overlay = Overlay(kb, None if timeout is None else time.monotonic() + timeout)
    Graph(store=overlay).update(update, initNs=PREFIXES)
    return set(overlay.added), set(overlay.removed)
