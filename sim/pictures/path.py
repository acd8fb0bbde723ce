"""A run from above: the robot's path over the map (seed 000 figs. 10 and 16).

The walls are grey lines, the map's places black dots with their labels, each person a
coloured marker where they stood, labelled with their name and the sim seconds they were
there (and the route they walked, when they walked). The robot's path is a line coloured by
sim time, with a colour bar in seconds; the start and end are marked, and each interrupt is a
red ring where the robot was when it fired, labelled with its time. Axes are in metres, with
equal scales, so distances read true.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection

from sim.pictures import encode, figure, write_picture

PEOPLE = ["#d9480f", "#1c7ed6", "#2b8a3e", "#e8a317"]
WALL = "#7a6e64"
INTERRUPT = "#d62828"
CMAP = "viridis"


def _thinned(path, step: float = 0.03):
    """The path's samples at least ``step`` metres apart (and its last): a robot standing still
    for a minute is 600 samples in one place, and every segment is drawn."""
    kept = []
    for p in path:
        if not kept or (p[1] - kept[-1][1]) ** 2 + (p[2] - kept[-1][2]) ** 2 >= step * step:
            kept.append(p)
    if path and kept[-1] is not path[-1]:
        kept.append(path[-1])
    return kept


def _near(path, t):
    return min(path, key=lambda p: abs(p[0] - t), default=None)


def draw_path(ax, result, title: str | None = None, colorbar: bool = True) -> None:
    """Draw ``result`` (a :class:`sim.runner.RunResult`) on the matplotlib axes ``ax``."""
    sc = result.scenario
    for a, b in sc.obstacles:
        ax.plot([a[0], b[0]], [a[1], b[1]], color=WALL, lw=3, solid_capstyle="butt", zorder=1)
    for label, (x, y) in sc.locations.items():
        ax.plot(x, y, "o", color="#222", ms=5, zorder=4)
        ax.annotate(label, (x, y), xytext=(5, 5), textcoords="offset points", fontsize=9,
                    color="#222", zorder=6,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))
    for i, person in enumerate(sc.people):
        colour = PEOPLE[i % len(PEOPLE)]
        x, y = sc.position(person.at)
        route = [(x, y)] + [sc.position(place) for _, place in person.walk]
        if len(route) > 1:
            ax.plot(*zip(*route), "--", color=colour, lw=1.2, zorder=2)
        ax.plot(x, y, "o", color=colour, ms=11, mec="white", mew=1.5, zorder=5)
        until = "end" if person.until is None else f"{person.until:g}"
        ax.annotate(f"{person.name} ({person.start:g}\u2013{until} s)", (x, y), xytext=(8, -12),
                    textcoords="offset points", fontsize=9, color=colour, zorder=6,
                    fontweight="bold")
    thin = _thinned(result.path)
    pts = np.asarray([(p[1], p[2]) for p in thin], float).reshape(-1, 2)
    ts = np.asarray([p[0] for p in thin], float)
    if len(pts) > 1:
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        line = LineCollection(segments, cmap=CMAP, lw=2.5, zorder=3)
        line.set_array(ts[:-1])
        line.set_clim(0, max(ts[-1], 1e-6))
        ax.add_collection(line)
        if colorbar:  # beside the map, as tall as it, wherever the equal aspect put it
            from mpl_toolkits.axes_grid1 import make_axes_locatable
            cax = make_axes_locatable(ax).append_axes("right", size="3%", pad=0.12)
            bar = ax.figure.colorbar(line, cax=cax)
            bar.set_label("sim time (s)")
    if len(pts):
        ax.plot(*pts[0], "s", color="#333", ms=8, zorder=5, label="start")
        ax.plot(*pts[-1], "X", color="#333", ms=10, zorder=5, label="end")
    for k, ev in enumerate(result.events("interrupt")):
        near = _near(result.path, ev["t"])
        if near is None:
            continue
        ax.plot(near[1], near[2], "o", ms=18, mfc="none", mec=INTERRUPT, mew=2.5, zorder=6,
                label="interrupt" if k == 0 else None)
        what = ev.get("activity") or ev.get("subject") or ""
        ax.annotate(f"{ev['t']:.0f} s {what}".strip(), (near[1], near[2]), xytext=(10, 10),
                    textcoords="offset points", color=INTERRUPT, fontsize=9, zorder=7)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, color="#e5e5e5", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    xs = [p[0] for ob in sc.obstacles for p in ob] + [v[0] for v in sc.locations.values()] \
        + list(pts[:, 0])
    ys = [p[1] for ob in sc.obstacles for p in ob] + [v[1] for v in sc.locations.values()] \
        + list(pts[:, 1])
    if xs and ys:
        ax.set_xlim(min(xs) - 0.5, max(xs) + 0.5)
        ax.set_ylim(min(ys) - 0.5, max(ys) + 0.5)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    ax.set_title(title or f"{result.activity}: {result.status} at {result.sim_time:.0f} s")


def path_figure(result, title: str | None = None):
    """The top-down picture of ``result`` as a matplotlib figure."""
    sc = result.scenario
    xs = [p[0] for ob in sc.obstacles for p in ob] + [v[0] for v in sc.locations.values()] or [0, 1]
    ys = [p[1] for ob in sc.obstacles for p in ob] + [v[1] for v in sc.locations.values()] or [0, 1]
    aspect = (max(ys) - min(ys) + 1) / max(max(xs) - min(xs) + 1, 1e-6)
    width = 8.0
    fig = figure(width, min(max(width * aspect * 0.85, 3.5), 9.0), layout=None)
    # placed by hand: matplotlib's constrained layout cost 40% of the picture's time
    draw_path(fig.add_axes((0.08, 0.09, 0.8, 0.84)), result, title)
    return fig


def path_bytes(result, fmt: str = "png", title: str | None = None) -> bytes:
    """The picture of ``result`` as PNG or SVG bytes."""
    return encode(path_figure(result, title), fmt)


def path_picture(result, path: str | Path, title: str | None = None) -> Path:
    """Draw ``result`` from above into ``path`` (``.png`` or ``.svg``); returns the path."""
    return write_picture(path, lambda fmt: path_bytes(result, fmt, title))
