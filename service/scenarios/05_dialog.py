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


def task_dot(task) -> str:
    """A task's flow graph (fig. 3 style) in Graphviz DOT: items as nodes, the success link
    solid (labelled yes/no at if and while nodes), the failure link dashed, contingencies as a
    note."""
    from reasoning.describe import activity_phrase, item_phrase

    def q(text: str) -> str:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

    lines = [f"digraph {q(task.label)} {{", "  rankdir=TB; node [fontname=Helvetica, "
             "fontsize=11]; edge [fontname=Helvetica, fontsize=9];",
             f"  label={q(task.label)}; labelloc=t;",
             '  start [shape=circle, label="", width=0.2, style=filled, fillcolor=black];',
             '  end [shape=doublecircle, label="", width=0.15, style=filled, fillcolor=black];']
    shapes = {"if": "diamond", "while": "hexagon", "exit": "box", "fail": "box"}
    for it in task.items:
        text = item_phrase(it)
        if it.permanent:
            text += "\n[while " + " and ".join(c.text or c.subject for c in it.permanent) + "]"
        style = ', style=filled, fillcolor="#f4cccc"' if it.kind == "fail" else \
            ', style=filled, fillcolor="#d9ead3"' if it.kind == "exit" else ""
        lines.append(f"  n{it.id} [shape={shapes.get(it.kind, 'box')}, label={q(text)}{style}];")
    if task.first:
        lines.append(f"  start -> n{task.first};")
    for it in task.items:
        branch = it.kind in ("if", "while")
        if it.kind in ("exit", "fail"):
            lines.append(f"  n{it.id} -> end;")
            continue
        ok = f"n{it.on_success}" if it.on_success else "end"
        lines.append(f"  n{it.id} -> {ok}" + (' [label="yes"];' if branch else ";"))
        if branch or it.on_failure:
            bad = f"n{it.on_failure}" if it.on_failure else "end"
            lines.append(f'  n{it.id} -> {bad} [style=dashed, label="no"];' if branch else
                         f'  n{it.id} -> {bad} [style=dashed, label="failed"];')
    for n, c in enumerate(task.contingencies):
        text = (f"meanwhile if {c.event.text or c.event.subject}:\n"
                f"{activity_phrase(c.activity, c.params)}\n"
                f"({'then resume' if c.resume else 'then stop'})")
        lines.append(f"  c{n} [shape=note, label={q(text)}, style=filled, fillcolor=\"#fff2cc\"];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _pictures(kb, labels, output, say) -> None:
    """DOT files of the taught tasks' flow graphs, rendered to PNG when Graphviz is there."""
    import shutil
    import subprocess
    from pathlib import Path
    if output is None:
        return
    folder = Path(output) / "dialog"
    folder.mkdir(parents=True, exist_ok=True)
    dot = shutil.which("dot")
    made = []
    for label in labels:
        if not kb.exists(label) or kb.load(label).kind != "task":
            continue
        name = label.replace(" ", "-")
        src = folder / f"{name}.dot"
        src.write_text(task_dot(kb.load(label)))
        if dot:
            try:
                subprocess.run([dot, "-Tpng", str(src), "-o", str(folder / f"{name}.png")],
                               check=True, capture_output=True, timeout=30)
                made.append(f"![{label}](dialog/{name}.png)")
                continue
            except (subprocess.SubprocessError, OSError):
                pass
        made.append(f"[{label}](dialog/{name}.dot)")
    say("### The taught tasks' flow graphs (fig. 3 style: diamonds are ifs, hexagons whiles, "
        "dashed links the False branch / a failure)")
    for m in made:
        say(m)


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
