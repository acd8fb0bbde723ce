"""Earlier versions of stored structures: what a replaced or deleted structure leaves behind.

When a save replaces a stored structure, or a delete removes one, the backend first turns the
old structure's triples into an *archive record* with :func:`archive_triples` and stores it:

``kb:history/<space>/<slug>/<n>`` (``<space>/<slug>`` is the root IRI below ``kb:``, so
``kb:history/activity/patrol-the-lab/1``), ``rdf:type tk:ArchivedVersion``, with

* ``tk:versionOf`` the root IRI, ``tk:versionNumber`` n (1 for the first version stored
  under that label; the live structure counts as the next number);
* ``tk:archiveReason`` ``"replaced"`` or ``"deleted"``, ``prov:invalidatedAtTime`` when;
* the old root's provenance copied as real triples (``prov:wasAttributedTo``,
  ``prov:generatedAtTime``, ``tk:learnedBy``, ``prov:wasDerivedFrom``), so SPARQL answers
  "who taught version 2";
* ``tk:snapshot``: the old structure itself, every triple, as one N-Triples literal. A
  literal, not triples, so that ``?t a tk:Task`` and the repertoire never meet an old version
  as a live activity, and the record is one subject whatever the structure's size.

:func:`structure_triples` gives the snapshot back as triples for :func:`kb.codec.decode`;
:func:`read_version` gives a record as a :class:`Version`. Pure, triple-level code in the plain
form of :mod:`kb.codec` (no owlready2), for every backend. Incremental task-graph updates
(``update_graph``, one per learning call) are not archived: copying the whole graph on each
demonstration would make learning quadratic; a graph is archived when it is saved whole over
an older one or deleted.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Iterable

from kb.codec import CLASS_KIND, KIND_CLASS, IRI, Triple
from kb.provenance import (GENERATED_AT_TIME, INVALIDATED_AT_TIME, WAS_ATTRIBUTED_TO,
                           WAS_DERIVED_FROM, agent_name, now)
from ontology.errors import KBFileError
from ontology.vocab import KB_NAMESPACE, OWL_NAMED_INDIVIDUAL, RDF_TYPE, TK

HISTORY_SPACE = KB_NAMESPACE + "history/"
REASONS = ("replaced", "deleted")
#: root predicates copied onto the record as triples (the old version's provenance)
_COPIED = (WAS_ATTRIBUTED_TO, GENERATED_AT_TIME, TK.learnedBy, WAS_DERIVED_FROM)

XSD = "http://www.w3.org/2001/XMLSchema#"


def record_iri(root: str, number: int) -> str:
    """Where version ``number`` of the structure rooted at ``root`` is archived."""
    if not root.startswith(KB_NAMESPACE):
        raise ValueError(f"{root} is not a root IRI of the KB")
    return f"{HISTORY_SPACE}{root[len(KB_NAMESPACE):]}/{int(number)}"


def next_number(numbers: Iterable[int]) -> int:
    """The number the next archived (or the live) version gets, given the archived ones."""
    return max(numbers, default=0) + 1


def archive_triples(root: str, old: list[Triple], number: int, reason: str,
                    when: datetime | None = None) -> tuple[str, list[Triple]]:
    """The record IRI and triples that keep ``old`` (all triples of the structure at ``root``,
    as the backend read them) as version ``number``, archived because of ``reason``."""
    if reason not in REASONS:
        raise ValueError(f"reason: one of {', '.join(REASONS)}, got {reason!r}")
    rec = record_iri(root, number)
    out: list[Triple] = [(rec, RDF_TYPE, IRI(TK.ArchivedVersion)),
                         (rec, RDF_TYPE, IRI(OWL_NAMED_INDIVIDUAL)),
                         (rec, TK.versionOf, IRI(root)),
                         (rec, TK.versionNumber, int(number)),
                         (rec, TK.archiveReason, reason),
                         (rec, INVALIDATED_AT_TIME, when or now())]
    seen = set()
    for s, p, o in old:
        if s == root and p in _COPIED and (p, o) not in seen:
            seen.add((p, o))
            out.append((rec, p, o))
    out.append((rec, TK.snapshot, snapshot(old)))
    return rec, out


# --------------------------------------------------------------------------- N-Triples

def _term(o: Any) -> str:
    """A plain value in N-Triples syntax (the one writer the store's updates use too)."""
    from kb.backend import term_text
    return term_text(o)


def snapshot(triples: Iterable[Triple]) -> str:
    """``triples`` as one N-Triples document, lines sorted (the same structure, the same text)."""
    return "".join(sorted({f"<{s}> <{p}> {_term(o)} .\n" for s, p, o in triples}))


_LINE = re.compile(r'<([^>]*)> <([^>]*)> (?:<([^>]*)>|(_:\S+)|("(?:[^"\\]|\\.)*")'
                   r'(?:\^\^<([^>]*)>|@[\w-]+)?) \.')


def _value(text: str, datatype: str | None) -> Any:
    s = json.loads(text)
    if datatype == XSD + "boolean":
        return s == "true"
    if datatype == XSD + "integer":
        return int(s)
    if datatype == XSD + "double":
        return float(s)
    if datatype == XSD + "dateTime":
        return datetime.fromisoformat(s)
    return s


def parse_snapshot(text: str) -> list[Triple]:
    """The triples of a :func:`snapshot` (the inverse)."""
    out: list[Triple] = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        m = _LINE.fullmatch(line.strip())
        if m is None:
            raise KBFileError(f"archived snapshot is torn at line {n}: {line[:80]!r}")
        s, p, iri, bnode, lit, dt = m.groups()
        o = IRI(iri) if iri is not None else IRI(bnode) if bnode is not None else _value(lit, dt)
        out.append((s, p, o))
    return out


# --------------------------------------------------------------------------- reading records

@dataclass(frozen=True)
class Version:
    """One version of a stored structure: archived (reason ``replaced`` or ``deleted``) or the
    live one (reason ``current``, ``invalidated`` None)."""

    number: int
    kind: str | None
    time: datetime | None  # when it was stored (prov:generatedAtTime)
    agent: str | None  # who taught it
    how: str | None
    reason: str
    invalidated: datetime | None = None
    iri: str | None = None  # the archive record, None for the live version

    def to_dict(self) -> dict:
        def iso(t):
            return None if t is None else t.isoformat() + "Z"
        return {"number": self.number, "kind": self.kind, "time": iso(self.time),
                "agent": self.agent, "how": self.how, "reason": self.reason,
                "invalidated": iso(self.invalidated), "iri": self.iri}


def _props(subject: str, triples: Iterable[Triple]) -> dict[str, list]:
    out: dict[str, list] = {}
    for s, p, o in triples:
        if s == subject:
            out.setdefault(p, []).append(o)
    return out


def root_of(record_triples: Iterable[Triple]) -> str:
    for _s, p, o in record_triples:
        if p == TK.versionOf:
            return str(o)
    raise KBFileError("archived version is torn: no tk:versionOf")


def structure_triples(record_triples: list[Triple]) -> tuple[str, list[Triple]]:
    """The root IRI and the triples of the archived structure, ready for
    :func:`kb.codec.decode`."""
    root = root_of(record_triples)
    text = next((o for _s, p, o in record_triples if p == TK.snapshot), None)
    if text is None:
        raise KBFileError(f"archived version of {root} is torn: no tk:snapshot")
    return root, parse_snapshot(str(text))


def _kind_in(root: str, snap: str) -> str | None:
    head = f"<{root}> <{RDF_TYPE}> <"
    found = {CLASS_KIND[c] for c in re.findall(re.escape(head) + r"([^>]*)>", snap)
             if c in CLASS_KIND}
    return next((k for k in KIND_CLASS if k in found), None)  # most specific first


def read_version(record: str, record_triples: list[Triple]) -> Version:
    """The :class:`Version` an archive record (its own triples) describes."""
    p = _props(record, record_triples)
    root = root_of(record_triples)
    times = [t for t in p.get(GENERATED_AT_TIME, ()) if isinstance(t, datetime)]
    agents = sorted(agent_name(str(a)) for a in p.get(WAS_ATTRIBUTED_TO, ()))
    snap = str((p.get(TK.snapshot) or [""])[0])
    return Version(int((p.get(TK.versionNumber) or [0])[0]), _kind_in(root, snap),
                   min(times) if times else None, agents[0] if agents else None,
                   (p.get(TK.learnedBy) or [None])[0],
                   str((p.get(TK.archiveReason) or ["replaced"])[0]),
                   (p.get(INVALIDATED_AT_TIME) or [None])[0], record)


def current_version(number: int, kind: str, provenance) -> Version:
    """The live structure as the last entry of a version list (``provenance``: a
    :class:`kb.provenance.Provenance` or None)."""
    return Version(number, kind, getattr(provenance, "time", None),
                   getattr(provenance, "agent", None), getattr(provenance, "how", None),
                   "current")
