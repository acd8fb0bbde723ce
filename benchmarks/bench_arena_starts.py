"""Networks that find their targets (issue #14 item 4): behavior networks run from seeded
random start poses in the arena, the success rate and the mean sim time.

    python benchmarks/bench_arena_starts.py                  # 20 starts for each network
    python benchmarks/bench_arena_starts.py --starts 5 --only fig5
    python benchmarks/bench_arena_starts.py --append docs/performance.md

The networks: the fig. 5 network of ``kb/examples.py`` (``deliver_the_box()``) run as
``POST /run`` runs it (:func:`sim.runner.run`) in the built-in ``arena``; the delivery network
a simulated human teaches (``sim.human_teacher.human_teaches``, fig. 4) in the same arena; and the
visiting-targets network (fig. 6, human-taught) in the built-in ``visiting`` world. Start
poses are uniform over the arena floor (0.8 m from the walls, 1 m from every post and the
box's stand), with a uniform heading, from ``random.Random(seed)``; the first target is "out
of view" when it is outside the camera's 90 degree field of view or farther than its 3 m.
Targets: each network succeeds from at least 18 of 20 starts. Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import math
import platform
import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from results_io import machine, write_results  # noqa: E402

from kb import examples  # noqa: E402
from sim.human_teacher import delivery_script, human_teaches, visiting_script  # noqa: E402
from sim.goal_behaviors import CAMERA_HALF_FOV, CAMERA_RANGE  # noqa: E402
from sim.runner import run  # noqa: E402
from sim.worlds import arena, get  # noqa: E402


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def start_poses(world: dict, n: int, seed: int = 0) -> list[tuple[float, float, float]]:
    """``n`` start poses on the arena floor, clear of the posts and props."""
    rng = random.Random(seed)
    posts = [t["at"] for t in world["targets"]] + [p[2][:2] for p in arena.PROPS]
    out = []
    while len(out) < n:
        x, y = rng.uniform(0.8, arena.W - 0.8), rng.uniform(0.8, arena.H - 0.8)
        if all(math.dist((x, y), p) >= 1.0 for p in posts):
            out.append((round(x, 2), round(y, 2), round(rng.uniform(-math.pi, math.pi), 3)))
    return out


def out_of_view(pose, target_xy) -> bool:
    x, y, yaw = pose
    b = math.atan2(target_xy[1] - y, target_xy[0] - x) - yaw
    b = (b + math.pi) % (2 * math.pi) - math.pi
    return abs(b) > CAMERA_HALF_FOV or math.dist((x, y), target_xy) > CAMERA_RANGE


def first_target(network, world: dict):
    first = min((n for n in network.nodes if n.behavior.startswith("Track(")),
                key=lambda n: n.interval[0])
    name = first.behavior[len("Track("):-1]
    return next(t["at"] for t in world["targets"] if t["name"] == name)


def trial(name: str, network, world_name: str, poses, max_time: float) -> dict:
    from kb import KnowledgeBase
    world = get(world_name)
    first = first_target(network, world)
    rows = []
    with KnowledgeBase.open(None) as kb:
        kb.save(network)
        for i, pose in enumerate(poses):
            scenario = {"world": world_name, "robot": {"at": list(pose[:2]), "yaw": pose[2]},
                        "seed": i}
            wall = time.perf_counter()
            r = run(kb, network.label, scenario, max_time)
            rows.append({"pose": pose, "status": r.status, "sim_time": round(r.sim_time, 1),
                         "reason": r.reason, "hidden": out_of_view(pose, first),
                         "wall": round(time.perf_counter() - wall, 1)})
            log(f"{name} {i + 1}/{len(poses)} {pose}: {r.status} {r.sim_time:.0f} s"
                + (f" ({r.reason})" if r.reason else ""))
    ok = [r for r in rows if r["status"] == "success"]
    return {"name": name, "runs": rows, "success": len(ok), "n": len(rows),
            "hidden": sum(r["hidden"] for r in rows),
            "hidden_success": sum(r["hidden"] for r in ok),
            "mean_time": round(statistics.mean(r["sim_time"] for r in ok), 1) if ok else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-time", type=float, default=240.0)
    ap.add_argument("--only", choices=("fig5", "delivery", "visiting"), action="append")
    ap.add_argument("--append", type=Path)
    args = ap.parse_args()
    which = args.only or ["fig5", "delivery", "visiting"]
    results = {"machine": machine(), "starts": args.starts, "seed": args.seed}
    lines = ["| network | world | success | first target out of view (succeeded) | mean sim "
             "time of a success | target |", "| --- | --- | --- | --- | --- | --- |"]
    for name in which:
        if name == "fig5":
            net, world = examples.deliver_the_box(), "arena"
        elif name == "delivery":
            net, world = human_teaches(arena.SCENARIO, delivery_script(),
                                       "deliver the box (learned)").network, "arena"
        else:
            net, world = human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                                       visiting_script(), "visit the targets",
                                       props=False).network, "visiting"
        poses = start_poses(get(world), args.starts, args.seed)
        res = trial(name, net, world, poses, args.max_time)
        results[name] = res
        lines.append(f"| {name} ({net.label}) | {world} | {res['success']} of {res['n']} | "
                     f"{res['hidden']} ({res['hidden_success']}) | {res['mean_time']} s | "
                     ">= 18 of 20 |")
        fails = [r for r in res["runs"] if r["status"] != "success"]
        for r in fails:
            lines.append(f"|  - start {r['pose']} | | {r['status']} | | | {r['reason']} |")
    write_results("arena_starts", results, merge=True)
    text = "\n".join(lines)
    print(text)
    if args.append:
        with open(args.append, "a") as fh:
            fh.write(f"\n## Networks from random start poses -- benchmarks/bench_arena_starts.py"
                     f"\n\n{time.strftime('%Y-%m-%d')}, {platform.machine()}; `python "
                     f"benchmarks/bench_arena_starts.py --starts {args.starts}`.\n\n"
                     + text + "\n")


if __name__ == "__main__":
    main()
