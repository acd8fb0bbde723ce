"""Sibling and backtracking analysis (seed 003, sections III-A and IV-C).

When the class a user asks for is not in a learned structure, look for the closest one that is:

1. **exact** -- the class itself is present;
2. **sibling** -- classes sharing a parent with it, ranked by Wu-Palmer similarity;
3. **backtrack** -- climb the hierarchy one level at a time (Wipe -> Clean -> RemoveSomething)
   and search the whole subtree below each ancestor; the first ancestor whose subtree holds a
   present class wins, and its best class by similarity is proposed.

The climb stops below the taxonomy's root: everything shares the root, and a match found there
has similarity 0, which says nothing. The answer carries the path climbed, so a user sees why a
structure was proposed: in the cleaning scenario of seed 003 the sandwich-making graph holds no
cleaning activity, and Wipe climbs to RemoveSomething, whose subtree holds Unwrap (0.4).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from reasoning.similarity import similarity_in
from reasoning.taxonomy import Taxonomy


@dataclass(frozen=True)
class Analogue:
    """A present class proposed for ``query``, how it was found and the path climbed."""

    query: str
    match: str
    similarity: float
    method: str  # "exact" | "sibling" | "backtrack"
    path: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict:
        return {"query": self.query, "activity": self.match, "similarity": self.similarity,
                "method": self.method, "path": list(self.path)}


def _best(tax: Taxonomy, query: str, candidates: Iterable[str]) -> tuple[str, float] | None:
    scored = [(similarity_in(tax, query, c).value, c) for c in candidates]
    if not scored:
        return None
    value, name = max(scored, key=lambda vc: (vc[0], [-ord(ch) for ch in vc[1]]))
    return name, value


def find_analogue(tax: Taxonomy, query: str, present: Iterable[str]) -> Analogue | None:
    """The closest class to ``query`` among ``present``, or None when only the root is shared."""
    query = tax.require(query)
    present = {p for p in present if p in tax}
    if query in present:
        return Analogue(query, query, 1.0, "exact", (query,))
    siblings = [s for s in tax.siblings(query) if s in present]
    if siblings:
        name, value = _best(tax, query, siblings)
        parent = max((p for p in tax.parents[query] if name in tax.children.get(p, ())),
                     key=lambda p: tax.depth[p])
        return Analogue(query, name, value, "sibling", (query, parent))
    # climb level by level (shortest distance first), never into the root's subtree
    levels = sorted(((d, a) for a, d in tax.ancestors[query].items() if d > 0),
                    key=lambda da: (da[0], -tax.depth[da[1]], da[1]))
    for _d, ancestor in levels:
        if not tax.parents[ancestor]:
            continue  # a root: every class is below it
        found = tax.descendants(ancestor) & present
        if found:
            name, value = _best(tax, query, found)
            return Analogue(query, name, value, "backtrack", _climb(tax, query, ancestor))
    return None


def _climb(tax: Taxonomy, start: str, ancestor: str) -> tuple[str, ...]:
    """A shortest upward path from ``start`` to ``ancestor``."""
    path = [start]
    node = start
    while node != ancestor:
        node = min((p for p in tax.parents[node] if ancestor in tax.ancestors[p]),
                   key=lambda p: (tax.ancestors[p][ancestor], p))
        path.append(node)
    return tuple(path)
