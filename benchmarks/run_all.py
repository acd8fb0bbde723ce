"""Run every benchmark in one go, then draw the charts.

    python benchmarks/run_all.py           # the full runs (the better part of an hour on 2 cores)
    python benchmarks/run_all.py --quick   # small sizes: a few minutes

Each benchmark runs as its own process (so one cannot distort another's memory figures),
one after the other (so they do not compete for the CPU); its output goes to the terminal,
under a progress bar of the benchmarks (plain ``benchmarks: 3/7 ...`` lines off a terminal:
``service/progress.py``), and its results to ``benchmarks/results/``. A benchmark that fails is reported and the others
still run; the exit status is 1 if any failed. Last, ``plots.py`` redraws every chart from the
results (``docs/img/bench-*.svg``: the store and Wu-Palmer comparisons, and the growth charts
of task-graph learning and inference, execution-map planning and behavior-network learning
and activation, each with its fitted exponent).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # service.progress, when run from a checkout

#: script -> (arguments of the full run, arguments of the quick run)
BENCHMARKS = {
    "bench_store.py": ([], ["--quick"]),
    "bench_reasoning.py": ([], ["--quick"]),
    "bench_dialog.py": ([], ["--sizes", "0,1000", "--repeat", "1"]),
    "bench_execution_map.py": ([], ["--quick"]),
    "bench_limits.py": ([], ["--repeat", "1"]),
    "bench_networks.py": ([], ["--quick"]),
    "bench_sim.py": ([], ["--quick"]),
    "bench_http.py": ([], ["--quick"]),
    "bench_validation.py": ([], ["--quick"]),
    "bench_pictures.py": ([], ["--quick"]),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes, a few minutes")
    ap.add_argument("--only", help="comma-separated script names to run")
    args = ap.parse_args(argv)
    only = set(args.only.split(",")) if args.only else None
    failed, timings = [], []
    chosen = [(script, runs) for script, runs in BENCHMARKS.items()
              if not only or script in only or script.removesuffix(".py") in only]
    from service.progress import progress
    with progress("benchmarks", total=len(chosen)) as bar:
        for script, (full, quick) in chosen:
            cmd = [sys.executable, str(HERE / script), *(quick if args.quick else full)]
            bar.update(bar.done, note=script)
            bar.print(f"\n=== {script} {' '.join(cmd[2:])}")
            t = time.perf_counter()
            # the benchmark's lines go through the bar, so they print above it
            with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, bufsize=1) as child:
                for line in child.stdout:
                    bar.print(line.rstrip("\n"))
            code = child.returncode
            timings.append((script, time.perf_counter() - t, code))
            if code != 0:
                failed.append(script)
            bar.advance()
    subprocess.call([sys.executable, str(HERE / "plots.py")])
    print("\n=== summary")
    for script, seconds, code in timings:
        print(f"{script:<26} {'ok' if code == 0 else f'FAILED ({code})':<12} {seconds:7.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
