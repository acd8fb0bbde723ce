"""Clear ends (issue #14 item 5): every fail or timeout of POST /run carries a reason; a
behavior called without what it needs is refused before the run, with a 422."""

from __future__ import annotations

from kb.structures import Task, TaskItem


def test_a_stored_task_calling_say_without_text_is_refused(client):
    kb = client.app.state.kb
    kb.save(Task("mumble", [TaskItem("1", activity="say", params={}, on_success="2"),
                            TaskItem("2", activity="go to", params={"location": "door"})]))
    r = client.post("/run", json={"activity": "mumble", "world": "lab"})
    assert r.status_code == 422
    assert "item 1" in r.json()["detail"] and "params.text" in r.json()["detail"]
    kb.save(Task("wander", [TaskItem("1", activity="say", params={"text": "off I go"},
                                     on_success="2"),
                            TaskItem("2", activity="go to", params={})]))
    kb.save(Task("outer", [TaskItem("1", activity="wander")]))
    r = client.post("/run", json={"activity": "outer", "world": "lab"})
    assert r.status_code == 422
    assert "'wander', item 2" in r.json()["detail"] and "params.location" in r.json()["detail"]


def test_fail_and_timeout_carry_a_reason(client):
    kb = client.app.state.kb
    kb.save(Task("to nowhere", [TaskItem("1", activity="go to",
                                         params={"location": "the moon"})]))
    r = client.post("/run", json={"activity": "to nowhere", "world": "lab", "max_time": 10})
    body = r.json()
    assert body["status"] == "fail" and "the moon" in body["reason"]
    end = [e for e in body["transcript"] if e["event"] == "task_end"][-1]
    assert end["status"] == "fail" and end["reason"]
    r = client.post("/run", json={"activity": "go to", "params": {"location": "QRIOs"},
                                  "world": "lab", "max_time": 3})
    body = r.json()
    assert body["status"] == "timeout"
    assert "max_time 3" in body["reason"] and "goto" in body["reason"]
    r = client.post("/run", json={"activity": "say", "params": {"text": "hi"}, "world": "lab"})
    assert r.json()["status"] == "success" and "reason" not in r.json()
