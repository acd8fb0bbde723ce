"""``POST /run`` with ``Accept: text/event-stream``: the run's EVENTs as they happen, the robot's
place, the result last; stopping a run (``DELETE /run/{ID}``, or closing the stream) really
ends it. The shape through the app in process; stopping through a real ``taskkb serve``."""

from __future__ import annotations

import json
import time

import httpx
import pytest

from kb import KnowledgeBase, examples
from tests.conftest import own_app, unchanged

SSE = {"Accept": "text/event-stream"}
QRIO_WORLD = {"world": "lab", "robot": {"at": "door"},
              "people": [{"name": "Kevin", "at": [10.3, 2.3], "from": 0, "talk": 3}]}


def parse(lines) -> list[tuple[str, dict]]:
    """Server-Sent Events from text lines: (event name, data), 'message' when unnamed."""
    out, name, data = [], "message", []
    for line in lines:
        if line == "":
            if data:
                out.append((name, json.loads("\n".join(data))))
            name, data = "message", []
        elif line.startswith("event:"):
            name = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].strip())
    return out


def store(client):
    kb = client.app.state.kb
    for s in (examples.give_the_qrio_tour(), examples.drive_around_the_lab()):
        kb.save(s)
    return client


@pytest.fixture
def stored(client):
    return store(client)


@pytest.fixture(scope="module")
def _stored_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        yield store(c)


@pytest.fixture
def stored_once(_stored_app):
    """The app with the tasks stored, once for the module's refused requests: the KB must be
    unchanged after each, and no run is left."""
    with unchanged(_stored_app):
        yield _stored_app


def test_stream_gives_events_as_they_happen_and_the_result_last(stored):
    r = stored.post("/run", json={"activity": "give the QRIO tour", "world": QRIO_WORLD,
                                  "max_time": 120, "picture": True}, headers=SSE)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/event-stream")
    events = parse(r.text.splitlines())
    kinds = [k for k, _ in events]
    assert kinds[0] == "run" and kinds[-1] == "result" and kinds.count("result") == 1
    head = events[0][1]
    assert head["activity"] == "give the QRIO tour" and head["max_time"] == 120
    assert "QRIOs" in head["world"]["locations"] and head["world"]["obstacles"]
    assert r.headers["x-run"] == head["run"]
    result = events[-1][1]
    assert result["status"] == "success" and result["picture"].startswith("data:image/png")
    # the unnamed messages are the transcript, in order, each the moment it happened
    assert [d for k, d in events if k == "message"] == result["transcript"]
    progress = [d for k, d in events if k == "progress"]
    ts = [p["t"] for p in progress]
    assert ts == sorted(ts) and ts[0] == 0 and ts[-1] >= result["sim_time"] - 0.6
    assert all({"x", "y", "max_time"} <= set(p) for p in progress)
    # an event comes after the progress line of its own time, before later ones
    first_goto = next(i for i, (k, d) in enumerate(events) if k == "message"
                      and d["event"] == "goto")
    before = [d["t"] for k, d in events[:first_goto] if k == "progress"]
    assert before and before[-1] <= events[first_goto][1]["t"]
    # the same run without the stream answers the same
    plain = stored.post("/run", json={"activity": "give the QRIO tour", "world": QRIO_WORLD,
                                      "max_time": 120}).json()
    assert plain["transcript"] == result["transcript"] and "reason" not in plain


@pytest.mark.parametrize("body, code, word", [
    ({"activity": "juggle"}, 404, "juggle"),
    ({"activity": "say", "world": "atlantis"}, 422, "atlantis"),
    ({"activity": "say", "max_time": -1}, 422, "max_time"),
])
def test_bad_requests_fail_before_the_stream_opens(stored_once, body, code, word):
    r = stored_once.post("/run", json=body, headers=SSE)
    assert r.status_code == code and word in r.json()["detail"]
    assert stored_once.get("/run").json() == []


def test_stopping_an_unknown_run_is_404(stored_once):
    r = stored_once.delete("/run/0123")
    assert r.status_code == 404 and "0123" in r.json()["detail"]


@pytest.fixture
def server(tmp_path):
    from tests.service.test_serve import serving
    kb_path = tmp_path / "live.sqlite3"
    with KnowledgeBase.open(kb_path) as kb:
        for make in (examples.patrol_the_lab, examples.drive_around_the_lab,
                     examples.sound_the_alert):
            kb.save(make())
    with serving(kb_path) as s:
        yield s


def _open(server, max_time=600):
    """Start 'patrol the lab' in a lab nobody visits: it goes round until max_time."""
    client = httpx.Client(timeout=60)
    req = client.build_request("POST", server.url + "/run", headers=SSE,
                               json={"activity": "patrol the lab", "world": "lab",
                                     "max_time": max_time})
    resp = client.send(req, stream=True)
    assert resp.status_code == 200
    return client, resp


def test_delete_stops_a_streaming_run(server):
    client, resp = _open(server)
    lines, run_id = [], None
    try:
        it = resp.iter_lines()
        for line in it:
            lines.append(line)
            if line.startswith("data:") and run_id is None:
                run_id = json.loads(line[5:])["run"]
                assert httpx.get(server.url + "/run").json() == [run_id]
            if lines[-2:-1] == ["event: progress"] and json.loads(line[5:])["t"] >= 5:
                break
        assert httpx.delete(f"{server.url}/run/{run_id}").status_code == 204
        lines.extend(it)
    finally:
        resp.close()
        client.close()
    events = parse(lines + [""])
    kind, result = events[-1]
    assert kind == "result" and result["status"] == "fail" and result["reason"] == "stopped"
    assert 5 <= result["sim_time"] < 60  # it ended soon after, far before max_time
    assert httpx.get(server.url + "/run").json() == []
    assert httpx.delete(f"{server.url}/run/{run_id}").status_code == 404


def test_closing_the_stream_ends_the_run(server):
    client, resp = _open(server)
    try:
        it = resp.iter_lines()  # held, so the loop's end does not close the response
        for line in it:
            if line.startswith("event: progress"):
                break
        assert len(httpx.get(server.url + "/run").json()) == 1
    finally:
        resp.close()
        client.close()
    deadline = time.monotonic() + 20
    while httpx.get(server.url + "/run").json():
        assert time.monotonic() < deadline, "the run went on after its stream closed"
        time.sleep(0.1)


def test_too_many_streaming_runs_is_a_503(stored, monkeypatch):
    from service import live_run
    monkeypatch.setattr(live_run, "MAX_LIVE", 0)
    r = stored.post("/run", json={"activity": "say", "params": {"text": "hi"}}, headers=SSE)
    assert r.status_code == 503 and "at most 0" in r.json()["detail"]
    assert stored.post("/run", json={"activity": "say", "params": {"text": "hi"}}
                       ).status_code == 200  # the plain answer is not limited by it
