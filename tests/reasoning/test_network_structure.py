"""The structural inspection of a learned network (seed 002 section 4.1: "a structurally
correct representation (sequencing of the relevant behaviors)"), on hand-made demonstrations
of the delivery task (fig. 4(b) as intervals) and a literal reference check."""

import itertools
import random

from kb.structures import BehaviorNetwork, NetworkNode
from reasoning.behavior_network import learn_network, trace_from_intervals
from reasoning.network_structure import TOGETHER, same_task, seen_together, sequence, steps

LG, PU, LO, Y, DG, DROP = ("Track(light-green)", "PickUp(box)", "Track(light-orange)",
                           "Track(yellow)", "Track(dark-green)", "Drop(box)")


def delivery(gate=((17.0, 27.5), (18.5, 28.0)), extra=None, without=()):
    """A delivery demonstration as section 4.1's runs record it: the gate's yellow post first
    seen at ``gate[0]``, the light-orange at ``gate[1]``."""
    spans = {LG: [(3, 11, {"angle": 90, "distance": 1.2}),
                  (50, 56, {"angle": 95, "distance": 1.2})],
             PU: [(8.5, 36)], Y: [(*gate[0], {"angle": 0.5, "distance": 0.9})],
             LO: [(*gate[1], {"angle": 179, "distance": 1.1})],
             DG: [(29, 33, {"angle": 88, "distance": 1.2})], DROP: [(36, 40)]}
    spans.update(extra or {})
    for b in without:
        spans.pop(b)
    return learn_network(trace_from_intervals(spans, 0.1, 58), "deliver the box").network


REFERENCE = delivery()


def test_the_gates_posts_form_one_step():
    assert steps(REFERENCE) == [[LG], [PU], [LO, Y], [DG], [DROP], [LG]]
    assert sequence(REFERENCE) == [LG, PU, Y, LO, DG, DROP, LG]


def test_posts_first_seen_more_than_4_s_apart_are_still_the_same_task():
    """Two of section 4.1's ten demonstrations: yellow first seen 4.2 s before light orange,
    the same nodes and links as the reference. The earlier reading (first seen within 4 s)
    judged them wrong."""
    late = delivery(gate=((17.2, 27.6), (21.4, 28.6)))
    assert {(lk.source, lk.target, lk.type) for lk in late.links} == \
        {(lk.source, lk.target, lk.type) for lk in REFERENCE.links}
    assert same_task(late, REFERENCE) and steps(late) == steps(REFERENCE)


def test_the_posts_in_the_other_order_are_the_same_task():
    swapped = delivery(gate=((18.5, 28.0), (17.0, 27.5)))
    assert sequence(swapped)[2:4] == [LO, Y]
    assert same_task(swapped, REFERENCE) and same_task(REFERENCE, swapped)


def test_a_missing_post_a_distractor_or_a_different_order_is_a_different_task():
    assert not same_task(delivery(without=[Y]), REFERENCE)  # demonstration 9's network
    distractor = {"Track(left-yellow)": [(24.5, 26.8, {"angle": 135, "distance": 1.9})]}
    assert not same_task(delivery(extra=distractor), REFERENCE)
    # the destination tracked before the gate: not seen together, so the order counts
    early = delivery(extra={DG: [(14, 16.5, {"angle": 88, "distance": 1.2})]})
    assert not same_task(early, REFERENCE)


def test_a_glimpse_shorter_than_two_seconds_is_not_seen_together():
    a = NetworkNode("Track(a)", "Track(a)", {}, (10.0, 16.1))
    b = NetworkNode("Track(b)", "Track(b)", {}, (15.8, 26.0))  # the visiting task's 0.3 s
    c = NetworkNode("Track(c)", "Track(c)", {}, (16.1 - TOGETHER, 20.0))
    assert not seen_together(a, b) and seen_together(a, c) and seen_together(c, a)
    assert not seen_together(NetworkNode(PU, PU, {}, (8, 36)), NetworkNode(Y, Y, {}, (17, 27)))


def reference_same_task(learned, reference):
    """Literally: some ordering of the reference, swapping only pairs of Tracks seen together
    in either network, is the learned sequence."""
    def occ(net):
        count, out = {}, []
        for n in sorted((n for n in net.nodes if n.behavior != "Init"),
                        key=lambda n: n.interval[0]):
            out.append(((n.behavior, count.get(n.behavior, 0)), n))
            count[n.behavior] = count.get(n.behavior, 0) + 1
        return out
    la, lb = occ(learned), occ(reference)
    if sorted(k for k, _ in la) != sorted(k for k, _ in lb):
        return False
    na, nb = dict(la), dict(lb)
    order_b = [k for k, _ in lb]
    for perm in itertools.permutations(order_b):
        if list(perm) != [k for k, _ in la]:
            continue
        pos = {k: i for i, k in enumerate(order_b)}
        if all(pos[x] < pos[y] or seen_together(na[x], na[y]) or seen_together(nb[x], nb[y])
               for i, x in enumerate(perm) for y in perm[i + 1:]):
            return True
    return False


def test_same_task_agrees_with_the_literal_reading_on_random_networks():
    rng = random.Random(7)
    names = ["Track(a)", "Track(b)", "Track(c)", "PickUp(x)"]
    for _ in range(300):
        def net():
            nodes = []
            for i, b in enumerate(rng.sample(names, rng.randint(2, 4))):
                t = rng.uniform(0, 20)
                nodes.append(NetworkNode(f"{b}", b, {}, (t, t + rng.uniform(0.5, 8))))
            return BehaviorNetwork("n", nodes, [])
        a, b = net(), net()
        assert same_task(a, b) == reference_same_task(a, b)
        assert same_task(a, a)
