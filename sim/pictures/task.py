"""A dialog-trained task, a todolist or a task map as a flow of steps (seed 000, fig. 3).

A task's items are boxes (an activity, in the words that run it: "go to the door"), diamonds
(an if) or hexagons (a while), from a *start* dot to the *end*; an activity's success link is
solid and its failure link dashed, an if's or a while's links are labelled *yes* and *no*; an
*exit* item is green, a *fail* item red. A permanent precondition is written in its item
(``[while ...]``) and an enabling one too (``[if ...]``); each "meanwhile if" contingency is a
note hanging off the start by a purple dashed link, saying whether the task resumes afterwards
(seed 000, section IV-D). A todolist is its items in round-robin order; a task map its pick and
place steps in order, ending in the final state (seed 001, fig. 3).
"""

from __future__ import annotations

from pathlib import Path

from kb.structures import Task, TaskMap, Todolist
from sim.pictures import digraph, render_dot, text, write_picture

FAILURE, MEANWHILE = "#c92a2a", "#9c36b5"
END = dict(shape="ellipse", fillcolor="#eef1f4")
SHAPES = {"if": dict(shape="diamond", fillcolor="#fff4e0", style="filled"),
          "while": dict(shape="hexagon", fillcolor="#fff4e0", style="filled"),
          "exit": dict(fillcolor="#d9ead3"), "fail": dict(fillcolor="#f4cccc")}


def condition_text(c) -> str:
    """A condition in words: its own text, else its predicate and subject."""
    if c is None:
        return ""
    return c.text or f"{'not ' if c.negated else ''}{c.predicate} {c.subject}".strip()


def item_text(item) -> str:
    """What a task item's node says: the command that runs it, and its preconditions."""
    from reasoning.describe import item_phrase
    label = item_phrase(item) or item.text
    if item.permanent:
        label += "\n[while " + " and ".join(map(condition_text, item.permanent)) + "]"
    if item.enabling:
        label += "\n[if " + " and ".join(map(condition_text, item.enabling)) + "]"
    return label


def task_dot(task: Task):
    """The Graphviz graph of a dialog-trained (or inferred) task."""
    from reasoning.describe import activity_phrase
    g = digraph(task.label, rankdir="TB", label=f"task \u201c{task.label}\u201d",
                labelloc="t", labeljust="l")
    g.node("@start", "", id="start", shape="circle", width="0.2", style="filled",
           fillcolor="black", **{"class": "end"})
    g.node("@end", "", id="end", shape="doublecircle", width="0.15", style="filled",
           fillcolor="black", **{"class": "end"})
    ids = {it.id for it in task.items}

    def node(t):
        return f"i{t}" if t in ids else "@end"

    if task.first:
        g.edge("@start", node(task.first))
    for it in task.items:
        g.node(f"i{it.id}", text(item_text(it), 30), id=f"item-{it.id}",
               **{"class": f"item {it.kind}"}, **SHAPES.get(it.kind, {}))
        if it.kind in ("exit", "fail"):
            g.edge(f"i{it.id}", "@end")
            continue
        branch = it.kind in ("if", "while")
        g.edge(f"i{it.id}", node(it.on_success), label="yes" if branch else "",
               **{"class": "success"})
        if branch or it.on_failure:
            g.edge(f"i{it.id}", node(it.on_failure), label="no" if branch else "failed",
                   style="dashed", color="#555555" if branch else FAILURE,
                   fontcolor="#333333" if branch else FAILURE, **{"class": "failure"})
    for i, c in enumerate(task.contingencies):
        g.node(f"@c{i}", text(f"meanwhile if {condition_text(c.event)}:\n"
                              f"{activity_phrase(c.activity, c.params)}\n"
                              f"(then {'resume' if c.resume else 'stop'})", 30),
               id=f"contingency-{i}", shape="note", fillcolor="#fff2cc", style="filled",
               **{"class": "contingency"})
        g.edge("@start", f"@c{i}", label="meanwhile", color=MEANWHILE, fontcolor=MEANWHILE,
               style="dashed", **{"class": "meanwhile"})
    return g


def todolist_dot(todo: Todolist):
    """The Graphviz graph of a todolist: its items, tried in turn."""
    g = digraph(todo.label, label=f"todolist \u201c{todo.label}\u201d (round robin, "
                f"{todo.max_num_tries} tries an item)", labelloc="t", labeljust="l")
    g.node("@t", text(todo.label, 30), id="todolist", **{"class": "end"}, **END)
    for i, it in enumerate(todo.items):
        g.node(f"i{i}", text(it.activity, 30), id=f"item-{i}", **{"class": "item"})
        g.edge("@t", f"i{i}", label=str(i + 1))
    return g


def task_map_dot(task_map: TaskMap):
    """The Graphviz graph of a task map: its steps in order, then the final state."""
    g = digraph(task_map.label, label=f"task map \u201c{task_map.label}\u201d",
                labelloc="t", labeljust="l")
    g.node("@s", "start", id="start", **{"class": "end"}, **END)
    prev = "@s"
    for i, st in enumerate(task_map.steps):
        g.node(f"s{i}", text(f"{st.primitive} {st.object} @ {st.zone}", 24), id=f"step-{i}",
               **{"class": "item"})
        g.edge(prev, f"s{i}")
        prev = f"s{i}"
    final = "; ".join(f"{zone}: " + (", ".join(o.id for o in z.objects) or "empty")
                      for zone, z in task_map.final.items())
    g.node("@f", text("final state" + (f"\n{final}" if final else ""), 30), id="final",
           **{"class": "end"}, **END)
    g.edge(prev, "@f")
    return g


def flow_bytes(structure, fmt: str = "svg") -> bytes:
    """A task, todolist or task map drawn as SVG or PNG bytes."""
    make = {"taskmap": task_map_dot, "todolist": todolist_dot}.get(structure.kind, task_dot)
    return render_dot(make(structure), fmt)


def flow_picture(structure, path: str | Path) -> Path:
    """Write the picture of a task, todolist or task map to ``path``; returns the path."""
    return write_picture(path, lambda fmt: flow_bytes(structure, fmt))
