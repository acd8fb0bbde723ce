"""Task-graph endpoints: demonstrations, the graph, inference, saving; auth and bad input."""

import pytest

from tests.conftest import TOKEN, own_app, unchanged
from tests.reasoning.test_task_inference import PICK_AND_PLACE, SORTING_SCENE, UNWRAP

AUTH = {"Authorization": f"Bearer {TOKEN}"}


def teach(client):
    for demo in (PICK_AND_PLACE, UNWRAP):
        r = client.post("/graphs/sandwich/demonstrations", json={"steps": demo}, headers=AUTH)
        assert r.status_code == 200, r.text
    return client


@pytest.fixture(scope="module")
def _taught_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        yield teach(c)


@pytest.fixture
def taught(_taught_app):
    """The app with the sandwich graph learned from both demonstrations, taught once for the
    module's tests that only read it or are refused: the KB must be unchanged after each."""
    with unchanged(_taught_app):
        yield _taught_app


def test_demonstrations_build_the_graph(taught):
    g = taught.get("/graphs/sandwich").json()
    assert g["name"] == "sandwich" and "Unwrap" in g["nodes"]
    edge = next(e for e in g["edges"] if e["from"] == "Reach")
    assert edge["to"] == "Take" and edge["weight"] == 2 and edge["objects"] == ["Food"]
    assert {"property", "from", "to", "variable"} <= set(edge["properties"][0])
    assert [x["name"] for x in taught.get("/graphs").json()] == ["sandwich"]


def test_infer_shape(taught):
    r = taught.post("/graphs/sandwich/infer", json={"key": "PutSomethingSomewhere",
                                                    "stop": "Release", "objects": SORTING_SCENE})
    body = r.json()
    assert body["activities"] == ["Reach", "Take", "PutSomethingSomewhere", "Release"]
    assert body["key_match"]["activity"] == "PutSomethingSomewhere"
    assert body["key_match"]["similarity"] == 1.0
    assert body["stop_match"]["activity"] == "Release"
    assert body["variables"][0]["property"] == "HasDestination"
    assert body["variables"][0]["candidates"] == ["Box", "Trash", "SqueezeArea"]


def test_wipe_request_over_http(taught):
    body = taught.post("/graphs/sandwich/infer", json={"key": "Wipe", "stop": "Release",
                                                       "start": "Take"}).json()
    assert body["key_match"] == {"requested": "Wipe", "activity": "Unwrap", "similarity": 0.4,
                                 "method": "backtrack", "path": ["Wipe", "Clean",
                                                                 "RemoveSomething"]}


def test_save_inferred_task(client):
    taught = teach(client)
    body = {"label": "put the orange into the trash",
            "activities": ["Reach", "Take", "PutSomethingSomewhere", "Release"],
            "values": [{"activity": "PutSomethingSomewhere", "property": "HasDestination",
                        "value": "Trash"}]}
    assert taught.post("/graphs/sandwich/tasks", json=body).status_code == 401
    r = taught.post("/graphs/sandwich/tasks", json=body, headers=AUTH)
    assert r.status_code == 201, r.text
    got = taught.get("/activities/put the orange into the trash").json()
    assert got["kind"] == "graph" and got["graph"] == "sandwich"
    rep = taught.get("/repertoire", params={"q": "put orange into trash"}).json()
    assert rep[0] == {"label": "put the orange into the trash", "kind": "graph", "score": 1.0}


@pytest.mark.parametrize("body,status,words", [
    ({"steps": [{"properties": {}}]}, 422, "steps[0].activity: missing"),
    ({"steps": [{"activity": "Reach", "properties": 5}]}, 422, "steps[0].properties"),
    ({"steps": [{"activity": "Box"}]}, 422, "not an activity class"),
    ({"steps": []}, 422, "non-empty"),
    ({"nope": 1}, 422, "steps"),
])
def test_bad_demonstrations_are_4xx_and_change_nothing(taught, body, status, words):
    before = taught.get("/graphs/sandwich").json()
    r = taught.post("/graphs/sandwich/demonstrations", json=body, headers=AUTH)
    assert r.status_code == status and words in r.json()["detail"]
    assert taught.get("/graphs/sandwich").json() == before


def test_bad_json_body(taught):
    r = taught.post("/graphs/sandwich/demonstrations", content=b"{not json",
                    headers={**AUTH, "Content-Type": "application/json"})
    assert r.status_code == 422 and "JSON" in r.json()["detail"]


@pytest.mark.parametrize("name,body,status,words", [
    ("nothing", {"key": "Take", "stop": "Release"}, 404, "nothing"),
    ("sandwich", {"key": "Wpie", "stop": "Release"}, 404, "Wpie"),
    ("sandwich", {"key": "Goto", "stop": "Release"}, 422, "no vertex"),
    ("sandwich", {"key": "Unwrap", "stop": "Release", "start": "Release"}, 422, "no path"),
    ("sandwich", {"stop": "Release"}, 422, "key"),
    ("sandwich", {"key": ["Take"], "stop": "Release"}, 422, "key"),
])
def test_bad_inference_requests(taught, name, body, status, words):
    r = taught.post(f"/graphs/{name}/infer", json=body)
    assert r.status_code == status and words in r.json()["detail"]


def test_demonstrations_need_the_token(taught):
    r = taught.post("/graphs/other/demonstrations", json={"steps": PICK_AND_PLACE})
    assert r.status_code == 401
    assert taught.get("/graphs/other").status_code == 404



# ------------------------------------------------------------------ pictures

def test_picture_of_a_task_graph_with_an_inferred_path(taught):
    r = taught.get("/pictures/graphs/sandwich", params={"highlight": "Reach,Take,Unwrap"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/svg+xml"
    assert b"Unwrap" in r.content and b"#d62828" in r.content
    png = taught.get("/pictures/graphs/sandwich?format=png")
    assert png.headers["content-type"] == "image/png" and png.content[:4] == b"\x89PNG"


def test_picture_of_an_activity_and_of_an_earlier_version(kb_path):
    from fastapi.testclient import TestClient

    from kb import KnowledgeBase, examples
    from service.app import create_app
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.patrol_the_lab())
        kb.save(examples.deliver_the_box())
        first = examples.sound_the_alert()
        kb.save(first)
        first.items[1].params = {"text": "hello again"}
        first.items[1].text = ""
        kb.save(first)
    with TestClient(create_app(kb_path, token=TOKEN)) as c:
        patrol = c.get("/pictures/activities/patrol the lab").text
        assert "while Kevin is not here" in patrol and "meanwhile" in patrol
        net = c.get("/pictures/activities/deliver the box").text
        assert "permanent" in net and "ordering" in net
        numbers = [v["number"] for v in c.get("/activities/sound the alert/versions").json()
                   ["versions"]]
        assert len(numbers) == 2
        old = c.get("/pictures/activities/sound the alert", params={"version": numbers[0]})
        assert old.status_code == 200 and "hello again" not in old.text
        assert "say hi Kevin" in old.text
        assert "hello again" in c.get("/pictures/activities/sound the alert").text
        r = c.get("/pictures/activities/sound the alert", params={"version": 99})
        assert r.status_code == 404


def test_picture_format_and_unknowns(reader):
    r = reader.get("/pictures/activities/nothing stored")
    assert r.status_code == 404 and "nothing stored" in r.json()["detail"]
    assert reader.get("/pictures/graphs/nope?format=png").status_code == 404
    r = reader.get("/pictures/graphs/nope?format=gif")
    assert r.status_code == 422 and "format" in str(r.json()["detail"])
    r = reader.get("/pictures/activities/x?version=0")
    assert r.status_code == 422


def test_without_dot_a_picture_is_a_503_that_says_why(taught, monkeypatch):
    monkeypatch.setenv("PATH", "/nonexistent")  # no dot to be found
    r = taught.get("/pictures/graphs/sandwich")
    assert r.status_code == 503 and "apt-get install graphviz" in r.json()["detail"]
