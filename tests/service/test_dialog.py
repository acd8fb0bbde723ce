"""The dialog over HTTP (``POST /dialog``, ``POST /dialog/{ID}``), the description endpoint and
``taskkb teach``: the real app through TestClient, the real store, the console script."""

from __future__ import annotations

import subprocess
import sys

import pytest

from kb import KnowledgeBase, examples
from tests.conftest import TOKEN
from tests.reasoning.test_dialog_transcripts import ALL, FIG6, FIG7, without_text


def open_session(client, auth) -> str:
    r = client.post("/dialog", json={}, headers=auth)
    assert r.status_code == 200, r.text
    return r.json()["session"]


def utter(client, auth, sid, text, teacher_at=None):
    body = {"text": text} if teacher_at is None else {"text": text, "teacher_at": teacher_at}
    r = client.post(f"/dialog/{sid}", json=body, headers=auth)
    assert r.status_code == 200, r.text
    return r.json()


def test_figs_6_and_7_over_http(client, auth):
    for lines in (FIG6, FIG7):
        sid = open_session(client, auth)
        for text, at, expected in lines:
            body = utter(client, auth, sid, text, at)
            assert body["replies"] == [expected], text
            assert body["mode"] in ("training", "execution")
    assert body["mode"] == "training" and body["training"] == "patrol the lab"
    stored = client.get("/activities/patrol the lab").json()
    assert stored["kind"] == "task"
    for item in stored["items"]:
        item.pop("text")
    assert stored["items"] == without_text(examples.patrol_the_lab())["items"]
    assert client.get("/activities/drive around the lab/description").json()["text"] == \
        "You said go to the door. Go to the QRIOs. Go to the AIBOs."


def test_modes_and_training_label(client, auth):
    sid = open_session(client, auth)
    body = utter(client, auth, sid, "hello there")
    assert body == {"replies": ["I did not understand. Could you please repeat that?"],
                    "mode": "execution", "training": None, "saved": [], "forgotten": [],
                    "run": None}
    body = utter(client, auth, sid, "When I say wave")
    assert body["mode"] == "training" and body["training"] == "wave"
    body = utter(client, auth, sid, "say hi")
    assert body["saved"] == ["wave"]
    body = utter(client, auth, sid, "Thank you")
    assert body["mode"] == "execution" and body["training"] is None
    body = utter(client, auth, sid, "wave")
    assert body["replies"] == ["Ok, I will wave."]
    assert body["run"] == {"activity": "wave", "params": {}}


def test_dialog_needs_the_token(client, auth):
    assert client.post("/dialog", json={}).status_code == 401
    sid = open_session(client, auth)
    r = client.post(f"/dialog/{sid}", json={"text": "When I say wave"})
    assert r.status_code == 401 and "Bearer" in r.json()["detail"]
    r = client.post(f"/dialog/{sid}", json={"text": "When I say wave"},
                    headers={"Authorization": "Bearer nope"})
    assert r.status_code == 401


def test_unknown_session_is_404(client, auth):
    r = client.post("/dialog/no-such-session", json={"text": "hi"}, headers=auth)
    assert r.status_code == 404 and "no-such-session" in r.json()["detail"]


@pytest.mark.parametrize("body, field", [
    ({}, "text"),
    ({"text": ""}, "text"),
    ({"text": "   "}, "text"),
    ({"text": 5}, "text"),
    ({"text": "x" * 1001}, "text"),
    ({"text": "come here", "teacher_at": "the moon"}, "teacher_at"),
    ({"text": "come here", "teacher_at": [1, 2, 3]}, "teacher_at"),
    ({"text": "come here", "teacher_at": True}, "teacher_at"),
    ({"text": "hi", "mood": "happy"}, "mood"),
    (["text"], "body"),
])
def test_bad_bodies_are_422_naming_the_field_and_change_nothing(client, auth, body, field):
    sid = open_session(client, auth)
    utter(client, auth, sid, "Let me show you what to do when I say errand")
    utter(client, auth, sid, "say hi")
    before = client.get("/activities/errand").json()
    r = client.post(f"/dialog/{sid}", json=body, headers=auth)
    assert r.status_code == 422, r.text
    assert isinstance(r.json()["detail"], str) and field in r.json()["detail"]
    assert client.get("/activities/errand").json() == before
    assert utter(client, auth, sid, "Where was I?")["replies"] == \
        ["You previously said say hi. What shall I do next?"]


def test_not_json_is_422(client, auth):
    sid = open_session(client, auth)
    r = client.post(f"/dialog/{sid}", content=b"{nope", headers={**auth,
                                                                   "Content-Type":
                                                                   "application/json"})
    assert r.status_code == 422


def test_teacher_at_coordinates_ground_to_the_nearest_lab_label(client, auth):
    sid = open_session(client, auth)
    utter(client, auth, sid, "Let me show you what to do when I say errand")
    utter(client, auth, sid, "Come here", [9.0, 3.5])
    utter(client, auth, sid, "Come here", "lab center")
    items = client.get("/activities/errand").json()["items"]
    assert [i["params"] for i in items] == [{"location": "QRIOs"}, {"location": "lab center"}]


def test_open_with_another_world(client, auth):
    r = client.post("/dialog", json={"world": {"locations": {"kitchen": [1, 1]}}}, headers=auth)
    sid = r.json()["session"]
    utter(client, auth, sid, "When I say cook")
    assert utter(client, auth, sid, "go to the kitchen")["replies"] == ["Ok."]
    assert client.post("/dialog", json={"world": "atlantis"}, headers=auth).status_code in (
        404, 422)
    assert client.post("/dialog", json={"colour": 1}, headers=auth).status_code == 422


def test_sessions_are_capped_and_expire():
    from reasoning.dialog import Session
    from service.routes.dialog import SessionStore
    now = [0.0]
    store = SessionStore(cap=3, ttl=10.0, clock=lambda: now[0])
    with KnowledgeBase.open() as kb:
        ids = [store.open(Session(kb)) for _ in range(3)]
        store.get(ids[0])                       # the first is now the most recently used
        ids.append(store.open(Session(kb)))     # the cap drops the least recently used
        assert len(store) == 3
        with pytest.raises(Exception, match="no dialog session"):
            store.get(ids[1])
        store.get(ids[0])
        now[0] = 11.0
        with pytest.raises(Exception, match="may have expired"):
            store.get(ids[0])
        assert len(store) == 0


def test_close_session(client, auth):
    sid = open_session(client, auth)
    assert client.delete(f"/dialog/{sid}", headers=auth).status_code == 204
    assert client.post(f"/dialog/{sid}", json={"text": "hi"}, headers=auth).status_code == 404
    assert client.delete(f"/dialog/{sid}", headers=auth).status_code == 404


def test_description_endpoint_for_every_seed_structure(kb_path, seed_case):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(seed_case)
    label = getattr(seed_case, "label", None) or seed_case.name
    with TestClient(create_app(kb_path, token=TOKEN)) as client:
        r = client.get(f"/activities/{label}/description")
        if seed_case.kind == "graph":
            assert r.status_code == 404  # graphs are not activities
            return
        assert r.status_code == 200, r.text
        text = r.json()["text"]
        assert isinstance(text, str) and len(text) > 10
        assert "{" not in text and "None" not in text


def test_description_of_unknown_and_behaviors(client):
    r = client.get("/activities/make coffee/description")
    assert r.status_code == 404 and "make coffee" in r.json()["detail"]
    assert client.get("/activities/say/description").json()["text"].startswith("Say is one")


def test_every_transcript_over_http_then_describe(client, auth):
    for _, lines in ALL:
        sid = open_session(client, auth)
        for text, at, expected in lines:
            assert utter(client, auth, sid, text, at)["replies"] == [expected], text
    text = client.get("/activities/give the QRIO tour/description").json()["text"]
    assert text == ("You said go to the QRIOs. Say these are the QRIOs. If Kevin is there, ask "
                    "Kevin to talk about the QRIOs, then say that concludes the QRIOs tour. "
                    "Otherwise, say unfortunately Kevin is not around to talk about the QRIOs, "
                    "then the task has failed.")
    labels = {a["label"] for a in client.get("/activities").json()}
    assert {"sound the alert", "drive around the lab", "patrol the lab", "give the QRIO tour",
            "give the AIBO tour", "talk about the robots", "give the lab tour"} <= labels


def test_taskkb_teach_in_the_terminal(kb_path):
    lines = "\n".join(["When I say wave", "say hello", "Otherwise", "What did you say?",
                       "Is that understood?", "Yes", "Let me show you what to do when I say "
                       "fetch", "Come here @door", "@9 3", "come here", "Thank you",
                       "Describe fetch", "fetch", "bye", "never read"]) + "\n"
    r = subprocess.run([sys.executable, "-m", "service.cli", "teach", "--kb", str(kb_path)],
                       input=lines, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    out = [ln for ln in r.stdout.splitlines() if ln.startswith(("robot:", "(you"))]
    assert out == [
        "robot: Ok, let's begin.",
        "robot: Ok.",
        "robot: I cannot do that: there is no if to add an otherwise to.",
        "robot: I cannot do that: there is no if to add an otherwise to.",
        "robot: Yes. You said say hello. Is this correct?",
        "robot: Task training is complete. Thank you.",
        "robot: Ok, let's begin.",
        "robot: Ok, the door.",
        "(you are at QRIOs)",
        "robot: Ok, the QRIOs.",
        "robot: Task training is complete. Thank you.",
        "robot: You said go to the door. Go to the QRIOs.",
        "robot: Ok, I will fetch.",
        out[-2],
        "robot: Goodbye.",
    ]
    # said outside training, the taught task ran on the simulated robot
    assert out[-2].startswith("robot: fetch: success after")
    gotos = [ln.split()[-1] for ln in r.stdout.splitlines() if " s  goto " in ln]
    assert gotos == ["door", "QRIOs"]
    with KnowledgeBase.open(kb_path) as kb:
        assert [i.params for i in kb.load("fetch").items] == [{"location": "door"},
                                                              {"location": "QRIOs"}]
        assert kb.load("wave").items[0].params == {"text": "hello"}


def test_random_utterances_over_http_never_5xx(client, auth):
    """Seeded random utterances and teacher positions: always 200 (words) or 422 (not an
    utterance), never a 5xx; every stored activity stays readable."""
    import random
    rng = random.Random(99)
    words = ("when i say let me show you what to do if while otherwise before after that "
             "meanwhile yes no thank you is that understood describe where was i come here say "
             "go to the door ask kevin to follow paul exit task the has failed two you see "
             "someone is not here let's make a to-do list called ' \" . , ?").split()
    sid = open_session(client, auth)
    for n in range(150):
        text = " ".join(rng.choice(words) for _ in range(rng.randint(0, 8)))
        at = rng.choice([None, "door", [rng.uniform(-5, 15), rng.uniform(-5, 15)], "nowhere",
                         [1], 7])
        body = {"text": text} if at is None else {"text": text, "teacher_at": at}
        r = client.post(f"/dialog/{sid}", json=body, headers=auth)
        assert r.status_code in (200, 422), (body, r.text)
        if r.status_code == 200:
            assert r.json()["replies"] and r.json()["mode"] in ("training", "execution")
    from urllib.parse import quote
    for a in client.get("/activities").json():
        path = "/activities/" + quote(a["label"], safe="")
        assert client.get(path).status_code == 200
        assert client.get(path + "/description").status_code == 200


def test_saying_a_taught_task_runs_it_when_asked(client, auth):
    """Section VII-A: "By saying 'Patrol the lab', the task is invoked" -- here Give the QRIO
    tour, taught over HTTP, then said in execution mode with execute: true."""
    from tests.reasoning.test_dialog_transcripts import FIG11
    r = client.post("/dialog", json={"world": {"world": "lab", "robot": {"at": "door"},
                                               "people": [{"name": "Kevin", "at": [10.3, 2.3],
                                                           "from": 0, "talk": 3}]}},
                    headers=auth)
    sid = r.json()["session"]
    for text, at, expected in FIG11:
        assert utter(client, auth, sid, text, at)["replies"] == [expected]
    utter(client, auth, sid, "Thank you")
    r = client.post(f"/dialog/{sid}", json={"text": "Give the QRIO tour", "execute": True,
                                            "max_time": 120}, headers=auth)
    body = r.json()
    assert r.status_code == 200 and body["replies"] == ["Ok, I will give the QRIO tour."]
    assert body["result"]["status"] == "success"
    events = [(e["event"], e.get("location") or e.get("text")) for e in
              body["result"]["transcript"] if e["event"] in ("goto", "say", "ask")]
    assert events[0] == ("goto", "QRIOs") and ("say", "that concludes the QRIOs tour") in events
    r = client.post(f"/dialog/{sid}", json={"text": "hi", "execute": "yes"}, headers=auth)
    assert r.status_code == 422 and "execute" in r.json()["detail"]
    r = client.post(f"/dialog/{sid}", json={"text": "hi", "max_time": -1}, headers=auth)
    assert r.status_code == 422 and "max_time" in r.json()["detail"]
