"""Pictures of what taskkb learns and does, drawn with matplotlib and Graphviz.

One module draws each kind of picture:

* :mod:`sim.pictures.path` -- a run from above: the robot's path over the map, axes in metres,
  coloured by sim time, places, people and interrupts labelled (seed 000 figs. 10 and 16);
* :mod:`sim.pictures.scene` -- a rendered view of the pybullet scene (its camera image shown
  with matplotlib), and a top view of the arena with trajectories over it (seed 002 fig. 5);
* :mod:`sim.pictures.task_map` -- a task map beside the execution map planned from an observed
  start (seed 001 figs. 3 and 5);
* :mod:`sim.pictures.task_graph` -- a task graph with its transition weights (seed 003 fig. 3);
* :mod:`sim.pictures.network` -- a behavior network with its link types (seed 002 fig. 6);
* :mod:`sim.pictures.task` -- a dialog-trained task or a todolist as a flow (seed 000 fig. 6);
* :mod:`sim.pictures.structure` -- any stored structure, by its kind.

Pictures made with matplotlib use the object-oriented API (:class:`matplotlib.figure.Figure`,
no pyplot, no global figure), so the service may draw in several threads at once. Structures
(graphs) are laid out by Graphviz's ``dot`` (Debian's ``graphviz``, through the ``graphviz``
package): its layered layout keeps edge labels apart and routes edges round the boxes. Every
picture is written as PNG or SVG, by the file's suffix, by the one writer
:func:`write_picture`; the font is DejaVu Sans, which matplotlib ships (Graphviz finds it
through fontconfig). A matplotlib figure becomes bytes in :func:`encode`, a Graphviz graph in
:func:`render_dot`; a view of the pybullet scene comes from the one camera,
:func:`sim.pictures.scene.camera_image`.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display: pictures are files

from matplotlib.figure import Figure  # noqa: E402

FONT = "DejaVu Sans"
FORMATS = ("png", "svg")
DPI = 100

matplotlib.rcParams.update({
    "font.family": FONT, "font.size": 10,
    "svg.fonttype": "none",  # text stays text in an SVG: searchable, selectable, small
    "svg.hashsalt": "taskkb",  # the same picture gives the same SVG bytes
})


def figure(width: float = 7.0, height: float = 5.5, layout: str | None = "constrained"
           ) -> Figure:
    """A new figure of ``width`` x ``height`` inches (at :data:`DPI` pixels an inch);
    ``layout=None`` when the caller places its axes itself (cheaper: matplotlib's constrained
    layout measures every text twice)."""
    return Figure(figsize=(width, height), dpi=DPI, layout=layout)


def format_of(path: str | Path) -> str:
    """The picture format a file name asks for: ``png`` or ``svg``."""
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(f"{path}: a picture is .png or .svg, not {fmt or 'no suffix'!r}")
    return fmt


def encode(fig: Figure, fmt: str = "png") -> bytes:
    """``fig`` as PNG or SVG bytes (no date or tool stamp, so a picture is reproducible)."""
    buf = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    fig.savefig(buf, format=fmt, dpi=DPI, metadata=metadata)
    return buf.getvalue()


def write_picture(path: str | Path, draw: Callable[[str], bytes]) -> Path:
    """The one picture writer: ``draw(fmt)`` makes the picture's bytes in the format the
    suffix of ``path`` names (``png`` or ``svg``), written to ``path``; returns the path."""
    path = Path(path)
    path.write_bytes(draw(format_of(path)))
    return path


def save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` in the format its suffix names; returns the path."""
    return write_picture(path, lambda fmt: encode(fig, fmt))


def data_url(data: bytes, fmt: str = "png") -> str:
    """A ``data:`` URL of a picture's bytes, for an ``<img src>``."""
    kind = "image/svg+xml" if fmt == "svg" else "image/png"
    return f"data:{kind};base64," + base64.b64encode(data).decode()


def digraph(name: str, rankdir: str = "LR", **graph_attr):
    """A Graphviz digraph with taskkb's font and look (a ``graphviz.Digraph``)."""
    import graphviz
    g = graphviz.Digraph(name, format="svg")
    if "label" in graph_attr:
        graph_attr["label"] = text(graph_attr["label"], 90)
    g.attr(rankdir=rankdir, fontname=FONT, fontsize="11", bgcolor="white", nodesep="0.35",
           ranksep="0.45", pad="0.15", **graph_attr)
    g.attr("node", fontname=FONT, fontsize="10", shape="box", style="rounded,filled",
           fillcolor="#e8f0f8", color="#667788", margin="0.12,0.06")
    g.attr("edge", fontname=FONT, fontsize="9", color="#555555", arrowsize="0.7")
    return g


def text(label: str, width: int = 28) -> str:
    """A label safe for Graphviz (backslashes kept literal), wrapped at about ``width``
    characters a line."""
    from textwrap import wrap
    lines = [part for line in str(label).replace("\\", "\\\\").split("\n")
             for part in (wrap(line, width) or [""])]
    return "\n".join(lines)


def render_dot(g, fmt: str = "svg") -> bytes:
    """Lay out and draw a Graphviz graph as SVG or PNG bytes with ``dot``."""
    import graphviz

    from ontology.errors import ToolMissingError
    if fmt not in FORMATS:
        raise ValueError(f"a picture is png or svg, not {fmt!r}")
    try:
        return g.pipe(format=fmt, engine="dot")
    except graphviz.ExecutableNotFound:
        raise ToolMissingError("pictures of structures need Graphviz's dot, which is not on "
                               "the PATH (Debian: apt-get install graphviz)") from None
