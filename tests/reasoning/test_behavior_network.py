"""Learning a behavior network from one demonstration (seed 002 section 3.2).

The fig. 4(b) demonstration of the object-delivery task is written down as intervals (with the
distractors, a flicker, a false short sighting and a far sighting) and must give fig. 5's network.
"""

import random

import pytest

from kb.structures import BehaviorNetwork
from ontology.errors import ValidationError
from reasoning.behavior_network import (NetworkBuilder, Trace, learn_network, link_type,
                                        link_type_step4, trace_from_intervals)

LG, PU, LO, Y, DG, DROP = ("Track(light-green)", "PickUp(box)", "Track(light-orange)",
                           "Track(yellow)", "Track(dark-green)", "Drop(box)")


def delivery_trace(salient=True, distractors=True):
    """Fig. 4(b): source, pick up, gate (light orange at 180 deg / 40 cm, yellow at 0 deg /
    50 cm), destination, drop, back to the source. Times in seconds, sampled at 10 Hz."""
    spans = {
        LG: [(0, 10, {"angle": 90, "distance": 0.4}), (50, 56, {"angle": 90, "distance": 0.4})],
        PU: [(8, 40)],
        LO: [(14, 20, {"angle": 180, "distance": 0.4})],
        # a 0.4 s drop-out while passing the gate: merged back (epsilon 1 s)
        Y: [(21, 23, {"angle": 10, "distance": 0.8}), (23.4, 27, {"angle": 0, "distance": 0.5})],
        DG: [(28, 38, {"angle": 90, "distance": 0.4})],
        DROP: [(40, 44)],
    }
    if distractors:
        spans["Track(orange)"] = [(2, 7, {"angle": 120, "distance": 1.2})]  # seen, never marked
        spans["Track(left-yellow)"] = [(30, 30.8, {"angle": 60, "distance": 1.0})]  # too short
        spans[DG].insert(0, (1, 6, {"angle": 80, "distance": 3.1}))  # far away: filtered
    marks = [9, 12, 19, 26, 37, 41, 55] if salient else []
    return trace_from_intervals(spans, dt=0.1, end=60, salient=marks)


def links_of(net):
    return {(lk.source, lk.target): lk.type for lk in net.links}


def test_object_delivery_fig5_network():
    learned = learn_network(delivery_trace(), "deliver the box")
    net = learned.network
    assert [n.id for n in net.nodes] == ["Init", f"{LG}#1", PU, LO, Y, DG, DROP, f"{LG}#2"]
    links = links_of(net)
    # fig. 5: carrying the box the whole time through the gate and to the destination
    for tracked in (LO, Y, DG):
        assert links[(PU, tracked)] == "permanent"
    # overlapping only for a while: being at the source enables the pick-up
    assert links[(f"{LG}#1", PU)] == "enabling"
    # the hand-over at the destination: PickUp ends in the frame Drop starts (t1K == t2J)
    assert links[(PU, DROP)] == "enabling"
    # the order of the demonstration
    for a, b in ((LO, Y), (Y, DG), (DG, DROP), (DROP, f"{LG}#2"), (f"{LG}#1", LO)):
        assert links[(a, b)] == "ordering"
    # Init has every behavior as predecessor
    assert {s for (s, t) in links if t == "Init"} == {n.id for n in net.nodes} - {"Init"}
    # learned parameters are the last observed values (the flicker was merged)
    nodes = {n.id: n for n in net.nodes}
    assert nodes[LO].params == {"angle": 180, "distance": 0.4}
    assert nodes[Y].params == {"angle": 0, "distance": 0.5}
    assert nodes[Y].interval == pytest.approx((21.0, 27.0))
    assert all(n.salient for n in net.nodes if n.id != "Init")
    reasons = {(d.behavior, d.reason) for d in learned.dropped}
    assert reasons == {("Track(orange)", "not salient"), ("Track(left-yellow)", "short"),
                       (DG, "far")}


def test_learned_network_round_trips_through_the_store(kb):
    net = learn_network(delivery_trace(), "deliver the box").network
    kb.save(net)
    assert kb.load("deliver the box") == net
    assert kb.sparql('ASK { ?n rdfs:label "deliver the box" ; a tk:BehaviorNetwork ; '
                     'tk:hasLink ?l . ?l a tk:PermanentLink }')


def test_without_any_cue_every_filtered_node_is_kept():
    net = learn_network(delivery_trace(salient=False), "deliver the box").network
    ids = [n.id for n in net.nodes]
    assert "Track(orange)" in ids  # a distractor: nothing told the robot to ignore it
    assert "Track(left-yellow)" not in ids  # still too short
    assert not any(n.salient for n in net.nodes)


def test_cues_remove_distractors_but_not_task_behaviors():
    with_cues = learn_network(delivery_trace(), "d").network
    clean = learn_network(delivery_trace(salient=False, distractors=False), "d").network
    assert [n.id for n in with_cues.nodes] == [n.id for n in clean.nodes]
    assert links_of(with_cues) == links_of(clean)


def test_online_part_opens_updates_and_merges():
    b = NetworkBuilder(dt=1.0, epsilon=1.5)
    frames = Trace.from_dict(trace_from_intervals(
        {"Track(a)": [(0, 3, {"angle": 1}), (4, 6, {"angle": 2}), (9, 10, {"angle": 3})]},
        dt=1.0, end=10)).frames
    for f in frames:
        b.observe(f)
    nodes = b.finish()
    # [0,3] and [4,6] are 1 s apart: merged; [9,10] starts 3 s after: a new instance,
    # ending at the first frame that saw it false
    assert [(n.interval, n.params) for n in nodes] == [((0, 6), {"angle": 2}),
                                                       ((9, 10), {"angle": 3})]
    assert nodes[0].merged == 1


def test_merge_only_same_behavior_id():
    tr = trace_from_intervals({"Track(a)": [(0, 3)], "Track(b)": [(3.5, 6)]}, 0.5, 8)
    net = learn_network(tr, "x", epsilon=2).network
    assert {n.id for n in net.nodes} == {"Init", "Track(a)", "Track(b)"}


@pytest.mark.parametrize("distance,kept", [(1.99, True), (2.0, True), (2.01, False)])
def test_distance_filter_threshold(distance, kept):
    tr = trace_from_intervals({"Track(a)": [(0, 5, {"distance": distance})]}, 0.5, 6)
    ids = [n.id for n in learn_network(tr, "x").network.nodes]
    assert ("Track(a)" in ids) is kept


@pytest.mark.parametrize("length,kept", [(1.9, False), (2.0, True), (2.5, True)])
def test_duration_filter_threshold(length, kept):
    tr = trace_from_intervals({"Push(box)": [(1, 1 + length)]}, 0.1, 6)
    ids = [n.id for n in learn_network(tr, "x").network.nodes]
    assert ("Push(box)" in ids) is kept


def test_options_change_the_filters():
    tr = trace_from_intervals({"Track(a)": [(0, 1.5, {"distance": 2.5})]}, 0.5, 3)
    assert len(learn_network(tr, "x").network.nodes) == 1
    net = learn_network(tr, "x", min_duration=1, max_distance=3).network
    assert [n.id for n in net.nodes] == ["Init", "Track(a)"]


def test_link_rules_of_fig2():
    assert link_type((0, 10), (2, 8)) == "permanent"  # case 1: K within J
    assert link_type((0, 10), (2, 10)) == "permanent"  # ends together
    assert link_type((0, 10), (5, 12)) == "enabling"  # case 2: overlap for a while
    assert link_type((0, 10), (11, 12)) == "ordering"  # case 3: after
    # the boundary where the two statements in the paper disagree
    assert link_type((0, 10), (10, 12)) == "enabling"
    assert link_type_step4((0, 10), (10, 12)) is None


def test_notation_list_and_step4_agree_except_at_the_boundary():
    rng = random.Random(7)
    disagreements = 0
    for _ in range(5000):
        t1j = rng.randint(0, 20)
        t2j = t1j + rng.randint(0, 10)
        t1k = rng.randint(t1j, 30)
        t2k = t1k + rng.randint(0, 10)
        a, b = link_type((t1j, t2j), (t1k, t2k)), link_type_step4((t1j, t2j), (t1k, t2k))
        assert a is not None
        if a != b:
            disagreements += 1
            assert t1k == t2j < t2k and (a, b) == ("enabling", None)
    assert disagreements > 0


def bad(trace, **kw):
    with pytest.raises(ValidationError) as exc:
        learn_network(trace, "x", **kw)
    return str(exc.value)


def test_malformed_traces_name_the_field():
    ok = {"t": 0, "effects": {"Track(a)": True}}
    assert "trace.frames" in bad({"dt": 0.1, "frames": {"t": 0}})
    assert "trace.frames" in bad({"dt": 0.1, "frames": []})
    assert "trace.dt" in bad({"dt": 0, "frames": [ok]})
    assert "trace.dt" in bad({"dt": -1, "frames": [ok]})
    assert "trace.dt" in bad({"frames": [ok]})
    assert "trace.frames[1].t" in bad({"dt": 0.1, "frames": [ok, ok]})
    assert "trace.frames[0].t" in bad({"dt": 0.1, "frames": [{"t": float("nan"), "effects": {}}]})
    msg = bad({"dt": 0.1, "frames": [{"t": 0, "effects": {"Track(a)": 1}}]})
    assert "trace.frames[0].effects.Track(a)" in msg
    msg = bad({"dt": 0.1, "frames": [{"t": 0, "effects": {"Fly(a)": True}}]})
    assert "trace.frames[0].effects" in msg and "Fly" in msg
    msg = bad({"dt": 0.1, "frames": [{"t": 0, "effects": {}, "params": {"Track(a)":
                                                                         {"angle": float("inf")}}}]})
    assert "trace.frames[0].params.Track(a).angle" in msg
    assert "salient" in bad({"dt": 0.1, "frames": [{"t": 0, "effects": {}, "salient": "yes"}]})
    assert "epsilon" in bad({"dt": 0.1, "frames": [ok]}, epsilon=-1)
    assert "max_distance" in bad({"dt": 0.1, "frames": [ok]}, max_distance=0)
    with pytest.raises(ValidationError, match="label"):
        learn_network({"dt": 0.1, "frames": [ok]}, "  ")


def test_network_is_a_valid_structure():
    net = learn_network(delivery_trace(), "deliver the box").network
    assert BehaviorNetwork.from_dict(net.to_dict()) == net
