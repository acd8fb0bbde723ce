"""8 concurrent writers and readers against one real ``taskkb serve`` (issue 7): no 5xx, no
lost or torn structure. The load is bounded by request counts, not by time: each writer sends
:data:`WRITES` writes, and the readers read until the writers are done, so a slow machine
makes the test take longer, never test less.

Writers: two threads teach demonstrations into one shared task graph (seed 003), one stores
task maps (seed 001) under new labels, one stores behavior networks (seed 002) and flips one
label between two different task maps. Readers: one re-reads acknowledged structures and
compares them with what the write answered, one reads the flipped label (it must be one of the
two maps whole, never a mix), one reads the graph (its weight never goes down and never passes
the demonstrations sent), one asks the repertoire, similarity and SPARQL. At the end every
acknowledged structure loads back equal and the graph's Reach -> Take weight equals the number
of acknowledged demonstrations exactly.
"""

from __future__ import annotations

import random
import threading
import time

import httpx

from tests.reliability.conftest import (AUTH, DEMOS, TOKEN, reach_take_weight, serving,
                                        snapshots, trace)

WRITES = 15  # writes per writer thread (the network writer also flips a label each time)
GRAPH = "shared"
FLIP = "flip the table"


class Shared:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.stored: dict[str, tuple[str, dict]] = {}  # label -> (kind, acknowledged answer)
        self.flip: list[dict] = []                     # the two maps FLIP may hold
        self.demos_sent = 0
        self.demos_acked = 0
        self.requests = 0
        self.errors: list[str] = []
        self.stop = threading.Event()

    def check(self, r: httpx.Response, what: str) -> bool:
        with self.lock:
            self.requests += 1
        if r.status_code >= 500:
            self.errors.append(f"{what}: {r.status_code} {r.text[:200]}")
        return r.is_success


def _same(kind: str, got: dict, sent: dict) -> bool:
    keys = ("steps", "final") if kind == "taskmap" else ("nodes", "links")
    return got.get("kind") == kind and all(got.get(k) == sent[k] for k in keys)


def demo_writer(c: httpx.Client, s: Shared, n: int) -> None:
    i = n
    for _ in range(WRITES):
        with s.lock:
            s.demos_sent += 1
        r = c.post(f"/graphs/{GRAPH}/demonstrations", json={"steps": DEMOS[i % 2]})
        if s.check(r, "demonstration"):
            with s.lock:
                s.demos_acked += 1
        else:
            s.errors.append(f"demonstration refused: {r.status_code} {r.text[:200]}")
        i += 1


def map_writer(c: httpx.Client, s: Shared, n: int) -> None:
    i = 0
    for _ in range(WRITES):
        label = f"map {i}"
        r = c.post("/taskmaps", json={"label": label, "snapshots": snapshots(i % 50)})
        if s.check(r, "taskmap"):
            with s.lock:
                s.stored[label] = ("taskmap", r.json())
        else:
            s.errors.append(f"taskmap refused: {r.status_code} {r.text[:200]}")
        i += 1


def network_writer(c: httpx.Client, s: Shared, n: int) -> None:
    i = 0
    for _ in range(WRITES):
        label = f"net {i}"
        r = c.post("/networks", json={"label": label, "trace": trace(i)})
        if s.check(r, "network"):
            with s.lock:
                s.stored[label] = ("network", r.json())
        else:
            s.errors.append(f"network refused: {r.status_code} {r.text[:200]}")
        r = c.post("/taskmaps", json={"label": FLIP, "snapshots": snapshots(100 + i % 2)})
        if not s.check(r, "flip"):
            s.errors.append(f"flip refused: {r.status_code} {r.text[:200]}")
        i += 1


def structure_reader(c: httpx.Client, s: Shared, n: int) -> None:
    rng = random.Random(n)
    while not s.stop.is_set():
        with s.lock:
            labels = sorted(s.stored)
        if not labels:
            time.sleep(0.01)
            continue
        label = rng.choice(labels)
        kind, sent = s.stored[label]
        r = c.get(f"/activities/{label}")
        if s.check(r, "read") and not _same(kind, r.json(), sent):
            s.errors.append(f"{label}: read back differs from the acknowledged write")


def flip_reader(c: httpx.Client, s: Shared, n: int) -> None:
    while not s.stop.is_set():
        r = c.get(f"/activities/{FLIP}")
        if r.status_code == 404:
            s.check(r, "flip read")
            time.sleep(0.01)
            continue
        if s.check(r, "flip read"):
            got = r.json()
            if not any(_same("taskmap", got, m) for m in s.flip):
                s.errors.append(f"{FLIP}: a torn task map {got.get('steps')}")


def graph_reader(c: httpx.Client, s: Shared, n: int) -> None:
    last = 0
    while not s.stop.is_set():
        r = c.get(f"/graphs/{GRAPH}")
        if r.status_code == 404:
            s.check(r, "graph read")
            continue
        if s.check(r, "graph read"):
            w = reach_take_weight(r.json())
            with s.lock:
                sent = s.demos_sent
            if w < last or w > sent:
                s.errors.append(f"graph weight {w} after {last}, {sent} sent")
            last = w


def query_reader(c: httpx.Client, s: Shared, n: int) -> None:
    q = "SELECT (COUNT(?m) AS ?n) WHERE { ?m a tk:TaskMap }"
    while not s.stop.is_set():
        s.check(c.get("/repertoire", params={"q": "map 3"}), "repertoire")
        s.check(c.get("/similarity", params={"a": "Sweep", "b": "Wipe"}), "similarity")
        s.check(c.get("/sparql", params={"query": q},
                      headers={"Accept": "application/sparql-results+json"}), "sparql")


WRITERS = [demo_writer, demo_writer, map_writer, network_writer]
READERS = [structure_reader, flip_reader, graph_reader, query_reader]


def test_eight_concurrent_writers_and_readers(tmp_path, location):
    """On each backend: the KB file, or the remote KB in a real Oxigraph server."""
    s = Shared()
    s.flip = [{"steps": m["steps"], "final": m["final"]} for m in _flip_maps(tmp_path)]
    with serving(location, "--token", TOKEN, log_dir=tmp_path) as server:
        def work(fn, n):
            try:
                with httpx.Client(base_url=server.url, headers=AUTH, timeout=60) as c:
                    fn(c, s, n)
            except Exception as exc:  # a transport error is a failure too
                s.errors.append(f"{fn.__name__}: {type(exc).__name__}: {exc}")
        writers = [threading.Thread(target=work, args=(fn, n)) for n, fn in enumerate(WRITERS)]
        readers = [threading.Thread(target=work, args=(fn, n))
                   for n, fn in enumerate(READERS, len(WRITERS))]
        started = time.monotonic()
        for t in writers + readers:
            t.start()
        for t in writers:
            t.join(timeout=600)
            assert not t.is_alive()
        s.stop.set()  # the readers stop once every write is answered
        for t in readers:
            t.join(timeout=120)
            assert not t.is_alive()
        took = time.monotonic() - started
        assert not s.errors, s.errors[:5]
        with httpx.Client(base_url=server.url, timeout=60) as c:
            for label, (kind, sent) in s.stored.items():
                assert _same(kind, c.get(f"/activities/{label}").json(), sent), label
            graph = c.get(f"/graphs/{GRAPH}").json()
            assert reach_take_weight(graph) == s.demos_acked == s.demos_sent
    backend = "remote" if isinstance(location, str) else "embedded"
    print(f"\nreliability/concurrency ({backend}): 8 threads for {took:.1f} s, {s.requests} requests "
          f"({s.requests / took:.0f}/s), {s.demos_acked} demonstrations, {len(s.stored)} "
          "structures stored, no 5xx, none lost or torn")
    assert s.demos_acked == 2 * WRITES and len(s.stored) == 2 * WRITES


def _flip_maps(tmp_path) -> list[dict]:
    """The two task maps FLIP alternates between, as the learner makes them."""
    from reasoning.task_map import learn_from_json
    return [learn_from_json(FLIP, snapshots(100 + k)).to_dict() for k in (0, 1)]
