"""The Activity Repertoire: natural-language label -> activity, across every kind in the KB.

Seed 000 section III: "the collective map that associates natural language symbolic labels to
known activities". Here it spans the primitive behaviors of the TBox (the ``rdfs:label`` of each
leaf below ``tk:Behavior``: "go to", "say", "pick up", ...) and every stored activity (tasks,
todolists, task maps, behavior networks, inferred tasks), so any kind can call any other by label.

Matching is tolerant of case, articles and small wording differences:

* labels and queries are normalised (case-folded, punctuation and the articles a/an/the dropped,
  whitespace collapsed); equal normal forms score 1.0;
* otherwise candidates that share the query's rarest words and character trigrams are scored
  by ``difflib.SequenceMatcher`` on the normal forms, and those scoring at least ``min_score``
  (0.6) come back best first -- the "did you mean" list.

An inverted index over words and trigrams keeps a lookup sub-millisecond with 100,000 stored
activities; it is built once and then follows the KB's label changes entry by entry (a stored
or deleted activity costs one index update, not a rebuild).
"""

from __future__ import annotations

import difflib
import re
import threading
import weakref
from collections import Counter, defaultdict
from dataclasses import dataclass

from ontology.errors import ValidationError

_ARTICLES = {"a", "an", "the"}
_WORD = re.compile(r"[a-z0-9]+")
#: primitive behaviors' kind name
BEHAVIOR = "behavior"


def normalize(text: str) -> str:
    """Case-folded words without punctuation or articles: "Go to the Door!" -> "go to door"."""
    return " ".join(w for w in _WORD.findall(text.casefold()) if w not in _ARTICLES)


def _trigrams(key: str) -> set[str]:
    padded = f"  {key} "
    return {padded[i:i + 3] for i in range(len(padded) - 2)}


@dataclass(frozen=True)
class Match:
    """One repertoire entry matched to a query, with how well (1.0: same label)."""

    label: str
    kind: str
    score: float

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "score": round(self.score, 4)}


class Repertoire:
    """An index over (label, kind) entries; build with :func:`repertoire`."""

    def __init__(self, entries: list[tuple[str, str]]) -> None:
        self.entries: dict[str, tuple[str, str]] = {}
        #: every (label, kind) that has a key, so removing one can bring back another
        self._all: dict[str, list[tuple[str, str]]] = defaultdict(list)
        self._by_word: dict[str, set[str]] = defaultdict(set)
        self._by_gram: dict[str, set[str]] = defaultdict(set)
        for label, kind in entries:
            self.add(label, kind)

    def _winner(self, key: str) -> tuple[str, str] | None:
        # stored activities win over behaviors of the same name (they were taught)
        cands = self._all.get(key) or []
        taught = [c for c in cands if c[1] != BEHAVIOR]
        return (taught or cands or [None])[-1]

    def add(self, label: str, kind: str) -> None:
        """Index one more entry (what a newly stored activity needs)."""
        key = normalize(label)
        if not key:
            return
        self._all[key].append((label, kind))
        if key not in self.entries:
            for w in key.split():
                self._by_word[w].add(key)
            for g in _trigrams(key):
                self._by_gram[g].add(key)
        self.entries[key] = self._winner(key)

    def remove(self, label: str, kind: str) -> None:
        """Forget one entry (a deleted activity)."""
        key = normalize(label)
        cands = self._all.get(key)
        if not cands:
            return
        for i in range(len(cands) - 1, -1, -1):
            if cands[i][1] == kind and normalize(cands[i][0]) == key:
                del cands[i]
                break
        winner = self._winner(key)
        if winner is not None:
            self.entries[key] = winner
            return
        self.entries.pop(key, None)
        self._all.pop(key, None)
        for w in key.split():
            self._by_word[w].discard(key)
        for g in _trigrams(key):
            self._by_gram[g].discard(key)

    def __len__(self) -> int:
        return len(self.entries)

    def exact(self, text: str) -> Match | None:
        hit = self.entries.get(normalize(text))
        return Match(hit[0], hit[1], 1.0) if hit else None

    def lookup(self, text: str, limit: int = 5, min_score: float = 0.6) -> list[Match]:
        """The best matches for ``text``, best first.

        An exact (normalised) match is the whole answer; otherwise the near misses scoring at
        least ``min_score`` -- the "did you mean" list.
        """
        key = normalize(text)
        if not key:
            return []
        if key in self.entries:
            label, kind = self.entries[key]
            return [Match(label, kind, 1.0)]
        out: list[Match] = []
        for cand in self._candidates(key):
            sm = difflib.SequenceMatcher(None, key, cand)
            if sm.real_quick_ratio() < min_score or sm.quick_ratio() < min_score:
                continue
            score = sm.ratio()
            if score >= min_score:
                label, kind = self.entries[cand]
                out.append(Match(label, kind, score))
        out.sort(key=lambda m: (-m.score, normalize(m.label)))
        return out[:limit]

    def _candidates(self, key: str, cap: int = 25, budget: int = 4000) -> list[str]:
        """Entries sharing the query's rarest words and trigrams, most shared first.

        Postings are visited rarest first until ``budget`` entries have been counted, so a
        lookup costs the same however many activities share a common word.
        """
        postings = [self._by_word.get(w, ()) for w in set(key.split())]
        postings += [self._by_gram.get(g, ()) for g in _trigrams(key)]
        postings = sorted((p for p in postings if p), key=len)
        votes: Counter = Counter()
        seen = 0
        for posting in postings:
            if seen and seen + len(posting) > budget:
                break
            votes.update(posting)
            seen += len(posting)
        return [k for k, _ in votes.most_common(cap)]

    def prefix(self, text: str) -> tuple[Match, str] | None:
        """The longest entry whose words start ``text``, and the rest of ``text`` as written.

        ``prefix("Go to the door")`` -> (Match("go to", "behavior", 1.0), "the door"): how an
        utterance names an activity and its parameters (seed 000, "Go to the door"). Articles
        inside the label are optional, as everywhere in the repertoire.
        """
        spans = []  # (normalised word, end offset in text) for each non-article word
        for m in _WORD.finditer(text.casefold()):
            if m.group(0) not in _ARTICLES:
                spans.append((m.group(0), m.end()))
        for n in range(len(spans), 0, -1):
            key = " ".join(w for w, _ in spans[:n])
            if key in self.entries:
                label, kind = self.entries[key]
                rest = text[spans[n - 1][1]:].strip(" ,.;:!?")
                return Match(label, kind, 1.0), rest
        return None


_CACHE: "weakref.WeakKeyDictionary[object, tuple[tuple[int, int], Repertoire]]" = \
    weakref.WeakKeyDictionary()


def behavior_entries(kb) -> list[tuple[str, str]]:
    """The primitive behaviors: labelled leaves below tk:Behavior."""
    from reasoning.taxonomy import taxonomy
    tax = taxonomy(kb)
    classes = kb.classes()
    if "Behavior" not in tax:
        return []
    out = []
    for name in tax.descendants("Behavior"):
        if name != "Behavior" and not tax.children.get(name) and classes[name].label:
            out.append((classes[name].label, BEHAVIOR))
    return out


_LOCK = threading.Lock()


def cached_repertoire(kb) -> Repertoire | None:
    """The repertoire of ``kb`` if it is built and current, else None; it never builds or
    waits (another thread updating it, or versions that need a round trip to the server,
    mean None), so the service's event loop can call it."""
    if not kb.fresh or not _LOCK.acquire(blocking=False):
        return None
    try:
        cached = _CACHE.get(kb)
        if cached is not None and cached[0] == (kb.label_version, kb.tbox_version):
            return cached[1]
        return None
    finally:
        _LOCK.release()


def repertoire(kb) -> Repertoire:
    """The repertoire of ``kb``: built once, then kept up to date from the KB's label changes
    (``kb.label_changes``); rebuilt when the TBox changed or the changes are not all known."""
    from kb.structures import PUBLIC_KIND
    with _LOCK:
        version = (kb.label_version, kb.tbox_version)
        cached = _CACHE.get(kb)
        if cached is not None and cached[0] == version:
            return cached[1]
        if cached is not None and cached[0][1] == kb.tbox_version:
            changes = kb.label_changes(cached[0][0])
            if changes is not None:
                rep = cached[1]
                for op, label, kind in changes:
                    if kind == "graph":
                        continue  # task graphs are not activities
                    kind = PUBLIC_KIND.get(kind, kind)
                    (rep.add if op == "add" else rep.remove)(label, kind)
                _CACHE[kb] = (version, rep)
                return rep
        entries = behavior_entries(kb)
        entries += [(a.label, PUBLIC_KIND.get(a.kind, a.kind)) for a in kb.structures()
                    if a.kind != "graph"]
        rep = Repertoire(entries)
        _CACHE[kb] = (version, rep)
        return rep


def lookup(kb, text: str, limit: int = 5) -> list[Match]:
    """Best matches for ``text`` in ``kb``'s repertoire (what ``GET /repertoire?q=`` answers)."""
    _check_query(text)
    return repertoire(kb).lookup(text, limit=limit)


def lookup_in(rep: Repertoire, text: str, limit: int = 5) -> list[Match]:
    """:func:`lookup` on a repertoire at hand (:func:`cached_repertoire`)."""
    _check_query(text)
    return rep.lookup(text, limit=limit)


def _check_query(text) -> None:
    if not isinstance(text, str) or not normalize(text):
        raise ValidationError("q: give some words to look up, e.g. 'patrol the lab'")
