"""Running a behavior network: activation spreading and the activation rule.

Seed ``002_c033a969663b0262.txt``, section 2 (and fig. 1). Every step the executor tells
:meth:`NetworkRun.step` which nodes currently see their effects (postconditions) met; the run
answers which behaviors are active. Nothing here moves a robot: ``sim/network_executor.py``
computes the effects from the robot's sensors and runs the active behaviors' actions.

* **Activation spreading** (:func:`spread`): the goal, ``Init``, sends activation to its
  predecessors -- every behavior of the network. A node's *activation level* is the number of
  successors that sent it a message; a node whose level is above zero sends a message to each
  predecessor whose postconditions it still needs: over a permanent link when that
  predecessor's effects are *not met now*; over an enabling link likewise, but only while the
  successor is not active yet (once active it no longer needs them: "their state can change
  during behavior execution"); over an ordering link when they have *not yet been met* in this
  run. Levels are recomputed from scratch every step ("set to zero after each
  execution step"), so a world that changes is answered at once.
* **Activation rule** (:meth:`NetworkRun.step`): a behavior is active iff its level is not
  zero, all its ordering preconditions have been met at some point, all its permanent
  preconditions hold now, and all its enabling preconditions hold now or it was active in the
  previous step.

Readings chosen (also in ``docs/networks.md``):

* **"Met at some point" is per node, not per behavior.** A network can hold two instances of
  one behavior (``Track(light-green)#1`` at the source, ``#2`` on the way back). A node is
  *achieved* (latched for the rest of the run) the first step its effects hold while its own
  preconditions are satisfied (the rule above without the activation level) -- so the return
  to the source does not count as achieved at the start just because the robot is standing at
  the source. Ordering links and Init's completion test read this latch; permanent and enabling
  links read the current effects.
* **Init** is the goal: it always sends activation (level 1) and the run is *complete* when
  every other node has been achieved. A network without an Init node (hand-made) gets an
  implicit one; an Init node with missing links still has every behavior as an (ordering)
  predecessor.
* An active behavior sends no activation over its enabling links: otherwise a successor that
  has started (the gate's second post) would pull its predecessor (the first post) back into
  action the moment the robot moves on from where the predecessor's goal held.
* Several behaviors may be active in one step (e.g. PickUp holds while Track runs); which one
  drives the wheels is the executor's business.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from kb.structures import BehaviorNetwork
from ontology.errors import ValidationError

INIT = "Init"


@dataclass(frozen=True)
class NetworkIndex:
    """The links of a network grouped for fast stepping: predecessors of each node by type."""

    nodes: tuple[str, ...]  # behavior nodes (Init excluded), in network order
    init: str
    permanent: dict[str, frozenset[str]]
    enabling: dict[str, frozenset[str]]
    ordering: dict[str, frozenset[str]]
    now_preds: dict[str, frozenset[str]]  # permanent | enabling: read the current effects

    @classmethod
    def of(cls, network: BehaviorNetwork) -> NetworkIndex:
        init = next((n.id for n in network.nodes if n.behavior == INIT), INIT)
        nodes = tuple(n.id for n in network.nodes if n.id != init)
        if not nodes:
            raise ValidationError(f"network {network.label!r}: has no behavior to run")
        known = set(nodes) | {init}
        groups: dict[str, dict[str, set[str]]] = {
            t: {n: set() for n in known} for t in ("permanent", "enabling", "ordering")}
        for lk in network.links:
            for end in (lk.source, lk.target):
                if end not in known:
                    raise ValidationError(f"network {network.label!r}: link names unknown node "
                                          f"{end!r}")
            if lk.source == init:
                raise ValidationError(f"network {network.label!r}: Init is the goal; it cannot "
                                      f"be a precondition of {lk.target!r}")
            groups[lk.type][lk.target].add(lk.source)
        linked_to_init = set().union(*(groups[t][init] for t in groups))
        groups["ordering"][init] |= set(nodes) - linked_to_init
        frozen = {t: {n: frozenset(s) for n, s in g.items()} for t, g in groups.items()}
        now = {n: frozen["permanent"][n] | frozen["enabling"][n] for n in known}
        return cls(nodes, init, frozen["permanent"], frozen["enabling"], frozen["ordering"], now)


def spread(index: NetworkIndex, met: frozenset[str] | set[str],
           achieved: frozenset[str] | set[str],
           active: frozenset[str] | set[str] = frozenset()) -> dict[str, int]:
    """Activation levels for one step: messages spread backwards from Init.

    ``met``: nodes whose effects hold now; ``achieved``: nodes whose effects have been met in
    this run; ``active``: nodes active in the previous step (they no longer need their
    enabling preconditions). Returns the level of every behavior node (Init excluded).
    """
    level = dict.fromkeys(index.nodes, 0)
    senders = [index.init]
    sending = {index.init}
    while senders:
        s = senders.pop()
        needs = index.permanent[s] if s in active else index.now_preds[s]
        wanted = (needs - met) | (index.ordering[s] - achieved)
        for p in wanted:
            level[p] += 1
            if p not in sending:
                sending.add(p)
                senders.append(p)
    return level


@dataclass
class StepResult:
    """One step of a run: who is active, the levels, what got achieved, whether Init is done."""

    active: list[str]
    activation: dict[str, int]
    achieved: list[str]  # newly achieved this step
    complete: bool


@dataclass
class NetworkRun:
    """The execution state of one network: previous activity and the achieved latch."""

    network: BehaviorNetwork
    index: NetworkIndex = field(init=False)
    active: set[str] = field(default_factory=set)
    achieved: set[str] = field(default_factory=set)
    steps: int = 0

    def __post_init__(self) -> None:
        self.index = NetworkIndex.of(self.network)

    def preconditions_hold(self, node: str, met: set[str] | frozenset[str]) -> bool:
        """The activation rule without the activation level (uses the previous step's activity)."""
        ix = self.index
        return (ix.ordering[node] <= self.achieved and ix.permanent[node] <= met
                and (ix.enabling[node] <= met or node in self.active))

    def step(self, met: Mapping[str, bool] | set[str] | frozenset[str]) -> StepResult:
        """Advance one step given which nodes' effects hold now (node id -> bool, or a set)."""
        if isinstance(met, Mapping):
            met_set = frozenset(n for n, v in met.items() if v)
        else:
            met_set = frozenset(met)
        ix = self.index
        newly = []
        for n in ix.nodes:
            if n not in self.achieved and n in met_set and self.preconditions_hold(n, met_set):
                newly.append(n)
        self.achieved.update(newly)
        levels = spread(ix, met_set, self.achieved, self.active)
        active = [n for n in ix.nodes if levels[n] and self.preconditions_hold(n, met_set)]
        self.active = set(active)
        self.steps += 1
        complete = len(self.achieved) == len(ix.nodes)
        return StepResult(active, levels, newly, complete)
