"""Counted repetition ("say hello 3 times", "go to the door twice") run on the robot.

``docs/dialog.md``: "N times" repeats the activity N times in a row (the paper has no
counter). Taught, the task holds N items; said in execution mode, the robot does it N times.
Both are run here in the lab world (pybullet DIRECT, simulated time) and checked by what the
robot says and where it goes.
"""

from __future__ import annotations

from tests.service.test_dialog import open_session, utter


def said(transcript: list[dict]) -> list[str]:
    return [e["text"] for e in transcript if e["event"] == "say"]


def went(transcript: list[dict]) -> list[str]:
    return [e["location"] for e in transcript if e["event"] == "goto"]


def test_a_taught_count_runs_that_many_times(client, auth):
    sid = open_session(client, auth)
    for text in ("When I say greet them all", "say hello 3 times", "go to the door twice",
                 "then go to the QRIOs", "say bye"):
        assert utter(client, auth, sid, text)["replies"] == (
            ["Ok, let's begin."] if text.startswith("When") else ["Ok."]), text
    assert utter(client, auth, sid, "Thank you")["mode"] == "execution"
    items = client.get("/activities/greet them all").json()["items"]
    assert [i["params"].get("text") or i["params"].get("location") for i in items] == [
        "hello", "hello", "hello", "door", "door", "QRIOs", "bye"]
    r = client.post("/run", json={"activity": "greet them all", "world": "lab", "max_time": 120})
    body = r.json()
    assert r.status_code == 200 and body["status"] == "success", body
    assert said(body["transcript"]) == ["hello", "hello", "hello", "bye"]
    assert went(body["transcript"]) == ["door", "door", "QRIOs"]


def test_a_count_said_in_execution_mode_runs_that_many_times(client, auth):
    sid = open_session(client, auth)
    r = client.post(f"/dialog/{sid}", json={"text": "say hello 3 times", "execute": True,
                                            "max_time": 60}, headers=auth)
    body = r.json()
    assert r.status_code == 200 and body["replies"] == ["Ok, I will say hello 3 times."]
    assert body["run"] == {"activity": "say", "params": {"text": "hello"}, "count": 3}
    assert body["result"]["status"] == "success"
    assert said(body["result"]["transcript"]) == ["hello", "hello", "hello"]
    r = client.post(f"/dialog/{sid}", json={"text": "go to the QRIOs twice", "execute": True,
                                            "max_time": 120}, headers=auth)
    body = r.json()
    assert body["replies"] == ["Ok, I will go to the QRIOs twice."]
    assert body["result"]["status"] == "success"
    assert went(body["result"]["transcript"]) == ["QRIOs", "QRIOs"]
    r = client.post(f"/dialog/{sid}", json={"text": "say hi once", "execute": True,
                                            "max_time": 60}, headers=auth)
    body = r.json()
    assert body["run"] == {"activity": "say", "params": {"text": "hi"}}
    assert said(body["result"]["transcript"]) == ["hi"]
