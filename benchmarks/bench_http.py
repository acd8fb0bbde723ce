"""HTTP benchmark for issue 6: requests/s and latency of the service under a bounded load.

What runs, once per backend (``--backends``, default both, one after the other): a KB with
``--tasks`` dialog-trained tasks (the generator of ``bench_store.py``) plus the seed cases, served
by a real ``taskkb serve`` process on 127.0.0.1 (uvicorn, one worker); this process is the load
generator. ``embedded``: the KB in a SQLite file (bulk written in one transaction). ``remote``:
the KB in an ``oxigraph serve --location DIR --union-default-graph`` process (a third process;
filled with N-Quads through Oxigraph's bulk loader), ``taskkb serve --kb http://127.0.0.1:PORT``.
For each endpoint

* ``GET /health``                         (the floor: no KB access)
* ``GET /activities/{label}``             (one stored task with its provenance, a different one
                                            each request)
* ``GET /similarity?a=Sweep&b=Wipe``      (Wu-Palmer over the TBox, seed 003 eq. 1)
* ``GET /repertoire?q=...``               (label lookup across every stored activity)
* ``GET /sparql?query=SELECT ... label``  (a label lookup, a different label each request)
* ``GET /sparql?query=SELECT ... items``  (a two-hop join: the items of one task)

it sends ``--count`` requests (at most ``--seconds`` s) over ``--concurrency`` keep-alive
connections (one thread each, raw HTTP/1.1 on a socket so the client costs microseconds, not
the server's milliseconds), after a short warm-up, and reports requests/s (completed / wall
time) and latency percentiles. Every answer is checked (status 200 and a non-empty body), so a
fast error does not count as speed. Concurrency 1 gives the latency a lone client sees; the
higher one gives throughput. Both backends' services run at once (an idle one costs nothing) and
each run is repeated ``--rounds`` times, alternating backends, so a burst of other work on a
shared machine weighs on both columns alike; the round with the median requests/s is reported
(all rounds are in the JSON). Last, a runaway SELECT (a cross product of the store) is sent
while ``/health`` is timed: it must be cut off at the server's limit (503) while the health
checks keep answering.

Targets (issue 6): ``/similarity`` and ``/repertoire`` >= 1,000 requests/s; a simple SPARQL
SELECT p50 < 10 ms on a 100k-task KB; the same against the Oxigraph backend, side by side.

``--ab``: the service beside a trivial FastAPI app (issue 15, "a fast service"). A trivial app
(one ``async def`` route answering ``{"status": "ok"}``, the first example of FastAPI's own
tutorial) and ``taskkb serve`` over a KB of the seed cases run at once, each one uvicorn worker
with the same settings. Apache's ``ab`` (``apache2-utils``, a C load generator: a Python client
tops out near the server's own rate here) loads ``/health``, ``/similarity`` and
``/repertoire`` and the trivial route for ``--ab-seconds`` each over ``--ab-concurrency``
keep-alive connections, in ``--rounds`` interleaved rounds. Two ratios to the trivial app per
endpoint, each the median over the rounds: by wall-clock requests/s, and by the server
process's CPU time per request (``/proc/PID/stat`` around each run). On an idle machine a
one-worker server is CPU-bound, so its throughput is 1 / (CPU time a request) and the CPU
ratio predicts the throughput ratio; on a shared machine whose load swings from second to
second the wall-clock ratio of runs seconds apart wanders (from 20% to 150% for one endpoint
here, at a load average of 10 on 2 cores) while the CPU time per request stays put.
Target: ``/similarity`` and ``/repertoire`` >= 80% of the trivial endpoint. Writes
``benchmarks/results/http_ab.json``.

Run: ``python benchmarks/bench_http.py`` (100k tasks: per backend ~1-2 min to build the KB,
~2-3 min of load) or ``--quick`` (2,000 tasks, smaller counts; a smoke run). Writes ``benchmarks/results/http.json``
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
    """The seed cases through ``kb.save``, then the tasks bulk-loaded into the KB directory
    (``bench_store.fill_directory``: N-Quads through Oxigraph's bulk loader; public APIs)."""
    from bench_store import fill_directory

    from kb import KnowledgeBase, examples
    started = time.perf_counter()

    def seed_cases(kb):
        for make in examples.ALL.values():
            kb.save(make())
    fill_directory(path, tasks, say, before=seed_cases)
    with KnowledgeBase.open(path) as kb:
        triples = kb.triple_count()
    return {"tasks": tasks, "triples": triples, "build_s": time.perf_counter() - started,
            "kb_mb": sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 1e6}


def build_remote_kb(url: str, tasks: int, say) -> dict:
    """The same KB on the Oxigraph server at ``url``: the seed cases through ``kb.save``, the
    tasks POSTed as N-Quads to its Graph Store endpoint in batches, with Oxigraph's bulk loader
    (``?no_transaction``: not atomic, fine for filling a server nobody else uses yet), each
    triple in the graph the KB keeps it in (``bench_store.task_nquads``). Every client opens
    the server after this, so no change mark is needed."""
    import httpx
    from bench_store import CHUNK, task_nquads

    from kb import KnowledgeBase, examples
    started = time.perf_counter()
    with KnowledgeBase.open(url) as kb, httpx.Client(timeout=600) as http:
        for make in examples.ALL.values():
            kb.save(make())
        for start in range(0, tasks, CHUNK):
            body = task_nquads(kb.class_iri, range(start, min(tasks, start + CHUNK)))
            http.post(url + "/store?no_transaction", content=body,
                      headers={"Content-Type": "application/n-quads"}).raise_for_status()
            say(f"  loaded {min(tasks, start + CHUNK):,}/{tasks:,} tasks")
    with KnowledgeBase.open(url) as kb:
        triples = kb.triple_count()
    return {"tasks": tasks, "triples": triples, "build_s": time.perf_counter() - started}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``taskkb serve`` on a free loopback port, stopped on exit."""

    def __init__(self, kb_path: Path | str, log: Path) -> None:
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
        "GET /activities/{label}": lambda n: "/activities/" + quote(f"task {spread(n)}"),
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
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")),
                       cpu)
    except OSError:
        pass
    return {"python": platform.python_version(), "cpus": os.cpu_count(), "cpu": cpu,
            "loadavg_1min": load1, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}


BACKENDS = ("embedded", "remote")
BACKEND_TITLES = {"embedded": "embedded (SQLite file)", "remote": "remote (Oxigraph server)"}


def markdown(res: dict) -> str:
    backs = [b for b in BACKENDS if b in res["backends"]]
    lines = []
    for b in backs:
        kb = res["backends"][b]["kb"]
        where = f"{kb['kb_mb']:.0f} MB SQLite file" if "kb_mb" in kb else \
            "an `oxigraph serve --location DIR --union-default-graph` process (RocksDB)"
        lines.append(f"- {BACKEND_TITLES[b]}: {kb['tasks']:,} tasks + the seed cases, "
                     f"{kb['triples']:,} triples in {where}, built in {kb['build_s']:.0f} s.")
    st = res["settings"]
    lines += ["", "Server: `taskkb serve`, uvicorn, one worker per backend; load from another "
              f"process on 127.0.0.1, keep-alive connections; {st['count']:,} requests a run "
              f"(at most {st['seconds']:g} s), the median of {st.get('rounds', 1)} rounds "
              "alternating the backends.", ""]
    head = ["endpoint", "connections"]
    for b in backs:
        head += [f"{b} req/s", f"{b} p50 ms", f"{b} p99 ms"]
    if len(backs) == 2:
        head += ["remote/embedded p50"]
    lines += ["| " + " | ".join(head) + " |", "| --- |" + " ---: |" * (len(head) - 1)]
    first = res["backends"][backs[0]]["endpoints"]
    for name in first:
        for k, r0 in enumerate(first[name]):
            row = [name, str(r0["concurrency"])]
            cells = []
            for b in backs:
                r = res["backends"][b]["endpoints"].get(name, [None] * (k + 1))[k]
                cells.append(r)
                if r is None:
                    row += ["-", "-", "-"]
                    continue
                cut = "*" if r["cut_by_time"] else ""
                row += [f"{r['rps']:,.0f}{cut}", f"{r['p50_ms']:.2f}", f"{r['p99_ms']:.2f}"]
            if len(backs) == 2 and all(cells):
                row.append(f"{cells[1]['p50_ms'] / cells[0]['p50_ms']:.1f}x")
            lines.append("| " + " | ".join(row) + " |")
    lines += ["", "`*`: the run hit its time bound before its request count."]
    for b in backs:
        r = res["backends"][b].get("runaway")
        if r:
            h = r["health_during"]
            lines += ["", f"{BACKEND_TITLES[b]}: a runaway SELECT (a cross product of the store, "
                      f"limit {r['limit_s']:g} s) answered {r['status']} after {r['took_s']:.2f} s;"
                      f" meanwhile `GET /health` answered {h['requests']:,} requests, p50 "
                      f"{h['p50_ms']:.2f} ms, p99 {h['p99_ms']:.2f} ms, max {h['max_ms']:.1f} ms."]
    return "\n".join(lines)


def measure(kbs: dict[str, Path | str], work: Path, args, levels: list[int], say) -> dict:
    """Serve every KB in ``kbs`` (backend -> file or URL) at once, one ``taskkb serve`` each, and
    load them in turn: per endpoint and connection count, ``args.rounds`` rounds of one run per
    backend, interleaved so that whatever else the machine does weighs on both alike; the
    round with the median requests/s is the figure. Then the runaway query on each."""
    servers = {}
    out: dict[str, dict] = {b: {"endpoints": {}} for b in kbs}
    try:
        for b, kb in kbs.items():
            servers[b] = Server(kb, work / f"serve-{b}.log")
        for b, server in servers.items():
            server.wait_ready()
            say(f"taskkb serve --kb {kbs[b]} on 127.0.0.1:{server.port}")
        for name, targets in endpoints(args.tasks).items():
            for server in servers.values():
                load(server.port, targets, 50, 10, 1)  # warm-up: caches, prepared queries
            for b in servers:
                out[b]["endpoints"][name] = []
            for c in levels:
                rounds: dict[str, list] = {b: [] for b in servers}
                for _ in range(args.rounds):
                    for b, server in servers.items():
                        rounds[b].append(load(server.port, targets, args.count, args.seconds, c))
                for b, runs in rounds.items():
                    runs.sort(key=lambda r: r["rps"])
                    r = dict(runs[len(runs) // 2])
                    r["rounds_rps"] = [round(x["rps"], 1) for x in runs]
                    r["rounds_p50_ms"] = sorted(round(x["p50_ms"], 3) for x in runs)
                    out[b]["endpoints"][name].append(r)
                    say(f"  {b:8s} {name:28s} c={c}: {r['rps']:7,.0f} req/s  p50 "
                        f"{r['p50_ms']:6.2f} ms  p99 {r['p99_ms']:6.2f} ms  (median of "
                        f"{len(runs)} rounds: {', '.join(f'{x:,.0f}' for x in r['rounds_rps'])})")
        for b, server in servers.items():
            stopped = runaway(server.port)
            out[b]["runaway"] = stopped
            say(f"  {b}: runaway SELECT: {stopped['status']} after {stopped['took_s']:.2f} s; "
                f"/health meanwhile p99 {stopped['health_during']['p99_ms']:.2f} ms")
    finally:
        for server in servers.values():
            server.stop()
    return out


# ------------------------------------------------------------------ ab: beside a trivial app
TRIVIAL_APP = """
import sys, uvicorn
from fastapi import FastAPI
app = FastAPI()

@app.get("/health")
async def health():
    return {"status": "ok"}

uvicorn.run(app, host="127.0.0.1", port=int(sys.argv[1]), log_level="warning")
"""


class TrivialServer(Server):
    """The trivial FastAPI app under uvicorn, one worker, like ``taskkb serve``."""

    def __init__(self, log: Path) -> None:
        self.port = free_port()
        self.log = open(log, "wb")
        self.proc = subprocess.Popen([sys.executable, "-c", TRIVIAL_APP, str(self.port)],
                                     stdout=self.log, stderr=subprocess.STDOUT, cwd=ROOT)


def _ab_command(port: int, path: str, seconds: float, concurrency: int) -> list[str]:
    # -t: run for that long (-n only caps it); both servers are loaded over the same seconds
    return ["ab", "-k", "-q", "-t", f"{seconds:g}", "-n", "10000000", "-c", str(concurrency),
            f"http://127.0.0.1:{port}{path}"]


def _ab_result(path: str, proc: subprocess.CompletedProcess) -> dict:
    """Requests/s as ab reports it. A failed or non-2xx request stops the benchmark (a fast
    error is not speed)."""
    if proc.returncode != 0:
        raise SystemExit(f"ab failed on {path}: {proc.stderr.strip() or proc.stdout[-300:]}")
    fields = {}
    for line in proc.stdout.splitlines():
        name, _, value = line.partition(":")
        fields[name.strip()] = value.strip()
    failed = int(fields.get("Failed requests", "0").split()[0])
    non2xx = int(fields.get("Non-2xx responses", "0").split()[0])
    if failed or non2xx:
        raise SystemExit(f"ab on {path}: {failed} failed, {non2xx} non-2xx answers")
    return {"rps": float(fields["Requests per second"].split()[0]),
            "requests": int(fields["Complete requests"])}


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far (``/proc/PID/stat``)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def ab(server: Server, path: str, seconds: float, concurrency: int) -> dict:
    """One ``ab`` run on ``server``: requests/s, and the server's CPU seconds per request."""
    before = cpu_seconds(server.proc.pid)
    proc = subprocess.run(_ab_command(server.port, path, seconds, concurrency),
                          capture_output=True, text=True, timeout=seconds + 120)
    out = _ab_result(path, proc)
    out["cpu_ms"] = (cpu_seconds(server.proc.pid) - before) * 1e3 / out["requests"]
    return out


AB_ENDPOINTS = {
    "trivial app GET /health": None,
    "GET /health": "/health",
    "GET /similarity": "/similarity?a=Sweep&b=Wipe",
    "GET /repertoire": "/repertoire?q=" + quote("patrol the lab"),
}


def ab_side_by_side(args, say) -> dict:
    from kb import KnowledgeBase, examples
    if shutil.which("ab") is None:
        raise SystemExit("ab is not installed (Debian: apt-get install apache2-utils)")
    work = Path(tempfile.mkdtemp(prefix="taskkb-bench-ab-"))
    servers: list[Server] = []
    try:
        with KnowledgeBase.open(work / "kb.sqlite3") as kb:
            for make in examples.ALL.values():
                kb.save(make())
        trivial = TrivialServer(work / "trivial.log")
        servers.append(trivial)
        taskkb = Server(work / "kb.sqlite3", work / "serve.log")
        servers.append(taskkb)
        for server in servers:
            server.wait_ready()
        targets = {name: (trivial, "/health") if path is None else (taskkb, path)
                   for name, path in AB_ENDPOINTS.items()}
        for server, path in targets.values():  # warm-up: caches, the taxonomy, the repertoire
            ab(server, path, 1, 1)
        runs: dict[str, list[dict]] = {name: [] for name in targets}
        names = list(targets)
        for rnd in range(args.rounds):
            # each round starts one endpoint further along, so none always runs first
            for name in names[rnd % len(names):] + names[:rnd % len(names)]:
                r = ab(*targets[name], args.ab_seconds, args.ab_concurrency)
                runs[name].append(r)
                say(f"  round {rnd + 1}/{args.rounds} {name:26s} {r['rps']:8,.0f} req/s "
                    f"{r['cpu_ms']:6.3f} CPU ms a request")
    finally:
        for server in servers:
            server.stop()
        shutil.rmtree(work, ignore_errors=True)
    out = {}
    base = runs["trivial app GET /health"]
    for name, rs in runs.items():
        cpu = sorted(b["cpu_ms"] / r["cpu_ms"] for r, b in zip(rs, base))
        wall = sorted(r["rps"] / b["rps"] for r, b in zip(rs, base))
        out[name] = {"rps": statistics.median(r["rps"] for r in rs),
                     "cpu_ms": statistics.median(r["cpu_ms"] for r in rs),
                     "ratio_cpu": statistics.median(cpu), "ratio_cpu_range": [cpu[0], cpu[-1]],
                     "ratio_wall": statistics.median(wall),
                     "ratio_wall_range": [wall[0], wall[-1]], "rounds": rs}
    return {"machine": machine(), "endpoints": out,
            "settings": {"seconds": args.ab_seconds, "concurrency": args.ab_concurrency,
                         "rounds": args.rounds, "kb": "the seed cases (examples.ALL)"}}


def ab_markdown(res: dict) -> str:
    st = res["settings"]
    lines = [f"`ab -k -t {st['seconds']:g} -c {st['concurrency']}` per endpoint, "
             f"{st['rounds']} interleaved rounds; the trivial app and `taskkb serve` (KB: "
             f"{st['kb']}) each one uvicorn worker on 127.0.0.1 (load average "
             f"{res['machine']['loadavg_1min']:.1f} at the start, "
             f"{res['machine']['loadavg_1min_at_end']:.1f} at the end).", "",
             "| endpoint | req/s | server CPU ms a request | throughput ratio by CPU (median, "
             "range) | by wall req/s (median, range) |",
             "| --- | ---: | ---: | ---: | ---: |"]
    for name, r in res["endpoints"].items():
        (c0, c1), (w0, w1) = r["ratio_cpu_range"], r["ratio_wall_range"]
        lines.append(f"| {name} | {r['rps']:,.0f} | {r['cpu_ms']:.3f} | {r['ratio_cpu']:.0%} "
                     f"({c0:.0%}-{c1:.0%}) | {r['ratio_wall']:.0%} ({w0:.0%}-{w1:.0%}) |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", type=int, default=100_000, help="stored tasks (default 100000)")
    ap.add_argument("--count", type=int, default=3000, help="requests per run (default 3000)")
    ap.add_argument("--seconds", type=float, default=10.0, help="time bound per run (10 s)")
    ap.add_argument("--concurrency", default="1,8", help="connections per run (default 1,8)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="runs per endpoint, connection count and backend; the median is "
                         "reported (default 3)")
    ap.add_argument("--backends", default=",".join(BACKENDS),
                    help="comma-separated, of " + ",".join(BACKENDS) + " (default both)")
    ap.add_argument("--quick", action="store_true", help="2,000 tasks, 500 requests a run")
    ap.add_argument("--output", type=Path, default=None,
                    help="default benchmarks/results/http.json (with --ab: http_ab.json)")
    ap.add_argument("--ab", action="store_true", help="the service beside a trivial FastAPI "
                    "app, with Apache's ab (see above)")
    ap.add_argument("--ab-seconds", type=float, default=5.0, help="seconds per ab run (5)")
    ap.add_argument("--ab-concurrency", type=int, default=8, help="ab connections (8)")
    args = ap.parse_args(argv)
    if args.ab:
        if not args.ab_seconds > 0 or args.ab_concurrency < 1 or args.rounds < 1:
            ap.error("--ab-seconds must be positive, --ab-concurrency and --rounds at least 1")
        started = machine()
        res = ab_side_by_side(args, lambda msg: print(msg, file=sys.stderr, flush=True))
        res["machine"] = {**started, "loadavg_1min_at_end": os.getloadavg()[0]}
        output = args.output or HERE / "results" / "http_ab.json"
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_text(json.dumps(res, indent=1))
        print(ab_markdown(res))
        return 0
    args.output = args.output or HERE / "results" / "http.json"
    if args.quick:
        args.tasks, args.count, args.seconds, args.rounds = 2000, 500, 5.0, 1
    levels = [int(c) for c in args.concurrency.split(",") if c.strip()]
    backs = [b for b in args.backends.split(",") if b]
    if args.tasks < 1 or args.count < 1 or args.rounds < 1 or not levels or min(levels) < 1:
        ap.error("--tasks, --count, --rounds and every --concurrency must be at least 1")
    if not backs or set(backs) - set(BACKENDS):
        ap.error("--backends: one or more of " + ", ".join(BACKENDS))

    def say(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    started = machine()  # the load average as the run begins
    work = Path(tempfile.mkdtemp(prefix="taskkb-bench-http-"))
    oxi = None
    kbs: dict[str, Path | str] = {}
    info: dict[str, dict] = {}
    try:
        if "embedded" in backs:
            say(f"building a KB with {args.tasks:,} tasks in {work} ...")
            info["embedded"] = build_kb(work / "kb", args.tasks, say)
            i = info["embedded"]
            say(f"  {i['triples']:,} triples, {i['kb_mb']:.0f} MB, {i['build_s']:.1f} s")
            kbs["embedded"] = work / "kb"
        if "remote" in backs:
            from service.oxigraph_server import OxigraphServer

            # the server's own query limit a little above the service's, so the service's
            # limit is the one a runaway query meets
            oxi = OxigraphServer(location=work / "oxigraph", timeout_s=int(RUNAWAY_LIMIT) + 1)
            oxi.start()
            say(f"filling the Oxigraph server at {oxi.url} with {args.tasks:,} tasks ...")
            info["remote"] = build_remote_kb(oxi.url, args.tasks, say)
            say(f"  {info['remote']['triples']:,} triples, {info['remote']['build_s']:.1f} s")
            kbs["remote"] = oxi.url
        out = measure(kbs, work, args, levels, say)
    finally:
        if oxi is not None:
            oxi.stop()
        shutil.rmtree(work, ignore_errors=True)
    for b in out:
        out[b] = {"kb": info[b], **out[b]}
    res = {"machine": started, "backends": out,
           "settings": {"count": args.count, "seconds": args.seconds, "concurrency": levels,
                        "rounds": args.rounds, "tasks": args.tasks}}
    res["machine"]["loadavg_1min_at_end"] = os.getloadavg()[0]
    res["machine"]["git_commit"] = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
        text=True).stdout.strip() or None
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(res, indent=1))
    print(markdown(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
