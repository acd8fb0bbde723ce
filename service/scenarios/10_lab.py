"""Demo scenario: seed 000 -- teach the lab tasks by dialog, then run Patrol the lab (fig. 9)
and Give the lab tour (fig. 15) on the simulated Husky+Kuka in the built-in lab, headless.

The training transcripts of figs. 6, 7, 11, 12 and 13 are spoken to a dialog session
(``reasoning.dialog``) with the teacher's position for "come here"; what the session saves
goes to the KB. Fig. 7 is trained in dialog-and-observation mode on the simulated robot, which
follows Kevin as he walks to the door, the QRIOs and the AIBOs (fig. 8; ``sim/training.py``). Should the dialog not be able to teach them, the hand-written structures of
``kb/examples.py`` / ``sim/worlds/lab.py`` are stored instead, and the report says so. People
are scheduled as in the paper (the same schedules as ``tests/sim/test_lab.py``). Pictures of
both runs' paths and the final scene go into ``output``.
"""

from __future__ import annotations

from sim.pictures.path import path_picture
from sim.pictures.scene import scene_picture
from sim.training import train_following
from sim import runner
from sim.worlds import lab

TITLE = "Teaching by dialog and running on the robot: the lab tasks (seed 000)"

PATROL_PEOPLE, TOUR_PEOPLE = lab.PATROL_PEOPLE, lab.TOUR_PEOPLE

#: (utterance, where the teacher stands) -- fig. 6, dialog only
FIG6 = [("When I say sound the alert", None), ("If you see Kevin", None),
        ("say hi Kevin", None), ("Otherwise", None), ("say intruder alert", None),
        ("Thank you", None)]
#: fig. 7 in dialog-and-observation mode, at the transcript's times (s); Kevin walks to the
#: door, the QRIOs and the AIBOs (fig. 8) while the robot follows him
FIG7 = [(0, "Let me show you what to do when I say patrol the lab"),
        (6, "While Kevin is not here"), (9, "Drive around the lab"), (12, "Yes"),
        (41, "Come here"), (63, "Come here"), (81, "Come here"),
        (84, "Is that understood?"), (88, "Yes"), (91, "Where was I?"),
        (95, "Meanwhile if you see someone"), (98, "sound the alert"), (101, "Yes")]
KEVIN_WALK = {"name": "Kevin", "at": [4.6, 5.0], "walk": [
    {"t": 14, "at": [4.6, 5.0]}, {"t": 38, "at": [1.4, 1.0]}, {"t": 43, "at": [1.4, 1.0]},
    {"t": 60, "at": [9.5, 2.9]}, {"t": 65, "at": [9.5, 2.9]}, {"t": 78, "at": [5.0, 9.7]}]}
#: figs. 11 (and the AIBO tour "trained similarly"), 12, 13
TOURS = [
    line for robots, expert in (("QRIO", "Kevin"), ("AIBO", "Paul")) for line in (
        (f"Let me show you what to do when I say give the {robots} tour", None),
        ("Come here", f"{robots}s"), (f"Say these are the {robots}s", None),
        (f"If {expert} is there", None), (f"ask {expert} to talk about the {robots}s", None),
        ("Otherwise", None),
        (f"say unfortunately {expert} is not around to talk about the {robots}s", None),
        ("The task has failed", None), ("before", None),
        (f"say that concludes the {robots}s tour", None), ("Thank you", None))
] + [
    ("Let's make a to-do list called talk about the robots", None),
    ("Give the QRIO tour", None), ("Give the AIBO tour", None), ("Is that understood?", None),
    ("Yes", None), ("Two", None),
    ("Let me show you what to do when I say give the lab tour", None),
    ("Come here", "door"), ("Say welcome to the multi-robot lab", None),
    ("Talk about the robots", None), ("Come here", "lab center"),
    ("Say thank you for visiting", None), ("Thank you", None),
]


def _taught_as_in_the_paper(kb) -> list[str]:
    """What differs in the taught structures from what figs. 6-13 describe (empty: nothing)."""
    problems = []
    patrol = kb.load("patrol the lab")
    if [c.activity for c in patrol.contingencies] != ["sound the alert"]:
        problems.append("patrol the lab has no 'sound the alert' contingency")
    drive = kb.load("drive around the lab")
    places = [i.params.get("location") for i in drive.items if i.kind == "activity"]
    if places != ["door", "QRIOs", "AIBOs"]:
        problems.append(f"drive around the lab goes to {places}")
    if kb.load("talk about the robots").max_num_tries != 2:
        problems.append("talk about the robots does not try each item twice")
    return problems


def _dialog(kb, lines) -> None:
    from reasoning.dialog import Session, apply_turn
    session = Session(kb, locations=lab.SCENARIO["locations"])
    for text, at in lines:
        apply_turn(kb, session.hear(text, teacher_at=at))


def teach(kb, say, output=None) -> str:
    """Teach the lab tasks by dialog; return how they were stored.

    The lab labels are forgotten first, so the dialog meets "drive around the lab" as a new
    task (training on the fly, fig. 7) even when the KB already holds the seed copies. Fig. 7
    is trained on the robot: it follows Kevin around the lab (TaskTrain with Follow).
    """
    wanted = [s.label for s in lab.lab_tasks()]
    for label in wanted:
        if kb.exists(label):
            kb.delete(label)
    try:
        _dialog(kb, FIG6)
        walk = train_following(kb, FIG7, {"world": "lab", "people": [KEVIN_WALK]}, "Kevin",
                               max_time=110)
        say(f"Fig. 7 trained on the robot following Kevin ({walk.sim_time:.0f} sim s):")
        say("```")
        for e in walk.events("hear"):
            say(f"{e['t']:6.1f}  \"{e['text']}\"   [Kevin at {e['teacher_at']}]")
            for reply in e["replies"]:
                if reply != "Ok.":
                    say(f"        <{reply}>")
        say("```")
        if output is not None:
            pic = path_picture(walk, output / "lab-patrol-training.png",
                               "PATROL THE LAB: TRAINING, FOLLOWING KEVIN (FIG. 8)")
            say(f"Training walk: {pic.name}")
        _dialog(kb, TOURS)
        missing = [w for w in wanted if not kb.exists(w)]
        if missing:
            raise RuntimeError(f"the dialog did not store {', '.join(missing)}")
        problems = _taught_as_in_the_paper(kb)
        if problems:
            raise RuntimeError("; ".join(problems))
        say(f"Taught by dialog ({len(FIG6) + len(FIG7) + len(TOURS)} utterances): "
            f"{', '.join(wanted)}.")
        return "dialog"
    except Exception as exc:  # the dialog is another capability: fall back, and say so
        for s in lab.lab_tasks():
            kb.save(s)
        say(f"The dialog could not teach the lab tasks ({exc}); stored the hand-written "
            "seed structures instead.")
        return "examples"


def _print(say, result) -> None:
    say("```")
    for e in result.transcript:
        ev = e["event"]
        if ev == "goto":
            say(f"{e['t']:6.1f}  Goto {e['location']}")
        elif ev in ("say", "ask"):
            say(f"{e['t']:6.1f}  <{e['text']}>")
        elif ev == "interrupt":
            say(f"{e['t']:6.1f}  interrupt: {e['condition']} -> {e['activity']}")
        elif ev in ("resume", "retry"):
            say(f"{e['t']:6.1f}  {ev} {e.get('label')}"
                + (f": {e['activity']} (attempt {e['attempt']})" if ev == "retry" else ""))
        elif ev == "task_end" and e["label"] == result.activity:
            say(f"{e['t']:6.1f}  {e['label']}: {e['status']}")
    say("```")


def run(kb, say, output) -> None:
    teach(kb, say, output)
    for label, people, robot, name in (
            ("patrol the lab", PATROL_PEOPLE, "lab center", "patrol"),
            ("give the lab tour", TOUR_PEOPLE, "door", "tour")):
        say(f"Running '{label}' in the lab, headless, in simulated time ...")
        result = runner.run(kb, label, {"world": "lab", "robot": {"at": robot}, "people": people},
                     max_time=300, snapshot=True)
        rtf = result.sim_time / result.wall_time if result.wall_time else 0.0
        say(f"### {label}: {result.status} after {result.sim_time:.1f} sim s "
            f"({rtf:.0f}x real time)")
        _print(say, result)
        picture = path_picture(result, output / f"lab-{name}-path.png")
        scene = scene_picture(result.snapshot, output / f"lab-{name}-scene.png",
                              f"{label}: the final scene")
        say(f"Path: {picture.name}; final scene: {scene.name}")
