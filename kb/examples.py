"""The seed experiments' structures, written out by hand as stored data.

A catalogue of named cases (in the spirit of unified-planning's examples) reused by the tests of
every layer and by ``taskkb demo``. They are what the learners of later layers must produce
from the seeds' transcripts and demonstrations; here they only exercise the store.

* "sound the alert", "drive around the lab", "patrol the lab" -- seed 000 figs. 6-7;
* "give the QRIO tour", "talk about the robots" -- seed 000 figs. 11-12;
* "set the table" -- seed 001 section V-A (the bowl and glass positions of the saved sequence);
* "deliver the box" -- seed 002 figs. 4-5 (object delivery through a gate);
* "cooking" -- a small seed-003 task graph (fig. 3c: pick-and-place, unwrapping, sweeping).
"""

from __future__ import annotations

from kb.structures import (BehaviorNetwork, Condition, Contingency, NetworkLink, NetworkNode,
                           ObjectState, Step, Task, TaskGraph, TaskItem, TaskMap, Todolist,
                           TodoItem, Transition, TransitionProperty, ZoneState)


def sound_the_alert() -> Task:
    """Fig. 6: if you see Kevin say "hi Kevin", otherwise say "intruder alert"."""
    return Task("sound the alert", [
        TaskItem("1", "if", condition=Condition("sees", "Kevin", text="you see Kevin"),
                 on_success="2", on_failure="3"),
        TaskItem("2", activity="say", params={"text": "hi Kevin"}, text="say hi Kevin"),
        TaskItem("3", activity="say", params={"text": "intruder alert"},
                 text="say intruder alert"),
    ], first="1")


def drive_around_the_lab() -> Task:
    """Fig. 7, trained on the fly: go to the door, the QRIOs, the AIBOs."""
    places = ["door", "QRIOs", "AIBOs"]
    items = [TaskItem(str(n + 1), activity="go to", params={"location": p},
                      on_success=str(n + 2) if n + 1 < len(places) else None,
                      text=f"go to the {p}")
             for n, p in enumerate(places)]
    return Task("drive around the lab", items, first="1")


def patrol_the_lab() -> Task:
    """Fig. 7: while Kevin is not here drive around the lab; meanwhile if you see someone
    sound the alert, then resume."""
    not_here = Condition("present", "Kevin", negated=True, text="Kevin is not here")
    return Task("patrol the lab", [
        TaskItem("1", "while", condition=not_here, on_success="2", on_failure=None),
        TaskItem("2", activity="drive around the lab", permanent=[not_here], on_success="1",
                 text="drive around the lab"),
    ], first="1", contingencies=[
        Contingency(Condition("sees", "someone", text="you see someone"), "sound the alert",
                    resume=True)])


def give_the_qrio_tour() -> Task:
    """Fig. 11: come here (the QRIOs), say, if Kevin is there ask him, otherwise say and fail,
    before saying the tour is over."""
    return Task("give the QRIO tour", [
        TaskItem("1", activity="go to", params={"location": "QRIOs"}, on_success="2",
                 text="come here"),
        TaskItem("2", activity="say", params={"text": "these are the QRIOs"}, on_success="3"),
        TaskItem("3", "if", condition=Condition("present", "Kevin", text="Kevin is there"),
                 on_success="4", on_failure="5"),
        TaskItem("4", activity="ask", params={"person": "Kevin",
                                              "text": "talk about the QRIOs"}, on_success="7"),
        TaskItem("5", activity="say", params={"text": "unfortunately Kevin is not around to "
                                                      "talk about the QRIOs"}, on_success="6"),
        TaskItem("6", "fail"),
        TaskItem("7", activity="say", params={"text": "that concludes the QRIOs tour"}),
    ], first="1")


def talk_about_the_robots() -> Todolist:
    """Fig. 12: two tours, each attempted at most twice."""
    return Todolist("talk about the robots", [TodoItem("give the QRIO tour"),
                                              TodoItem("give the AIBO tour")], max_num_tries=2)


def set_the_table() -> TaskMap:
    """Seed 001 section V-A: bowl and glass from the sink to the table (zone-frame positions).

    The paper's printed sequence places each object at the other's final position (its model
    ids look swapped); here each Place puts the object where the final state has it.
    """
    bowl_t, glass_t = (-0.0432, 0.0075, -0.0212), (-0.2226, 0.0148, -0.0164)
    return TaskMap("set the table", steps=[
        Step("pick", "bowl", "sink", (-0.1326, 0.0051, 0.0100)),
        Step("place", "bowl", "table", bowl_t),
        Step("pick", "glass", "sink", (-0.0512, 0.0123, -0.0256)),
        Step("place", "glass", "table", glass_t),
    ], final={
        "table": ZoneState([ObjectState("bowl", "bowl", bowl_t),
                            ObjectState("glass", "glass", glass_t)]),
        "sink": ZoneState([]),
    }, initial={
        "table": ZoneState([]),
        "sink": ZoneState([ObjectState("bowl", "bowl", (-0.1326, 0.0051, 0.0100)),
                           ObjectState("glass", "glass", (-0.0512, 0.0123, -0.0256))]),
    })


def deliver_the_box() -> BehaviorNetwork:
    """Seed 002 figs. 4-5: track the source, pick up the box, go through the gate, drop it at
    the destination, come back."""
    nodes = [
        NetworkNode("Track(light-green)#1", "Track(light-green)", {"angle": 0.0, "distance": 0.4},
                    (0.0, 9.0), True),
        NetworkNode("PickUp(box)", "PickUp(box)", {}, (8.0, 40.0), True),
        NetworkNode("Track(light-orange)", "Track(light-orange)",
                    {"angle": 180.0, "distance": 0.4}, (12.0, 18.0), True),
        NetworkNode("Track(yellow)", "Track(yellow)", {"angle": 0.0, "distance": 0.5},
                    (19.0, 25.0), True),
        NetworkNode("Track(dark-green)", "Track(dark-green)", {"angle": 0.0, "distance": 0.4},
                    (27.0, 39.0), True),
        NetworkNode("Drop(box)", "Drop(box)", {}, (40.0, 44.0), True),
        NetworkNode("Track(light-green)#2", "Track(light-green)",
                    {"angle": 0.0, "distance": 0.4}, (50.0, 56.0), True),
    ]
    links = [
        NetworkLink("Track(light-green)#1", "PickUp(box)", "enabling"),
        NetworkLink("PickUp(box)", "Track(light-orange)", "permanent"),
        NetworkLink("PickUp(box)", "Track(yellow)", "permanent"),
        NetworkLink("PickUp(box)", "Track(dark-green)", "permanent"),
        NetworkLink("Track(light-orange)", "Track(yellow)", "ordering"),
        NetworkLink("Track(yellow)", "Track(dark-green)", "ordering"),
        NetworkLink("Track(dark-green)", "Drop(box)", "ordering"),
        NetworkLink("Drop(box)", "Track(light-green)#2", "ordering"),
    ]
    return BehaviorNetwork("deliver the box", nodes, links)


def cooking_graph() -> TaskGraph:
    """A seed-003 style task graph: pick-and-place with a destination variable, unwrapping and
    sweeping branches (fig. 3c)."""
    dest = TransitionProperty("HasDestination", None, None, variable=True)
    in_hand = TransitionProperty("IsInHand", False, True)
    released = TransitionProperty("IsInHand", True, False)
    return TaskGraph("cooking", ["Reach", "Take", "PutSomethingSomewhere", "Release", "Unwrap",
                                 "Sweep"], [
        Transition("Reach", "Take", 3, [in_hand], ["PhysicalObject"]),
        Transition("Take", "PutSomethingSomewhere", 2, [dest], ["Food"]),
        Transition("PutSomethingSomewhere", "Release", 2, [released], ["Food"]),
        Transition("Take", "Unwrap", 1, [TransitionProperty("IsWrapped", True, False)],
                   ["Cheese"]),
        Transition("Unwrap", "PutSomethingSomewhere", 1, [dest], ["Wrap"]),
        Transition("Take", "Sweep", 1, [], ["Tool"]),
        Transition("Sweep", "Release", 1, [released], ["Tool"]),
    ], properties=["HasDestination", "IsInHand", "IsWrapped"], demonstrations=3)


ALL = {f.__name__: f for f in (sound_the_alert, drive_around_the_lab, patrol_the_lab,
                               give_the_qrio_tour, talk_about_the_robots, set_the_table,
                               deliver_the_box, cooking_graph)}


# --------------------------------------------------------------------------- seed 003 demonstrations
# Observations as POST /graphs/{name}/demonstrations takes them: {"activity", "properties",
# "objects"}. The paper trains on 9 labelled recordings of sandwich making (3 participants x 3
# trials, 14 activities) from a public cooking data set we cannot ship; these are synthetic
# stand-ins built from the same activities and the sub-tasks such a recording holds (placing
# bread, unwrapping and cutting cheese, spreading butter, ...), with each participant's own order
# and omissions drawn from a seeded generator, so the learned graph has the paper's ingredients:
# a pick-and-place core (Reach, Take, PutSomethingSomewhere, Release), branches for unwrapping,
# cutting, spreading and pouring, and HasDestination as a variable.

SANDWICH_ACTIVITIES = ("Idle", "Reach", "Take", "Release", "PutSomethingSomewhere", "Cut",
                       "Unwrap", "Spread", "Sprinkle", "Pour", "Open", "Close", "Stir", "Flip")


def _obs(activity, objects=(), **props):
    return {"activity": activity, "properties": dict(props), "objects": list(objects)}


def _pick_and_place(obj, dest):
    return [_obs("Reach", [obj], IsInHand=False, ObjectActedOn=obj),
            _obs("Take", [obj], IsInHand=True),
            _obs("PutSomethingSomewhere", [obj], HasDestination=dest),
            _obs("Release", [obj], IsInHand=False)]


def _sandwich_subtasks():
    return {
        "bread": lambda: _pick_and_place("Bread", "Plate"),
        "ham": lambda: _pick_and_place("Ham", "Plate"),
        "cheese": lambda: [
            _obs("Reach", ["Cheese"], IsInHand=False, ObjectActedOn="Cheese"),
            _obs("Take", ["Cheese"], IsInHand=True),
            _obs("PutSomethingSomewhere", ["Cheese"], HasDestination="CuttingBoard"),
            _obs("Unwrap", ["Cheese", "Wrap"], IsWrapped=False),
            _obs("PutSomethingSomewhere", ["Wrap"], HasDestination="Trash"),
            _obs("Release", ["Wrap"], IsInHand=False)],
        "cut": lambda: [
            _obs("Reach", ["Knife"], IsInHand=False, ObjectActedOn="Knife"),
            _obs("Take", ["Knife"], IsInHand=True),
            _obs("Cut", ["Cheese"], ObjectActedOn="Cheese"),
            _obs("PutSomethingSomewhere", ["Knife"], HasDestination="CuttingBoard"),
            _obs("Release", ["Knife"], IsInHand=False)],
        "butter": lambda: [
            _obs("Reach", ["Butter"], IsInHand=False, ObjectActedOn="Butter"),
            _obs("Open", ["Butter"]),
            _obs("Reach", ["Knife"], ObjectActedOn="Knife"),
            _obs("Take", ["Knife"], IsInHand=True),
            _obs("Spread", ["Butter", "Bread"], ObjectActedOn="Bread"),
            _obs("Release", ["Knife"], IsInHand=False),
            _obs("Close", ["Butter"])],
        "drink": lambda: [
            _obs("Reach", ["Glass"], IsInHand=False, ObjectActedOn="Glass"),
            _obs("Take", ["Glass"], IsInHand=True),
            _obs("Pour", ["Glass"]),
            _obs("PutSomethingSomewhere", ["Glass"], HasDestination="Table"),
            _obs("Release", ["Glass"], IsInHand=False)],
        "season": lambda: [
            _obs("Reach", ["Spoon"], IsInHand=False, ObjectActedOn="Spoon"),
            _obs("Take", ["Spoon"], IsInHand=True),
            _obs("Sprinkle", ["Bread"]),
            _obs("Stir", ["Cup"]),
            _obs("Release", ["Spoon"], IsInHand=False)],
        "flip": lambda: [
            _obs("Reach", ["Bread"], IsInHand=False, ObjectActedOn="Bread"),
            _obs("Take", ["Bread"], IsInHand=True),
            _obs("Flip", ["Bread"]),
            _obs("PutSomethingSomewhere", ["Bread"], HasDestination="Plate"),
            _obs("Release", ["Bread"], IsInHand=False)],
    }


def sandwich_demonstrations(seed: int = 3) -> list[list[dict]]:
    """Nine sandwich-making demonstrations: 3 participants x 3 trials (seed 003 IV-A)."""
    import random
    rng = random.Random(seed)
    parts = _sandwich_subtasks()
    demos = []
    for participant in range(3):
        style = rng.sample(["bread", "cheese", "cut", "butter", "ham", "drink", "season",
                            "flip"], 8)
        for _trial in range(3):
            order = list(style)
            i, j = rng.sample(range(len(order)), 2)  # trials differ a little
            order[i], order[j] = order[j], order[i]
            if rng.random() < 0.5:
                order.remove(rng.choice(["drink", "season", "flip"]))
            steps = [_obs("Idle", IsInHand=False)]
            for name in order:
                steps += parts[name]()
            steps.append(_obs("Idle", IsInHand=False))
            demos.append(steps)
    return demos


def identify_orange(texture: str) -> list[dict]:
    """Orange sorting task 4/5: squeeze the orange to tell good (rigid) from bad (soft)."""
    return [_obs("Reach", ["Orange"], IsInHand=False, ObjectActedOn="Orange"),
            _obs("Take", ["Orange"], IsInHand=True),
            _obs("PutSomethingSomewhere", ["Orange"], HasDestination="SqueezeArea"),
            _obs("Squeeze", ["Orange"], HasTexture=texture),
            _obs("Release", ["Orange"], IsInHand=False)]


def clean_the_plate() -> list[dict]:
    """Seed 003 IV-C: reach the sponge, take it, move it above the plate, wipe the plate, move
    the sponge back, release it."""
    return [_obs("Reach", ["Sponge"], IsInHand=False, ObjectActedOn="Sponge"),
            _obs("Take", ["Sponge"], IsInHand=True),
            _obs("PutSomethingSomewhere", ["Sponge"], HasDestination="Plate"),
            _obs("Wipe", ["Sponge", "Plate"], IsClean=True),
            _obs("PutSomethingSomewhere", ["Sponge"], HasDestination="Sink"),
            _obs("Release", ["Sponge"], IsInHand=False)]


SORTING_SCENE = ["Orange", "Box", "Trash", "SqueezeArea", "Table"]
CLEANING_SCENE = ["Sponge", "Plate", "Sink", "Table"]
