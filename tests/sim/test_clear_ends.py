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


def test_a_timeout_ends_every_running_task_with_the_reason(client):
    """A run cut off at max_time closes each task still running, innermost first, with a
    task_end of status timeout and the run's reason."""
    from kb.structures import Condition
    kb = client.app.state.kb
    never = Condition("present", "Kevin", negated=True, text="Kevin is not here")
    kb.save(Task("chatter", [
        TaskItem("1", "while", condition=never, on_success="2", on_failure=None),
        TaskItem("2", activity="say", params={"text": "still here"}, on_success="1")], first="1"))
    kb.save(Task("host", [TaskItem("1", activity="chatter")]))
    body = client.post("/run", json={"activity": "host", "world": "lab", "max_time": 3}).json()
    assert body["status"] == "timeout" and body["reason"]
    starts = [e["label"] for e in body["transcript"] if e["event"] == "task_start"]
    ends = [e for e in body["transcript"] if e["event"] == "task_end"]
    assert starts == ["host", "chatter"]
    assert [(e["label"], e["status"], e["reason"]) for e in ends] == [
        ("chatter", "timeout", body["reason"]), ("host", "timeout", body["reason"])]
    assert ends[-1] is body["transcript"][-1] or ends[-1] == body["transcript"][-1]


def test_a_trace_of_a_behavior_without_its_target_is_refused(client, auth):
    """Every behavior a learner owns acts on something: "Track" alone would track nothing
    until its time ran out (issue #14), so the trace is refused at training."""
    from reasoning.behavior_network import trace_from_intervals
    for bid, example in (("Track", "Track(green)"), ("PickUp", "PickUp(box)"),
                         ("OpenDoor", "OpenDoor(door)")):
        trace = trace_from_intervals({bid: [(0, 5)]}, 0.5, 6)
        r = client.post("/networks", json={"label": "aimless", "trace": trace}, headers=auth)
        assert r.status_code == 422
        assert r.json()["detail"] == (f"trace.frames[0].effects: {bid!r} names no target; "
                                      f"{bid} needs one, as in {example!r}")
    assert client.get("/activities/aimless").status_code == 404
