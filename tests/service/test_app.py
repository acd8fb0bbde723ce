"""The FastAPI skeleton: health, classes, similarity, activities, auth and error shapes."""

import pytest

from kb import KnowledgeBase, examples
from tests.conftest import TOKEN


def test_health(reader):
    assert reader.get("/health").json() == {"status": "ok"}


def test_class_endpoint(reader):
    body = reader.get("/ontology/classes/Wipe").json()
    assert body["name"] == "Wipe" and body["iri"] == "http://taskkb.org/ontology#Wipe"
    assert body["parents"] == ["Clean"] and body["children"] == []
    assert body["siblings"] == ["Sweep"] and body["depth"] == 3
    assert reader.get("/ontology/classes/tk:Clean").json()["children"] == ["Sweep", "Wipe"]


def test_unknown_class_is_404_naming_it(reader):
    r = reader.get("/ontology/classes/Wipee")
    assert r.status_code == 404
    assert "Wipee" in r.json()["detail"] and "Wipe" in r.json()["detail"]


def test_similarity_endpoint(reader):
    body = reader.get("/similarity", params={"a": "Sweep", "b": "Wipe"}).json()
    assert body["a"] == "Sweep" and body["b"] == "Wipe" and body["common"] == "Clean"
    assert round(body["similarity"], 2) == 0.67


def test_missing_parameter_is_422_with_string_detail(reader):
    r = reader.get("/similarity", params={"a": "Sweep"})
    assert r.status_code == 422
    assert isinstance(r.json()["detail"], str) and "b" in r.json()["detail"]


def test_activities_read_and_delete_with_token(kb_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.talk_about_the_robots())
    with TestClient(create_app(kb_path, token=TOKEN)) as client:
        body = client.get("/activities/Talk about the robots").json()
        assert body["kind"] == "todolist" and body["max_num_tries"] == 2
        assert [a["label"] for a in client.get("/activities").json()] == ["talk about the robots"]
        r = client.delete("/activities/talk about the robots")
        assert r.status_code == 401 and "Bearer" in r.json()["detail"]
        r = client.delete("/activities/talk about the robots",
                          headers={"Authorization": "Bearer wrong"})
        assert r.status_code == 401
        assert client.get("/activities/talk about the robots").status_code == 200
        r = client.delete("/activities/talk about the robots",
                          headers={"Authorization": f"Bearer {TOKEN}"})
        assert r.status_code == 204
        r = client.get("/activities/talk about the robots")
        assert r.status_code == 404 and "talk about the robots" in r.json()["detail"]


def test_graph_endpoint(kb_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.cooking_graph())
    with TestClient(create_app(kb_path)) as client:
        body = client.get("/graphs/cooking").json()
        assert body["name"] == "cooking" and "Sweep" in body["nodes"]
        edge = body["edges"][0]
        assert set(edge) >= {"from", "to", "weight", "properties", "objects"}
        assert client.get("/graphs/nothing").status_code == 404


def test_bad_kb_file_fails_at_creation(tmp_path):
    from ontology.errors import KBFileError
    from service.app import create_app
    bad = tmp_path / "kb.sqlite3"
    bad.write_text("garbage")
    with pytest.raises(KBFileError, match="kb.sqlite3"):
        create_app(bad)


def test_oversized_body_is_413_before_it_is_read(reader, auth):
    r = reader.post("/networks", content=b"x" * (5 * 1024 * 1024),
                    headers={**auth, "Content-Type": "application/json"})
    assert r.status_code == 413 and "limit" in r.json()["detail"]
    assert reader.get("/health").json() == {"status": "ok"}


def test_labels_with_a_slash_are_addressable(kb_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    task = examples.sound_the_alert()
    task.label = "check in/out"
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(task)
    with TestClient(create_app(kb_path, token=TOKEN)) as client:
        assert client.get("/activities/check in/out").json()["label"] == "check in/out"
        text = client.get("/activities/check in/out/description").json()["text"]
        assert "hi Kevin" in text or "Kevin" in text
        r = client.delete("/activities/check in/out", headers={"Authorization": f"Bearer {TOKEN}"})
        assert r.status_code == 204


def test_a_streamed_body_past_the_limit_is_413(reader, auth):
    from service.limits import MAX_BODY

    def chunks():
        piece = b" " * 65536
        for _ in range(MAX_BODY // len(piece) + 2):
            yield piece
    r = reader.post("/networks", content=chunks(),
                    headers={**auth, "Content-Type": "application/json"})
    assert r.status_code == 413 and "limit" in r.json()["detail"]
    assert reader.get("/health").json() == {"status": "ok"}


def test_no_middleware_is_a_base_http_middleware(reader):
    """Pure ASGI only: a BaseHTTPMiddleware layer costs cheap endpoints half their throughput
    (docs/performance.md)."""
    from starlette.middleware.base import BaseHTTPMiddleware
    assert reader.app.user_middleware
    assert not [m for m in reader.app.user_middleware
                if isinstance(m.cls, type) and issubclass(m.cls, BaseHTTPMiddleware)]


def test_the_cached_answers_equal_the_computed_ones(client, auth):
    """/similarity and /repertoire answer from the cache on the event loop: the same answers,
    and a label taught since is found (the stale cache is not used)."""
    from reasoning.repertoire import cached_repertoire
    kb = client.app.state.kb
    first = client.get("/similarity", params={"a": "Sweep", "b": "Wipe"}).json()
    assert client.get("/similarity", params={"a": "Sweep", "b": "Wipe"}).json() == first
    assert first["common"] == "Clean"
    assert client.get("/similarity", params={"a": "Sweepp", "b": "Wipe"}).status_code == 404
    assert client.get("/repertoire", params={"q": "say"}).json()[0]["kind"] == "behavior"
    assert kb.label_version >= 0  # reads the store's change marks if they are due (the cache is current)
    assert not kb.fresh or cached_repertoire(kb) is not None
    from kb import examples
    kb.save(examples.sound_the_alert())
    assert cached_repertoire(kb) is None
    got = client.get("/repertoire", params={"q": "sound the alert"}).json()
    assert got[0] == {"label": "sound the alert", "kind": "task", "score": 1.0}
    assert client.get("/repertoire", params={"q": "  "}).status_code == 422


def test_the_event_loop_never_waits_for_the_store(client):
    """The KB directory is kept in a store process (a shared backend). Change marks older than
    ``FRESHNESS`` are read again in a background thread while the cached answers go on; once
    they are older than ``FRESHNESS + GRACE`` (nobody asked meanwhile) the cached lookups
    answer None rather than ask the store on the event loop, and the route's worker thread
    reads them (the same answer)."""
    import time

    from kb.store import FRESHNESS, GRACE
    from reasoning.repertoire import cached_repertoire
    from reasoning.taxonomy import cached_taxonomy
    kb = client.app.state.kb
    first = client.get("/similarity", params={"a": "Sweep", "b": "Wipe"}).json()
    client.get("/repertoire", params={"q": "say"})
    time.sleep(FRESHNESS + GRACE + 0.05)
    assert not kb.fresh
    assert cached_taxonomy(kb) is None and cached_repertoire(kb) is None
    assert client.get("/similarity", params={"a": "Sweep", "b": "Wipe"}).json() == first
    assert client.get("/repertoire", params={"q": "say"}).json()[0]["kind"] == "behavior"


def test_a_write_by_another_process_reaches_the_cached_answers(client, kb_path):
    """Another ``taskkb`` process writes through the app's store process; the app's cached
    /repertoire (answered on the event loop, marks read again in the background) finds the
    new label within a fraction of a second, with nobody reading the marks in its place."""
    import subprocess
    import sys
    import time
    assert client.get("/repertoire", params={"q": "sound the alert"}).json() == []
    code = ("import sys; from kb import KnowledgeBase, examples\n"
            "with KnowledgeBase.open(sys.argv[1]) as kb: kb.save(examples.sound_the_alert())")
    subprocess.run([sys.executable, "-c", code, str(kb_path)], check=True, timeout=120)
    deadline = time.monotonic() + 10
    while True:
        got = client.get("/repertoire", params={"q": "sound the alert"}).json()
        if got or time.monotonic() > deadline:
            break
        time.sleep(0.01)
    assert got == [{"label": "sound the alert", "kind": "task", "score": 1.0}]


LANE_REQUESTS = [
    ("/similarity", {"a": "Sweep", "b": "Wipe"}), ("/similarity", {"a": "Wipe", "b": "Wipe"}),
    ("/similarity", {"a": "Sweepp", "b": "Wipe"}), ("/similarity", {"b": "Wipe"}),
    ("/similarity", [("a", "Move"), ("a", "Sweep"), ("b", "Wipe")]),  # the last one counts
    ("/repertoire", {"q": "patrol the lab"}), ("/repertoire", {"q": "Patrol  THE lab!"}),
    ("/repertoire", {"q": "patrl the lab", "limit": "2"}), ("/repertoire", {"q": "say"}),
    ("/repertoire", {"q": "café ☕"}), ("/repertoire", {"q": "say", "limit": "0"}),
    ("/repertoire", {"q": ""}), ("/repertoire", {}),
]


@pytest.mark.parametrize("path, params", LANE_REQUESTS)
def test_the_fast_lane_answers_as_the_route(client, path, params):
    """service/fastpath.py: a GET answered before the app is byte for byte what the route
    answers (a GET with a body never takes the lane: the route's answer, to compare with);
    what the lane cannot answer (errors included) is the route's own answer."""
    from service.fastpath import LANES
    kb = client.app.state.kb
    kb.save(examples.patrol_the_lab())
    client.get(path, params=params)  # builds the caches
    routed = client.get(path, params=params, headers={"Content-Length": "0"})
    laned = client.get(path, params=params)
    assert (laned.status_code, laned.headers["content-type"], laned.content) == \
        (routed.status_code, routed.headers["content-type"], routed.content)
    if routed.status_code == 200:
        assert kb.label_version >= 0  # the change marks read: the lane can answer now
        assert not kb.fresh or LANES[path](kb, dict(params)) is not None


@pytest.mark.parametrize("path, params, words", [
    ("/similarity", {"b": "Wipe"}, "a: missing"),
    ("/repertoire", {}, "q: missing"),
    ("/repertoire", {"q": "say", "limit": "0"}, "limit: must be from 1 to 50, got 0"),
    ("/repertoire", {"q": "say", "limit": "many"}, "limit: expected a whole number"),
])
def test_hand_read_query_parameters_are_422_naming_them(reader, path, params, words):
    r = reader.get(path, params=params)
    assert r.status_code == 422 and words in r.json()["detail"]


def test_hand_read_query_parameters_are_in_the_document(reader):
    paths = reader.get("/openapi.json").json()["paths"]
    sim = {p["name"]: p for p in paths["/similarity"]["get"]["parameters"]}
    assert sim["a"]["required"] and sim["b"]["required"] and sim["a"]["in"] == "query"
    rep = {p["name"]: p for p in paths["/repertoire"]["get"]["parameters"]}
    assert rep["q"]["required"] and rep["limit"]["schema"]["maximum"] == 50
    assert len(reader.get("/repertoire", params={"q": "go", "limit": 2}).json()) <= 2
