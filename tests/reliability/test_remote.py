"""The remote backend when its SPARQL server goes away (issue 6, "Bad input and security"; 7).

A real Oxigraph server on a directory is killed (SIGKILL) and restarted on the same port: the
service answers 503 with a message that names the server while it is gone, writes nothing half,
and is back to normal -- without a restart of its own -- once the server is.
"""

from __future__ import annotations

import threading

import pytest
from fastapi.testclient import TestClient

from kb import KnowledgeBase, Task, TaskItem
from ontology.errors import BackendUnavailableError
from service.app import create_app
from tests.oxigraph import OxigraphServer
from tests.service.test_taskmaps import SNAPSHOTS

TOKEN = "remote-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}


@pytest.fixture
def server(tmp_path):
    srv = OxigraphServer(location=tmp_path / "oxigraph").start()
    yield srv
    srv.stop()


def test_server_gone_is_a_503_and_the_service_recovers(server):
    with TestClient(create_app(server.url, token=TOKEN)) as client:
        r = client.post("/taskmaps", json={"label": "set the table", "snapshots": SNAPSHOTS},
                        headers=AUTH)
        assert r.status_code == 200, r.text
        server.stop(kill=True)
        for method, path, body in (("GET", "/activities/set the table", None),
                                   ("GET", "/repertoire?q=set the table", None),
                                   ("POST", "/taskmaps", {"label": "clear the table",
                                                          "snapshots": SNAPSHOTS}),
                                   ("DELETE", "/activities/set the table", None)):
            r = client.request(method, path, json=body, headers=AUTH)
            assert r.status_code == 503, (path, r.status_code, r.text)
            assert server.url in r.json()["detail"] and "not answering" in r.json()["detail"]
        assert client.get("/health").status_code == 200  # the service itself is up
        server.start()
        print("\nreliability/remote: Oxigraph killed -9; 4 requests (2 reads, 2 writes) answered "
              "503 naming the server, /health 200; server restarted: the next requests work, "
              "the refused write is absent")
        assert client.get("/activities/set the table").json()["kind"] == "taskmap"
        assert client.get("/activities/clear the table").status_code == 404  # refused: absent
        r = client.post("/taskmaps", json={"label": "clear the table", "snapshots": SNAPSHOTS},
                        headers=AUTH)
        assert r.status_code == 200, r.text


def _big_task(n: int, size: int = 400) -> Task:
    """A task of ``size`` items (~4,000 triples): a write that takes a while to send."""
    items = [TaskItem(str(i), "activity", activity="say", params={"text": f"{n}-{i}"})
             for i in range(size)]
    return Task(f"long speech {n}", items, first="0")


def test_kill_9_of_the_server_mid_write_tears_nothing(server):
    acked: list[str] = []
    stop = threading.Event()
    errors: list[BaseException] = []

    def writer(kb: KnowledgeBase) -> None:
        n = 0
        while not stop.is_set():
            try:
                kb.save(_big_task(n))
            except BackendUnavailableError:
                return  # the server is gone: this write was not acknowledged
            except BaseException as exc:  # noqa: BLE001 - reported by the test
                errors.append(exc)
                return
            acked.append(f"long speech {n}")
            n += 1

    with KnowledgeBase.open(server.url) as kb:
        thread = threading.Thread(target=writer, args=(kb,))
        thread.start()
        while len(acked) < 5 and thread.is_alive():
            thread.join(0.01)
        server.stop(kill=True)  # while the next write is on its way
        stop.set()
        thread.join(30)
        assert not errors, errors
        server.start()
        stored = {a.label for a in kb.structures("task")}
        assert set(acked) <= stored
        for label in stored:  # acknowledged or not, nothing stored is torn
            n = int(label.rsplit(" ", 1)[1])
            assert kb.load(label) == _big_task(n)
        assert stored - set(acked) <= {f"long speech {len(acked)}"}  # at most the one in flight
    in_flight = "committed" if stored - set(acked) else "not committed"
    print(f"\nreliability/remote: Oxigraph killed -9 after {len(acked)} acknowledged writes of "
          f"~4,000 triples each; restarted: all {len(acked)} there whole, the write in flight "
          f"{in_flight}, nothing torn")
