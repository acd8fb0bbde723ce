"""Demo scenario: teaching the seed-000 tasks by dialog (figs. 6, 7, 11, 12, 13), verbatim.

Each figure's transcript is spoken, line by line, to a fresh dialog session
(:class:`reasoning.dialog.Session`) over the demo KB, with the teacher's position for "come
here" given as coordinates near the map's places (the robot grounds them to the nearest
label); the AIBO tour is "trained similarly" to fig. 11 with Paul (section VII-B). What the
sessions store is read back with "Describe T". The transcripts print the user's lines in
quotes and the robot's replies in <>, as the paper does (with the "ok"s it omits).
"""

from __future__ import annotations

import time

TITLE = "Teaching by dialog: the training transcripts of seed 000 (figs. 6, 7, 11-13)"


def _tour(who: str, what: str) -> list:
    return [(f"Let me show you what to do when I say give the {what} tour", None),
            ("Come here", f"{what}s"), (f"Say these are the {what}s", None),
            (f"If {who} is there", None), (f"ask {who} to talk about the {what}s", None),
            ("Otherwise", None),
            (f"say unfortunately {who} is not around to talk about the {what}s", None),
            ("The task has failed", None), ("before", None),
            (f"say that concludes the {what}s tour", None)]


#: (figure, task, [(utterance, where the teacher stands)])
TRANSCRIPTS = [
    ("Fig. 6", "sound the alert", [
        ("When I say sound the alert", None), ("If you see Kevin", None),
        ("say hi Kevin", None), ("Otherwise", None), ("say intruder alert", None),
        ("Thank you", None)]),
    ("Fig. 7", "patrol the lab", [
        ("Let me show you what to do when I say patrol the lab", None),
        ("While Kevin is not here", None), ("Drive around the lab", None), ("Yes", None),
        ("Come here", [1.5, 1.4]), ("Come here", [9.1, 3.0]), ("Come here", [5.2, 9.0]),
        ("Is that understood?", None), ("Yes", None), ("Where was I?", None),
        ("Meanwhile if you see someone", None), ("sound the alert", None), ("Yes", None)]),
    ("Fig. 11", "give the QRIO tour", _tour("Kevin", "QRIO")),
    ("Section VII-B (trained similarly)", "give the AIBO tour", _tour("Paul", "AIBO")),
    ("Fig. 12", "talk about the robots", [
        ("Let's make a to-do list called talk about the robots", None),
        ("Give the QRIO tour", None), ("Give the AIBO tour", None),
        ("Is that understood?", None), ("Yes", None), ("Two", None)]),
    ("Fig. 13", "give the lab tour", [
        ("Let me show you what to do when i say give the lab tour", None),
        ("Come here", [1.0, 1.5]), ("Say welcome to the multi-robot lab", None),
        ("Talk about the robots", None), ("Come here", [5.6, 4.8]),
        ("Say thank you for visiting", None)]),
]


def _pictures(kb, labels, output, say) -> None:
    """The taught tasks' flow graphs (``sim.pictures.task``), as SVG and PNG."""
    from pathlib import Path

    from sim.pictures.task import flow_picture
    if output is None:
        return
    folder = Path(output) / "dialog"
    folder.mkdir(parents=True, exist_ok=True)
    say("### The taught tasks' flow graphs (fig. 3 style: diamonds are ifs, hexagons whiles, "
        "dashed links the no branch or a failure)")
    for label in labels:
        if not kb.exists(label) or kb.load(label).kind != "task":
            continue
        name = label.replace(" ", "-")
        task = kb.load(label)
        flow_picture(task, folder / f"{name}.svg")
        flow_picture(task, folder / f"{name}.png")
        say(f"![{label}](dialog/{name}.png)")


def run(kb, say, output) -> None:
    from reasoning.describe import describe_label
    from reasoning.dialog import Session
    from reasoning.dialog import apply_turn
    from service.routes.dialog import world_locations

    locations = world_locations("lab")
    say("Each transcript is its own session; \"quoted\" lines are the teacher's, <> the "
        "robot's; [at x, y] is where the teacher stands.")
    handled, took = 0, 0.0
    taught = []
    for figure, label, lines in TRANSCRIPTS:
        session = Session(kb, locations)
        say(f"### {figure}: {label}")
        say("```")
        for text, at in lines:
            t0 = time.perf_counter()
            turn = session.hear(text, at)
            apply_turn(kb, turn)
            took += time.perf_counter() - t0
            handled += 1
            where = f"   [at {at[0]:g}, {at[1]:g}]" if isinstance(at, list) else \
                f"   [at the {at}]" if at else ""
            say(f'"{text}"{where}')
            for reply in turn.replies:
                say(f"    <{reply}>")
        say("```")
        taught.append(label)
    say("### What the knowledge base now holds, read back with \"Describe T\"")
    for label in ["sound the alert", "drive around the lab"] + taught[1:]:
        if kb.exists(label):
            say(f"- **{label}** ({kb.load(label).kind}): {describe_label(kb, label)}")
        else:
            say(f"- **{label}**: NOT STORED")
    _pictures(kb, ["sound the alert", "drive around the lab"] + taught[1:], output, say)
    say(f"{handled} utterances handled in {took * 1000:.0f} ms "
        f"({took * 1000 / max(handled, 1):.2f} ms each, KB writes included).")
