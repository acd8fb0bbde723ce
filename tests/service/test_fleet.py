"""A fleet on one knowledge base (issue 6 part 4): two ``taskkb serve`` processes, one per robot,
on one real Oxigraph server, each with its own token.

What one robot learns the other uses at once: a task taught by dialog to robot A runs on robot
B, and a behavior network robot B learned by watching robot A (seed 002's robot-to-robot
teaching) is stored where robot A -- and any robot -- runs it.
"""

from __future__ import annotations

from contextlib import ExitStack

import httpx
import pytest

from tests.service.test_serve import serving

TOKENS = {"a": "token-robot-a", "b": "token-robot-b"}


@pytest.fixture
def fleet(remote_url, tmp_path):
    """Robot A's and robot B's services; each knows its own caller by name (``--tokens``), so
    provenance says which robot learned what."""
    with ExitStack() as stack:
        robots = {}
        for name, token in TOKENS.items():
            tokens = tmp_path / f"tokens-{name}"
            tokens.write_text(f"robot-{name} {token}\n")
            server = stack.enter_context(serving(remote_url, "--tokens", str(tokens),
                                                 log_dir=tmp_path))
            client = stack.enter_context(httpx.Client(
                base_url=server.url, timeout=120,
                headers={"Authorization": f"Bearer {token}"}))
            robots[name] = client
        yield robots


def test_a_task_taught_to_one_robot_runs_on_the_other(fleet):
    a, b = fleet["a"], fleet["b"]
    sid = a.post("/dialog", json={}).json()["session"]
    for text in ("When I say sound the alert", "If you see Kevin", "say hi Kevin",
                 "Otherwise", "say intruder alert", "Thank you"):
        assert a.post(f"/dialog/{sid}", json={"text": text}).status_code == 200
    # robot B knows it at once: stored (taught through robot A), in its repertoire, and it runs
    seen = b.get("/activities/sound the alert").json()
    assert seen["kind"] == "task"
    assert (seen["provenance"]["agent"], seen["provenance"]["how"]) == ("robot-a", "dialog")
    assert b.get("/repertoire", params={"q": "sound the alert"}).json()[0]["label"] == \
        "sound the alert"
    r = b.post("/run", json={"activity": "sound the alert", "max_time": 20,
                             "world": {"world": "lab", "people": [{"name": "Kevin",
                                                                   "at": "QRIOs"}]}})
    assert r.status_code == 200, r.text
    assert r.json()["status"] == "success"
    assert [e["text"] for e in r.json()["transcript"] if e["event"] == "say"] == ["hi Kevin"]
    # a token belongs to its own robot's service only
    r = httpx.delete(str(b.base_url) + "/activities/sound the alert",
                     headers={"Authorization": f"Bearer {TOKENS['a']}"})
    assert r.status_code == 401
    assert a.get("/activities/sound the alert").status_code == 200


def test_a_network_one_robot_learned_from_another_lands_for_every_robot(fleet):
    from reasoning.behavior_network import learn_network
    from sim.robot_teacher import ROBOT_EPSILON, robot_teaches
    from sim.worlds import arena
    from tests.service.test_networks import visiting_trace

    a, b = fleet["a"], fleet["b"]
    # robot A learned the visiting task from a human (its trace posted to its own service)
    r = a.post("/networks", json={"label": "visit the targets", "trace": visiting_trace()})
    assert r.status_code == 200, r.text
    known = learn_network(visiting_trace(), "visit the targets").network
    # robot B follows robot A through the arena and learns the task from it (seed 002, V)
    episode = robot_teaches(known, arena.VISITING, "visit the targets", seed=1)
    assert episode.status == "success"
    r = b.post("/networks", json={"label": "visit the targets as taught by robot A",
                                  "trace": episode.trace, "epsilon": ROBOT_EPSILON})
    assert r.status_code == 200, r.text
    # every robot has it: robot A runs what robot B learned from it
    stored = a.get("/activities/visit the targets as taught by robot A").json()
    assert stored["kind"] == "network"
    assert (stored["provenance"]["agent"], stored["provenance"]["how"]) == \
        ("robot-b", "observation")
    assert [n["behavior"] for n in stored["nodes"]] == [n["behavior"] for n in r.json()["nodes"]]
    r = a.post("/run", json={"activity": "visit the targets as taught by robot A",
                             "world": arena.VISITING, "max_time": 120})
    assert r.status_code == 200, r.text
    assert r.json()["status"] == "success"
    signals = [e["node"] for e in r.json()["transcript"] if e["event"] == "signal"]
    assert set(signals) == {n.id for n in known.nodes if n.id != "Init"}


def _children(pid: int) -> list[int]:
    from pathlib import Path
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        children = (task / "children").read_text().split()
        out += [int(c) for c in children]
    return out


def test_serve_runs_several_workers_on_a_server_kb(remote_url, tmp_path):
    """``--workers 2`` on a SPARQL server's KB: two worker processes answer, and what one
    stores the other reads (the KB is the server, not a process's memory)."""
    with serving(remote_url, "--workers", "2", "--token", "w", log_dir=tmp_path) as server:
        assert "2 worker processes" in server.output()
        auth = {"Authorization": "Bearer w"}
        sid = httpx.post(server.url + "/dialog", json={}, headers=auth).json()["session"]
        assert len(sid) > 8
        label = "deliver the box"
        from tests.reliability.conftest import trace
        r = httpx.post(server.url + "/networks", json={"label": label, "trace": trace(0),
                                                       "min_duration": 0.5}, headers=auth)
        assert r.status_code == 200, r.text
        pids = set()
        for _ in range(40):  # a new connection each time: the kernel spreads them
            with httpx.Client() as c:
                assert c.get(server.url + f"/activities/{label}").json()["kind"] == "network"
        deadline = __import__("time").monotonic() + 30
        while len(pids) < 2 and __import__("time").monotonic() < deadline:
            pids = set(_children(server.proc.pid)) - {server.proc.pid}
            pids = {p for p in pids if "python" in open(f"/proc/{p}/cmdline").read()}
        assert len(pids) >= 2, pids


def test_several_workers_share_one_store_process_on_a_kb_directory(tmp_path):
    """``--workers 2`` on a KB directory: one store process holds it, both workers are its
    clients, and what one stores the other reads."""
    with serving(tmp_path / "kb", "--workers", "2", "--token", "w", log_dir=tmp_path) as server:
        assert "2 worker processes" in server.output()
        auth = {"Authorization": "Bearer w"}
        from tests.reliability.conftest import trace
        r = httpx.post(server.url + "/networks", json={"label": "deliver the box",
                                                       "trace": trace(0), "min_duration": 0.5},
                       headers=auth)
        assert r.status_code == 200, r.text
        for _ in range(10):  # a new connection each time: the kernel spreads them
            with httpx.Client() as c:
                assert c.get(server.url + "/activities/deliver the box").json()["kind"] == \
                    "network"
