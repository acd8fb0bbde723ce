"""A task map beside the execution map planned from it (seed 001, figs. 3, 4 and 7).

Two strips of primitives, one box a step, read left to right: the task map as learned from the
demonstration, and below it the execution map the planner made for one observed start
(``reasoning.execution_map.plan``). A step the planner pruned (already achieved) is greyed in the
task map; a step it added (clearing an obstruction, repeating a failed
grasp) is green in the execution map. Under each pruned or added step the planner's reason is
written small. Steps the two strips share are joined by a thin line, so the eye can follow
what the planner kept.
"""

from __future__ import annotations

from pathlib import Path
from textwrap import fill

from matplotlib.patches import FancyBboxPatch

from sim.pictures import figure, save

KEPT, PRUNED, ADDED = "#e8f0f8", "#d9d9d9", "#c3eac3"
BOX_W, BOX_H, GAP = 1.6, 0.62, 0.25


def _box(ax, x, y, step, fill_colour, struck=False):
    ax.add_patch(FancyBboxPatch((x, y), BOX_W, BOX_H, boxstyle="round,pad=0.02,rounding_size=0.08",
                                fc=fill_colour, ec="#556", lw=1))
    ax.text(x + BOX_W / 2, y + BOX_H * 0.64, step.primitive.capitalize(), ha="center",
            va="center", fontsize=10, fontweight="bold",
            color="#777" if struck else "#222")
    ax.text(x + BOX_W / 2, y + BOX_H * 0.28, f"{step.object} @ {step.zone}", ha="center",
            va="center", fontsize=9, color="#777" if struck else "#222")


def plan_figure(task_map, execution_map, title: str | None = None):
    """The picture of ``task_map`` (a :class:`kb.structures.TaskMap`) over ``execution_map``
    (what ``reasoning.execution_map.plan`` returned for it)."""
    pruned = {id(s): why for s, why in execution_map.pruned}
    pruned_eq = [(s, why) for s, why in execution_map.pruned]
    added_eq = [(s, why) for s, why in execution_map.added]
    n = max(len(task_map.steps), len(execution_map.steps), 1)
    width = 1.6 + n * (BOX_W + GAP)
    fig = figure(min(max(width * 1.05, 5.0), 18.0), 3.0)
    ax = fig.add_subplot()
    rows = (("task map", 1.9, task_map.steps), ("execution map", 0.4, execution_map.steps))
    centres: dict[int, list] = {0: [], 1: []}
    for r, (name, y, steps) in enumerate(rows):
        ax.text(1.45, y + BOX_H / 2, name, ha="right", va="center", fontsize=10,
                color="#333", fontstyle="italic")
        for i, st in enumerate(steps):
            x = 1.6 + i * (BOX_W + GAP)
            why = None
            if r == 0:
                why = next((w for s, w in pruned_eq if s == st), pruned.get(id(st)))
                _box(ax, x, y, st, PRUNED if why else KEPT, struck=bool(why))
            else:
                why = next((w for s, w in added_eq if s == st), None)
                _box(ax, x, y, st, ADDED if why else KEPT)
            if why:
                ax.text(x + BOX_W / 2, y - 0.08, fill(str(why), 26), ha="center", va="top",
                        fontsize=7, color="#555")
            centres[r].append((st, x + BOX_W / 2))
    # join the steps both strips hold (same primitive, object and zone), in order
    used = set()
    for st, cx in centres[0]:
        for j, (st2, cx2) in enumerate(centres[1]):
            if j not in used and (st.primitive, st.object, st.zone) == \
                    (st2.primitive, st2.object, st2.zone):
                used.add(j)
                ax.plot([cx, cx2], [1.9, 0.4 + BOX_H], color="#99a", lw=0.8, ls=":")
                break
    ax.set_xlim(0, 1.6 + n * (BOX_W + GAP))
    ax.set_ylim(-0.15, 2.75)
    ax.set_axis_off()
    handles = [FancyBboxPatch((0, 0), 1, 1, fc=c, ec="#556") for c in (KEPT, PRUNED, ADDED)]
    ax.legend(handles, ["kept", "pruned (already so)", "added by the planner"], loc="upper right",
              fontsize=8, ncol=3, frameon=False, bbox_to_anchor=(1.0, 1.04))
    ax.set_title(title or f"{task_map.label}: task map and execution map", loc="left")
    return fig


def plan_picture(task_map, execution_map, path: str | Path, title: str | None = None) -> Path:
    """Write :func:`plan_figure` to ``path`` (``.png`` or ``.svg``); returns the path."""
    return save(plan_figure(task_map, execution_map, title), path)
