"""Wu-Palmer similarity over the KB's class tree (seed 003, section III-D, eq. 1).

    Sim(a_i, a_j) = 2 D_ij(a_ij) / (D_i(a_i) + D_j(a_j) + 2 D_ij(a_ij))

where a_ij is a class common to both, D_i and D_j are the distances (in edges) from a_i and a_j
up to it, and D_ij(a_ij) is its depth below the taxonomy's root (the root has depth 0). With the
TBox of ``ontology/taskkb.owl`` this gives the paper's Sim(Sweep, Wipe) = 4/6 = 0.67 (common class
Clean at depth 2) and Sim(Unwrap, Wipe) = 2/5 = 0.4 (RemoveSomething at depth 1).

Readings chosen where the paper is silent (docs/reasoning.md):

* distances are counted in edges; the paper says "number of nodes on the path", but only edges
  reproduce its own 0.67 and 0.4;
* with multiple inheritance every common ancestor is tried and the one that maximises the
  similarity is the least common class (ties: the deeper class, then the name);
* two classes that share only the root, or nothing, have similarity 0; a class compared with
  itself has similarity 1 (the formula is 0/0 for the root itself).

The fast path reads the ancestor-distance tables of :mod:`reasoning.taxonomy`; the tests hold it
against a literal evaluation of eq. 1 over explicit paths.

References
----------
Z. Wu and M. Palmer, "Verbs semantics and lexical selection", ACL 1994. Seed 003, eq. 1.
"""

from __future__ import annotations

from typing import Iterable, NamedTuple

from reasoning.taxonomy import _SHIFT, Taxonomy, taxonomy

_MASK = (1 << _SHIFT) - 1


class Similarity(NamedTuple):
    """The similarity of two classes and the least common class it was computed at.

    A named tuple rather than a frozen dataclass: building one is a C-level tuple, where a
    frozen dataclass's ``__init__`` cost more than eq. 1 itself (docs/performance.md)."""

    a: str
    b: str
    value: float
    common: str | None

    def to_dict(self) -> dict:
        return {"a": self.a, "b": self.b, "similarity": self.value, "common": self.common}


def similarity_in(tax: Taxonomy, a: str, b: str) -> Similarity:
    """Eq. 1 on a prebuilt taxonomy (names must exist: ``tax.require``).

    Reads precomputed tables only. Two tree classes (every ancestor single-parent, most of
    any taxonomy) meet at their lowest common ancestor, found in constant time
    (:class:`reasoning.taxonomy.TreeLCA`), which is the best common class there: eq. 1 grows
    with its depth along one chain. Otherwise every common ancestor is tried, a pass over the
    smaller ancestor-distance dict with a probe per class."""
    lca = tax.lca
    if lca is not None and a != b:
        meet = lca.meet(a, b)
        if meet is not None:  # two tree classes: one chain each, the LCA read off the tour
            if not meet:
                return Similarity(a, b, 0.0, None)
            dc = (meet >> _SHIFT) - 1
            depth = tax.depth
            # on one chain D_i = depth(a) - dc and D_j = depth(b) - dc
            return Similarity(a, b, 2 * dc / (depth[a] + depth[b]) if dc else 0.0,
                              lca.names[meet & _MASK])
    ancestors = tax.ancestors
    anc_a, anc_b = ancestors.get(a), ancestors.get(b)
    if anc_a is None or anc_b is None:  # ``tk:`` prefixes and unknown names: the slow path
        a, b = tax.require(a), tax.require(b)
        anc_a, anc_b = ancestors[a], ancestors[b]
    if a == b:
        return Similarity(a, b, 1.0, a)
    if len(anc_b) < len(anc_a):
        anc_a, anc_b = anc_b, anc_a
    depth = tax.depth
    best, best_value, best_depth = None, -1.0, -1
    for c, da in anc_a.items():
        db = anc_b.get(c)
        if db is None:
            continue
        dc = depth[c]
        value = 2 * dc / (da + db + 2 * dc) if dc else 0.0
        if value > best_value or (value == best_value and (
                dc > best_depth or (dc == best_depth and c < best))):
            best, best_value, best_depth = c, value, dc
    if best is None:
        return Similarity(a, b, 0.0, None)
    return Similarity(a, b, best_value, best)


def similarity_values(tax: Taxonomy, a: str, candidates: list[str]) -> list[float]:
    """Sim(a, c) for every candidate, without building result objects: the batch path used to
    match one class against all vertices of a graph."""
    a = tax.require(a)
    anc_a = tax.ancestors[a]
    depth = tax.depth
    ancestors = tax.ancestors
    out = []
    for cand in candidates:
        if cand == a:
            out.append(1.0)
            continue
        best = 0.0
        for c, db in ancestors[cand].items():
            da = anc_a.get(c)
            if da is not None:
                dc = depth[c]
                if dc:
                    v = 2 * dc / (da + db + 2 * dc)
                    if v > best:
                        best = v
        out.append(best)
    return out


def wu_palmer(kb, a: str, b: str) -> float:
    """The Wu-Palmer similarity of classes ``a`` and ``b`` (by name) in ``kb``'s TBox.

    >>> round(wu_palmer(kb, "Sweep", "Wipe"), 2)   # doctest: +SKIP
    0.67
    """
    return similarity_in(taxonomy(kb), a, b).value


def similarity(kb, a: str, b: str) -> Similarity:
    """Like :func:`wu_palmer`, with the least common class (what ``GET /similarity`` answers)."""
    return similarity_in(taxonomy(kb), a, b)


def most_similar(kb, a: str, candidates: Iterable[str]) -> list[Similarity]:
    """Every candidate's similarity to ``a``, best first (ties by name)."""
    tax = taxonomy(kb)
    candidates = [tax.require(c) for c in candidates]
    values = similarity_values(tax, a, candidates)
    ranked = sorted(zip(values, candidates), key=lambda vc: (-vc[0], vc[1]))
    return [similarity_in(tax, c, a) for _v, c in ranked]
