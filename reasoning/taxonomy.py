"""The class tree of the KB as precomputed tables: parents, children, depths, ancestor distances.

Built once from ``kb.classes()`` and cached per KB until its TBox changes (``kb.tbox_version``),
so similarity and sibling queries are dictionary lookups. Any tree in the KB is covered --
activities, properties, objects, places, and classes added by an extension ontology.

Depth follows seed 003 eq. 1: counted in edges from the taxonomy's root, the topmost class below
``owl:Thing`` (``tk:Activity``, ``tk:Property``, ``tk:PhysicalObject``, ...), which has depth 0.
With multiple inheritance a class's depth is its shortest distance to a root and its distance to
an ancestor is the shortest path; the similarity then takes the common class that maximises it
(``reasoning/similarity.py``).
"""

from __future__ import annotations

import weakref
from collections import deque
from dataclasses import dataclass, field

from ontology.errors import UnknownTermError


@dataclass
class Taxonomy:
    """Parents, children, depth and ancestor distances of every named class."""

    parents: dict[str, tuple[str, ...]]
    children: dict[str, tuple[str, ...]]
    depth: dict[str, int]
    #: class -> {ancestor (itself included): shortest distance in edges}
    ancestors: dict[str, dict[str, int]]
    roots: tuple[str, ...] = field(default=())
    #: constant-time lowest common ancestors for the classes whose every ancestor has one
    #: parent (:class:`TreeLCA`); None for a taxonomy built by hand
    lca: "TreeLCA | None" = field(default=None, repr=False, compare=False)

    def __contains__(self, name: object) -> bool:
        return name in self.parents

    def require(self, name: str) -> str:
        """``name`` if the taxonomy has it, else UnknownTermError with near matches."""
        if name in self.parents:
            return name
        if name.startswith("tk:") and name[3:] in self.parents:
            return name[3:]
        import difflib
        near = difflib.get_close_matches(name, list(self.parents), n=3)
        hint = f"; did you mean {', '.join(near)}?" if near else ""
        raise UnknownTermError(f"unknown class {name!r}{hint}")

    def siblings(self, name: str) -> tuple[str, ...]:
        """Classes that share a parent with ``name`` (not ``name`` itself), sorted."""
        name = self.require(name)
        out = {c for p in self.parents[name] for c in self.children.get(p, ())}
        out.discard(name)
        return tuple(sorted(out))

    def descendants(self, name: str) -> set[str]:
        """``name`` and every class below it."""
        name = self.require(name)
        out, todo = {name}, [name]
        while todo:
            for c in self.children.get(todo.pop(), ()):
                if c not in out:
                    out.add(c)
                    todo.append(c)
        return out

    def root_of(self, name: str) -> str:
        """The (nearest) root above ``name``."""
        name = self.require(name)
        anc = self.ancestors[name]
        return min((r for r in anc if not self.parents[r]), key=lambda r: (anc[r], r))

    def is_a(self, name: str, ancestor: str) -> bool:
        """Whether ``name`` is ``ancestor`` or below it."""
        return self.require(ancestor) in self.ancestors[self.require(name)]


def build_taxonomy(parents: dict[str, tuple[str, ...]]) -> Taxonomy:
    """Precompute the tables from a ``class -> direct parents`` map.

    Parents the map does not define (a class of another vocabulary the KB does not describe)
    are dropped, so every class reaches a root. Cycles (equivalent classes written as mutual
    subclasses) are tolerated: distances are shortest paths.
    """
    parents = {c: tuple(p for p in ps if p in parents and p != c) for c, ps in parents.items()}
    children: dict[str, list[str]] = {c: [] for c in parents}
    for c, ps in parents.items():
        for p in ps:
            children[p].append(c)
    ancestors: dict[str, dict[str, int]] = {}
    for c in parents:
        dist = {c: 0}
        queue = deque([c])
        while queue:
            x = queue.popleft()
            for p in parents[x]:
                if p not in dist:
                    dist[p] = dist[x] + 1
                    queue.append(p)
        ancestors[c] = dist
    roots = tuple(sorted(c for c, ps in parents.items() if not ps))
    depth = {}
    for c, dist in ancestors.items():
        tops = [d for a, d in dist.items() if not parents[a]]
        depth[c] = min(tops) if tops else 0
    sorted_children = {c: tuple(sorted(v)) for c, v in children.items()}
    return Taxonomy(parents, sorted_children, depth, ancestors, roots,
                    TreeLCA(parents, sorted_children, depth, roots))


_SHIFT = 32  # an Euler-tour entry is ((depth + 1) << _SHIFT) | class id; 0 joins two trees


class TreeLCA:
    """The lowest common ancestor of two tree classes in a few integer operations: an Euler
    tour of the single-parent part of the taxonomy and a sparse table of range minima over
    it (Bender and Farach-Colton's reduction of LCA to RMQ, 2000).

    A class is a *tree class* when it and every ancestor have at most one parent; its ancestors
    are then one chain, and its distance to an ancestor is the difference of their depths. The
    trees hang off a virtual node between them, so two classes of different trees meet nowhere.
    """

    def __init__(self, parents, children, depth, roots) -> None:
        self.names: list[str] = []
        self.first: dict[str, int] = {}
        tour: list[int] = []
        for root in roots:
            tour.append(0)  # the virtual node above every root
            self.first[root] = len(tour)
            self.names.append(root)
            tour.append(((depth[root] + 1) << _SHIFT) | (len(self.names) - 1))
            # iterative (WordNet's hierarchy is deeper than is kind to recursion): each entry
            # is a node's tour key and the iterator over its single-parent children
            stack = [(tour[-1], iter([c for c in children.get(root, ())
                                      if len(parents[c]) == 1]))]
            while stack:
                key, kids = stack[-1]
                child = next(kids, None)
                if child is None:
                    stack.pop()
                    if stack:
                        tour.append(stack[-1][0])  # back up at the parent
                    continue
                self.first[child] = len(tour)
                self.names.append(child)
                tour.append(((depth[child] + 1) << _SHIFT) | (len(self.names) - 1))
                stack.append((tour[-1], iter([c for c in children.get(child, ())
                                              if len(parents[c]) == 1])))
        tour.append(0)
        self.table = [tour]
        span = 1
        while 2 * span <= len(tour):
            prev = self.table[-1]
            self.table.append(list(map(min, prev, prev[span:])))
            span *= 2

    def meet(self, a: str, b: str) -> int | None:
        """The Euler-tour key of the lowest common ancestor of tree classes ``a`` and ``b``
        (0: they share none), or None when either is not a tree class."""
        first = self.first
        i, j = first.get(a), first.get(b)
        if i is None or j is None:
            return None
        if i > j:
            i, j = j, i
        k = (j - i + 1).bit_length() - 1
        row = self.table[k]
        x, y = row[i], row[j - (1 << k) + 1]
        return x if x < y else y


_CACHE: "weakref.WeakKeyDictionary[object, tuple[int, Taxonomy]]" = weakref.WeakKeyDictionary()


def cached_taxonomy(kb) -> Taxonomy | None:
    """The taxonomy of ``kb`` if it is built and current, else None (never builds it): what a
    caller that must not wait (the service's event loop) can use at once."""
    if not kb.fresh:  # reading the version would be a round trip to the server
        return None
    cached = _CACHE.get(kb)
    return cached[1] if cached is not None and cached[0] == kb.tbox_version else None


def taxonomy(kb) -> Taxonomy:
    """The taxonomy of ``kb``'s TBox, rebuilt only when ``kb.tbox_version`` moves."""
    version = kb.tbox_version
    cached = _CACHE.get(kb)
    if cached is not None and cached[0] == version:
        return cached[1]
    classes = kb.classes()
    tax = build_taxonomy({name: info.parents for name, info in classes.items()})
    _CACHE[kb] = (version, tax)
    return tax
