"""A bounded soak of mixed operations against one real ``taskkb serve``: memory stays flat.

Two client threads loop for ``DURATION`` seconds over a fixed mix -- teach a demonstration,
re-learn one of a few task maps (so the KB's size stays bounded and what grows is only what
leaks), a short ``POST /run``, a dialog opened, taught and closed, a SPARQL SELECT, a
repertoire query. After a warm-up the server's resident memory (``/proc/PID/status`` VmRSS) is
sampled every second; the last samples may exceed the first ones by at most ``GROWTH_LIMIT``.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import httpx

from tests.reliability.conftest import AUTH, DEMOS, TOKEN, serving, snapshots

WARMUP = 4.0
DURATION = 16.0
GROWTH_LIMIT = 40 * 1024  # kB between the first and the last samples


def rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def mixed(url: str, n: int, stop: threading.Event, counts: dict, errors: list) -> None:
    with httpx.Client(base_url=url, headers=AUTH, timeout=60) as c:
        i = 0
        while not stop.is_set():
            answers = [
                c.post("/graphs/soak/demonstrations", json={"steps": DEMOS[i % 2]}),
                c.post("/taskmaps", json={"label": f"soak map {i % 5}",
                                          "snapshots": snapshots(i % 7)}),
                c.post("/run", json={"activity": "say", "params": {"text": f"tick {i}"},
                                     "max_time": 2}),
                c.get("/sparql", params={"query": "SELECT ?m WHERE { ?m a tk:TaskMap }"}),
                c.get("/repertoire", params={"q": f"soak map {i % 5}"}),
            ]
            sid = c.post("/dialog", json={}).json()["session"]
            for text in (f"When I say greet {n} {i % 3}", "say hello", "Thank you"):
                answers.append(c.post(f"/dialog/{sid}", json={"text": text}))
            answers.append(c.delete(f"/dialog/{sid}"))
            for r in answers:
                if not r.is_success:
                    errors.append(f"{r.request.method} {r.request.url.path}: {r.status_code} "
                                  f"{r.text[:200]}")
            counts[n] = counts.get(n, 0) + len(answers) + 1
            i += 1


def test_soak_of_mixed_operations_keeps_memory_flat(tmp_path):
    counts: dict = {}
    errors: list = []
    stop = threading.Event()
    with serving(tmp_path / "kb.sqlite3", "--token", TOKEN) as server:
        pid = server.proc.pid
        threads = [threading.Thread(target=mixed, args=(server.url, n, stop, counts, errors))
                   for n in range(2)]
        for t in threads:
            t.start()
        time.sleep(WARMUP)
        samples = []
        end = time.monotonic() + DURATION
        while time.monotonic() < end and not errors:
            samples.append(rss_kb(pid))
            time.sleep(1.0)
        stop.set()
        for t in threads:
            t.join(timeout=120)
            assert not t.is_alive()
    assert not errors, errors[:5]
    first, last = min(samples[:3]), max(samples[-3:])
    print(f"\nreliability/soak: {sum(counts.values())} requests in {WARMUP + DURATION:.0f} s, "
          f"server RSS {first // 1024} MB -> {last // 1024} MB (peak "
          f"{max(samples) // 1024} MB, {len(samples)} samples)")
    assert last - first < GROWTH_LIMIT, samples
