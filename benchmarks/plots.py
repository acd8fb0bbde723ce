"""Charts of cost against size from the benchmark results, as SVG (no plotting library).

    python benchmarks/plots.py            # reads benchmarks/results/*.json, writes docs/img/bench-*.svg

Each chart is log-log: a straight line of slope 1 is linear growth, flatter is sub-linear. One
line per engine or implementation, the same colours everywhere. Missing results are skipped.
"""

from __future__ import annotations

import json
import math
import sys
from html import escape
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
OUT = ROOT / "docs" / "img"
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]


def line_chart(title: str, xlabel: str, ylabel: str,
               series: dict[str, list[tuple[float, float]]], width: int = 560,
               height: int = 360) -> str:
    """A log-log line chart of ``series`` (name -> [(x, y)]) as SVG text."""
    points = [p for pts in series.values() for p in pts if p[0] > 0 and p[1] > 0]
    if not points:
        return ""
    lx = [math.log10(x) for x, _ in points]
    ly = [math.log10(y) for _, y in points]
    x0, x1 = math.floor(min(lx)), math.ceil(max(lx))
    y0, y1 = math.floor(min(ly)), math.ceil(max(ly))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    left, right, top, bottom = 70, 150, 40, 50

    def px(x: float) -> float:
        return left + (math.log10(x) - x0) / (x1 - x0) * (width - left - right)

    def py(y: float) -> float:
        return height - bottom - (math.log10(y) - y0) / (y1 - y0) * (height - top - bottom)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           'font-family="sans-serif" font-size="11">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="20" font-size="13">{escape(title)}</text>']
    for e in range(x0, x1 + 1):
        x = left + (e - x0) / (x1 - x0) * (width - left - right)
        out.append(f'<line x1="{x}" y1="{top}" x2="{x}" y2="{height - bottom}" stroke="#eee"/>')
        out.append(f'<text x="{x}" y="{height - bottom + 15}" text-anchor="middle">'
                   f'{_tick(10 ** e)}</text>')
    for e in range(y0, y1 + 1):
        y = height - bottom - (e - y0) / (y1 - y0) * (height - top - bottom)
        out.append(f'<line x1="{left}" y1="{y}" x2="{width - right}" y2="{y}" stroke="#eee"/>')
        out.append(f'<text x="{left - 5}" y="{y + 4}" text-anchor="end">{_tick(10 ** e)}</text>')
    out.append(f'<text x="{(left + width - right) / 2}" y="{height - 12}" '
               f'text-anchor="middle">{escape(xlabel)}</text>')
    out.append(f'<text x="14" y="{(top + height - bottom) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 14 {(top + height - bottom) / 2})">{escape(ylabel)}</text>')
    for i, (name, pts) in enumerate(series.items()):
        pts = sorted(p for p in pts if p[0] > 0 and p[1] > 0)
        if not pts:
            continue
        c = COLORS[i % len(COLORS)]
        path = " ".join(f"{'M' if j == 0 else 'L'}{px(x):.1f},{py(y):.1f}"
                        for j, (x, y) in enumerate(pts))
        out.append(f'<path d="{path}" fill="none" stroke="{c}" stroke-width="2"/>')
        for x, y in pts:
            out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{c}"/>')
        ly_ = top + 10 + 16 * i
        out.append(f'<line x1="{width - right + 10}" y1="{ly_}" x2="{width - right + 30}" '
                   f'y2="{ly_}" stroke="{c}" stroke-width="2"/>')
        out.append(f'<text x="{width - right + 35}" y="{ly_ + 4}">{escape(name)}</text>')
    out.append("</svg>")
    return "\n".join(out)


def _tick(v: float) -> str:
    for unit, scale in (("M", 1e6), ("k", 1e3)):
        if v >= scale:
            return f"{v / scale:g}{unit}"
    return f"{v:g}"


def reasoning_charts(data: dict) -> dict[str, str]:
    sim = data.get("similarity") or []
    series = {"ours": [(r["classes"], r["ours_us"]) for r in sim],
              "parent walk": [(r["classes"], r["walk_us"]) for r in sim],
              "networkx LCA": [(r["classes"], r["networkx_lca_us"]) for r in sim]}
    return {"bench-wu-palmer.svg": line_chart("Wu-Palmer: one query", "classes in the taxonomy",
                                              "microseconds", series)}


def store_charts(data: dict) -> dict[str, str]:
    sizes = data.get("sizes") or {}
    out = {}
    for query, title in (("label", "label lookup"), ("two_hop", "two-hop join"),
                         ("path_join", "subClassOf* join for one task")):
        series: dict[str, list[tuple[float, float]]] = {}
        for n, res in sizes.items():
            for engine, figures in (res.get("engines") or {}).items():
                q = figures.get(query) or {}
                if q.get("median_s"):
                    series.setdefault(engine, []).append((float(n), q["median_s"] * 1e6))
        chart = line_chart(f"SPARQL {title}", "stored tasks", "microseconds", series)
        if chart:
            out[f"bench-store-{query}.svg"] = chart
    return out


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in (("reasoning.json", reasoning_charts), ("store.json", store_charts)):
        path = RESULTS / name
        if not path.exists():
            continue
        for fname, svg in make(json.loads(path.read_text())).items():
            (OUT / fname).write_text(svg)
            written.append(OUT / fname)
    for w in written:
        print(f"wrote {w.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
