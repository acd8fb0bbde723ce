"""How long pictures take (sim/pictures/): a run's path, a framed scene, every seed structure.

    python benchmarks/bench_pictures.py            # 5 draws each, paths of 500 and 5,000 points
    python benchmarks/bench_pictures.py --quick    # 3 draws, 500 points

The path picture is drawn from a synthetic run in the lab (a spiral of N samples, the lab's
places and people), so the figure does not depend on the simulator; the scene picture frames a
480 x 360 image. Results: ``benchmarks/results/pictures.json``; figures in
``docs/performance.md``, "Pictures". Target: a ``POST /run`` with ``"picture": true`` adds at
most 1 s on an idle 2-core machine; a structure picture (the console's Browse tab) at most
0.2 s.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from results_io import machine, median_of, write_results  # noqa: E402


def synthetic_run(points: int):
    """A RunResult in the lab whose path is a spiral of ``points`` samples, 0.1 s apart."""
    from sim.runner import RunResult
    from sim.scenario import scenario_from
    sc = scenario_from({"world": "lab", "people": [{"name": "Kevin", "at": "QRIOs", "from": 10,
                                                    "until": 50}]})
    path = [(0.1 * i, 6 + 4 * (i / points) * math.cos(i / 40),
             5 + 4 * (i / points) * math.sin(i / 40)) for i in range(points)]
    transcript = [{"t": 0.1 * points / 2, "event": "interrupt", "activity": "sound the alert"}]
    return RunResult("success", 0.1 * points, transcript, "spiral", path, sc)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    repeat = 3 if args.quick else 5
    t0 = time.perf_counter()
    import sim.pictures  # noqa: F401  (matplotlib's import, once a process)
    results = {"machine": machine(), "quick": args.quick,
               "import_s": time.perf_counter() - t0, "repeat": repeat}
    from kb import examples
    from sim.pictures.path import path_bytes
    from sim.pictures.scene import scene_bytes
    from sim.pictures.structure import structure_bytes
    from service.progress import progress
    sizes = [500] if args.quick else [500, 5000]
    cases = [(f"path {n} points {fmt}", lambda n=n, fmt=fmt: path_bytes(synthetic_run(n), fmt))
             for n in sizes for fmt in ("png", "svg")]
    rgb = (np.random.default_rng(0).random((360, 480, 3)) * 255).astype(np.uint8)
    cases += [(f"scene 480x360 {fmt}", lambda fmt=fmt: scene_bytes(rgb, fmt, "a scene"))
              for fmt in ("png", "svg")]
    cases += [(f"structure {name} svg", lambda make=make: structure_bytes(make(), "svg"))
              for name, make in examples.ALL.items()]
    rows = []
    with progress("pictures", total=len(cases)) as bar:
        for name, draw in cases:
            draw()  # warm: fonts, the dot binary in the page cache
            med, times = median_of(draw, repeat)
            rows.append({"picture": name, "median_s": med, "min_s": min(times),
                         "max_s": max(times)})
            bar.advance(note=name)
    results["pictures"] = rows
    print(f"import of matplotlib and sim.pictures: {results['import_s']:.2f} s "
          f"(load at start {results['machine']['load_1min_at_start']})")
    print("| picture | median | min | max |\n| --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['picture']} | {r['median_s'] * 1000:.0f} ms | {r['min_s'] * 1000:.0f} ms "
              f"| {r['max_s'] * 1000:.0f} ms |")
    write_results("pictures", results)


if __name__ == "__main__":
    main()
