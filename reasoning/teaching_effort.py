"""The teaching experiments of seed 003 (section IV-C): with and without task inference.

The paper teaches the orange-sorting tasks 1-5 and the plate-cleaning task twice: once by
kinesthetic demonstration of every step, once with the framework (infer the structure, let the
user pick the missing values, demonstrate only what is unknown) and reports teaching TIME
(136.3 s -> 53 s, 61.12 %; 48.7 s -> 21 s, 56.87 %). We have no human to time, so we count
what the user has to do instead:

* ``steps`` -- observations demonstrated kinesthetically,
* ``values`` -- variables filled in by choosing from the candidates,
* ``requests`` -- inference requests made (choosing a key and a stop activity in the GUI).

Both protocols run the real learner and planner over the KB: the tasks taught with inference
are stored as inferred tasks, the unknown task 4 is demonstrated and grows a new branch in the
graph, task 5 then reuses it, and the cleaning task reuses the unwrapping structure with Unwrap
replaced by a demonstrated Wipe (fig. 5b). Reductions are reported next to the paper's time
reductions; they measure a different thing (counts, not seconds) and say so.
"""

from __future__ import annotations

from dataclasses import dataclass

from kb import examples
from kb.structures import InferredTask, TaskItem
from ontology.errors import TaskKBError
from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import infer_task, save_inferred_task

PAPER_TIME_REDUCTION = {"sorting": 0.6112, "cleaning": 0.5687}


@dataclass
class TaskEffort:
    """What teaching one task cost the user, and what came out."""

    task: str
    steps: int = 0
    values: int = 0
    requests: int = 0
    method: str = "demonstration"  # or "inference", "inference+replace"
    activities: tuple[str, ...] = ()

    @property
    def total(self) -> int:
        return self.steps + self.values + self.requests

    def to_dict(self) -> dict:
        return {"task": self.task, "steps": self.steps, "values": self.values,
                "requests": self.requests, "total": self.total, "method": self.method,
                "activities": list(self.activities)}


SORTING_TASKS = [  # label, destination, what it acts on (ids of the built-in sorting world)
    ("put the orange into the squeezing area", "SqueezeArea", "Orange"),
    ("put the good orange into the box", "Box", "good_orange"),
    ("put the bad orange into the trash", "Trash", "bad_orange"),
]


def _store_demonstrated(kb, graph: str, label: str, demo: list[dict]) -> TaskEffort:
    """Whole kinesthetic demonstration: learned into the graph and stored as a task."""
    learn_demonstrations(kb, graph, [demo])
    classes = kb.classes()
    obj = demo[0]["objects"][0] if demo and demo[0]["objects"] else None
    items = [TaskItem(str(i + 1), activity=classes[o["activity"]].label,
                      params={"class": o["activity"], **({"object": obj} if obj else {}),
                              **{k: v for k, v in o["properties"].items()
                                 if _user_defined(kb, k)}},
                      on_success=str(i + 2) if i + 1 < len(demo) else None)
             for i, o in enumerate(demo)]
    kb.save(InferredTask(label, items, "1", [], graph))
    return TaskEffort(label, steps=len(demo), method="demonstration",
                      activities=tuple(o["activity"] for o in demo))


def _user_defined(kb, prop: str) -> bool:
    from reasoning.taxonomy import taxonomy
    return taxonomy(kb).is_a(prop, "UserDefinedProperty")


def _pick_and_place_demo(dest: str) -> list[dict]:
    return examples._pick_and_place("Orange", dest)


def teach_sorting(kb, graph: str = "sandwich", inference: bool = True) -> list[TaskEffort]:
    """Orange-sorting tasks 1-5 (seed 003 IV-C), over a graph already trained on sandwiches."""
    scene = examples.SORTING_SCENE
    out = []
    for label, dest, obj in SORTING_TASKS:
        if not inference:
            out.append(_store_demonstrated(kb, graph, label, _pick_and_place_demo(dest)))
            continue
        inf = infer_task(kb, graph, "PutSomethingSomewhere", "Release", scene=scene)
        values = []
        for v in inf.variables:
            if dest not in v.candidates:
                raise TaskKBError(f"{dest} is not among the candidates {v.candidates}")
            values.append({"position": v.position, "property": v.property, "value": dest})
        save_inferred_task(kb, graph, label, inf.activities, values, obj=obj)
        out.append(TaskEffort(label, values=len(values), requests=1, method="inference",
                              activities=tuple(inf.activities)))
    # task 4 is unknown: nothing in the graph is similar to Squeeze, so it is demonstrated
    good = "identify the good orange"
    if inference:
        try:
            infer_task(kb, graph, "Squeeze", "Release", scene=scene)
            known = True
        except TaskKBError:
            known = False
        effort = _store_demonstrated(kb, graph, good, examples.identify_orange("rigid"))
        effort.requests = 1  # the failed request counts too
        effort.method = "demonstration (structure unknown)" if not known else effort.method
        out.append(effort)
        # task 5 reuses task 4's branch: only the values change
        inf = infer_task(kb, graph, "Squeeze", "Release", start="Reach", scene=scene)
        chosen = {"HasTexture": "soft", "HasDestination": "SqueezeArea"}
        values = [{"position": v.position, "property": v.property,
                   "value": chosen[v.property]} for v in inf.variables]
        save_inferred_task(kb, graph, "identify the bad orange", inf.activities, values,
                           obj="Orange")
        out.append(TaskEffort("identify the bad orange", values=len(values), requests=1,
                              method="inference", activities=tuple(inf.activities)))
    else:
        out.append(_store_demonstrated(kb, graph, good, examples.identify_orange("rigid")))
        out.append(_store_demonstrated(kb, graph, "identify the bad orange",
                                       examples.identify_orange("soft")))
    return out


def teach_cleaning(kb, graph: str = "sandwich", inference: bool = True) -> TaskEffort:
    """The plate-cleaning task (seed 003 IV-C): with inference, Wipe finds the unwrapping
    structure (backtracking, 0.4), Unwrap is replaced by a demonstrated Wipe."""
    label = "clean the plate"
    demo = examples.clean_the_plate()
    if not inference:
        return _store_demonstrated(kb, graph, label, demo)
    inf = infer_task(kb, graph, "Wipe", "Release", start="Reach",
                     scene=examples.CLEANING_SCENE)
    replaced = [("Wipe" if a == inf.key_match.activity and inf.key_match.method != "exact"
                 else a) for a in inf.activities]
    dests = iter(["Plate", "Sink"])  # above the plate, then back to the sink
    values = [{"position": v.position, "property": v.property, "value": next(dests)}
              for v in inf.variables]
    save_inferred_task(kb, graph, label, replaced, values, obj="Sponge")
    return TaskEffort(label, steps=1 if replaced != inf.activities else 0, values=len(values),
                      requests=1, method="inference+replace", activities=tuple(replaced))


def summary(without: list[TaskEffort], with_: list[TaskEffort]) -> dict:
    """Totals and reductions, the way the paper reports its times."""
    a, b = sum(e.total for e in without), sum(e.total for e in with_)
    sa, sb = sum(e.steps for e in without), sum(e.steps for e in with_)
    return {"without": {"steps": sa, "total": a}, "with": {"steps": sb, "total": b,
                                                           "values": sum(e.values for e in with_),
                                                           "requests": sum(e.requests
                                                                           for e in with_)},
            "reduction_total": 1 - b / a if a else 0.0,
            "reduction_steps": 1 - sb / sa if sa else 0.0}
