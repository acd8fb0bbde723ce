"""Seed 002's experiments in the pybullet arena: the object-delivery task (figs. 4-5) and the
visiting-targets task (fig. 6) taught by a simulated human, run by the learned network on its
own, a world that changes mid-run, and robot-to-robot teaching (section 4.1)."""

import math

import pytest

from reasoning.behavior_network import learn_network
from reasoning.network_structure import same_task, steps
from sim.episodes import run_network
from sim.experiments import geometric_ci, transfer_chain
from sim.human_teacher import delivery_script, human_teaches, visiting_script
from sim.robot_teacher import robot_teaches
from sim.worlds import arena


@pytest.fixture(scope="module")
def delivery():
    return human_teaches(arena.SCENARIO, delivery_script(), "deliver the box")


@pytest.fixture(scope="module")
def visiting():
    return human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                         visiting_script(), "visit the targets", props=False)


def links(net):
    return {(lk.source, lk.target): lk.type for lk in net.links}


def first_activations(transcript):
    out = []
    for e in transcript:
        if e["event"] in ("track", "pickup", "drop") and e["node"] not in out:
            out.append(e["node"])
    return out


def test_object_delivery_fig5_learned_from_a_human_teacher(delivery):
    assert delivery.status == "success"
    net = delivery.network
    assert steps(net) == [["Track(light-green)"], ["PickUp(box)"],
                          ["Track(light-orange)", "Track(yellow)"], ["Track(dark-green)"],
                          ["Drop(box)"], ["Track(light-green)"]]
    lk = links(net)
    # carrying the box the whole time through the gate and to the destination: permanent
    for tracked in ("Track(light-orange)", "Track(yellow)", "Track(dark-green)"):
        assert lk[("PickUp(box)", tracked)] == "permanent"
    assert lk[("Track(light-green)#1", "PickUp(box)")] == "enabling"  # at the source
    assert lk[("PickUp(box)", "Drop(box)")] == "enabling"  # the hand-over at the destination
    assert lk[("Track(dark-green)", "Drop(box)")] == "ordering"
    assert lk[("Drop(box)", "Track(light-green)#2")] == "ordering"
    # the distractors never made it in; sightings off the task were dropped by the cues
    behaviors = {n.behavior for n in net.nodes}
    assert not behaviors & {"Track(orange)", "Track(left-yellow)"}
    assert "not salient" in {d.reason for d in delivery.learned.dropped}
    # "track the light orange target until it is at 180 degrees, then the yellow at 0"
    params = {n.id: n.params for n in net.nodes}
    assert abs(params["Track(light-orange)"]["angle"] - 180) < 10
    assert abs(params["Track(yellow)"]["angle"]) < 10


def test_learned_delivery_runs_on_its_own(delivery, tmp_path):
    png = tmp_path / "delivery.png"
    run = run_network(delivery.network, arena.SCENARIO, picture=png)
    assert run.status == "success", run.transcript[-1]
    order = first_activations(run.transcript)
    assert order[:2] == ["Track(light-green)#1", "PickUp(box)"]
    assert order[-3:] == ["Track(dark-green)", "Drop(box)", "Track(light-green)#2"]
    box, dest = run.objects["box"], dict(arena.SCENARIO["locations"])["destination"]
    assert math.dist(box[:2], dest) < 1.6 and box[2] < 0.2  # put down at the destination
    assert math.dist(run.paths["robot"][-1], dict(arena.SCENARIO["locations"])["source"]) < 1.8
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_world_changes_mid_run_box_knocked_out_and_put_back(delivery):
    """After the gate the box falls out of the gripper and a bystander puts it back on its
    stand: the permanent link stops the tracking, activation flows back to PickUp and its
    enabling precondition (the source), and the robot fetches it again."""
    state = {"done": False}

    def knock(w):
        import pybullet as p
        if not state["done"] and w.robot.held_name == "box" and w.robot.pose()[1] > 3.6:
            w.robot.release()
            p.resetBasePositionAndOrientation(w.objects["box"], (3.72, 0.62, 0.56), (0, 0, 0, 1),
                                              physicsClientId=w.client)
            state["done"] = True

    run = run_network(delivery.network, arena.SCENARIO, world_hook=knock, max_time=120)
    assert state["done"]
    events = [(e["event"], e.get("node")) for e in run.transcript]
    # the source is tracked again, the box picked up again, and then delivered
    knocked = events.index(("track", "Track(dark-green)"))
    after = events[knocked:]
    assert ("track", "Track(light-green)#1") in after
    second = after.index(("pickup", "PickUp(box)"))
    assert ("signal", "Drop(box)") in after[second:]
    box, dest = run.objects["box"], dict(arena.SCENARIO["locations"])["destination"]
    assert math.dist(box[:2], dest) < 1.6


def test_the_simulated_learner_produces_the_post_networks_trace(delivery, client, auth):
    r = client.post("/networks", json={"label": "deliver the box", "trace": delivery.trace},
                    headers=auth)
    assert r.status_code == 200, r.text
    assert r.json()["nodes"] == [n.to_dict() for n in delivery.network.nodes]
    assert learn_network(delivery.trace, "deliver the box").network == delivery.network


def test_visiting_targets_fig6(visiting):
    assert visiting.status == "success"
    net = visiting.network
    assert steps(net) == [["Track(light-orange)", "Track(yellow)"], ["Track(light-green)"],
                          ["Track(orange)", "Track(pink)"]]
    assert not {n.behavior for n in net.nodes} & {"Track(green)", "Track(bottom-yellow)"}
    assert ("Track(green)", "far") in {(d.behavior, d.reason) for d in visiting.learned.dropped}
    run = run_network(net, arena.VISITING, props=False)
    assert run.status == "success"


def test_a_robot_teacher_passes_the_task_on(visiting):
    ep = robot_teaches(visiting.network, arena.VISITING, "visit the targets", seed=0,
                       noise=(2.0, 0.03))
    assert ep.status == "success"
    assert [n for _, n in ep.signals] == [n.id for n in visiting.network.nodes if n.id != "Init"]
    assert any(f["salient"] for f in ep.trace["frames"])
    assert same_task(ep.network, visiting.network), steps(ep.network)


def test_a_robot_teacher_can_show_its_learner_a_distractor(visiting):
    """Why a noisy transmission fails (seed 1, 2 deg / 3 cm; seeds 2 and 4 alike, 0, 3 and 5
    pass, ``docs/networks.md``): the teacher does the task and signals each behavior, but it
    achieves the return gate's pink post while its learner, 1.35 m behind on a trail that has
    not yet turned south, faces the green distractor 2.4 m away; green stays tracked through
    the signal's 4 s and is last seen 1.55 m away, inside the 2 m filter, so the paper's
    method (every behavior whose effects hold at a signal pertains to the task) learns it."""
    ep = robot_teaches(visiting.network, arena.VISITING, "visit the targets", seed=1,
                       noise=(2.0, 0.03))
    assert ep.status == "success"
    assert [n for _, n in ep.signals] == [n.id for n in visiting.network.nodes if n.id != "Init"]
    green = [n for n in ep.network.nodes if n.behavior == "Track(green)"]
    assert len(green) == 1 and green[0].salient and green[0].params["distance"] < 2.0
    (pink_signal,) = [t for t, n in ep.signals if n == "Track(pink)"]
    assert green[0].interval[0] < pink_signal < green[0].interval[1]
    assert not same_task(ep.network, visiting.network)
    net = ep.network
    without = type(net)(net.label, [n for n in net.nodes if n.behavior != "Track(green)"], [])
    assert same_task(without, visiting.network)  # the rest of the task came across


def test_task_transfer_chain_ends_with_a_failure(visiting):
    chain = transfer_chain(visiting.network, arena.VISITING, seed=0, noise=(2.0, 0.03),
                           max_links=3)
    assert 1 <= chain.ttr <= 4 and len(chain.episodes) == min(chain.ttr, 3)
    assert chain.reason
    mean, lo, hi = geometric_ci([chain.ttr] * 3)
    assert lo <= mean <= hi


def test_geometric_confidence_interval():
    mean, lo, hi = geometric_ci([2, 2, 3, 2, 6, 2, 2, 3, 2, 1])  # the paper's mean of 2.5
    assert mean == 2.5 and 1.4 < lo < 2.0 and 4.0 < hi < 8.0
    assert geometric_ci([1, 1, 1])[1] == 1.0
    narrow = geometric_ci([2, 3] * 20)
    assert narrow[2] - narrow[1] < hi - lo
