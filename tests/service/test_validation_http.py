"""A structure a raw SPARQL update has torn: the service names the broken shape (422), never
a 5xx, and ``taskkb validate`` reports it; the real app over a real KB."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from kb import KnowledgeBase, codec, examples
from service.app import create_app
from tests.conftest import TOKEN
from tests.service.test_cli import taskkb

SOUND = codec.root_iri("task", "sound the alert")
PATROL = codec.root_iri("task", "patrol the lab")


@pytest.fixture
def app_kb(kb_path):
    with KnowledgeBase.open(kb_path) as kb:
        for make in (examples.sound_the_alert, examples.patrol_the_lab,
                     examples.talk_about_the_robots):
            kb.save(make())
    return kb_path


def update(client, text: str) -> None:
    r = client.post("/sparql", content=text, headers={
        "Content-Type": "application/sparql-update", "Authorization": f"Bearer {TOKEN}"})
    assert r.status_code in (200, 204), r.text


#: raw updates that tear a stored task, and the shape each one breaks
TEARS = [
    # decodes, but as an activity item that runs nothing
    (f"WITH <{SOUND}> DELETE {{ <{SOUND}/item/2> tk:activityLabel ?a }} WHERE "
     f"{{ <{SOUND}/item/2> tk:activityLabel ?a }}", "sound the alert",
     "tks:ActivityItemShape"),
    # decoding meets a string where it sorts numbers (a TypeError inside the decoder)
    (f"WITH <{PATROL}> DELETE {{ <{PATROL}/item/2> tk:position ?p }} INSERT "
     f"{{ <{PATROL}/item/2> tk:position 'second' }} WHERE {{ <{PATROL}/item/2> tk:position ?p }}",
     "patrol the lab",
     "tks:TaskItemShape"),
    # the condition an if item checks is gone: decoding fails on the missing predicate
    (f"DELETE WHERE {{ GRAPH <{SOUND}> {{ <{SOUND}/item/1/condition> tk:predicate ?p }} }}",
     "sound the alert",
     "tks:ConditionShape"),
]


@pytest.mark.parametrize("text,label,shape", TEARS, ids=[t[2] for t in TEARS])
def test_a_torn_structure_answers_422_naming_the_shape(app_kb, text, label, shape):
    with KnowledgeBase.open(app_kb) as kb:
        kb.sparql(text)  # torn by a raw update outside the service (/sparql would refuse it)
    with TestClient(create_app(app_kb, token=TOKEN), raise_server_exceptions=False) as client:
        for path in (f"/activities/{label}", f"/activities/{label}/description"):
            r = client.get(path)
            assert r.status_code == 422, (path, r.status_code, r.text)
            assert shape in r.json()["detail"] and label in r.json()["detail"]
        # the others are untouched, and the broken one can still be deleted
        assert client.get("/activities/talk about the robots").status_code == 200
        assert client.delete(f"/activities/{label}",
                             headers={"Authorization": f"Bearer {TOKEN}"}).status_code == 204
        assert client.get(f"/activities/{label}").status_code == 404


def test_validate_command(app_kb):
    r = taskkb("validate", "--kb", str(app_kb))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines() == ["3 stored structures, all conform to their shapes"]
    with KnowledgeBase.open(app_kb) as kb:
        kb.sparql(TEARS[0][0])
        todo = codec.root_iri('todolist', 'talk about the robots')
        kb.sparql(f"DELETE WHERE {{ GRAPH <{todo}> {{ <{todo}> tk:maxNumTries ?n }} }}")
    r = taskkb("validate", "--kb", str(app_kb))
    assert r.returncode == 1 and "Traceback" not in r.stderr + r.stdout
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 2, r.stdout
    assert lines[0].startswith("broken task 'sound the alert' (tks:ActivityItemShape): ")
    assert lines[1].startswith("broken todolist 'talk about the robots' (tks:TodolistShape): ")
    assert "tk:maxNumTries" in lines[1]
    assert r.stderr.strip() == "taskkb: 2 of 3 stored structures break their shapes"


# --------------------------------------------------------------------------- updates that would break


def test_an_update_that_would_break_a_structure_is_refused(app_kb):
    auth = {"Authorization": f"Bearer {TOKEN}"}
    with TestClient(create_app(app_kb, token=TOKEN), raise_server_exceptions=False) as client:
        before = client.get("/activities/sound the alert").json()
        for text, shape in ((TEARS[0][0], "tks:ActivityItemShape"),
                            # the root alone: its items would be orphans
                            (f"DELETE WHERE {{ GRAPH <{SOUND}> {{ <{SOUND}> ?p ?o }} }}",
                             "tks:TaskItemShape"),
                            # two operations: the second one breaks what the first one wrote
                            (f"INSERT DATA {{ GRAPH <{SOUND}> {{ <{SOUND}/item/2> tk:text "
                             f"'say hello' }} }} ; DELETE WHERE {{ GRAPH <{SOUND}> "
                             f"{{ <{SOUND}/item/2> tk:itemId ?i }} }}",
                             "tks:TaskItemShape")):
            r = client.post("/sparql", content=text, headers={
                "Content-Type": "application/sparql-update", **auth})
            assert r.status_code == 422, r.text
            detail = r.json()["detail"]
            assert "nothing was changed" in detail and "'sound the alert'" in detail
            assert shape in detail
            assert client.get("/activities/sound the alert").json() == before
        # updates that break nothing go through: a new text, a triple outside every structure
        update(client, f"WITH <{SOUND}> DELETE {{ <{SOUND}/item/2> tk:text ?t }} INSERT "
                       f"{{ <{SOUND}/item/2> tk:text 'greet Kevin' }} WHERE "
                       f"{{ <{SOUND}/item/2> tk:text ?t }}")
        update(client, "INSERT DATA { kb:paul a tk:Person }")
        items = client.get("/activities/sound the alert").json()["items"]
        assert items[1]["text"] == "greet Kevin"


def test_a_broken_structure_can_be_repaired_by_update(app_kb):
    with KnowledgeBase.open(app_kb) as kb:
        kb.sparql(TEARS[0][0])  # torn outside the service
    with TestClient(create_app(app_kb, token=TOKEN), raise_server_exceptions=False) as client:
        assert client.get("/activities/sound the alert").status_code == 422
        # an update that leaves it as broken as it was is not refused for that ...
        update(client, f"INSERT DATA {{ GRAPH <{SOUND}> {{ <{SOUND}/item/3> tk:text "
                       f"'say intruder' }} }} ; DELETE DATA {{ GRAPH <{SOUND}> "
                       f"{{ <{SOUND}/item/3> tk:text 'say intruder alert' }} }}")
        # ... and one that repairs it goes through
        update(client, f"INSERT DATA {{ GRAPH <{SOUND}> {{ <{SOUND}/item/2> tk:activityLabel "
                       "'say' } }")
        assert client.get("/activities/sound the alert").status_code == 200
