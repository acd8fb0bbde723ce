"""A task graph learned from demonstrations, with its weights (seed 003, fig. 3).

One box per activity class, an arrow per transition labelled with its weight (how many
demonstrations went that way) and the properties it changes; a property whose value becomes a
variable (a :class:`tk:UserDefinedProperty`, seed 003 section III-A) is marked with ``?`` and
its arrow is dashed. Heavier transitions are drawn thicker. An inferred path (Algorithm 2's
answer) is drawn in red over the graph. Graphviz's ``dot`` lays it out left to right.
"""

from __future__ import annotations

from pathlib import Path

from kb.structures import TaskGraph
from sim.pictures import digraph, render_dot, text, write_picture

HOT = "#d62828"


def task_graph_dot(graph: TaskGraph, highlight: list[str] | None = None):
    """The Graphviz graph of ``graph``; ``highlight`` (a path of activity classes) in red."""
    on_path = set(zip(highlight or [], (highlight or [])[1:]))
    g = digraph(graph.name, label=f"task graph \u201c{graph.name}\u201d: "
                f"{len(graph.vertices)} activities, {len(graph.transitions)} transitions, "
                f"{graph.demonstrations} demonstrations", labelloc="t", labeljust="l")
    ids = {v: f"v{i}" for i, v in enumerate(graph.vertices)}
    heaviest = max((t.weight for t in graph.transitions), default=1) or 1
    for v, vid in ids.items():
        end = v in ("Start", "End")
        hot = bool(highlight) and v in highlight
        g.node(vid, text(v, 22), id=vid, **{"class": "vertex"},
               shape="ellipse" if end else "box",
               fillcolor="#fde2e1" if hot else ("#eef1f4" if end else "#e8f0f8"),
               color=HOT if hot else "#667788")
    for t in graph.transitions:
        props = ", ".join(p.property + ("?" if p.variable else "") for p in t.properties)
        hot = (t.source, t.target) in on_path
        g.edge(ids[t.source], ids[t.target],
               label=text(f"{t.weight}" + (f"  {props}" if props else ""), 24),
               penwidth=f"{1 + 2.5 * t.weight / heaviest:.2f}",
               style="dashed" if any(p.variable for p in t.properties) else "solid",
               color=HOT if hot else "#555555", fontcolor=HOT if hot else "#333333",
               **{"class": "transition"})
    return g


def task_graph_bytes(graph: TaskGraph, fmt: str = "svg",
                     highlight: list[str] | None = None) -> bytes:
    """``graph`` drawn as SVG or PNG bytes."""
    return render_dot(task_graph_dot(graph, highlight), fmt)


def task_graph_picture(graph: TaskGraph, path: str | Path,
                       highlight: list[str] | None = None) -> Path:
    """Write the picture of ``graph`` to ``path`` (``.svg`` or ``.png``); returns the path."""
    return write_picture(path, lambda fmt: task_graph_bytes(graph, fmt, highlight))
