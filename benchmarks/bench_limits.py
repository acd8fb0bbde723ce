"""Benchmark for issue 14 item 6: what a structure at the size limits costs to save, load and
delete, and how much room it takes in the KB directory.

Through the real service (``service.app.create_app`` over a KB directory, its store process,
FastAPI's TestClient): for each kind of structure a client sends, one at the limits of
``service/limits.py`` and one at half of them, ``POST`` (learning and saving), ``GET`` (the
stored structure read back, what ``GET /activities/{label}`` answers), ``DELETE``; the triples
the structure holds (one ``COUNT`` over its named graph) and the growth of the KB directory
on disk after the save (``du``: RocksDB's log and tables, so a few KB of noise). Each is
repeated (``--repeat``, default 3) and the median reported, in wall time and in CPU time (this
process, which runs the app, plus the store process, from /proc): on the shared 2-core
machine the wall time is mostly waiting for a core, the CPU time is what the work costs. Last, the issue's own case: a
20,000-object snapshot, now refused, and how long the refusal takes.

Run: ``python benchmarks/bench_limits.py`` (about a minute on an idle machine). Writes
``benchmarks/results/limits.json``; figures in ``docs/service.md`` ("Limits of the
structures") and ``docs/performance.md``.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from results_io import machine, write_results  # noqa: E402

from service import limits  # noqa: E402
from tests.service.test_limits import CYCLE, moved, objects, sequence_trace  # noqa: E402

TOKEN = "bench"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
JSON = {**AUTH, "Content-Type": "application/json"}


def taskmap_wide(share: float) -> list:
    """Two snapshots of a full zone state (two zones), every object moved: the most steps
    and the largest initial and final states (at ``share`` of the limits)."""
    per = int(limits.MAX_STATE_OBJECTS * share) // 2
    first = {"table": {"pose": [2.0, 0.0, 0.0], "objects": objects(per, "t")},
             "sink": {"pose": [0.0, 2.0, 1.57], "objects": objects(per, "s")}}
    return [first, moved(moved(first, "table", per, 0.2), "sink", per, 0.2)]


def taskmap_long(share: float) -> list:
    """The most snapshots, with the most objects in all; one object moves each time."""
    n = int(limits.MAX_SNAPSHOTS * share)
    per = limits.MAX_DEMONSTRATION_OBJECTS // limits.MAX_SNAPSHOTS
    snaps = [{"table": {"objects": objects(per)}}]
    for k in range(1, n):
        snap = copy.deepcopy(snaps[-1])
        o = snap["table"]["objects"][k % per]
        o["pos"][1] = 0.1 if o["pos"][1] == 0.0 else 0.0
        snaps.append(snap)
    return snaps


def network(share: float) -> dict:
    return sequence_trace(int(limits.MAX_NETWORK_NODES * share),
                          int(limits.MAX_TRACE_FRAMES * share))


def demonstration(share: float) -> list:
    return [copy.deepcopy(CYCLE[i % len(CYCLE)])
            for i in range(int(limits.MAX_DEMONSTRATION_STEPS * share))]


def du(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def triples_in(client, iri: str) -> int:
    q = f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{iri}> {{ ?s ?p ?o }} }}"
    r = client.get("/sparql", params={"query": q},
                   headers={"Accept": "application/sparql-results+json"})
    return int(r.json()["results"]["bindings"][0]["n"]["value"])


class Clock:
    """Wall and CPU seconds of a block: CPU of this process and of the store process."""

    def __init__(self, store_pid: int | None) -> None:
        self.store_pid = store_pid

    def cpu(self) -> float:
        t = os.times()
        own = t.user + t.system
        if self.store_pid is None:
            return own
        with open(f"/proc/{self.store_pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return own + (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def __enter__(self):
        self.wall, self.cpu0 = time.perf_counter(), self.cpu()
        return self

    def __exit__(self, *exc) -> None:
        self.wall = time.perf_counter() - self.wall
        self.used = self.cpu() - self.cpu0


def measure(client, kb_dir: Path, kind: str, share: float, repeat: int, clock: Clock) -> dict:
    """Median seconds (wall, CPU) of POST, GET and DELETE of one structure, its triples and
    disk growth."""
    saves, loads, deletes, growth, triples = [], [], [], [], 0
    for k in range(repeat):
        label = f"{kind} {share:g} {k}"
        if kind == "task map (wide)":
            post = ("/taskmaps", {"label": label, "snapshots": taskmap_wide(share)})
        elif kind == "task map (long)":
            post = ("/taskmaps", {"label": label, "snapshots": taskmap_long(share)})
        elif kind == "behavior network":
            post = ("/networks", {"label": label, "trace": network(share)})
        else:
            post = (f"/graphs/{label}/demonstrations", {"steps": demonstration(share)})
        before = du(kb_dir)
        body = json.dumps(post[1])
        with clock as c:
            r = client.post(post[0], content=body, headers=JSON)
        saves.append((c.wall, c.used))
        assert r.status_code == 200, r.text[:300]
        growth.append(du(kb_dir) - before)
        if kind == "task graph":
            iri = next(g["iri"] for g in client.get("/graphs").json() if g["name"] == label)
            get, delete = (f"/graphs/{label}", ("/store", {"graph": iri}))
        else:
            iri = next(a["iri"] for a in client.get("/activities").json() if a["label"] == label)
            get, delete = (f"/activities/{label}", (f"/activities/{label}", None))
        triples = triples_in(client, iri)
        with clock as c:
            assert client.get(get).status_code == 200
        loads.append((c.wall, c.used))
        with clock as c:
            r = client.delete(delete[0], params=delete[1], headers=AUTH)
        deletes.append((c.wall, c.used))
        assert r.status_code in (200, 204), r.text[:200]
    out = {"kind": kind, "share": share, "triples": triples,
           "disk_bytes": statistics.median(growth), "body_bytes": len(body)}
    for name, series in (("save", saves), ("load", loads), ("delete", deletes)):
        out[f"{name}_s"] = statistics.median(w for w, _ in series)
        out[f"{name}_cpu_s"] = statistics.median(u for _, u in series)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from fastapi.testclient import TestClient

    from service.app import create_app
    results = {"machine": machine(), "limits": {k: v for k, (v, _) in limits.LIMITS.items()},
               "structures": []}
    with tempfile.TemporaryDirectory() as tmp:
        kb_dir = Path(tmp) / "kb"
        with TestClient(create_app(kb_dir, token=TOKEN)) as client:
            owner = getattr(client.app.state.kb, "_owner", None)
            proc = getattr(owner, "proc", None)
            clock = Clock(proc.pid if proc is not None else None)
            print("| structure | share of the limits | triples | POST | GET | DELETE | on disk "
                  "| bytes a triple |")
            print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
            for kind in ("task map (wide)", "task map (long)", "behavior network",
                         "task graph"):
                for share in (0.5, 1.0):
                    row = measure(client, kb_dir, kind, share, args.repeat, clock)
                    results["structures"].append(row)
                    cells = " | ".join(f"{row[f'{op}_s'] * 1000:.0f} ms "
                                       f"({row[f'{op}_cpu_s'] * 1000:.0f} ms CPU)"
                                       for op in ("save", "load", "delete"))
                    print(f"| {kind} | {share:.0%} | {row['triples']:,} | {cells} | "
                          f"{row['disk_bytes'] / 1e6:.2f} MB "
                          f"| {row['disk_bytes'] / max(1, row['triples']):.0f} |")
            # the case: one snapshot of 20,000 objects (in 200 zones of 100)
            huge = {f"z{k}": {"objects": objects(100, f"z{k}o")} for k in range(200)}
            body = json.dumps({"label": "huge", "snapshots": [huge, huge]})
            with clock as c:
                r = client.post("/taskmaps", content=body, headers=JSON)
            took = c.wall
            results["refused_20000"] = {"status": r.status_code, "seconds": took,
                                        "detail": r.json()["detail"][:200]}
            print(f"\n20,000-object snapshot: {r.status_code} in {took * 1000:.0f} ms: "
                  f"{r.json()['detail'][:160]}")
    results["machine"]["load_1min_at_end"] = os.getloadavg()[0]
    print(f"load average (1 min): {results['machine']['load_1min_at_start']:.2f} at the start, "
          f"{results['machine']['load_1min_at_end']:.2f} at the end")
    write_results("limits", results)


if __name__ == "__main__":
    main()
