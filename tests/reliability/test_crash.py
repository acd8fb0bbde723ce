"""kill -9 of a real ``taskkb serve`` in the middle of a burst of writes (issue 7).

Four client threads write at once -- demonstrations into one task graph (seed 003), task maps
(seed 001), behavior networks (seed 002) and deletes of maps already acknowledged -- and the
server is killed with SIGKILL once a set number of writes have been acknowledged, while others
are still in flight. It is then restarted on the same file. Every write answered 2xx must be
there and equal to what the server answered; every acknowledged delete must stay deleted; the
graph's Reach -> Take weight must be at least the acknowledged demonstrations and at most the
ones sent (a write cut off in flight may or may not have committed: both are correct). This is
done for several kill/restart cycles on one KB, and at the end the file opens cleanly in
process (no KBFileError) and holds the same. It runs on both backends: the embedded file, and
the remote KB in a real Oxigraph server (the service killed, the server holding the KB).
"""

from __future__ import annotations

import os
import signal
import threading

import httpx

from kb import KnowledgeBase
from tests.reliability.conftest import (AUTH, DEMOS, TOKEN, reach_take_weight, request,
                                        serving, snapshots, trace)

CYCLES = 3          # kill -9 / restart cycles on the same KB
KILL_AFTER = 24     # acknowledged writes in a cycle before the kill
MAX_OPS = 60        # per thread and cycle: the burst is bounded even if the kill came late
GRAPH = "burst"


class Ledger:
    """What the clients sent and what the server acknowledged, across cycles."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.maps: dict[str, dict] = {}      # acknowledged task maps: label -> answer
        self.networks: dict[str, dict] = {}  # acknowledged networks: label -> answer
        self.deleted: set[str] = set()       # acknowledged deletes
        self.delete_sent: set[str] = set()   # deletes sent (answered or not)
        self.demos_acked = 0
        self.demos_sent = 0
        self.acked_in_cycle = 0
        self.in_flight = 0
        self.in_flight_at_kill: list[int] = []
        self.enough = threading.Event()
        self.errors: list[BaseException] = []

    def ack(self) -> None:
        self.acked_in_cycle += 1
        if self.acked_in_cycle >= KILL_AFTER:
            self.enough.set()


def _writer(url: str, kind: str, cycle: int, ledger: Ledger) -> None:
    try:
        _write(url, kind, cycle, ledger)
    except BaseException as exc:  # a failed assertion in a thread must fail the test
        ledger.errors.append(exc)
        ledger.enough.set()


def _write(url: str, kind: str, cycle: int, ledger: Ledger) -> None:
    with httpx.Client(base_url=url, headers=AUTH, timeout=30) as client:
        for i in range(MAX_OPS):
            label = f"{kind} {cycle}-{i}"
            if kind == "demo":
                with ledger.lock:
                    ledger.demos_sent += 1
                    ledger.in_flight += 1
                r = request(client, "POST", f"/graphs/{GRAPH}/demonstrations",
                            json={"steps": DEMOS[i % 2]})
            elif kind == "map":
                with ledger.lock:
                    ledger.in_flight += 1
                r = request(client, "POST", "/taskmaps",
                            json={"label": label, "snapshots": snapshots(i)})
            elif kind == "net":
                with ledger.lock:
                    ledger.in_flight += 1
                r = request(client, "POST", "/networks", json={"label": label, "trace": trace(i)})
            else:  # delete a map whose creation was acknowledged
                with ledger.lock:
                    todo = sorted(set(ledger.maps) - ledger.delete_sent)
                    if not todo:
                        victim = None
                    else:
                        victim = todo[0]
                        ledger.delete_sent.add(victim)
                        ledger.in_flight += 1
                if victim is None:
                    if ledger.enough.wait(0.05):
                        return
                    continue
                r = request(client, "DELETE", f"/activities/{victim}")
            with ledger.lock:
                ledger.in_flight -= 1
                if r is None:          # the server is gone: this write was not acknowledged
                    return
                assert r.status_code < 500, (kind, r.status_code, r.text)
                assert r.is_success, (kind, r.status_code, r.text)
                if kind == "demo":
                    ledger.demos_acked += 1
                elif kind == "map":
                    ledger.maps[label] = r.json()
                elif kind == "net":
                    ledger.networks[label] = r.json()
                else:
                    ledger.deleted.add(victim)
                ledger.ack()


def _check_over_http(url: str, ledger: Ledger) -> None:
    with httpx.Client(base_url=url, timeout=30) as client:
        for label, sent in ledger.maps.items():
            r = client.get(f"/activities/{label}")
            if label in ledger.deleted:
                assert r.status_code == 404, (label, r.text)
            elif label not in ledger.delete_sent:
                assert r.status_code == 200, (label, r.text)
                got = r.json()
                assert got["kind"] == "taskmap"
                assert (got["steps"], got["final"]) == (sent["steps"], sent["final"]), label
        for label, sent in ledger.networks.items():
            got = client.get(f"/activities/{label}").json()
            assert got["kind"] == "network", (label, got)
            assert (got["nodes"], got["links"]) == (sent["nodes"], sent["links"]), label
        r = client.get(f"/graphs/{GRAPH}")
        weight = reach_take_weight(r.json()) if r.status_code == 200 else 0
        assert ledger.demos_acked <= weight <= ledger.demos_sent, \
            (ledger.demos_acked, weight, ledger.demos_sent)


def test_kill_9_in_a_burst_of_writes_loses_no_acknowledged_write(tmp_path, location):
    """On each backend: the KB file, or a real Oxigraph server the killed service wrote to."""
    kb_path = location
    ledger = Ledger()
    for cycle in range(CYCLES):
        with serving(kb_path, "--token", TOKEN, log_dir=tmp_path) as server:
            _check_over_http(server.url, ledger)  # what the previous kill left
            ledger.acked_in_cycle = 0
            ledger.enough.clear()
            threads = [threading.Thread(target=_writer, args=(server.url, kind, cycle, ledger))
                       for kind in ("demo", "map", "net", "delete")]
            for t in threads:
                t.start()
            assert ledger.enough.wait(120), "the burst never reached the kill point"
            with ledger.lock:
                ledger.in_flight_at_kill.append(ledger.in_flight)
                os.kill(server.proc.pid, signal.SIGKILL)
            server.proc.wait(timeout=30)
            for t in threads:
                t.join(timeout=60)
                assert not t.is_alive()
            assert server.proc.returncode == -signal.SIGKILL
            assert not ledger.errors, ledger.errors
    with serving(kb_path, "--token", TOKEN, log_dir=tmp_path) as server:
        _check_over_http(server.url, ledger)
    with KnowledgeBase.open(kb_path) as kb:  # opens cleanly, in process too
        for label, sent in ledger.maps.items():
            if label not in ledger.delete_sent:
                assert kb.load(label).to_dict()["steps"] == sent["steps"]
        assert ledger.demos_acked <= reach_take_weight(kb.load(GRAPH, kind="graph").to_dict())
    acked = len(ledger.maps) + len(ledger.networks) + len(ledger.deleted) + ledger.demos_acked
    print(f"\nreliability/crash ({type(kb).__name__}): {CYCLES} kill -9 cycles, {acked} acknowledged writes "
          f"({ledger.demos_acked} demonstrations, {len(ledger.maps)} task maps, "
          f"{len(ledger.networks)} networks, {len(ledger.deleted)} deletes), writes in flight "
          f"at each kill: {ledger.in_flight_at_kill}, none lost")
    assert acked >= CYCLES * KILL_AFTER
