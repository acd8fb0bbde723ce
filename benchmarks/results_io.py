"""What every growth benchmark writes: the machine it ran on and its results as JSON.

    from results_io import machine, write_results, median_of
    write_results("networks", {"learning_frames": [...]})   # -> benchmarks/results/networks.json

``merge=True`` keeps the keys of an earlier run that this run did not measure (a benchmark run
with only some of its parts must not erase the others' figures).
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any, Callable

RESULTS = Path(__file__).resolve().parent / "results"


def cpu_model(default: str | None = None) -> str:
    """The CPU's model name from /proc/cpuinfo (``default``, else platform's, elsewhere)."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return default if default is not None else platform.processor()


def machine() -> dict[str, Any]:
    """The machine as the docs name it: cores, CPU model, Python, load when the run began."""
    cpu = cpu_model()
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = None
    return {"nproc": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "platform": platform.platform(), "load_1min_at_start": load,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}


def median_of(fn: Callable[[], Any], repeat: int) -> tuple[float, list[float]]:
    """The median wall time of ``repeat`` calls of ``fn`` and every timing (seconds)."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), times


def write_results(name: str, data: dict[str, Any], merge: bool = False) -> Path:
    """Write ``benchmarks/results/<name>.json``; with ``merge``, over the previous file's keys."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.json"
    out: dict[str, Any] = {}
    if merge and path.exists():
        try:
            out = json.loads(path.read_text())
        except ValueError:  # a half-written file from an interrupted run: start afresh
            out = {}
    out.update(data)
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path.relative_to(RESULTS.parent.parent)}", flush=True)
    return path
