"""Activation spreading and the activation rule (seed 002 section 2) on hand-made networks.

A small symbolic world stands in for the robot: Track(X) is met when the robot is at X (it
takes a few steps to get there), PickUp(box) when it holds the box, Drop(box) when the box
lies at the destination.
"""

import pytest

from kb import examples
from kb.structures import BehaviorNetwork, NetworkLink, NetworkNode
from ontology.errors import ValidationError
from reasoning.activation import NetworkIndex, NetworkRun, spread
from reasoning.behavior_network import learn_network
from tests.reasoning.test_behavior_network import delivery_trace


def net(nodes, links, label="t"):
    return BehaviorNetwork(label, [NetworkNode(n, n.split("#")[0]) for n in nodes],
                           [NetworkLink(a, b, t) for a, b, t in links])


def test_levels_count_successors_that_need_the_postconditions():
    n = net(["A", "B", "C"], [("A", "C", "ordering"), ("B", "C", "enabling")])
    ix = NetworkIndex.of(n)  # Init is implicit: A, B, C are all its predecessors
    assert spread(ix, set(), set()) == {"A": 2, "B": 2, "C": 1}
    # B's effects hold now: C no longer asks for them (enabling reads the current state); Init
    # still does (its ordering link reads the achieved latch, and B was not achieved yet)
    assert spread(ix, {"B"}, set()) == {"A": 2, "B": 1, "C": 1}
    assert spread(ix, {"B"}, {"B"}) == {"A": 2, "B": 0, "C": 1}
    # A was achieved once: ordering reads the latch, so A no longer gets any
    assert spread(ix, set(), {"A"}) == {"A": 0, "B": 2, "C": 1}
    # a behavior at level 0 sends nothing: C achieved -> only Init asks for B
    assert spread(ix, set(), {"A", "C"}) == {"A": 0, "B": 1, "C": 0}


def test_activation_rule():
    n = net(["P", "E", "O", "X"], [("P", "X", "permanent"), ("E", "X", "enabling"),
                                   ("O", "X", "ordering")])
    run = NetworkRun(n)
    r = run.step({"P": True, "E": True})
    assert "X" not in r.active  # O never met yet
    run.achieved.add("O")
    assert "X" in run.step({"P": True, "E": True}).active
    # enabling may lapse while X runs; permanent may not
    assert "X" in run.step({"P": True, "E": False}).active
    assert "X" not in run.step({"P": False, "E": False}).active
    # after deactivation the enabling precondition is needed again
    assert "X" not in run.step({"P": True, "E": False}).active
    assert "X" in run.step({"P": True, "E": True}).active


class World:
    """The delivery task as symbols: where the robot is, where the box is."""

    def __init__(self, robot="start", box="light-green", holding=False):
        self.robot, self.box, self.holding = robot, box, holding
        self.going, self.eta = None, 0
        self.log = []

    def met(self, node):
        behavior = node.behavior
        if behavior.startswith("Track("):
            return self.robot == behavior[6:-1]
        if behavior == "PickUp(box)":
            return self.holding
        if behavior == "Drop(box)":
            return not self.holding and self.box == "dark-green"
        return False

    def act(self, node):
        b = node.behavior
        if b.startswith("Track("):
            target = b[6:-1]
            if self.going != target:
                self.going, self.eta = target, 3
                self.robot = "between"
            self.eta -= 1
            if self.eta <= 0:
                self.robot = target
        elif b == "PickUp(box)" and self.box == self.robot:
            self.holding, self.box = True, "gripper"
        elif b == "Drop(box)" and self.holding:
            self.holding, self.box = False, self.robot


def run_in(world, network, steps=200, events=None):
    run = NetworkRun(network)
    nodes = {n.id: n for n in network.nodes}
    firsts = []
    for k in range(steps):
        if events and k in events:
            events[k](world)
        r = run.step({i: world.met(n) for i, n in nodes.items() if i != "Init"})
        if r.complete:
            return firsts, k
        for a in r.active:
            if not firsts or firsts[-1] != a:
                firsts.append(a)
        motion = [a for a in r.active if nodes[a].behavior.startswith("Track(")]
        for a in r.active:
            if not nodes[a].behavior.startswith("Track(") or a == motion[0]:
                world.act(nodes[a])
    return firsts, None


ORDER = ["Track(light-green)#1", "PickUp(box)", "Track(light-orange)", "Track(yellow)",
         "Track(dark-green)", "Drop(box)", "Track(light-green)#2"]


@pytest.mark.parametrize("network", [examples.deliver_the_box(),
                                     learn_network(delivery_trace(), "deliver").network],
                         ids=["hand-made", "learned"])
def test_delivery_network_runs_in_demonstrated_order(network):
    world = World()
    firsts, steps = run_in(world, network)
    assert steps is not None, "the task never completed"
    assert firsts == ORDER
    assert world.box == "dark-green" and world.robot == "light-green"


def test_world_changes_mid_run_box_falls_and_is_put_back():
    """While heading for the destination the box is knocked out of the gripper and a bystander
    puts it back at the source: the permanent link stops Track(dark-green), activation flows back
    through PickUp to the source, and the robot carries on from there."""
    network = learn_network(delivery_trace(), "deliver").network
    world = World()

    def knock(w):
        w.holding, w.box = False, "light-green"

    # find when Track(dark-green) first runs, then knock the box out two steps later
    probe = World()
    run = NetworkRun(network)
    nodes = {n.id: n for n in network.nodes}
    at = None
    for k in range(200):
        r = run.step({i: probe.met(n) for i, n in nodes.items() if i != "Init"})
        if "Track(dark-green)" in r.active:
            at = k + 2
            break
        motion = [a for a in r.active if nodes[a].behavior.startswith("Track(")]
        for a in r.active:
            if not nodes[a].behavior.startswith("Track(") or a == motion[0]:
                probe.act(nodes[a])
    firsts, steps = run_in(world, network, events={at: knock})
    assert steps is not None
    assert firsts == ORDER[:5] + ["Track(light-green)#1", "PickUp(box)", "Track(dark-green)",
                                  "Drop(box)", "Track(light-green)#2"]
    assert world.box == "dark-green"


def test_world_changes_mid_run_help_skips_a_behavior():
    """Someone hands the robot the box at the source: PickUp is achieved without acting."""
    network = learn_network(delivery_trace(), "deliver").network
    world = World(robot="light-green", box="gripper", holding=True)
    firsts, steps = run_in(world, network)
    assert steps is not None and "PickUp(box)" not in firsts


def test_achieved_is_per_instance():
    """Standing at the source at the start does not achieve the return to the source."""
    network = learn_network(delivery_trace(), "deliver").network
    run = NetworkRun(network)
    met = {n.id: n.behavior == "Track(light-green)" for n in network.nodes if n.id != "Init"}
    r = run.step(met)
    assert r.achieved == ["Track(light-green)#1"] and not r.complete


def test_init_links_and_bad_networks():
    with pytest.raises(ValidationError, match="no behavior"):
        NetworkIndex.of(net([], []))
    n = net(["A", "Init"], [("Init", "A", "ordering")])
    with pytest.raises(ValidationError, match="Init"):
        NetworkIndex.of(n)
    ix = NetworkIndex.of(net(["Init", "A", "B"], [("A", "Init", "ordering")]))
    assert ix.ordering["Init"] == {"A", "B"}
