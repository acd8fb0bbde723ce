"""Inspecting a learned behavior network structurally: is it the same task?

Seed ``002_c033a969663b0262.txt`` (Nicolescu & Mataric), section 4.1: each learned
representation was evaluated "by inspecting it structurally" -- "a structurally correct
representation (sequencing of the relevant behaviors)" -- and by running it; section 5.2 ends a
chain of robot-to-robot transmissions when a learner's representation is no longer the task.
This module is that inspection, as plain functions over :class:`kb.structures.BehaviorNetwork`.

Readings chosen (also in ``docs/networks.md``):

* **Sequencing** is the order in which the behaviors were first observed (the nodes by the
  start of their interval, Init left out), each occurrence of a behavior counted
  (``Track(light-green)`` at the source and again at the end).
* **Seen together.** Two Track nodes whose intervals overlap by at least ``TOGETHER`` (2 s,
  the paper's shortest real observation, section 3.2 step 3) -- the later one was first seen
  while the earlier was still tracked, as a gate's two posts are -- have no order the teacher
  chose: which post comes into view first depends on a few centimetres of the approach. Their
  order may differ between two networks of the same task (:func:`seen_together`). Any other
  difference in order, a behavior missing or one too many, makes a different task.
* Link types and learned parameters are not compared: the paper's structural inspection is of
  the sequencing, and its one structurally right network that ran wrong did so by a parameter
  value; running the network tests those.

An earlier reading grouped behaviors first observed within 4 s of each other into one step. It
judged networks with the very same nodes and links as the reference "wrong" when a jittered
approach brought the second post into view 4.2 s after the first (two of section 4.1's ten
demonstrations, ``docs/performance.md``); overlap is what the learning algorithm itself reads
as "together" (an enabling or permanent link, section 3.2), so it replaces the threshold on
the start times.

References
----------
M. N. Nicolescu and M. J. Mataric, "Experience-based representation construction: learning from
human and robot teachers", 2001 (seed 002), sections 3.2, 4.1 and 5.2.
"""

from __future__ import annotations

from kb.structures import BehaviorNetwork, NetworkNode
from reasoning.behavior_network import DEFAULT_MIN_DURATION

INIT = "Init"
#: s two Tracks' intervals must overlap to be seen together: a shorter overlap is a glimpse of
#: the next target as the last one leaves the view (the visiting task's light green and the
#: return gate's orange, 0.3 s), not the two seen at once
TOGETHER = DEFAULT_MIN_DURATION


def _ordered(network: BehaviorNetwork) -> list[NetworkNode]:
    """The behavior nodes by the start of their interval (ties in network order)."""
    nodes = [n for n in network.nodes if n.behavior != INIT]
    return [n for _, _, n in sorted((n.interval[0], i, n) for i, n in enumerate(nodes))]


def seen_together(a: NetworkNode, b: NetworkNode, together: float = TOGETHER) -> bool:
    """Whether ``a`` and ``b`` are two Tracks observed at once: their intervals overlap by at
    least ``together`` seconds."""
    overlap = min(a.interval[1], b.interval[1]) - max(a.interval[0], b.interval[0])
    return (a.behavior.startswith("Track(") and b.behavior.startswith("Track(")
            and overlap >= together)


def sequence(network: BehaviorNetwork) -> list[str]:
    """The behaviors in the order they were first observed (Init left out)."""
    return [n.behavior for n in _ordered(network)]


def steps(network: BehaviorNetwork) -> list[list[str]]:
    """The task's sequencing for reading: behaviors in the order first observed, consecutive
    Tracks seen together (:func:`seen_together`: a gate's two posts) as one sorted step."""
    out: list[list[NetworkNode]] = []
    for n in _ordered(network):
        if out and any(seen_together(m, n) for m in out[-1]):
            out[-1].append(n)
        else:
            out.append([n])
    return [sorted(m.behavior for m in group) for group in out]


def _occurrences(network: BehaviorNetwork) -> dict[tuple[str, int], NetworkNode]:
    """Each node keyed by (behavior, how many times it was seen before): comparable across
    networks whatever their node ids."""
    out, count = {}, {}
    for n in _ordered(network):
        k = count.get(n.behavior, 0)
        count[n.behavior] = k + 1
        out[(n.behavior, k)] = n
    return out


def same_task(learned: BehaviorNetwork, reference: BehaviorNetwork) -> bool:
    """Structurally the same task: the same behaviors, each as often, in the same order,
    except that Tracks seen together (in either network) may come in either order.

    >>> from kb.structures import NetworkNode as N
    >>> ref = BehaviorNetwork("gate", [N("Track(a)", "Track(a)", {}, (0, 6)),
    ...                                N("Track(b)", "Track(b)", {}, (3, 9)),
    ...                                N("Track(c)", "Track(c)", {}, (12, 15))], [])
    >>> swapped = BehaviorNetwork("gate", [N("Track(b)", "Track(b)", {}, (0, 6)),
    ...                                    N("Track(a)", "Track(a)", {}, (3, 9)),
    ...                                    N("Track(c)", "Track(c)", {}, (12, 15))], [])
    >>> c_first = BehaviorNetwork("gate", [N("Track(c)", "Track(c)", {}, (0, 3)),
    ...                                    N("Track(a)", "Track(a)", {}, (3, 9)),
    ...                                    N("Track(b)", "Track(b)", {}, (8, 15))], [])
    >>> same_task(swapped, ref), same_task(c_first, ref), steps(swapped)
    (True, False, [['Track(a)', 'Track(b)'], ['Track(c)']])
    """
    a, b = _occurrences(learned), _occurrences(reference)
    if a.keys() != b.keys():
        return False
    keys = list(a)  # in the learned network's order
    where = {k: i for i, k in enumerate(b)}  # in the reference's
    for i, x in enumerate(keys):
        for y in keys[i + 1:]:
            if where[x] > where[y] and not (seen_together(a[x], a[y])
                                            or seen_together(b[x], b[y])):
                return False
    return True
