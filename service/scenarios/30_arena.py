"""Demo scenario: behavior networks in the seed-002 arena (figs. 4-6).

A simulated human leads the robot through the object-delivery task (fig. 4(a)): to the source,
hands it the box, through the gate, to the destination, takes the box back, returns to the
source, and raises the saliency marker at each of those moments. The robot's behaviors watched
it all; their TRACE goes through the one learning algorithm (the network of fig. 5 is printed
and drawn with its link types), is stored, and then runs on its own with the trajectory saved
as a picture. Last, one robot-to-robot transmission of the visiting-targets task (fig. 6).
"""

from __future__ import annotations

from pathlib import Path

TITLE = "Behavior networks: learning by watching a teacher in the arena (seed 002, figs. 4-6)"


def run(kb, say, output: Path) -> None:
    from reasoning.network_structure import same_task, steps
    from sim.episodes import run_network
    from sim.human_teacher import delivery_script, human_teaches, visiting_script
    from sim.robot_teacher import robot_teaches
    from sim.worlds import arena

    say("### A human teaches 'deliver the box' (fig. 4(a))")
    demo = human_teaches(arena.SCENARIO, delivery_script(), "deliver the box",
                         picture=output / "arena_demonstration.png")
    frames = demo.trace["frames"]
    say(f"The robot followed its teacher for {demo.sim_time:.0f} sim s ({len(frames)} frames, "
        f"{sum(f['salient'] for f in frames)} with the marker up).")
    net = demo.network
    kb.save(net)
    say("Learned network (fig. 5), nodes in demonstration order:")
    for n in net.nodes:
        params = ", ".join(f"{k} {v}" for k, v in n.params.items())
        say(f"- {n.id}: effects true {n.interval[0]:.1f}-{n.interval[1]:.1f} s"
            + (f" ({params})" if params else ""))
    for kind in ("permanent", "enabling", "ordering"):
        pairs = [f"{lk.source} -> {lk.target}" for lk in net.links
                 if lk.type == kind and lk.target != "Init"]
        say(f"- {kind} links: {'; '.join(pairs) or 'none'}")
    say(f"- Init has all {len(net.nodes) - 1} behaviors as predecessors")
    say("Dropped by the off-line part: " + "; ".join(
        f"{d.behavior} {d.interval[0]:.1f}-{d.interval[1]:.1f} s ({d.reason})"
        for d in demo.learned.dropped))
    from sim.pictures.network import network_picture
    svg = network_picture(net, output / "deliver_the_box_network.svg")
    network_picture(net, output / "deliver_the_box_network.png")
    say(f"Picture of the network with its link types: {svg.name}; of the demonstration: "
        "arena_demonstration.png")
    say("")
    say("### The robot runs the learned network on its own")
    run = run_network(net, arena.SCENARIO, picture=output / "arena_delivery.png")
    for e in run.transcript:
        if e["event"] in ("signal", "task_end"):
            what = e.get("node") or e.get("status")
            say(f"    t={e['t']:6.1f}  {e['event']:8s} {what}")
    speed = run.sim_time / run.wall_time if run.wall_time else 0.0
    say(f"Status {run.status} after {run.sim_time:.1f} sim s ({speed:.0f}x real time); "
        f"the trajectory: arena_delivery.png")
    say("")
    say("### A robot teaches another robot 'visit the targets' (fig. 6)")
    human = human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                          visiting_script(), "visit the targets", props=False)
    say(f"Human-taught steps: {steps(human.network)}")
    ep = robot_teaches(human.network, arena.VISITING, "visit the targets", seed=0,
                       noise=(2.0, 0.03), picture=output / "arena_robot_teacher.png")
    say(f"Teacher robot: {ep.status}; it signalled {', '.join(n for _, n in ep.signals)}")
    same = same_task(ep.network, human.network)
    say(f"Learner robot's steps: {steps(ep.network)} -> "
        f"{'the same task' if same else 'a different task'} (arena_robot_teacher.png)")
    say("The task transfer rate over many seeded chains is measured by "
        "benchmarks/bench_networks.py (docs/networks.md).")
