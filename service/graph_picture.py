"""Task graphs as pictures: a small SVG writer with a layered layout, no extra dependencies.

Vertices are placed in columns by their breadth-first distance from the graph's entry vertex and
spread vertically within a column; edges are drawn with their weight, thicker when heavier, and
a variable transition (a user-defined property) is dashed. The console and ``taskkb demo`` use
it; SVG opens in any browser.
"""

from __future__ import annotations

from collections import defaultdict, deque
from html import escape
from pathlib import Path

from kb.structures import TaskGraph


def layout(graph: TaskGraph) -> dict[str, tuple[float, float]]:
    succ = defaultdict(list)
    indeg = defaultdict(int)
    for t in graph.transitions:
        succ[t.source].append(t.target)
        indeg[t.target] += 1
    roots = [v for v in graph.vertices if indeg[v] == 0] or graph.vertices[:1]
    level: dict[str, int] = {}
    queue = deque((r, 0) for r in roots)
    while queue:
        v, d = queue.popleft()
        if v in level:
            continue
        level[v] = d
        for w in succ[v]:
            if w not in level:
                queue.append((w, d + 1))
    for v in graph.vertices:  # unreachable ones go last
        level.setdefault(v, max(level.values(), default=0) + 1)
    columns = defaultdict(list)
    for v in graph.vertices:
        columns[level[v]].append(v)
    pos = {}
    for c, names in columns.items():
        for r, v in enumerate(names):
            pos[v] = (100 + 210 * c, 60 + 60 * r + (30 if c % 2 else 0))
    return pos


def graph_svg(graph: TaskGraph, highlight: list[str] | None = None) -> str:
    """An SVG drawing of ``graph``; ``highlight`` (an inferred path) is drawn in colour."""
    pos = layout(graph)
    on_path = set(zip(highlight or [], (highlight or [])[1:]))
    width = max((x for x, _ in pos.values()), default=0) + 140
    height = max((y for _, y in pos.values()), default=0) + 80
    max_w = max((t.weight for t in graph.transitions), default=1)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'font-family="sans-serif" font-size="12">',
           '<defs><marker id="a" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="8" '
           'markerHeight="8" markerUnits="userSpaceOnUse" orient="auto"><path d="M0,0L10,5L0,10z" fill="#555"/></marker>'
           '</defs>',
           f'<text x="10" y="18" font-size="14">task graph "{escape(graph.name)}": '
           f'{len(graph.vertices)} activities, {len(graph.transitions)} transitions, '
           f'{graph.demonstrations} demonstrations</text>']
    for t in graph.transitions:
        (x1, y1), (x2, y2) = pos[t.source], pos[t.target]
        hot = (t.source, t.target) in on_path
        dash = ' stroke-dasharray="5,3"' if any(p.variable for p in t.properties) else ""
        colour = "#d33" if hot else "#555"
        width_px = 1 + 3 * t.weight / max_w
        bend = 25 if x2 <= x1 else 0
        mx, my = (x1 + x2) / 2, (y1 + y2) / 2 - bend
        out.append(f'<path d="M{x1 + 70},{y1} Q{mx},{my} {x2 - 70},{y2}" fill="none" '
                   f'stroke="{colour}" stroke-width="{width_px:.1f}"{dash} '
                   'marker-end="url(#a)"/>')
        out.append(f'<text x="{mx}" y="{my - 4}" fill="{colour}">{t.weight}</text>')
    for v, (x, y) in pos.items():
        fill = "#fde" if highlight and v in highlight else "#eef"
        out.append(f'<rect x="{x - 70}" y="{y - 14}" width="140" height="28" rx="8" '
                   f'fill="{fill}" stroke="#336"/>')
        label = v if len(v) <= 22 else v[:21] + "…"
        out.append(f'<text x="{x}" y="{y + 4}" text-anchor="middle">{escape(label)}</text>')
    out.append("</svg>")
    return "\n".join(out)


def write_graph_svg(graph: TaskGraph, path: Path, highlight: list[str] | None = None) -> Path:
    path.write_text(graph_svg(graph, highlight))
    return path
