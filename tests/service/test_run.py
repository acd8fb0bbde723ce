"""POST /run through the real FastAPI app: the contract shape, the lab tour, bad input."""

from __future__ import annotations

import pytest

from kb import examples
from sim.worlds.lab import give_the_aibo_tour
from tests.conftest import own_app, unchanged

QRIO_WORLD = {"world": "lab", "robot": {"at": "door"},
              "people": [{"name": "Kevin", "at": [10.3, 2.3], "from": 0, "talk": 3}]}


def store(client):
    kb = client.app.state.kb
    for s in (examples.give_the_qrio_tour(), give_the_aibo_tour(), examples.sound_the_alert()):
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
    """The app with the tours stored, once for the module's refused requests: the KB must be
    unchanged after each."""
    with unchanged(_stored_app):
        yield _stored_app


def test_run_a_stored_task_in_a_scenario(stored):
    r = stored.post("/run", json={"activity": "give the QRIO tour", "world": QRIO_WORLD,
                                  "max_time": 120})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "success" and 20 < body["sim_time"] < 120
    events = body["transcript"]
    assert all({"t", "event"} <= set(e) for e in events)
    assert [e["t"] for e in events] == sorted(e["t"] for e in events)
    gotos = [e for e in events if e["event"] == "goto"]
    assert gotos[0]["location"] == "QRIOs"
    ask = next(e for e in events if e["event"] == "ask")
    assert ask["person"] == "Kevin" and "talk about the QRIOs" in ask["text"]
    assert events[-1] == {**events[-1], "event": "task_end", "status": "success"}


def test_run_fails_when_the_expert_is_absent_and_does_not_change_the_kb(stored):
    before = stored.app.state.kb.triple_count()
    r = stored.post("/run", json={"activity": "give the AIBO tour", "world": "lab",
                                  "max_time": 120})
    assert r.status_code == 200 and r.json()["status"] == "fail"
    says = [e["text"] for e in r.json()["transcript"] if e["event"] == "say"]
    assert says[-1] == "unfortunately Paul is not around to talk about the AIBOs"
    assert stored.app.state.kb.triple_count() == before


def test_run_a_primitive_behavior_and_time_out(stored):
    r = stored.post("/run", json={"activity": "say", "params": {"text": "hello"},
                                  "world": "lab"})
    assert r.json()["status"] == "success"
    assert [e["text"] for e in r.json()["transcript"] if e["event"] == "say"] == ["hello"]
    r = stored.post("/run", json={"activity": "follow", "params": {"person": "Kevin"},
                                  "world": {"world": "lab", "people": [
                                      {"name": "Kevin", "at": "lab center"}]},
                                  "max_time": 5})
    assert r.json()["status"] == "timeout" and r.json()["sim_time"] == pytest.approx(5, abs=0.2)


@pytest.mark.parametrize("body,status,words", [
    ({"activity": "dance the tango", "world": "lab"}, 404, "dance the tango"),
    ({"world": "lab"}, 422, "activity: missing"),
    ({"activity": 7}, 422, "activity"),
    ({"activity": "say", "world": "moon"}, 422, "world: 'moon'"),
    ({"activity": "say", "world": {"people": [{"name": "K"}]}}, 422, "world.people[0].at"),
    ({"activity": "say", "max_time": -1}, 422, "max_time"),
    ({"activity": "say", "max_time": 0}, 422, "max_time"),
    ({"activity": "say", "max_time": "long"}, 422, "max_time"),
    ({"activity": "say", "speed": 3}, 422, "speed: unknown field"),
    ([1, 2], 422, "body"),
])
def test_bad_run_requests_name_the_field(stored_once, body, status, words):
    r = stored_once.post("/run", json=body)
    assert r.status_code == status, r.text
    assert words in r.json()["detail"]


def test_max_time_has_a_default_and_a_cap(stored):
    r = stored.post("/run", json={"activity": "say", "params": {"text": "hi"}})
    assert r.json()["max_time"] == 300
    r = stored.post("/run", json={"activity": "say", "params": {"text": "hi"},
                                  "max_time": 10000})
    assert r.status_code == 200 and r.json()["max_time"] == 600
    assert r.json()["status"] == "success"


def test_run_can_return_a_path_picture(stored):
    import base64
    r = stored.post("/run", json={"activity": "go to", "params": {"location": "door"},
                                  "picture": True, "max_time": 60})
    assert r.json()["status"] == "success"
    url = r.json()["picture"]
    assert url.startswith("data:image/png;base64,")
    assert base64.b64decode(url.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert stored.post("/run", json={"activity": "say", "picture": "yes"}).status_code == 422


def test_run_needs_no_token_but_is_listed_in_openapi(stored):
    assert "/run" in stored.get("/openapi.json").json()["paths"]


def test_a_task_taught_over_http_runs_on_the_robot(client, auth):
    """The contract between the dialog and the executor: teach fig. 6 by POST /dialog, then
    POST /run it with Kevin in sight and with Paul in sight."""
    sid = client.post("/dialog", json={}, headers=auth).json()["session"]
    for text in ("When I say sound the alert", "If you see Kevin", "say hi Kevin",
                 "Otherwise", "say intruder alert", "Thank you"):
        r = client.post(f"/dialog/{sid}", json={"text": text}, headers=auth)
        assert r.status_code == 200, r.text
    for person, words in (("Kevin", "hi Kevin"), ("Paul", "intruder alert")):
        r = client.post("/run", json={"activity": "sound the alert", "max_time": 20, "world": {
            "world": "lab", "people": [{"name": person, "at": "QRIOs"}]}})
        says = [e["text"] for e in r.json()["transcript"] if e["event"] == "say"]
        assert r.json()["status"] == "success" and says == [words]


def test_bad_behavior_params_are_a_422_not_a_crash(stored):
    r = stored.post("/run", json={"activity": "check", "params": {"condition": "x"}})
    assert r.status_code == 422 and "params.condition" in r.json()["detail"]
    r = stored.post("/run", json={"activity": "check", "params": {
        "condition": {"predicate": "sees", "subject": "someone"}}})
    assert r.status_code == 200 and r.json()["status"] == "fail"  # nobody in the lab
    for params in ({"x": "left", "y": 1}, {"location": {"a": 1}}, {"location": [1, None]}):
        r = stored.post("/run", json={"activity": "go to", "params": params, "max_time": 5})
        assert r.status_code == 200 and r.json()["status"] == "fail", params
        assert r.json()["reason"], params
    # a behavior called without what it needs is refused before it runs (issue #14)
    for label, params, words in (("go to", {}, "params.location"), ("say", {}, "params.text"),
                                 ("say", {"text": "  "}, "params.text"),
                                 ("ask", {"text": "hi"}, "params.person")):
        r = stored.post("/run", json={"activity": label, "params": params, "max_time": 5})
        assert r.status_code == 422 and words in r.json()["detail"], (label, params)
