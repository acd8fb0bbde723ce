"""Who taught a stored structure, when, how, and from what: provenance as W3C PROV-O triples.

Every structure :func:`kb.codec.encode` writes carries on its root

* ``prov:wasAttributedTo`` an agent individual ``kb:agent/<name>`` (``rdf:type prov:Agent``,
  ``rdfs:label`` the name): the name of the token the service saw, or whatever a program set
  with :func:`acting_as`; ``"local"`` when nothing was set;
* ``prov:generatedAtTime`` (``xsd:dateTime``, UTC, seconds; the same instant as ``tk:createdAt``);
* ``tk:learnedBy``: how it was learned, one of :data:`HOWS`. The default follows the kind
  (:data:`DEFAULT_HOW`); a caller that knows better says so with ``acting_as(name, how=...)``
  or :func:`learned_by`;
* ``prov:wasDerivedFrom`` its sources: an inferred task -> the root of its task graph; a task
  map, a behavior network -> its one demonstration record; a task graph -> one record per
  demonstration learned into it.

A *demonstration record* is a small part of the structure, ``<root>/demonstration/<k>``
(``tk:DemonstrationRecord``): ``tk:position k``, ``prov:generatedAtTime``,
``prov:wasAttributedTo`` and, when the structure tells it, ``tk:stepCount``. Being a part, it
is stored, replaced, archived and deleted with its structure, in whatever unit the backend uses
(the embedded store's subject tree, a remote store's named graph).

Everything here is pure and backend-neutral: triples in the plain form of :mod:`kb.codec`, no
owlready2. The agent and the "how" travel in :mod:`contextvars`, so the HTTP service sets them
once per request (a middleware) and nothing between the route and ``save`` has to pass them on.
"""

from __future__ import annotations

import contextvars
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Any, Iterable, Iterator
from urllib.parse import quote, unquote

from kb.codec import IRI, Triple
from ontology.errors import ValidationError
from ontology.vocab import KB_NAMESPACE, OWL_NAMED_INDIVIDUAL, RDF_TYPE, RDFS_LABEL, TK

PROV = "http://www.w3.org/ns/prov#"
PROV_AGENT = PROV + "Agent"
WAS_ATTRIBUTED_TO = PROV + "wasAttributedTo"
GENERATED_AT_TIME = PROV + "generatedAtTime"
WAS_DERIVED_FROM = PROV + "wasDerivedFrom"
INVALIDATED_AT_TIME = PROV + "invalidatedAtTime"

#: how a structure can have been learned (the values of ``tk:learnedBy``)
HOWS = ("dialog", "demonstration", "observation", "inference", "import", "api")
#: the default by kind: dialog teaches tasks and todolists (seed 000); a task map comes from one
#: demonstration (seed 001), a behavior network from one observed demonstration (seed 002), a
#: task graph from demonstrations and an inferred task from a task graph (seed 003)
DEFAULT_HOW = {"task": "dialog", "todolist": "dialog", "taskmap": "demonstration",
               "network": "observation", "graph": "demonstration", "inferred": "inference"}
#: the agent of a write when nobody said who is acting (Python API, CLI)
DEFAULT_AGENT = "local"
AGENT_SPACE = KB_NAMESPACE + "agent/"

_agent: contextvars.ContextVar[str | None] = contextvars.ContextVar("taskkb_agent", default=None)
_how: contextvars.ContextVar[str | None] = contextvars.ContextVar("taskkb_how", default=None)


# --------------------------------------------------------------------------- who and how

def _check_agent(name: Any) -> str:
    if not isinstance(name, str) or not name.strip():
        raise ValidationError(f"agent name: expected a non-empty string, got {name!r}")
    return name.strip()


def _check_how(how: Any) -> str:
    if how not in HOWS:
        raise ValidationError(f"how: expected one of {', '.join(HOWS)}, got {how!r}")
    return how


def set_agent(name: str | None) -> contextvars.Token:
    """Make ``name`` the agent of the writes that follow in this context (None: the default);
    hand the returned token to :func:`reset_agent` to undo. For middleware; code prefers
    :func:`acting_as`."""
    return _agent.set(None if name is None else _check_agent(name))


def reset_agent(token: contextvars.Token) -> None:
    _agent.reset(token)


@contextmanager
def acting_as(name: str, how: str | None = None) -> Iterator[None]:
    """Attribute the structures saved inside the block to agent ``name`` (and, when given,
    record them as learned by ``how`` instead of the kind's default).

    >>> with acting_as("alice"):          # doctest: +SKIP
    ...     kb.save(task)
    """
    token = set_agent(name)
    how_token = _how.set(_check_how(how)) if how is not None else None
    try:
        yield
    finally:
        if how_token is not None:
            _how.reset(how_token)
        _agent.reset(token)


@contextmanager
def learned_by(how: str) -> Iterator[None]:
    """Record the structures saved inside the block as learned by ``how`` (one of :data:`HOWS`),
    whoever the agent is."""
    token = _how.set(_check_how(how))
    try:
        yield
    finally:
        _how.reset(token)


def current_agent() -> str:
    """The name writes are attributed to now (:data:`DEFAULT_AGENT` when nobody said)."""
    return _agent.get() or DEFAULT_AGENT


def current_how(kind: str) -> str:
    """How a structure of ``kind`` saved now counts as learned."""
    return _how.get() or DEFAULT_HOW.get(kind, "api")


def now() -> datetime:
    """The timestamp written: UTC, whole seconds, naive (as ``tk:createdAt`` has always been)."""
    return datetime.now(timezone.utc).replace(microsecond=0, tzinfo=None)


def agent_iri(name: str) -> str:
    """``kb:agent/<name>``, the name percent-encoded so that :func:`agent_name` inverts it."""
    return AGENT_SPACE + quote(_check_agent(name), safe="")


def agent_name(iri: str) -> str:
    return unquote(iri[len(AGENT_SPACE):]) if iri.startswith(AGENT_SPACE) else iri


def agent_triples(name: str) -> list[Triple]:
    """The agent individual itself (outside every structure; writing it twice is harmless)."""
    iri = agent_iri(name)
    return [(iri, RDF_TYPE, IRI(PROV_AGENT)), (iri, RDF_TYPE, IRI(OWL_NAMED_INDIVIDUAL)),
            (iri, RDFS_LABEL, name)]


# --------------------------------------------------------------------------- writing

def demonstration_iri(root: str, k: int) -> str:
    return f"{root}/demonstration/{k}"


def root_triples(root: str, kind: str, when: datetime, derived_from: Iterable[str] = (),
                 demonstration_steps: int | None = None) -> list[Triple]:
    """The provenance of the structure rooted at ``root``, written by :func:`kb.codec.encode`.

    ``derived_from`` are IRIs of other things it came from (an inferred task's graph);
    ``demonstration_steps`` not None adds the one demonstration record a task map or a behavior
    network was learned from, with that step count. Task graphs get their records from
    :func:`graph_demonstration_triples`.
    """
    agent = current_agent()
    out: list[Triple] = [(root, WAS_ATTRIBUTED_TO, IRI(agent_iri(agent))),
                         (root, GENERATED_AT_TIME, when),
                         (root, TK.learnedBy, current_how(kind))]
    out += agent_triples(agent)
    for iri in derived_from:
        out.append((root, WAS_DERIVED_FROM, IRI(iri)))
    if demonstration_steps is not None:
        out += _record(root, 0, agent, when, demonstration_steps)
    return out


def _record(root: str, k: int, agent: str, when: datetime, steps: int | None) -> list[Triple]:
    rec = demonstration_iri(root, k)
    out: list[Triple] = [(root, WAS_DERIVED_FROM, IRI(rec)),
                         (rec, RDF_TYPE, IRI(TK.DemonstrationRecord)),
                         (rec, RDF_TYPE, IRI(OWL_NAMED_INDIVIDUAL)),
                         (rec, TK.position, k),
                         (rec, GENERATED_AT_TIME, when),
                         (rec, WAS_ATTRIBUTED_TO, IRI(agent_iri(agent)))]
    if steps is not None:
        out.append((rec, TK.stepCount, steps))
    return out


def graph_demonstration_triples(root: str, demonstrations: int, *, every: bool = False,
                                since: int | None = None,
                                when: datetime | None = None) -> list[Triple]:
    """The demonstration records of a task graph that has learned ``demonstrations``.

    A whole save (``every=True``) writes a record for each. An incremental update (the store's
    ``update_graph``, once per learning call) writes records only for the demonstrations it
    adds, positions ``since`` .. ``demonstrations - 1`` (``since`` None: the newest one), so
    learning one more demonstration costs the same whatever the graph's size. Demonstrations
    learned in one call share its time and agent.
    """
    if demonstrations <= 0:
        return []
    when = when or now()
    agent = current_agent()
    first = 0 if every else max(0, demonstrations - 1 if since is None else since)
    out: list[Triple] = []
    for k in range(first, demonstrations):
        out += _record(root, k, agent, when, None)
    out += agent_triples(agent)
    return out


# --------------------------------------------------------------------------- reading

@dataclass(frozen=True)
class Demonstration:
    """A demonstration record as plain data."""

    iri: str
    position: int
    time: datetime | None
    agent: str | None
    steps: int | None

    def to_dict(self) -> dict:
        return {"iri": self.iri, "position": self.position, "time": _iso(self.time),
                "agent": self.agent, "steps": self.steps}


@dataclass(frozen=True)
class Provenance:
    """Who (agent name), when, how, and from what (IRIs) a stored structure was learned."""

    agent: str | None
    time: datetime | None
    how: str | None
    derived_from: tuple[str, ...] = ()
    demonstrations: tuple[Demonstration, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {"agent": self.agent, "time": _iso(self.time), "how": self.how,
                "derived_from": list(self.derived_from),
                "demonstrations": [d.to_dict() for d in self.demonstrations]}


def _iso(t: datetime | None) -> str | None:
    return None if t is None else t.isoformat() + ("Z" if t.tzinfo is None else "")


def read(root: str, triples: Iterable[Triple]) -> Provenance | None:
    """The provenance of the structure rooted at ``root`` from its triples (what the backend
    read for :func:`kb.codec.decode`); None for a structure stored before provenance existed
    (or imported without it)."""
    by_subject: dict[str, dict[str, list]] = {}
    for s, p, o in triples:
        by_subject.setdefault(s, {}).setdefault(p, []).append(o)
    r = by_subject.get(root, {})
    if not any(p in r for p in (WAS_ATTRIBUTED_TO, GENERATED_AT_TIME, TK.learnedBy)):
        return None
    demos, derived = [], []
    for iri in sorted(set(r.get(WAS_DERIVED_FROM, ())), key=str):
        d = by_subject.get(iri)
        if d is None or TK.DemonstrationRecord not in d.get(RDF_TYPE, ()):
            derived.append(str(iri))
            continue
        demos.append(Demonstration(str(iri), int(_first(d, TK.position, 0)),
                                   _earliest(d.get(GENERATED_AT_TIME)),
                                   _agent_of(d), _opt_int(_first(d, TK.stepCount, None))))
    demos.sort(key=lambda d: d.position)
    return Provenance(_agent_of(r), _earliest(r.get(GENERATED_AT_TIME)),
                      _first(r, TK.learnedBy, None), tuple(derived + [d.iri for d in demos]),
                      tuple(demos))


def _first(props: dict, p: str, default: Any) -> Any:
    values = props.get(p)
    return values[0] if values else default


def _opt_int(v: Any) -> int | None:
    return None if v is None else int(v)


def _earliest(values) -> datetime | None:
    times = [v for v in values or () if isinstance(v, datetime)]
    return min(times) if times else None


def _agent_of(props: dict) -> str | None:
    agents = sorted(agent_name(str(a)) for a in props.get(WAS_ATTRIBUTED_TO, ()))
    return agents[0] if agents else None
