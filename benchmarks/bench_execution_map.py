"""Benchmark for issue 4 (seed 001): execution-map planning cost as scenes grow, and the
four-step table setting on the simulated robot.

Planning: for each (objects, zones) pair a seeded synthetic task -- every object moved from its
start zone to a spot in another zone -- and an observed start state in which a third of the
objects already sit at their final spots, a third are elsewhere in their target zone, the rest
are in their start zone, and one foreign object blocks a target spot in every zone (so all
four planner phases work). ``plan`` is timed over repeated calls (median).

Execution: ``set the table`` from the paper's first start state in the ``kitchen`` world, run
headless through ``sim.runner.run``; the figure is simulated seconds per wall second.

Run: ``python benchmarks/bench_execution_map.py`` (``--quick`` for fewer sizes, ``--no-sim``
to skip the robot). Target (issue 4): 50 objects / 4 zones in < 10 ms; the table setting
>= 10x faster than real time; issue 14: < 5 ms and near-linear growth. ``--before REV`` also
times ``reasoning/execution_map.py`` as it was at git revision REV, loaded beside today's, call
for call in the same run (the two alternate, so load changes hit both), checks that both plan
the same steps, and prints each series' fitted growth exponent and the load average at the
start and the end. Writes ``benchmarks/results/execution_map.json`` (objects -> median
milliseconds, one series per zone count; ``benchmarks/plots.py`` charts it).
"""

from __future__ import annotations

import argparse
import math
import os
import random
import statistics
import subprocess
import sys
import time
import types
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from results_io import machine, write_results  # noqa: E402

from kb.structures import ObjectState, Step, TaskMap, ZoneState  # noqa: E402
from reasoning.execution_map import plan  # noqa: E402

TYPES = ["bowl", "glass", "plate", "cup", "fork", "knife", "spoon", "mug"]


def scene(n_objects: int, n_zones: int, seed: int = 0):
    """A task map and an observed initial state with ``n_objects`` objects in ``n_zones``."""
    rng = random.Random(seed)
    zones = [f"zone{i}" for i in range(n_zones)]
    per = -(-n_objects // n_zones) + 2
    side = max(2, int(per ** 0.5) + 1)
    spots = [(-0.4 + 0.8 * (i % side) / side, -0.4 + 0.8 * (i // side) / side, 0.0)
             for i in range(side * side)]
    start_slot = {z: 0 for z in zones}
    goal_slot = {z: 0 for z in zones}
    steps, final, initial, observed = [], {z: [] for z in zones}, {z: [] for z in zones}, \
        {z: [] for z in zones}
    for i in range(n_objects):
        oid, otype = f"o{i}", TYPES[i % len(TYPES)]
        src = zones[i % n_zones]
        dst = zones[(i + 1) % n_zones] if n_zones > 1 else src
        s_pos = spots[start_slot[src] % len(spots)]
        start_slot[src] += 1
        g_pos = spots[(goal_slot[dst] + len(spots) // 2) % len(spots)]
        goal_slot[dst] += 1
        initial[src].append(ObjectState(oid, otype, s_pos))
        final[dst].append(ObjectState(oid, otype, g_pos))
        steps += [Step("pick", oid, src, s_pos), Step("place", oid, dst, g_pos)]
        r = rng.random()
        if r < 1 / 3:
            observed[dst].append(ObjectState(oid, otype, g_pos))
        elif r < 2 / 3:
            observed[dst].append(ObjectState(oid, otype, (g_pos[0] + 0.5, g_pos[1], 0.0)))
        else:
            observed[src].append(ObjectState(oid, otype, s_pos))
    occupied = {(z, o.pos) for z in zones for o in observed[z]}
    for k, z in enumerate(zones):  # one foreign object on a free target spot per zone
        for o in final[z]:
            if (z, o.pos) not in occupied:
                observed[z].append(ObjectState(f"junk{k}", "box", o.pos))
                break
    tm = TaskMap("bench", steps, {z: ZoneState(v) for z, v in final.items()},
                 {z: ZoneState(v) for z, v in initial.items()})
    return tm, {z: ZoneState(v) for z, v in observed.items()}


def time_plan(n_objects: int, n_zones: int, repeat: int, planners=(plan,)
              ) -> tuple[list[float], int, list[list[float]]]:
    """Median milliseconds of each planner on the scene (calls alternate between them), the
    step count, and every timing; the planners must plan the same steps."""
    tm, observed = scene(n_objects, n_zones)
    extents = {z: (2.0, 2.0) for z in observed}
    maps = [p(tm, observed, extents=extents).to_dict() for p in planners]
    assert all(m == maps[0] for m in maps), f"the planners differ at {n_objects}/{n_zones}"
    times: list[list[float]] = [[] for _ in planners]
    for _ in range(repeat):
        for p, series in zip(planners, times):
            t0 = time.perf_counter()
            p(tm, observed, extents=extents)
            series.append((time.perf_counter() - t0) * 1000)
    return [statistics.median(t) for t in times], len(maps[0]["steps"]), times


def planner_at(rev: str):
    """``plan`` of ``reasoning/execution_map.py`` as it was at git revision ``rev``."""
    root = Path(__file__).resolve().parent.parent
    src = subprocess.run(["git", "show", f"{rev}:reasoning/execution_map.py"], cwd=root,
                         capture_output=True, text=True, check=True).stdout
    name = f"execution_map_at_{rev.replace('/', '_')}"
    module = types.ModuleType(name)
    sys.modules[name] = module  # dataclasses look their module up
    exec(compile(src, f"{rev}:reasoning/execution_map.py", "exec"), module.__dict__)
    return module.plan


def exponent(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of log(ms) on log(objects): 1 linear, 2 quadratic."""
    xs, ys = [math.log(x) for x, _ in points], [math.log(y) for _, y in points]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return (sum((x - mx) * (y - my) for x, y in zip(xs, ys))
            / sum((x - mx) ** 2 for x in xs))


def time_table_setting() -> tuple[float, float, str]:
    from kb import KnowledgeBase, examples
    from sim.runner import run
    with KnowledgeBase.open() as kb:
        kb.save(examples.set_the_table())
        r = run(kb, "set the table", world="kitchen", max_time=300)
    return r.sim_time, r.wall_time, r.status


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-sim", action="store_true")
    ap.add_argument("--before", metavar="REV", help="also time the planner at git revision "
                    "REV, side by side")
    args = ap.parse_args()
    objects = [10, 50, 100] if args.quick else [10, 25, 50, 100, 200, 400, 800]
    zones = [1, 4] if args.quick else [1, 2, 4, 8]
    planners = (plan,) if not args.before else (plan, planner_at(args.before))
    results = {"machine": machine(), "quick": args.quick, "planning": []}
    if args.before:
        results["before"] = {"rev": args.before, "planning": []}
    from service.progress import progress
    heads = [f"{z} zone{'s' if z > 1 else ''}" for z in zones]
    with progress("execution maps", total=len(objects) * len(zones)) as bar:
        bar.print("| objects | " + " | ".join(heads) + " |")
        bar.print("| --- |" + " --- |" * len(zones))
        for n in objects:
            cells = []
            for z in zones:
                repeat = 20 if n <= 100 else 7 if n <= 200 else 3
                ms, nsteps, times = time_plan(n, z, repeat, planners)
                results["planning"].append({"objects": n, "zones": z, "median_ms": ms[0],
                                            "runs": repeat, "steps": nsteps,
                                            "min_ms": min(times[0]), "max_ms": max(times[0])})
                cell = f"{ms[0]:.2f} ms ({nsteps} steps)"
                if args.before:
                    results["before"]["planning"].append({
                        "objects": n, "zones": z, "median_ms": ms[1], "runs": repeat,
                        "steps": nsteps, "min_ms": min(times[1]), "max_ms": max(times[1])})
                    # median (fastest) before -> after: on a loaded machine the fastest call
                    # is the one least interrupted
                    cell = (f"{ms[1]:.2f} ({min(times[1]):.2f}) -> {ms[0]:.2f} "
                            f"({min(times[0]):.2f}) ms")
                cells.append(cell)
                bar.advance(note=f"{n} objects, {z} zones")
            bar.print(f"| {n} | " + " | ".join(cells) + " |")
        series = [("now", results["planning"])]
        if args.before:
            series.insert(0, (f"at {args.before}", results["before"]["planning"]))
        for name, rows in series:
            for stat in ("median_ms", "min_ms"):
                fits = [exponent([(r["objects"], r[stat]) for r in rows
                                  if r["zones"] == z and r["objects"] >= 50]) for z in zones]
                bar.print(f"| fitted exponent of the {stat[:-3]}, 50+ objects ({name}) | "
                          + " | ".join(f"{f:.2f}" for f in fits) + " |")
    results["machine"]["load_1min_at_end"] = os.getloadavg()[0]
    print(f"load average (1 min): {results['machine']['load_1min_at_start']:.2f} at the start, "
          f"{results['machine']['load_1min_at_end']:.2f} at the end")
    if not args.no_sim:
        sim_s, wall_s, status = time_table_setting()
        results["table_setting"] = {"status": status, "sim_s": sim_s, "wall_s": wall_s,
                                    "real_time_factor": sim_s / wall_s}
        print(f"\nset the table (kitchen, 4 steps): {status}, {sim_s:.1f} sim s in "
              f"{wall_s:.1f} wall s = {sim_s / wall_s:.1f}x real time")
    write_results("execution_map", results, merge=True)


if __name__ == "__main__":
    main()
