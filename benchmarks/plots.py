"""Charts of cost against size from the benchmark results, as SVG (no plotting library).

    python benchmarks/plots.py            # reads benchmarks/results/*.json, writes docs/img/bench-*.svg

Each chart is log-log: a straight line of slope 1 is linear growth, flatter is sub-linear. One
line per engine or implementation, the same colours everywhere. Missing results are skipped.
Growth charts (``growth=True``) also draw a dashed slope-1 guide and give each series its fitted
exponent in the legend (the least-squares slope of log cost on log size: 1.0 linear, 2.0
quadratic; n log n shows as a little over 1).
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


def fitted_slope(pts: list[tuple[float, float]]) -> float | None:
    """Least-squares slope of log10(y) on log10(x): the growth exponent of y in x."""
    pts = [(math.log10(x), math.log10(y)) for x, y in pts if x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def growth_word(slope: float) -> str:
    """A name for an exponent, as a reader would say it."""
    for lo, hi, word in ((-0.25, 0.25, "flat"), (0.25, 0.75, "sub-linear"),
                         (0.75, 1.2, "linear"), (1.2, 1.75, "super-linear"),
                         (1.75, 2.3, "quadratic")):
        if lo <= slope < hi:
            return word
    return "super-quadratic" if slope >= 2.3 else "falling"


def slope_label(name: str, pts: list[tuple[float, float]]) -> str:
    """``name: slope 1.02 ≈ linear``, plus the last step's slope when the curve bends."""
    k = fitted_slope(pts)
    if k is None:
        return name
    out = f"{name}: slope {k:.2f} ≈ {growth_word(k)}"
    pts = sorted(p for p in pts if p[0] > 0 and p[1] > 0)
    last = fitted_slope(pts[-2:]) if len(pts) >= 3 else None
    if last is not None and abs(last - k) > 0.15:
        out += f" (last step {last:.2f})"
    return out


def line_chart(title: str, xlabel: str, ylabel: str,
               series: dict[str, list[tuple[float, float]]], width: int = 560,
               height: int = 360, growth: bool = False) -> str:
    """A log-log line chart of ``series`` (name -> [(x, y)]) as SVG text; with ``growth``, a
    dashed slope-1 guide and each series' fitted exponent in its legend entry."""
    points = [p for pts in series.values() for p in pts if p[0] > 0 and p[1] > 0]
    if not points:
        return ""
    if growth:
        series = {slope_label(name, pts): pts for name, pts in series.items()}
        width = max(width, 440 + 7 * max(len(n) for n in series))
    lx = [math.log10(x) for x, _ in points]
    ly = [math.log10(y) for _, y in points]
    x0, x1 = math.floor(min(lx)), math.ceil(max(lx))
    y0, y1 = math.floor(min(ly)), math.ceil(max(ly))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    left, right, top, bottom = 70, (width - 400 if growth else 150), 40, 50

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
    if growth:  # slope-1 guide through the lowest first point, clipped to the plot
        first = min((sorted(p for p in pts if p[0] > 0 and p[1] > 0)[0]
                     for pts in series.values() if any(p[0] > 0 and p[1] > 0 for p in pts)),
                    key=lambda p: p[1])
        gx0, gy0 = first
        gx1 = min(10 ** x1, gx0 * 10 ** (y1 - math.log10(gy0)))
        out.append(f'<path d="M{px(gx0):.1f},{py(gy0):.1f} L{px(gx1):.1f},'
                   f'{py(gy0 * gx1 / gx0):.1f}" stroke="#999" stroke-dasharray="5,4" '
                   'fill="none"/>')
        ly_ = top + 10 + 16 * len(series)
        out.append(f'<line x1="{width - right + 10}" y1="{ly_}" x2="{width - right + 30}" '
                   f'y2="{ly_}" stroke="#999" stroke-dasharray="5,4"/>')
        out.append(f'<text x="{width - right + 35}" y="{ly_ + 4}">slope 1 (linear), '
                   'for reference</text>')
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


def task_graph_charts(data: dict) -> dict[str, str]:
    """Issue 7: task-graph learning and inference against demonstrations learned."""
    rows = data.get("task_graph_growth") or []
    if not rows:
        return {}
    n = [r["demonstrations"] for r in rows]
    series = {"learn all n (total)": [(x, r["learn_total_s"] * 1e3) for x, r in zip(n, rows)],
              "learn one more, at n": [(x, r["learn_per_demo_us"] / 1e3)
                                       for x, r in zip(n, rows)],
              "inference p50": [(x, r["infer_p50_ms"]) for x, r in zip(n, rows)]}
    # the same growth run at an earlier commit, kept for comparison when a change moved it
    ref_path = RESULTS / "task_graph_reference.json"
    if ref_path.exists():
        ref = json.loads(ref_path.read_text())
        at = ref.get("commit", "earlier")
        series[f"learn all n ({at})"] = [
            (r["demonstrations"], r["learn_total_s"] * 1e3) for r in ref.get("rows", [])]
        series[f"learn one more, at n ({at})"] = [
            (r["demonstrations"], r["learn_per_demo_us"] / 1e3) for r in ref.get("rows", [])]
    return {"bench-task-graph.svg": line_chart(
        f"Task graph over {rows[0].get('activities', '?')} activities: cost against size",
        "demonstrations learned", "milliseconds", series, growth=True)}


def execution_map_charts(data: dict) -> dict[str, str]:
    """Issue 4: planning an execution map against objects in the scene, per zone count."""
    series: dict[str, list[tuple[float, float]]] = {}
    for r in data.get("planning") or []:
        name = f"{r['zones']} zone{'s' if r['zones'] > 1 else ''}"
        series.setdefault(name, []).append((r["objects"], r["median_ms"]))
    before = data.get("before") or {}
    for r in before.get("planning") or []:  # bench_execution_map.py --before REV, same run
        name = f"{r['zones']} zone{'s' if r['zones'] > 1 else ''} at {before.get('rev')}"
        series.setdefault(name, []).append((r["objects"], r["median_ms"]))
    chart = line_chart("Execution-map planning: cost against scene size", "objects in the scene",
                       "milliseconds (median)", series, growth=True)
    return {"bench-execution-map.svg": chart} if chart else {}


def network_charts(data: dict) -> dict[str, str]:
    """Issue 5: behavior-network learning against trace length and behaviors; activation."""
    out = {}
    frames = data.get("learning_frames") or []
    if frames:
        b = frames[0]["behaviors"]
        out["bench-networks-frames.svg"] = line_chart(
            f"Behavior-network learning: {b} behaviors, traces at 10 Hz", "frames in the trace",
            "milliseconds (median)",
            {"learn_network": [(r["frames"], r["median_s"] * 1e3) for r in frames]},
            growth=True)
    behaviors = data.get("learning_behaviors") or []
    if behaviors:
        out["bench-networks-behaviors.svg"] = line_chart(
            "Behavior-network learning: 10-minute traces at 10 Hz", "behaviors in the trace",
            "milliseconds (median)",
            {"learn_network": [(r["behaviors"], r["median_s"] * 1e3) for r in behaviors]},
            growth=True)
    act = data.get("activation") or []
    if act:
        out["bench-networks-activation.svg"] = line_chart(
            "Activation spreading: one step against network size", "behaviors in the network",
            "milliseconds (median)",
            {"step (spreading + rule)": [(r["nodes"], r["step_median_ms"]) for r in act],
             "spreading alone": [(r["nodes"], r["spread_median_ms"]) for r in act]},
            growth=True)
    return out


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
    for name, make in (("reasoning.json", reasoning_charts), ("reasoning.json", task_graph_charts),
                       ("store.json", store_charts), ("execution_map.json", execution_map_charts),
                       ("networks.json", network_charts)):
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
