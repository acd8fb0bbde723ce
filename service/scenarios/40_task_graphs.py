"""Demo scenario: seed 003 -- learn a task graph from sandwich making, reuse it for orange
sorting and plate cleaning (the Wipe request finds the unwrapping structure)."""

from __future__ import annotations

from kb import KnowledgeBase, examples
from reasoning import similarity
from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import infer_task
from reasoning.teaching_effort import PAPER_TIME_REDUCTION, summary, teach_cleaning, teach_sorting
from sim.pictures.task_graph import task_graph_picture

TITLE = "Task graphs: learn from sandwich making, reuse for sorting and cleaning (seed 003)"


def run(kb, say, output) -> None:
    demos = examples.sandwich_demonstrations()
    graph = learn_demonstrations(kb, "sandwich", demos)
    say(f"Learned task graph 'sandwich' from {len(demos)} demonstrations: "
        f"{len(graph.vertices)} activities, {len(graph.transitions)} transitions.")
    heavy = sorted(graph.transitions, key=lambda t: -t.weight)[:5]
    say("Heaviest transitions: " + "; ".join(f"{t.source} -> {t.target} ({t.weight})"
                                             for t in heavy))
    inf = infer_task(kb, "sandwich", "PutSomethingSomewhere", "Release",
                     scene=examples.SORTING_SCENE)
    say(f"Request (PutSomethingSomewhere, Release) -> {' -> '.join(inf.activities)}; "
        f"fill in {inf.variables[0].property} from {', '.join(inf.variables[0].candidates)}")
    task_graph_picture(graph, output / "task-graph.svg", inf.activities)
    task_graph_picture(graph, output / "task-graph.png", inf.activities)
    s = similarity(kb, "Wipe", "Unwrap")
    wipe = infer_task(kb, "sandwich", "Wipe", "Release", start="Reach")
    say(f"Request (Wipe, Release): no cleaning activity in the graph; climbing "
        f"{' -> '.join(wipe.key_match.path)} finds {wipe.key_match.activity} "
        f"(similarity {s.value:.2f}) -> {' -> '.join(wipe.activities)}")
    efforts = {}
    for inference in (False, True):
        with KnowledgeBase.open() as scratch:
            learn_demonstrations(scratch, "sandwich", demos)
            efforts[inference] = (teach_sorting(scratch, inference=inference),
                                  teach_cleaning(scratch, inference=inference))
    # the demo KB keeps the tasks taught with inference
    sorting = teach_sorting(kb)
    cleaning = teach_cleaning(kb)
    for e in sorting + [cleaning]:
        say(f"- '{e.task}' by {e.method}: {e.steps} steps demonstrated, {e.values} values "
            f"chosen, {e.requests} requests -> {' -> '.join(e.activities)}")
    plate = kb.load("clean the plate")
    say("'clean the plate' (Unwrap replaced by a demonstrated wipe): "
        + ", ".join(i.activity for i in plate.items))
    for name, (without, with_) in (("sorting", (efforts[False][0], efforts[True][0])),
                                   ("cleaning", ([efforts[False][1]], [efforts[True][1]]))):
        r = summary(without, with_)
        say(f"Teaching effort, {name}: {r['without']['steps']} demonstrated steps without "
            f"inference, {r['with']['steps']} with ({r['reduction_steps']:.0%} fewer); all user "
            f"inputs {r['without']['total']} -> {r['with']['total']} "
            f"({r['reduction_total']:.0%} fewer). The paper measured time: "
            f"{PAPER_TIME_REDUCTION[name]:.0%} less.")
    say(f"Picture of the graph with the inferred pick-and-place path: {output / 'task-graph.svg'}")
    # the inferred structures on the simulated robot
    from sim.pictures.scene import scene_picture
    from sim.runner import run
    for label, world, picture in (("put the good orange into the box", "sorting", "sorting.png"),
                                  ("put the bad orange into the trash", "sorting", None),
                                  ("clean the plate", "cleaning", "cleaning.png")):
        result = run(kb, label, world, max_time=300, snapshot=picture is not None)
        steps = [e for e in result.transcript
                 if e["event"] in ("pick", "place", "carry", "wipe", "squeeze", "release")]
        say(f"Robot runs '{label}' in the {world} world: {result.status} after "
            f"{result.sim_time:.0f} sim s -- " + "; ".join(
                f"{e['event']} {e.get('object')}" + (f" in {e['zone']}" if e.get("zone") else "")
                for e in steps))
        if picture and result.snapshot is not None:
            scene_picture(result.snapshot, output / picture, f"{label}: the final scene")
            say(f"Picture of the final scene: {output / picture}")
