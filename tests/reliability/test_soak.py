"""A bounded soak of mixed operations against one real ``taskkb serve``: memory stays flat.

Two client threads each run :data:`ROUNDS` rounds of a fixed mix -- teach a demonstration,
re-learn one of a few task maps (so the KB's size stays bounded and what grows is only what
leaks), a short ``POST /run``, a dialog opened, taught and closed, a SPARQL SELECT, a
repertoire query. After :data:`WARMUP` rounds the server's resident memory (``/proc/PID/status``
VmRSS) is sampled after every round of the first thread; the last samples may exceed the first
ones by at most ``GROWTH_LIMIT``. Bounded by request counts, not by time: a slow machine takes
longer, it does not test less.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import httpx

from tests.reliability.conftest import AUTH, DEMOS, TOKEN, serving, snapshots

ROUNDS = 20  # rounds of the mix per thread (10 requests each)
WARMUP = 5  # rounds before memory is sampled
GROWTH_LIMIT = 40 * 1024  # kB between the first and the last samples


def rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def mixed(url: str, n: int, counts: dict, errors: list, sample) -> None:
    with httpx.Client(base_url=url, headers=AUTH, timeout=60) as c:
        for i in range(ROUNDS):
            if errors:
                return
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
            if n == 0 and i >= WARMUP:
                sample()


def test_soak_of_mixed_operations_keeps_memory_flat(tmp_path):
    counts: dict = {}
    errors: list = []
    samples: list[int] = []
    with serving(tmp_path / "kb.sqlite3", "--token", TOKEN) as server:
        pid = server.proc.pid
        started = time.monotonic()
        threads = [threading.Thread(target=mixed, args=(server.url, n, counts, errors,
                                                        lambda: samples.append(rss_kb(pid))))
                   for n in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=600)
            assert not t.is_alive()
        took = time.monotonic() - started
    assert not errors, errors[:5]
    first, last = min(samples[:3]), max(samples[-3:])
    print(f"\nreliability/soak: {sum(counts.values())} requests in {took:.0f} s, "
          f"server RSS {first // 1024} MB -> {last // 1024} MB (peak "
          f"{max(samples) // 1024} MB, {len(samples)} samples)")
    assert last - first < GROWTH_LIMIT, samples
