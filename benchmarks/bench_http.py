"""HTTP benchmark for issue 6: requests/s and latency of the service under a bounded load.

What runs: a KB with ``--tasks`` dialog-trained tasks (the generator of ``bench_store.py``, bulk
written in one transaction) plus the seed cases, served by a real ``taskkb serve`` process on
127.0.0.1 (uvicorn, one worker); this process is the load generator. For each endpoint

* ``GET /health``                         (the floor: no KB access)
* ``GET /similarity?a=Sweep&b=Wipe``      (Wu-Palmer over the TBox, seed 003 eq. 1)
* ``GET /repertoire?q=...``               (label lookup across every stored activity)
* ``GET /sparql?query=SELECT ... label``  (a label lookup, a different label each request)
* ``GET /sparql?query=SELECT ... items``  (a two-hop join: the items of one task)

it sends ``--count`` requests (at most ``--seconds`` s) over ``--concurrency`` keep-alive
connections (one thread each, raw HTTP/1.1 on a socket so the client costs microseconds, not
the server's milliseconds), after a short warm-up, and reports requests/s (completed / wall
time) and latency percentiles. Every answer is checked (status 200 and a non-empty body), so a
fast error does not count as speed. Concurrency 1 gives the latency a lone client sees; the
higher one gives throughput. Last, a runaway SELECT (a cross product of the store) is sent
while ``/health`` is timed: it must be cut off at the server's limit (503) while the health
checks keep answering.

Targets (issue 6): ``/similarity`` and ``/repertoire`` >= 1,000 requests/s; a simple SPARQL
SELECT p50 < 10 ms on a 100k-task KB. The Oxigraph-backend column of the issue waits for the
remote backend (issue 6 part 4, not built).

Run: ``python benchmarks/bench_http.py`` (100k tasks: ~1 min to build the KB, ~2 min of load)
or ``--quick`` (2,000 tasks, smaller counts; a smoke run). Writes ``benchmarks/results/http.json``
and prints a Markdown table. Loopback only; the server is stopped however the run ends.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from urllib.parse import quote

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for p in (str(ROOT), str(HERE)):
    if p not in sys.path:  # run from a checkout without installing
        sys.path.insert(0, p)

TOKEN = "bench-token"
RUNAWAY_LIMIT = 2.0  # the server's --sparql-timeout in this benchmark
RUNAWAY = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }"


# ------------------------------------------------------------------ the KB and the server
def build_kb(path: Path, tasks: int, say) -> dict:
    from bench_store import make_task

    from kb import KnowledgeBase, examples
    from kb.codec import encode
    started = time.perf_counter()
    with KnowledgeBase.open(path) as kb:
        for make in examples.ALL.values():
            kb.save(make())
        step = max(1, tasks // 10)
        with kb._write():  # one transaction for the bulk load (kb.save commits per task)
            for i in range(tasks):
                _root, triples = encode(make_task(i), kb.class_iri)
                kb._insert(triples)
                if (i + 1) % step == 0:
                    say(f"  built {i + 1:,}/{tasks:,} tasks")
        triples = kb.triple_count()
    return {"tasks": tasks, "triples": triples, "build_s": time.perf_counter() - started,
            "kb_mb": path.stat().st_size / 1e6}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``taskkb serve`` on a free loopback port, stopped on exit."""

    def __init__(self, kb_path: Path, log: Path) -> None:
        self.port = free_port()
        self.log = open(log, "wb")
        env = {k: v for k, v in os.environ.items() if k != "TASKKB_TOKEN"}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "service.cli", "serve", "--kb", str(kb_path), "--port",
             str(self.port), "--token", TOKEN, "--sparql-timeout", str(RUNAWAY_LIMIT)],
            stdout=self.log, stderr=subprocess.STDOUT,
            env=env, cwd=ROOT)

    def wait_ready(self, limit: float = 180) -> None:
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise SystemExit(f"taskkb serve exited with {self.proc.returncode}")
            try:
                conn = Connection(self.port)
                status, _ = conn.get("/health")
                conn.close()
                if status == 200:
                    return
            except OSError:
                pass
            try:
                self.proc.wait(timeout=0.2)
            except subprocess.TimeoutExpired:
                pass
        raise SystemExit("taskkb serve did not answer /health in time")

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


# ------------------------------------------------------------------ the load generator
class Connection:
    """One keep-alive HTTP/1.1 connection; ``get`` answers (status, body)."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=60)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = b""

    def _fill(self) -> None:
        chunk = self.sock.recv(1 << 16)
        if not chunk:
            raise OSError("connection closed by the server")
        self.buf += chunk

    def get(self, target: str) -> tuple[int, bytes]:
        self.sock.sendall(f"GET {target} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
        while b"\r\n\r\n" not in self.buf:
            self._fill()
        head, _, rest = self.buf.partition(b"\r\n\r\n")
        self.buf = rest
        length = 0
        for line in head.split(b"\r\n")[1:]:
            name, _, value = line.partition(b":")
            if name.strip().lower() == b"content-length":
                length = int(value)
        while len(self.buf) < length:
            self._fill()
        body, self.buf = self.buf[:length], self.buf[length:]
        return int(head[9:12]), body

    def close(self) -> None:
        self.sock.close()


def load(port: int, targets, count: int, seconds: float, concurrency: int) -> dict:
    """``count`` requests (at most ``seconds``) over ``concurrency`` connections."""
    lock = threading.Lock()
    issued = [0]
    latencies: list[float] = []
    failures: list[str] = []
    deadline = time.monotonic() + seconds

    def worker() -> None:
        conn = Connection(port)
        mine = []
        try:
            while True:
                with lock:
                    n = issued[0]
                    if n >= count or time.monotonic() > deadline or failures:
                        break
                    issued[0] += 1
                target = targets(n)
                t = time.perf_counter()
                status, body = conn.get(target)
                mine.append(time.perf_counter() - t)
                if status != 200 or not body:
                    with lock:
                        failures.append(f"{target}: {status} {body[:200]!r}")
        finally:
            conn.close()
            with lock:
                latencies.extend(mine)

    threads = [threading.Thread(target=worker) for _ in range(concurrency)]
    started = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - started
    if failures:
        raise SystemExit(f"a request failed: {failures[0]}")
    ms = sorted(x * 1e3 for x in latencies)

    def pct(p: float) -> float:
        return ms[min(len(ms) - 1, int(p / 100 * len(ms)))]

    return {"requests": len(ms), "wall_s": wall, "rps": len(ms) / wall,
            "p50_ms": statistics.median(ms), "p90_ms": pct(90), "p99_ms": pct(99),
            "max_ms": ms[-1], "concurrency": concurrency, "cut_by_time": len(ms) < count}


def endpoints(tasks: int) -> dict:
    def spread(n: int) -> int:
        return (n * 7919 + 13) % tasks

    label = "SELECT ?t WHERE {{ ?t rdfs:label \"task {}\" }}"
    items = "SELECT ?i WHERE {{ ?t rdfs:label \"task {}\" ; tk:hasItem ?i }}"
    return {
        "GET /health": lambda n: "/health",
        "GET /similarity": lambda n: "/similarity?a=Sweep&b=Wipe",
        "GET /repertoire": lambda n: "/repertoire?q=" + quote("patrol the lab"),
        "SPARQL SELECT label lookup": lambda n: "/sparql?query=" + quote(label.format(spread(n))),
        "SPARQL SELECT two-hop join": lambda n: "/sparql?query=" + quote(items.format(spread(n))),
    }


def runaway(port: int) -> dict:
    """A runaway SELECT (a triple cross product of the store) and /health while it runs."""
    answer: dict = {}

    def send() -> None:
        conn = Connection(port)
        t = time.perf_counter()
        status, body = conn.get("/sparql?query=" + quote(RUNAWAY))
        answer.update(status=status, took_s=time.perf_counter() - t, detail=body[:120].decode())
        conn.close()

    thread = threading.Thread(target=send)
    thread.start()
    health = load(port, lambda n: "/health", 1_000_000, RUNAWAY_LIMIT * 0.9, 1)
    thread.join()
    return {"limit_s": RUNAWAY_LIMIT, **answer, "health_during": health}


# ------------------------------------------------------------------ report
def machine() -> dict:
    try:
        load1 = os.getloadavg()[0]
    except OSError:
        load1 = None
    return {"python": platform.python_version(), "cpus": os.cpu_count(), "loadavg_1min": load1,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}


def markdown(res: dict) -> str:
    kb = res["kb"]
    lines = [f"KB: {kb['tasks']:,} tasks + the seed cases, {kb['triples']:,} triples, "
             f"{kb['kb_mb']:.0f} MB (built in {kb['build_s']:.0f} s). Server: `taskkb serve`, "
             "uvicorn, one worker; load from a second process on 127.0.0.1, keep-alive "
             "connections.", "",
             "| endpoint | connections | requests | requests/s | p50 ms | p90 ms | p99 ms |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for name, runs in res["endpoints"].items():
        for r in runs:
            cut = " (time bound)" if r["cut_by_time"] else ""
            lines.append(f"| {name} | {r['concurrency']} | {r['requests']:,}{cut} | "
                         f"{r['rps']:,.0f} | {r['p50_ms']:.2f} | {r['p90_ms']:.2f} | "
                         f"{r['p99_ms']:.2f} |")
    r = res.get("runaway")
    if r:
        h = r["health_during"]
        lines += ["", f"A runaway SELECT (a cross product of the store, limit {r['limit_s']:g} s): "
                  f"answered {r['status']} after {r['took_s']:.2f} s; meanwhile `GET /health` "
                  f"answered {h['requests']:,} requests, p50 {h['p50_ms']:.2f} ms, "
                  f"p99 {h['p99_ms']:.2f} ms, max {h['max_ms']:.1f} ms."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", type=int, default=100_000, help="stored tasks (default 100000)")
    ap.add_argument("--count", type=int, default=3000, help="requests per run (default 3000)")
    ap.add_argument("--seconds", type=float, default=15.0, help="time bound per run (15 s)")
    ap.add_argument("--concurrency", default="1,8", help="connections per run (default 1,8)")
    ap.add_argument("--quick", action="store_true", help="2,000 tasks, 500 requests a run")
    ap.add_argument("--output", type=Path, default=HERE / "results" / "http.json")
    args = ap.parse_args(argv)
    if args.quick:
        args.tasks, args.count, args.seconds = 2000, 500, 5.0
    levels = [int(c) for c in args.concurrency.split(",") if c.strip()]
    if args.tasks < 1 or args.count < 1 or not levels or min(levels) < 1:
        ap.error("--tasks, --count and every --concurrency must be at least 1")

    def say(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    work = Path(tempfile.mkdtemp(prefix="taskkb-bench-http-"))
    server = None
    try:
        say(f"building a KB with {args.tasks:,} tasks in {work} ...")
        info = build_kb(work / "kb.sqlite3", args.tasks, say)
        say(f"  {info['triples']:,} triples, {info['kb_mb']:.0f} MB, {info['build_s']:.1f} s")
        server = Server(work / "kb.sqlite3", work / "serve.log")
        server.wait_ready()
        say(f"taskkb serve on 127.0.0.1:{server.port}")
        results = {}
        for name, targets in endpoints(args.tasks).items():
            load(server.port, targets, 50, 10, 1)  # warm-up: caches, prepared queries
            runs = []
            for c in levels:
                r = load(server.port, targets, args.count, args.seconds, c)
                say(f"  {name:30s} c={c}: {r['rps']:7,.0f} req/s  p50 {r['p50_ms']:6.2f} ms  "
                    f"p99 {r['p99_ms']:6.2f} ms  ({r['requests']} requests)")
                runs.append(r)
            results[name] = runs
        stopped = runaway(server.port)
        say(f"  runaway SELECT: {stopped['status']} after {stopped['took_s']:.2f} s; /health "
            f"meanwhile p99 {stopped['health_during']['p99_ms']:.2f} ms")
    finally:
        if server is not None:
            server.stop()
        shutil.rmtree(work, ignore_errors=True)
    res = {"machine": machine(), "kb": info, "endpoints": results, "runaway": stopped,
           "settings": {"count": args.count, "seconds": args.seconds, "concurrency": levels}}
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(res, indent=1))
    print(markdown(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
