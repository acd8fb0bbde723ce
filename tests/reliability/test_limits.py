"""Work that would never end, bounded by its limit while the service answers others (issue 7).

One real ``taskkb serve`` (``--sparql-timeout 2``) over a KB of some thousands of triples
(the seed cases and 40 learned task maps). Each test starts the bounded work in a thread and,
while it runs, keeps asking ``GET /health`` (and a light KB read) from the main thread:

* a runaway SPARQL query -- a triple cross product with MINUS, which only rdflib's evaluator
  runs -- is stopped at the time limit with a 503, and the next query answers at once;
* an endless task -- seed 000 fig. 7's "patrol the lab" with Kevin never coming, and a tight
  ``while`` loop of ``say`` -- ends with status ``timeout`` at its ``max_time`` sim seconds;
* a huge scene -- a SCENARIO with every list at its size limit runs; one more of any kind,
  or a multi-megabyte body, is refused with a 422 naming the field.
"""

from __future__ import annotations

import threading
import time

import httpx
import pytest

from kb import KnowledgeBase, examples
from kb.structures import Condition, Task, TaskItem
from sim.scenario import LIMITS
from tests.reliability.conftest import AUTH, TOKEN, serving, snapshots

SPARQL_LIMIT = 2.0
RUNAWAY = "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i MINUS { ?a ?b ?i } }"
HEALTH_WAIT = 3.0  # the longest /health may take while the bounded work runs (a loaded CI box)


@pytest.fixture(scope="module", params=["embedded", "remote"])
def live(request, tmp_path_factory):
    """A served KB with the seed cases and 40 task maps, on each backend (the remote one on an
    Oxigraph server of its own)."""
    from tests.oxigraph import OxigraphServer
    folder = tmp_path_factory.mktemp("limits")
    if request.param == "embedded":
        yield from _live(folder / "kb.sqlite3", folder)
    else:
        with OxigraphServer() as oxigraph:
            yield from _live(oxigraph.url, folder)


def _live(path, folder):
    with KnowledgeBase.open(path) as kb:
        for case in examples.ALL.values():
            kb.save(case())
        never = Condition("present", "Kevin", negated=True, text="Kevin is not here")
        kb.save(Task("chatter forever", [
            TaskItem("1", "while", condition=never, on_success="2", on_failure=None),
            TaskItem("2", activity="say", params={"text": "still here"}, on_success="1")],
            first="1"))
    with serving(path, "--token", TOKEN, "--sparql-timeout", str(SPARQL_LIMIT),
                 log_dir=folder) as server:
        with httpx.Client(base_url=server.url, headers=AUTH, timeout=60) as c:
            for i in range(40):
                assert c.post("/taskmaps", json={"label": f"map {i}",
                                                 "snapshots": snapshots(i)}).is_success
            n = c.get("/sparql", params={"query": "SELECT (COUNT(*) AS ?n) WHERE {?s ?p ?o}"})
            server.triples = int(n.json()["results"]["bindings"][0]["n"]["value"])
        yield server


def while_answering(url: str, work) -> tuple[object, dict]:
    """Run ``work()`` in a thread; meanwhile ask /health and a KB-free read over and over.
    Answer work's result and the figures of the health checks."""
    out: dict = {}

    def target():
        try:
            out["result"] = work()
        except BaseException as exc:  # pragma: no cover - surfaced below
            out["error"] = exc
    thread = threading.Thread(target=target)
    started = time.monotonic()
    thread.start()
    waits = []
    with httpx.Client(base_url=url, timeout=30) as c:
        while thread.is_alive():
            t = time.monotonic()
            r = c.get("/health")
            waits.append(time.monotonic() - t)
            assert r.json() == {"status": "ok"}
            time.sleep(0.05)
    thread.join()
    if "error" in out:
        raise out["error"]
    return out["result"], {"took": time.monotonic() - started, "health": len(waits),
                           "worst": max(waits, default=0.0)}


def test_runaway_sparql_is_stopped_at_its_time_limit(live):
    assert live.triples > 2000  # a cross product of thousands cubed: it would never end

    def runaway():
        return httpx.get(live.url + "/sparql", params={"query": RUNAWAY}, timeout=60)
    r, fig = while_answering(live.url, runaway)
    assert r.status_code == 503 and f"time limit of {SPARQL_LIMIT:g} s" in r.json()["detail"]
    assert fig["took"] < SPARQL_LIMIT + 8
    assert fig["health"] >= 3 and fig["worst"] < HEALTH_WAIT
    ok = httpx.get(live.url + "/sparql", params={"query": "ASK { ?t a tk:Task }"}, timeout=30)
    assert ok.json()["boolean"] is True
    print(f"\nreliability/limits: runaway SPARQL over {live.triples} triples stopped after "
          f"{fig['took']:.1f} s (limit {SPARQL_LIMIT:g} s); /health answered {fig['health']} "
          f"times meanwhile, worst {fig['worst'] * 1000:.0f} ms")


@pytest.mark.parametrize("label,world", [
    ("patrol the lab", "lab"),  # seed 000 fig. 7: Kevin never comes, the while never ends
    ("chatter forever", "lab"),  # a while loop whose body takes no time at all
])
def test_endless_task_times_out_at_max_time(live, label, world):
    def endless():
        return httpx.post(live.url + "/run", json={"activity": label, "world": world,
                                                   "max_time": 30}, timeout=120)
    r, fig = while_answering(live.url, endless)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "timeout" and body["sim_time"] == pytest.approx(30, abs=0.2)
    assert body["transcript"][0]["event"] == "task_start"
    assert fig["health"] >= 3 and fig["worst"] < HEALTH_WAIT
    print(f"\nreliability/limits: endless {label!r} ended 'timeout' at {body['sim_time']} sim s "
          f"after {fig['took']:.1f} s wall, {len(body['transcript'])} events; /health "
          f"answered {fig['health']} times, worst {fig['worst'] * 1000:.0f} ms")


def huge_scene(extra: str | None = None) -> dict:
    """A scene with every list at its limit (``extra``: that one one over)."""
    n = {k: v + (k == extra) for k, v in LIMITS.items()}
    return {"world": "lab",
            "locations": {f"spot {i}": [0.02 * i, 0.5] for i in range(n["locations"])},
            "obstacles": [{"from": [20 + 0.1 * i, 20], "to": [20 + 0.1 * i, 20.05]}
                          for i in range(n["obstacles"])],
            "people": [{"name": f"visitor {i}", "at": [30 + 0.1 * i, 30]}
                       for i in range(n["people"])],
            "targets": [{"name": f"t{i}", "color": "red", "at": [40 + 0.1 * i, 40]}
                        for i in range(n["targets"])],
            "zones": {f"zone {i}": {"objects": []} for i in range(n["zones"])}}


def test_huge_scene_is_bounded_by_the_size_limits(live):
    def at_limit():
        return httpx.post(live.url + "/run", json={"activity": "say", "params": {"text": "hi"},
                                                   "world": huge_scene(), "max_time": 5},
                          timeout=120)
    r, fig = while_answering(live.url, at_limit)
    assert r.status_code == 200 and r.json()["status"] == "success", r.text
    assert fig["worst"] < HEALTH_WAIT
    for key, most in LIMITS.items():
        if key not in huge_scene():
            continue  # doors and props are bounded too; their shapes are tested in tests/sim
        t = time.monotonic()
        r = httpx.post(live.url + "/run", json={"activity": "say", "params": {"text": "hi"},
                                                "world": huge_scene(key)}, timeout=60)
        assert r.status_code == 422, (key, r.text)
        assert f"world.{key}: at most {most} allowed, got {most + 1}" in r.json()["detail"]
        assert time.monotonic() - t < 10
    people = [{"name": f"p{i}", "at": [0.001 * i, 0.0]} for i in range(100_000)]  # ~4 MB

    def flood():
        return httpx.post(live.url + "/run", json={"activity": "say", "params": {"text": "hi"},
                                                   "world": {"world": "lab", "people": people}},
                          timeout=120)
    r, fig2 = while_answering(live.url, flood)
    assert r.status_code == 422 and "world.people: at most" in r.json()["detail"]
    assert fig2["worst"] < HEALTH_WAIT
    print(f"\nreliability/limits: a scene at every limit ran in {fig['took']:.1f} s; one over "
          f"each of {len(LIMITS)} limits refused; a 100,000-person body refused in "
          f"{fig2['took']:.1f} s; /health worst {max(fig['worst'], fig2['worst']) * 1000:.0f} ms")
