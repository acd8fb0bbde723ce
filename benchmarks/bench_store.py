"""Storage benchmark for issue 2 ("the foundation"): the embedded store against rdflib and pyoxigraph.

One run measures, side by side and on the same data, for each KB size (stored dialog-trained tasks):

* generating the KB (tasks encoded by ``kb.codec`` and written in one transaction), exporting it
  as N-Triples, and storing / replacing / loading / deleting one task through the public
  ``KnowledgeBase.save`` / ``load`` / ``delete`` on the large KB;
* opening the existing KB file with ``KnowledgeBase.open(path)``, each open in a fresh process;
* five SPARQL queries (label lookup, a two-hop join, ``rdfs:subClassOf*`` over the TBox, a
  selective and an unselective ``subClassOf*`` join with the ABox) on every engine:

  ``ours``      ``kb.sparql()``: the router (owlready2's native engine for SELECT), a new query
                text per call where the query has a parameter, exactly as a client would send it;
  ``prepared``  owlready2's native engine with the query prepared once and the label bound as a
                parameter (``??1``) -- the floor for ours; the kb API does not expose it;
  ``fallback``  rdflib's SPARQL engine over owlready2's rdflib adapter on the same SQLite store --
                what the router uses for ASK/CONSTRUCT/DESCRIBE and for any SELECT owlready2
                cannot translate;
  ``pyoxigraph`` the exported N-Triples bulk-loaded into an in-memory ``pyoxigraph.Store``;
  ``rdflib``    the exported N-Triples parsed into an in-memory ``rdflib.Graph``;
  ``remote``    ``kb.sparql()`` on the remote backend (``kb/remote.py``): the same tasks in an
                ``oxigraph serve --location DIR --union-default-graph`` process on loopback
                (RocksDB on disk), each structure in its own named graph; what a user of the
                Python API pays there: an HTTP round trip, the server's evaluation, JSON parsing.

For the remote backend the run also times filling the server (``REMOTE_LOADS``: SPARQL updates,
N-Quads POSTs, N-Quads with Oxigraph's bulk loader; batches of ``REMOTE_BATCH`` tasks; all three
up to 10k tasks, the bulk loader alone above), opening it (``KnowledgeBase.open(url)`` in fresh
processes) and ``save`` / ``load`` / ``delete`` of one task, beside the embedded figures.

Every engine runs in its own subprocess (so memory is its own and caches do not carry over); the
parent enforces a time limit on every step and reports ``> N s (cut off)`` instead of hanging
(rdflib's join planner can take minutes, DESIGN.md). Results of each query are compared across
engines, so a fast wrong answer shows up as a mismatch.

Run: ``python benchmarks/bench_store.py --sizes 10000,100000`` (``--quick`` for a 500-task smoke
run; ``--engines ours,remote`` for the two backends alone). It prints a table and writes
``benchmarks/results/store.json`` (and ``store.md``). The remote column needs the ``oxigraph``
server binary (``pip install oxigraph``, a dependency of taskkb); without it the column says so.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import queue
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

ENGINES = ("ours", "prepared", "fallback", "pyoxigraph", "rdflib", "remote")
ENGINE_TITLES = {
    "ours": "ours: kb.sparql()",
    "prepared": "owlready2 prepared+bound",
    "fallback": "router fallback (rdflib on owlready2)",
    "pyoxigraph": "pyoxigraph (in-memory)",
    "rdflib": "rdflib (in-memory Graph)",
    "remote": "remote: kb.sparql() on Oxigraph server",
}
#: how the remote server is filled, a batch of tasks a request: ``update``, SPARQL INSERT DATA
#: (``kb._insert`` inside one ``kb._write``, as ``kb.save`` writes); ``nquads``, N-Quads POSTed to
#: the Graph Store endpoint (one transaction each); ``nquads_bulk``, the same with Oxigraph's
#: ``no_transaction`` (its bulk loader: faster, not atomic -- for filling a server, not for use)
REMOTE_LOADS = ("update", "nquads", "nquads_bulk")
REMOTE_BATCH = 5000
UPDATE_BATCH = 1000  # tasks per SPARQL update (a 5,000-task one can pass the 30 s client limit)

PREFIXES = ("PREFIX tk: <http://taskkb.org/ontology#> "
            "PREFIX rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> "
            "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#> ")

#: name -> (query with {label} where the label goes, one-line description). ``{label}`` is filled
#: with a different stored task's label on every call.
QUERIES: dict[str, tuple[str, str]] = {
    "label": ('SELECT ?t WHERE {{ ?t rdfs:label {label} }}',
              "label lookup: the task with one rdfs:label"),
    "two_hop": ('SELECT ?a WHERE {{ ?t rdfs:label {label} ; tk:hasItem ?i . '
                '?i tk:activityLabel ?a }}',
                "two-hop join: task by label -> tk:hasItem -> tk:activityLabel"),
    "path_tbox": ('SELECT ?c WHERE {{ ?c rdfs:subClassOf* tk:Activity }}',
                  "rdfs:subClassOf* over the TBox (all classes below tk:Activity)"),
    "path_join": ('SELECT ?i WHERE {{ ?t rdfs:label {label} ; tk:hasItem ?i . ?i rdf:type ?k . '
                  '?k rdfs:subClassOf* tk:TaskItem }}',
                  "selective subClassOf* join: one task's items whose class is below tk:TaskItem"),
    "path_count": ('SELECT (COUNT(?i) AS ?n) WHERE {{ ?i rdf:type ?k . '
                   '?k rdfs:subClassOf* tk:TaskItem }}',
                   "unselective subClassOf* join: count every item whose class is below tk:TaskItem"),
}

PERSONS = ("Kevin", "Hiro", "Ana", "Ravi", "Mei", "Tom")
LOCATIONS = ("door", "lab center", "QRIO table", "AIBO pen", "kitchen", "window")
XSD_STRING_SUFFIX = b'"^^<http://www.w3.org/2001/XMLSchema#string> .\n'


# ============================================================================ data

def make_task(i: int, label: str | None = None, variant: int = 0):
    """A dialog-trained task (seed 000 fig. 2 shape): an "if" item on a condition, then "say",
    "go to" and (every other task) "ask"/"go to" items with params, linked by success/failure."""
    from kb.structures import Condition, Task, TaskItem
    person = PERSONS[i % len(PERSONS)]
    place = LOCATIONS[(i + variant) % len(LOCATIONS)]
    four = i % 2 == 1
    items = [
        TaskItem("1", "if", condition=Condition("sees", person, i % 3 == 0, f"you see {person}"),
                 on_success="2", on_failure="3"),
        TaskItem("2", "activity", activity="say", params={"text": f"hello {person} ({i})"},
                 on_success="4" if four else None),
        TaskItem("3", "activity", activity="go to", params={"location": place}, on_success="1"),
    ]
    if four:
        items.append(TaskItem("4", "activity", activity="ask" if i % 4 == 1 else "go to",
                              params={"person": person} if i % 4 == 1 else {"location": "door"}))
    return Task(label or f"task {i}", items, "1")


def label_of(k: int) -> str:
    return f"task {k}"


def label_sequence(size: int, count: int, salt: int = 0) -> list[int]:
    """Deterministic, spread-out task numbers (the same for every engine)."""
    return [(j * 7919 + 13 + salt * 104729) % size for j in range(count)]


# ============================================================================ measuring helpers

def rss_mb() -> dict:
    out = {}
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(("VmRSS:", "VmHWM:")):
                out[line.split(":")[0]] = int(line.split()[1]) / 1024
    return {"rss_mb": round(out.get("VmRSS", 0), 1), "peak_rss_mb": round(out.get("VmHWM", 0), 1)}


def summarize(times: list[float]) -> dict:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "n": len(times)}


def canonical(rows: list[list[str]]) -> dict:
    flat = sorted("\t".join(r) for r in rows)
    return {"rows": len(flat), "sha1": hashlib.sha1("\n".join(flat).encode()).hexdigest()[:12],
            "sample": flat[:3]}


def emit(obj: dict) -> None:
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def timed_reps(call, labels: list[str], reps: int, budget: float) -> tuple[dict, list]:
    """Run ``call(label)`` once as warm-up (reported as ``first_s``), then up to ``reps`` timed
    calls, stopping after ``budget`` seconds once 3 are done. A warm-up slower than ``budget``
    is the only measurement (n=1) -- no point repeating a multi-second query."""
    t, c = time.perf_counter(), time.process_time()
    result = call(labels[0])
    first, first_cpu = time.perf_counter() - t, time.process_time() - c
    if first > budget:
        return {"first_s": first, **summarize([first]), "cpu_median_s": first_cpu}, result
    times: list[float] = []
    cpu: list[float] = []
    spent = 0.0
    for j in range(reps):
        lab = labels[(j + 1) % len(labels)]
        t, c = time.perf_counter(), time.process_time()
        call(lab)
        dt = time.perf_counter() - t
        cpu.append(time.process_time() - c)
        times.append(dt)
        spent += dt
        if len(times) >= 3 and spent > budget:
            break
    return {"first_s": first, **summarize(times), "cpu_median_s": statistics.median(cpu)}, result


# ============================================================================ workers (subprocesses)

def worker_generate(args) -> None:
    """Create the KB at ``args.kb`` with ``args.size`` tasks in one transaction; export N-Triples."""
    from kb import KnowledgeBase
    from kb.codec import encode
    kb_path, nt_path = Path(args.kb), Path(args.nt)
    for suffix in ("", "-journal", "-wal", "-shm"):
        Path(str(kb_path) + suffix).unlink(missing_ok=True)
    t = time.perf_counter()
    kb = KnowledgeBase.open(kb_path)
    created = time.perf_counter() - t
    tbox_triples = kb.triple_count()
    emit({"event": "start", "step": "generate"})
    t = time.perf_counter()
    with kb._write():  # one transaction for the whole bulk load (kb.save is one per task)
        for i in range(args.size):
            _root, triples = encode(make_task(i), kb.class_iri)
            kb._insert(triples)
    gen = time.perf_counter() - t
    triples = kb.triple_count()
    emit({"event": "result", "step": "generate", "create_s": created, "generate_s": gen,
          "tasks": args.size, "tasks_per_s": args.size / gen, "triples": triples,
          "tbox_triples": tbox_triples, "abox_triples": triples - tbox_triples,
          "kb_file_mb": kb_path.stat().st_size / 1e6, **rss_mb()})
    emit({"event": "start", "step": "export"})
    t = time.perf_counter()
    raw = nt_path.with_suffix(".raw.nt")
    kb.world.save(str(raw), format="ntriples")
    kb.close()
    # RDF 1.1 writes xsd:string literals without a datatype; rdflib 7 does not treat
    # "x"^^xsd:string and "x" as the same term, so normalise (pyoxigraph does either way).
    with open(raw, "rb") as src, open(nt_path, "wb") as dst:
        for line in src:
            if line.endswith(XSD_STRING_SUFFIX):
                line = line[:-len(XSD_STRING_SUFFIX)] + b'" .\n'
            dst.write(line)
    raw.unlink()
    emit({"event": "result", "step": "export", "export_s": time.perf_counter() - t,
          "nt_file_mb": nt_path.stat().st_size / 1e6})


def _nquads(triples, graph_of, term_text) -> list[str]:
    return [f"<{s}> <{p}> {term_text(o)} <{graph_of(s)}> .\n" for s, p, o in triples]


def worker_remote_load(args) -> None:
    """Fill the Oxigraph server at ``args.kb`` with the same ``args.size`` tasks, once per way
    in ``args.steps`` (the server emptied between them), in batches of ``REMOTE_BATCH`` tasks:
    ``update`` sends each batch as one SPARQL update (the backend's own ``kb._insert``, one
    ``kb._write`` = one request); ``nquads`` POSTs each batch as N-Quads to the Graph Store
    endpoint (``<url>/store``), the graph of each triple the one the backend would pick. Both
    time the encoding too (as ``generate`` does for the embedded store)."""
    import httpx

    from kb.codec import encode
    from kb.remote import RemoteKnowledgeBase, _term_text, graph_of
    for way in [w.removeprefix("load_") for w in args.steps.split(",") if w]:
        httpx.post(args.kb + "/update", content=b"DROP ALL", timeout=600,
                   headers={"Content-Type": "application/sparql-update"}).raise_for_status()
        emit({"event": "start", "step": f"load_{way}"})
        t = time.perf_counter()
        kb = RemoteKnowledgeBase.open(args.kb, timeout=600)  # puts the TBox on the emptied server
        opened = time.perf_counter() - t
        tbox_triples = kb.triple_count()
        t = time.perf_counter()
        requests = 0
        with httpx.Client(timeout=600) as http:
            for start in range(0, args.size, REMOTE_BATCH):
                tasks = range(start, min(args.size, start + REMOTE_BATCH))
                if way == "update":  # smaller requests: one is one server transaction
                    for sub in range(tasks.start, tasks.stop, UPDATE_BATCH):
                        with kb._write():
                            for i in range(sub, min(tasks.stop, sub + UPDATE_BATCH)):
                                kb._insert(encode(make_task(i), kb.class_iri)[1])
                        requests += 1
                    continue
                else:
                    lines: list[str] = []
                    for i in tasks:
                        lines += _nquads(encode(make_task(i), kb.class_iri)[1], graph_of,
                                         _term_text)
                    r = http.post(args.kb + "/store" + ("?no_transaction" if way ==
                                                         "nquads_bulk" else ""),
                                  content="".join(lines).encode(),
                                  headers={"Content-Type": "application/n-quads"})
                    r.raise_for_status()
                requests += 1
            if way != "update":  # a change mark, as a write through the backend leaves
                with kb._write():
                    kb._ops.append(kb._meta_insert("bulk-load", str(args.size)))
        load = time.perf_counter() - t
        triples = kb.triple_count()
        kb.close()
        emit({"event": "result", "step": f"load_{way}", "load_s": load, "requests": requests,
              "batch_tasks": UPDATE_BATCH if way == "update" else REMOTE_BATCH, "tasks_per_s": args.size / load, "triples": triples,
              "abox_triples": triples - tbox_triples, "open_empty_s": opened, **rss_mb()})


def worker_open(args) -> None:
    """One cold open in this fresh process: import time, ``KnowledgeBase.open`` time, memory."""
    t0 = time.perf_counter()
    from kb import KnowledgeBase
    t1, c1 = time.perf_counter(), time.process_time()
    kb = KnowledgeBase.open(args.kb)
    t2, c2 = time.perf_counter(), time.process_time()
    rows = kb.sparql('SELECT ?t WHERE { ?t rdfs:label "task 1" }')
    t3 = time.perf_counter()
    mem = rss_mb()
    kb.close()
    emit({"event": "result", "step": "open", "import_s": t1 - t0, "open_s": t2 - t1,
          "open_cpu_s": c2 - c1,
          "first_query_s": t3 - t2, "rows": len(rows), **mem})


def _literal(label: str) -> str:
    return json.dumps(label)  # a SPARQL string literal (labels are plain ASCII here)


def worker_engine(args) -> None:
    """Load one engine, then run the query steps (and, for ``ours``, the write steps)."""
    engine = args.engine
    steps = args.steps.split(",")
    labels = [label_of(k) for k in label_sequence(args.size, args.reps + 1)]
    if engine in ("ours", "prepared", "fallback", "remote"):  # imports are not part of the load
        from kb import KnowledgeBase
    elif engine == "pyoxigraph":
        import pyoxigraph
    elif engine == "rdflib":
        import rdflib
    else:
        raise SystemExit(f"unknown engine {engine!r}")
    base = rss_mb()
    emit({"event": "start", "step": "load"})
    t = time.perf_counter()
    kb = None
    if engine in ("ours", "prepared", "fallback", "remote"):  # remote: args.kb is the server URL
        kb = KnowledgeBase.open(args.kb)
        if engine == "fallback":
            kb.rdflib_graph()
        loaded = None
    elif engine == "pyoxigraph":
        store = pyoxigraph.Store()  # in memory
        store.bulk_load(path=args.nt, format=pyoxigraph.RdfFormat.N_TRIPLES)
        loaded = len(store)
    else:
        graph = rdflib.Graph()  # in memory
        graph.parse(args.nt, format="nt")
        loaded = len(graph)
    load_s = time.perf_counter() - t
    after = rss_mb()
    emit({"event": "result", "step": "load", "load_s": load_s, "triples": loaded,
          "rss_before_mb": base["rss_mb"], **after,
          "rss_delta_mb": round(after["rss_mb"] - base["rss_mb"], 1)})

    def runner(name: str):
        template = QUERIES[name][0]
        has_param = "{label}" in template
        if engine in ("ours", "remote"):  # the same call; remote pays HTTP + the server
            def call(label):
                rows = kb.sparql(template.format(label=_literal(label)))
                return [[str(v) for v in r] for r in rows]
            return call
        if engine == "prepared":
            prepared = kb.world.prepare_sparql(PREFIXES + template.format(label="??1"),
                                               error_on_undefined_entities=False)

            def call(label):
                return list(prepared.execute_raw((label,) if has_param else ()))
            call.convert = lambda raw: _convert_raw(kb, prepared.column_types, raw)
            return call
        if engine == "fallback":  # what kb.sparql does when owlready2 cannot answer
            from ontology.vocab import PREFIXES as NS
            rdf_view = kb.rdflib_graph()

            def call(label):
                return [[str(t) for t in row] for row in
                        rdf_view.query(template.format(label=_literal(label)), initNs=NS)]
            return call
        if engine == "pyoxigraph":
            def call(label):
                return [[t.value for t in sol] for sol in
                        store.query(PREFIXES + template.format(label=_literal(label)))]
            return call

        def call(label):  # rdflib
            return [[str(t) for t in row] for row in
                    graph.query(PREFIXES + template.format(label=_literal(label)))]
        return call

    for name in steps:
        if name in ROUND_TRIPS and engine == "remote":
            emit({"event": "start", "step": name})
            stats, _ = timed_reps(ROUND_TRIPS[name](kb), labels, args.reps, args.budget)
            emit({"event": "result", "step": name, **stats})
        elif name in QUERIES:
            emit({"event": "start", "step": name})
            call = runner(name)
            stats, result = timed_reps(call, labels, args.reps, args.budget)
            convert = getattr(call, "convert", None)
            rows = convert(result) if convert else result
            emit({"event": "result", "step": name, "label": labels[0], **stats,
                  "result": canonical(rows)})
        elif name in WRITE_STEPS:
            emit({"event": "start", "step": name})
            emit({"event": "result", "step": name, **WRITE_STEPS[name](kb, args)})
    emit({"event": "result", "step": "memory_end", **rss_mb()})
    if kb is not None:
        kb.close()


def _rt_socket(kb):
    """The label lookup as one raw HTTP/1.1 POST on a kept-alive socket: the server's share
    (its parsing, evaluation and JSON writing, plus loopback), without any client library."""
    import socket
    from urllib.parse import urlencode, urlsplit

    from kb.sparql import _with_prefixes
    u = urlsplit(kb.url)
    sock = socket.create_connection((u.hostname, u.port))
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def call(label):
        body = urlencode({"query": _with_prefixes(QUERIES["label"][0].format(
            label=_literal(label)))}).encode()
        sock.sendall(b"POST /query HTTP/1.1\r\nHost: x\r\nAccept: application/sparql-results"
                     b"+json\r\nContent-Type: application/x-www-form-urlencoded\r\n"
                     b"Content-Length: %d\r\n\r\n%s" % (len(body), body))
        buf = b""
        while b"\r\n\r\n" not in buf:
            buf += sock.recv(65536)
        head, _, rest = buf.partition(b"\r\n\r\n")
        fields = {k.strip().lower(): v.strip() for k, _, v in
                  (ln.partition(b":") for ln in head.split(b"\r\n")[1:])}
        if b"content-length" in fields:
            while len(rest) < int(fields[b"content-length"]):
                rest += sock.recv(65536)
            return json.loads(rest)
        body = b""  # chunked (what Oxigraph sends for query results)
        while True:
            while b"\r\n" not in rest:
                rest += sock.recv(65536)
            size_line, _, rest = rest.partition(b"\r\n")
            size = int(size_line.split(b";")[0], 16)
            while len(rest) < size + 2:
                rest += sock.recv(65536)
            body, rest = body + rest[:size], rest[size + 2:]
            if size == 0:
                return json.loads(body)
    return call


def _rt_httpx(kb):
    """The same POST through the backend's own httpx client, the answer parsed as JSON, no
    rdflib terms built: what the client library adds over the raw socket."""
    from kb.sparql import _with_prefixes

    def call(label):
        return kb._http.post(kb._query_url, data={"query": _with_prefixes(
            QUERIES["label"][0].format(label=_literal(label)))},
            headers={"Accept": "application/sparql-results+json"}).json()
    return call


#: for the remote engine only: where a label lookup's time goes (kb.sparql is the ``label`` row)
ROUND_TRIPS = {"rt_socket": _rt_socket, "rt_httpx": _rt_httpx}


def _convert_raw(kb, types: list[str], raw: list) -> list[list[str]]:
    """owlready2's raw rows (storids, value+datatype pairs) as strings, as kb.sparql does."""
    w, out = kb.world, []

    def resource(storid):
        return f"_:b{-storid}" if storid < 0 else w._unabbreviate(storid)
    for r in raw:
        row, i = [], 0
        while i < len(r):
            if types[i] in ("objs", "onto"):
                row.append(resource(r[i]) if types[i] == "objs" else str(r[i]))
                i += 1
            else:
                value, datatype = r[i], r[i + 1]
                row.append(resource(value) if datatype == "o"
                           else str(w._to_python(value, datatype)))
                i += 2
        out.append(row)
    return out


def _write_save_new(kb, args) -> dict:
    kb.save(make_task(0, "bench warm-up task"))  # first save builds the class cache
    kb.delete("bench warm-up task")
    times = []
    for j in range(args.writes):
        task = make_task(j, f"bench new task {j}")
        t = time.perf_counter()
        kb.save(task)
        times.append(time.perf_counter() - t)
    return summarize(times)


def _write_save_replace(kb, args) -> dict:
    times = []
    for j in range(args.writes):
        task = make_task(j + 1, f"bench new task {j}", variant=1)  # other shape: 3 <-> 4 items
        t = time.perf_counter()
        kb.save(task)
        times.append(time.perf_counter() - t)
    return summarize(times)


def _write_load(kb, args) -> dict:
    times = []
    for k in label_sequence(args.size, args.writes, salt=1):
        t = time.perf_counter()
        kb.load(label_of(k))
        times.append(time.perf_counter() - t)
    return summarize(times)


def _write_delete(kb, args) -> dict:
    times = []
    for j in range(args.writes):
        t = time.perf_counter()
        kb.delete(f"bench new task {j}")
        times.append(time.perf_counter() - t)
    return {**summarize(times), "triples_after": kb.triple_count()}


WRITE_STEPS = {"save_new": _write_save_new, "save_replace": _write_save_replace,
               "load_task": _write_load, "delete": _write_delete}


# ============================================================================ the parent

LIVE_WORKERS: list = []  # killed by main however the run ends


class Worker:
    """A worker subprocess whose JSON-lines output is read with a deadline per step."""

    def __init__(self, argv: list[str], log: Path) -> None:
        self.log = open(log, "ab")
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), *argv],
                                     stdout=subprocess.PIPE, stderr=self.log, cwd=str(ROOT))
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._pump, daemon=True).start()
        LIVE_WORKERS.append(self)

    def _pump(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def next(self, timeout: float) -> dict | None:
        """The next message, ``None`` at end of output; raises ``queue.Empty`` on timeout."""
        line = self.lines.get(timeout=timeout)
        return None if line is None else json.loads(line)

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()  # our own child, by its handle
        self.proc.wait()

    def close(self) -> int:
        rc = self.proc.wait()
        self.log.close()
        return rc


def run_steps(argv: list[str], steps: list[str], limits: dict[str, float], log: Path,
              say) -> dict[str, dict]:
    """Run a worker for ``steps`` (in order), each under its time limit.

    ``limits`` maps a step name to seconds, with ``default`` for the rest and ``startup`` for the
    time before the worker's first message. A step over its limit is recorded as cut off and the
    worker is killed; a new worker is started for the steps after it (an engine worker loads its
    data again first; that second load is not reported). A cut-off load ends the run.
    """
    results: dict[str, dict] = {}
    while True:
        todo = [s for s in steps if s not in results]
        if not todo:
            break
        w = Worker(argv + ["--steps", ",".join(s for s in todo if s != "load")], log)
        current, t0, cut = None, time.perf_counter(), None
        try:
            while True:
                limit = limits.get(current, limits["default"]) if current else limits["startup"]
                msg = w.next(timeout=max(0.1, limit - (time.perf_counter() - t0)))
                if msg is None:
                    break
                if msg["event"] == "start":
                    current, t0 = msg["step"], time.perf_counter()
                    continue
                step = msg.pop("step")
                msg.pop("event")
                if step not in results:
                    results[step] = msg
                    say(step, msg)
                current, t0 = None, time.perf_counter()
        except queue.Empty:
            cut = current or "startup"
            w.kill()
        rc = w.close()
        if cut is None:
            for s in todo:
                if s not in results:
                    results[s] = {"error": f"worker exited with {rc} before this step; see {log}"}
            break
        if cut == "startup":
            for s in todo:
                results.setdefault(s, {"error": f"no output within {limits['startup']:.0f} s"})
            break
        results[cut] = {"cut_off": True, "limit_s": limits.get(cut, limits["default"])}
        say(cut, results[cut])
        if cut == "load":
            for s in todo:
                results.setdefault(s, {"skipped": "load was cut off"})
            break
    return results


def machine_info() -> dict:
    import importlib.metadata as md
    import sqlite3
    from results_io import cpu_model
    cpu = cpu_model("unknown")
    mem = None
    try:
        with open("/proc/meminfo") as fh:
            mem = round(int(fh.readline().split()[1]) / 1024 / 1024, 1)
    except OSError:
        pass
    versions = {}
    for pkg in ("owlready2", "rdflib", "pyoxigraph", "taskkb"):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            versions[pkg] = None
    versions["sqlite"] = sqlite3.sqlite_version
    commit, dirty = os.environ.get("BENCH_GIT_COMMIT"), None  # set when run from a snapshot
    try:
        if not commit:
            commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                    capture_output=True, text=True).stdout.strip() or None
            dirty = subprocess.run(["git", "status", "--porcelain", "kb", "ontology"], cwd=ROOT,
                                   capture_output=True, text=True).stdout.split("\n")
            dirty = [d[3:] for d in dirty if d.strip()]
    except OSError:
        pass
    return {"loadavg_at_start": os.getloadavg(), "nproc": os.cpu_count(), "usable_cpus": len(os.sched_getaffinity(0)), "cpu": cpu,
            "memory_gb": mem, "python": platform.python_version(),
            "platform": platform.platform(), "packages": versions, "git_commit": commit,
            "uncommitted_kb_changes": dirty}


# ---------------------------------------------------------------------------- formatting

def fmt_time(r: dict | None, key: str = "median_s") -> str:
    if not r:
        return "-"
    if r.get("cut_off"):
        return f"> {r['limit_s']:g} s (cut off)"
    if "error" in r or "skipped" in r:
        return "n/a"
    s = r[key]
    if s >= 1:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.2f} ms"
    return f"{s * 1e6:.0f} us"


def ratio(r: dict | None, ours: dict | None) -> str:
    if not r or not ours or ours.get("cut_off") or "median_s" not in ours:
        return ""
    if r.get("cut_off"):
        return f"> {r['limit_s'] / ours['median_s']:.0f}x"
    if "median_s" not in r:
        return ""
    x = r["median_s"] / ours["median_s"]
    return f"{x:.2g}x" if x < 10 else f"{x:.0f}x"


def mismatches(engines: dict) -> dict[str, list[str]]:
    """Per query, the engines whose answer differs from ours."""
    out: dict[str, list[str]] = {}
    for q in QUERIES:
        ref = engines.get("ours", {}).get(q, {}).get("result")
        if not ref:
            continue
        bad = [e for e in ENGINES if e != "ours" and engines.get(e, {}).get(q, {}).get("result")
               and (engines[e][q]["result"]["rows"], engines[e][q]["result"]["sha1"])
               != (ref["rows"], ref["sha1"])]
        if bad:
            out[q] = bad
    return out


def size_report(n: int, res: dict, markdown: bool) -> str:
    lines: list[str] = []
    kb = res.get("kb", {})
    opens = res.get("open", {})
    eng = res.get("engines", {})
    ours = eng.get("ours", {})

    def table(header: list[str], rows: list[list[str]]) -> None:
        if markdown:
            lines.append("| " + " | ".join(header) + " |")
            lines.append("|" + "|".join(" --- " for _ in header) + "|")
            lines.extend("| " + " | ".join(r) + " |" for r in rows)
        else:
            widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
            for r in [header, ["-" * w for w in widths], *rows]:
                lines.append("  ".join(str(x).ljust(w) for x, w in zip(r, widths)).rstrip())
        lines.append("")

    gen = kb.get("generate", {})
    exp = kb.get("export", {})
    title = f"{n:,} tasks ({gen.get('triples', 0):,} triples, {gen.get('abox_triples', 0):,} in the ABox)"
    lines.append(f"#### {title}" if markdown else f"=== {title} ===")
    lines.append("")
    if res.get("loadavg_after"):
        lines.append("Load average when this size finished: "
                     + " / ".join(f"{x:.1f}" for x in res["loadavg_after"]) + " (1/5/15 min).")
        lines.append("")
    if gen:
        lines.append(f"Generation (bulk, one transaction): {gen['generate_s']:.1f} s "
                     f"({gen['tasks_per_s']:,.0f} tasks/s); KB file {gen['kb_file_mb']:.0f} MB; "
                     f"N-Triples export {exp.get('export_s', 0):.1f} s "
                     f"({exp.get('nt_file_mb', 0):.0f} MB).")
        lines.append("")
    rows = []
    remote = res.get("remote", {})
    rem_eng = eng.get("remote", {})

    def open_details(o: dict) -> str:
        return (f"min {fmt_time(o['open'], 'min_s')}, max {fmt_time(o['open'], 'max_s')}, "
                f"n={o['open']['n']}; CPU time {fmt_time(o['open_cpu'])}; import kb "
                f"{fmt_time(o['import'])}; first query after open {fmt_time(o['first_query'])}; "
                f"RSS {o['rss_mb']:.0f} MB")
    if opens.get("runs"):
        rows.append(["KnowledgeBase.open(path), fresh process", fmt_time(opens["open"]),
                     open_details(opens)])
    if remote.get("open"):
        rows.append(["remote: KnowledgeBase.open(url), fresh process",
                     fmt_time(remote["open"]["open"]) + f" ({ratio(remote['open']['open'], opens.get('open'))})",
                     open_details(remote["open"])])
    for step, what in (("save_new", "kb.save(new task)"), ("save_replace", "kb.save(replace same label)"),
                       ("load_task", "kb.load(label)"), ("delete", "kb.delete(label)")):
        for name, src in (("", ours), ("remote: ", rem_eng)):
            r = src.get(step)
            if r:
                cell = fmt_time(r)
                if name and ratio(r, ours.get(step)):
                    cell += f" ({ratio(r, ours.get(step))})"
                extra = "" if "median_s" not in r else f"min {fmt_time(r, 'min_s')}, max {fmt_time(r, 'max_s')}, n={r['n']}"
                rows.append([name + what, cell, extra])
    if rows:
        table(["store operation", "median", "details"], rows)
    for way, r in remote.get("load", {}).items():
        if "load_s" in r:
            lines.append(f"Remote {way.removeprefix('load_')} load into the Oxigraph server "
                         f"({r['requests']} requests of {r['batch_tasks']:,} tasks, encoding "
                         f"included): {r['load_s']:.1f} s ({r['tasks_per_s']:,.0f} tasks/s), "
                         f"{r['triples']:,} triples on the server.")
        else:
            lines.append(f"Remote {way.removeprefix('load_')} load: {fmt_time(r)} "
                         f"{r.get('error', '')}".rstrip())
    rt = [rem_eng.get(k) for k in ("rt_socket", "rt_httpx")]
    if all(r and "median_s" in r for r in rt) and "median_s" in rem_eng.get("label", {}):
        lines.append(f"Where a remote label lookup's time goes (medians): a raw HTTP POST on a "
                     f"socket {fmt_time(rt[0])} (the server and loopback); the same through the "
                     f"backend's httpx client, JSON parsed {fmt_time(rt[1])}; `kb.sparql()` "
                     f"{fmt_time(rem_eng['label'])} (prefixes, rdflib terms, plain values).")
    if remote.get("server_disk_mb"):
        lines.append(f"Server store on disk (RocksDB) after the run: "
                     f"{remote['server_disk_mb']:.0f} MB.")
    if remote.get("error"):
        lines.append(f"Remote backend not measured: {remote['error']}")
    if remote:
        lines.append("")

    header = ["", *[ENGINE_TITLES[e] for e in ENGINES]]
    load_row = ["load / open"]
    mem_row = ["RSS after load (delta)"]
    for e in ENGINES:
        ld = eng.get(e, {}).get("load")
        load_row.append(fmt_time(ld, "load_s") if ld and "load_s" in ld else fmt_time(ld))
        mem_row.append(f"{ld['rss_mb']:.0f} MB (+{ld['rss_delta_mb']:.0f})" if ld and "rss_mb" in ld else "-")
    end_row = ["RSS after queries (peak)"]
    for e in ENGINES:
        me = eng.get(e, {}).get("memory_end")
        end_row.append(f"{me['rss_mb']:.0f} MB ({me['peak_rss_mb']:.0f})" if me else "-")
    qrows = [load_row, mem_row, end_row]
    for q in QUERIES:
        row = [q]
        for e in ENGINES:
            r = eng.get(e, {}).get(q)
            cell = fmt_time(r)
            rt = ratio(r, ours.get(q)) if e != "ours" else ""
            if rt:
                cell += f" ({rt})"
            if r and "n" in r:
                cell += f" n={r['n']}"
            row.append(cell)
        qrows.append(row)
    first = ["label, first call"]
    for e in ENGINES:
        r = eng.get(e, {}).get("label")
        first.append(fmt_time(r, "first_s") if r and "first_s" in r else fmt_time(r))
    qrows.append(first)
    table(header, qrows)
    bad = mismatches(eng)
    if bad:
        lines.append("RESULT MISMATCH vs ours: " + "; ".join(f"{q}: {', '.join(es)}" for q, es in bad.items()))
    else:
        lines.append("All engines returned the same rows as ours for every query they finished.")
    lines.append("")
    return "\n".join(lines)


# ---------------------------------------------------------------------------- main

def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="10000,100000",
                   help="comma-separated KB sizes in stored tasks (default 10000,100000)")
    p.add_argument("--quick", action="store_true", help="smoke run: 500 tasks, few repetitions")
    p.add_argument("--engines", default=",".join(ENGINES), help="subset of " + ",".join(ENGINES))
    p.add_argument("--reps", type=int, default=25, help="timed repetitions per query (max)")
    p.add_argument("--budget", type=float, default=3.0,
                   help="seconds of repetitions per query before stopping early (min 3 reps)")
    p.add_argument("--opens", type=int, default=5, help="fresh-process opens per size")
    p.add_argument("--writes", type=int, default=50, help="kb.save/load/delete calls per size")
    p.add_argument("--step-timeout", type=float, default=60.0,
                   help="seconds a query step may take before it is cut off")
    p.add_argument("--load-timeout", type=float, default=300.0,
                   help="seconds an engine may take to load before it is cut off")
    p.add_argument("--workdir", help="where KB and N-Triples files go (default: a temp dir)")
    p.add_argument("--keep", action="store_true", help="keep the generated files")
    p.add_argument("--output", default=str(HERE / "results" / "store.json"))
    # worker mode (internal)
    p.add_argument("--remote-loads", default=None,
                   help="ways to fill the Oxigraph server, comma-separated, of "
                        f"{','.join(REMOTE_LOADS)}; the last one stays for the queries "
                        "(default: all three up to 10k tasks, nquads_bulk only above)")
    p.add_argument("--worker", choices=("generate", "open", "engine", "remote_load"),
                   help=argparse.SUPPRESS)
    p.add_argument("--engine", help=argparse.SUPPRESS)
    p.add_argument("--kb", help=argparse.SUPPRESS)
    p.add_argument("--nt", help=argparse.SUPPRESS)
    p.add_argument("--size", type=int, help=argparse.SUPPRESS)
    p.add_argument("--steps", default="", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.quick:
        args.sizes = "500"
        args.reps = min(args.reps, 5)
        args.opens = min(args.opens, 2)
        args.writes = min(args.writes, 5)
    return args


LIVE_SERVERS: list = []


def _du_mb(path: Path) -> float:
    return round(sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 1e6, 1)


def remote_server(n: int, args, workdir: Path, res: dict, log: Path, say, started: float):
    """Start an Oxigraph server on ``workdir`` (RocksDB on disk, as a lab would keep a fleet's
    KB), fill it with the ``n`` tasks (``worker_remote_load``) and time fresh-process opens of
    it; ``None`` (and the reason in ``res``) when it cannot be started or filled."""
    from service.oxigraph_server import OxigraphServer
    ways = args.remote_loads or (",".join(REMOTE_LOADS) if n <= 10_000 else "nquads_bulk")
    ways = [w for w in ways.split(",") if w]
    for w in ways:
        if w not in REMOTE_LOADS:
            raise SystemExit(f"--remote-loads: unknown way {w!r}; one of {', '.join(REMOTE_LOADS)}")
    location = workdir / f"oxigraph_{n}"
    shutil.rmtree(location, ignore_errors=True)
    location.mkdir(parents=True)
    server = OxigraphServer(location=location, timeout_s=int(args.step_timeout))
    LIVE_SERVERS.append(server)  # stopped by main however the run ends
    try:
        server.start()
    except RuntimeError as exc:
        res["remote"] = {"error": str(exc)}
        print(f"  remote: {exc}", flush=True)
        return None
    res["remote"] = {"server": "oxigraph serve --location DIR --union-default-graph (RocksDB)"}
    argv = ["--worker", "remote_load", "--kb", server.url, "--size", str(n)]
    gen_limit = max(600.0, n * 0.01)
    res["remote"]["load"] = run_steps(argv, [f"load_{w}" for w in ways],
                                      {"startup": 120.0, "default": gen_limit}, log, say)
    if "load_s" not in res["remote"]["load"].get(f"load_{ways[-1]}", {}):
        print(f"  remote: loading failed; see {log}", flush=True)
        server.stop()
        return None
    runs = []
    for _ in range(args.opens):
        r = run_steps(["--worker", "open", "--kb", server.url], ["open"],
                      {"startup": 120.0, "default": 120.0}, log, lambda *a: None)
        if "open_s" in r.get("open", {}):
            runs.append(r["open"])
    if runs:
        res["remote"]["open"] = {"runs": runs,
                                 "open": summarize([r["open_s"] for r in runs]),
                                 "open_cpu": summarize([r["open_cpu_s"] for r in runs]),
                                 "import": summarize([r["import_s"] for r in runs]),
                                 "first_query": summarize([r["first_query_s"] for r in runs]),
                                 "rss_mb": statistics.median(r["rss_mb"] for r in runs)}
        print(f"  [{time.perf_counter() - started:6.0f}s] remote open: median "
              f"{fmt_time(res['remote']['open']['open'])} of {len(runs)} fresh processes",
              flush=True)
    return server


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.worker == "generate":
        worker_generate(args)
        return 0
    if args.worker == "open":
        worker_open(args)
        return 0
    if args.worker == "engine":
        worker_engine(args)
        return 0
    if args.worker == "remote_load":
        worker_remote_load(args)
        return 0

    # a terminated run still stops its Oxigraph servers and removes its files (finally below)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    sizes = [int(s.replace("_", "")) for s in args.sizes.split(",") if s.strip()]
    engines = [e for e in args.engines.split(",") if e]
    for e in engines:
        if e not in ENGINES:
            raise SystemExit(f"--engines: unknown engine {e!r}; one of {', '.join(ENGINES)}")
    workdir = Path(args.workdir or tempfile.mkdtemp(prefix="taskkb-bench-"))
    workdir.mkdir(parents=True, exist_ok=True)
    log = workdir / "workers.log"
    out_path = Path(args.output)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    report = {"benchmark": "store (issue 2)", "machine": machine_info(),
              "config": {"sizes": sizes, "engines": engines, "reps": args.reps,
                         "budget_s": args.budget, "opens": args.opens, "writes": args.writes,
                         "step_timeout_s": args.step_timeout, "load_timeout_s": args.load_timeout,
                         "queries": {k: {"sparql": v[0].replace("{{", "{").replace("}}", "}"),
                                         "what": v[1]} for k, v in QUERIES.items()}},
              "sizes": {}}
    m = report["machine"]
    print(f"machine: {m['nproc']} CPUs ({m['cpu']}), {m['memory_gb']} GB, Python {m['python']}, "
          + ", ".join(f"{k} {v}" for k, v in m["packages"].items())
          + f"; code at {m['git_commit']}", flush=True)
    print(f"workdir: {workdir}  (worker stderr: {log})", flush=True)

    def say_for(prefix):
        def say(step, msg):
            if msg.get("cut_off"):
                text = f"> {msg['limit_s']:g} s (cut off)"
            elif "median_s" in msg:
                text = f"median {fmt_time(msg)} n={msg['n']}"
            elif "load_s" in msg:
                text = f"{msg['load_s']:.2f} s, RSS {msg['rss_mb']:.0f} MB"
            else:
                text = ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                                 for k, v in msg.items() if not isinstance(v, dict))
            print(f"  [{time.perf_counter() - started:6.0f}s] {prefix} {step}: {text}", flush=True)
        return say

    try:
        for n in sizes:
            print(f"\n--- {n:,} tasks", flush=True)
            kb_path, nt_path = workdir / f"kb_{n}.sqlite3", workdir / f"kb_{n}.nt"
            res: dict = {"kb": {}, "open": {}, "engines": {}}
            report["sizes"][str(n)] = res
            base = ["--kb", str(kb_path), "--nt", str(nt_path), "--size", str(n)]
            gen_limit = max(600.0, n * 0.01)
            res["kb"] = run_steps(["--worker", "generate", *base], ["generate", "export"],
                                  {"startup": 120.0, "default": gen_limit}, log, say_for("kb"))
            if "generate_s" not in res["kb"].get("generate", {}):
                print(f"  generation failed; see {log}", flush=True)
                continue
            runs = []
            for _ in range(args.opens):
                r = run_steps(["--worker", "open", *base], ["open"],
                              {"startup": 120.0, "default": 120.0}, log, lambda *a: None)
                if "open_s" in r.get("open", {}):
                    runs.append(r["open"])
            if runs:
                res["open"] = {"runs": runs,
                               "open": summarize([r["open_s"] for r in runs]),
                               "open_cpu": summarize([r["open_cpu_s"] for r in runs]),
                               "import": summarize([r["import_s"] for r in runs]),
                               "first_query": summarize([r["first_query_s"] for r in runs]),
                               "rss_mb": statistics.median(r["rss_mb"] for r in runs)}
                print(f"  [{time.perf_counter() - started:6.0f}s] open: median "
                      f"{fmt_time(res['open']['open'])} of {len(runs)} fresh processes", flush=True)
            server = None
            for e in engines:
                steps = ["load", *QUERIES]
                if e in ("ours", "remote"):
                    steps += list(WRITE_STEPS)
                if e == "remote":
                    steps += list(ROUND_TRIPS)
                kb_arg = base
                if e == "remote":
                    server = remote_server(n, args, workdir, res, log, say_for("remote"), started)
                    if server is None:
                        continue
                    kb_arg = ["--kb", server.url, "--nt", str(nt_path), "--size", str(n)]
                argv = ["--worker", "engine", "--engine", e, *kb_arg, "--reps", str(args.reps),
                        "--budget", str(args.budget), "--writes", str(args.writes)]
                limits = {"startup": 120.0, "load": args.load_timeout,
                          "default": args.step_timeout}
                res["engines"][e] = run_steps(argv, steps, limits, log, say_for(e))
                if server is not None:
                    res["remote"]["server_disk_mb"] = _du_mb(server.location)
                    server.stop()
                    shutil.rmtree(server.location, ignore_errors=True)
                    server = None
            res["mismatches"] = mismatches(res["engines"])
            res["loadavg_after"] = os.getloadavg()  # other work on the machine skews timings
            report["elapsed_s"] = time.perf_counter() - started
            out_path.write_text(json.dumps(report, indent=1) + "\n")
    finally:
        for w in LIVE_WORKERS:
            w.kill()
        for server in LIVE_SERVERS:
            server.stop()
        if not args.keep and not args.workdir:
            shutil.rmtree(workdir, ignore_errors=True)
        elif not args.keep:
            for f in workdir.glob("kb_*"):
                f.unlink(missing_ok=True)

    report["elapsed_s"] = time.perf_counter() - started
    out_path.write_text(json.dumps(report, indent=1) + "\n")
    text = "\n".join(size_report(int(n), r, False) for n, r in report["sizes"].items())
    md = "\n".join(size_report(int(n), r, True) for n, r in report["sizes"].items())
    out_path.with_suffix(".md").write_text(md)
    print("\n" + text)
    print("ratios are engine time / ours (kb.sparql) time: 3x = three times slower than ours, "
          "0.3x = faster.")
    print(f"total {report['elapsed_s']:.0f} s; results in {out_path} and {out_path.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
