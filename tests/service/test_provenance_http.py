"""Provenance and history over HTTP: two named tokens teach by dialog, ``GET /activities/{label}``
names who taught each, the versions endpoints give earlier versions back, and the write guard
is unchanged (real app through TestClient, real store)."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.identity import read_tokens_file, token_table
from ontology.errors import ValidationError
from tests.conftest import new_kb

TOKENS = {"alice": "alice-secret", "bob": "bob-secret"}


@pytest.fixture
def client(kb_path, served_template):
    with TestClient(create_app(new_kb(served_template, kb_path), token=TOKENS)) as c:
        yield c


def as_(name: str) -> dict:
    return {"Authorization": f"Bearer {TOKENS[name]}"}


def teach(client, who: str, label: str, command: str) -> None:
    r = client.post("/dialog", json={}, headers=as_(who))
    assert r.status_code == 200, r.text
    sid = r.json()["session"]
    for text in (f"When I say {label}", command, "Thank you"):
        r = client.post(f"/dialog/{sid}", json={"text": text}, headers=as_(who))
        assert r.status_code == 200, r.text
        if any("Shall I replace it?" in reply for reply in r.json()["replies"]):
            r = client.post(f"/dialog/{sid}", json={"text": "Yes"}, headers=as_(who))
            assert r.status_code == 200, r.text
    assert label in r.json().get("saved", []) or client.get(f"/activities/{label}").is_success


def test_each_token_name_is_the_agent(client):
    teach(client, "alice", "wave", "say hi")
    teach(client, "bob", "greet", "say hello")
    for label, who in (("wave", "alice"), ("greet", "bob")):
        body = client.get(f"/activities/{label}").json()
        assert body["kind"] == "task"
        prov = body["provenance"]
        assert (prov["agent"], prov["how"]) == (who, "dialog")
        assert prov["time"].endswith("Z") and prov["derived_from"] == []
    rows = client.get("/sparql", params={"query": "SELECT ?who WHERE { ?t rdfs:label 'wave' ; "
                                                  "prov:wasAttributedTo ?a . ?a rdfs:label ?who }"},
                      headers={"Accept": "application/sparql-results+json"}).json()
    assert [b["who"]["value"] for b in rows["results"]["bindings"]] == ["alice"]


def test_versions_after_replace_and_delete(client):
    teach(client, "alice", "wave", "say hi")
    teach(client, "bob", "wave", "say hello")  # bob teaches it again: replaces alice's
    body = client.get("/activities/wave/versions").json()
    assert body["label"] == "wave"
    assert [(v["number"], v["agent"], v["reason"]) for v in body["versions"]] == \
        [(1, "alice", "replaced"), (2, "bob", "current")]
    old = client.get("/activities/wave/versions/1").json()
    assert old["kind"] == "task" and old["version"]["agent"] == "alice"
    assert old["items"][0]["params"] == {"text": "hi"}
    assert client.delete("/activities/wave", headers=as_("alice")).status_code == 204
    assert client.get("/activities/wave").status_code == 404
    versions = client.get("/activities/wave/versions").json()["versions"]
    assert [v["reason"] for v in versions] == ["replaced", "deleted"]
    assert client.get("/activities/wave/versions/2").json()["items"][0]["params"] == \
        {"text": "hello"}


def test_unknown_versions_answer_404(client):
    r = client.get("/activities/dance/versions")
    assert r.status_code == 404 and "'dance'" in r.json()["detail"]
    teach(client, "alice", "wave", "say hi")
    r = client.get("/activities/wave/versions/9")
    assert r.status_code == 404 and "no version 9" in r.json()["detail"]
    r = client.get("/activities/wave/versions/one")
    assert r.status_code == 422 and "number" in r.json()["detail"]


def test_writes_without_a_valid_token_are_refused(client):
    for headers in ({}, {"Authorization": "Bearer nobody-secret"}):
        r = client.post("/dialog", json={}, headers=headers)
        assert r.status_code == 401 and r.json()["detail"]
    assert client.delete("/activities/wave").status_code == 401


def test_one_token_is_the_operator(kb_path):
    with TestClient(create_app(kb_path, token="single")) as c:
        teach_headers = {"Authorization": "Bearer single"}
        sid = c.post("/dialog", json={}, headers=teach_headers).json()["session"]
        for text in ("When I say wave", "say hi", "Thank you"):
            c.post(f"/dialog/{sid}", json={"text": text}, headers=teach_headers)
        assert c.get("/activities/wave").json()["provenance"]["agent"] == "operator"


def test_token_tables_and_files_are_checked(tmp_path):
    assert token_table("t") == {"operator": "t"} and token_table(None) == {}
    with pytest.raises(ValidationError, match="the same"):
        token_table({"a": "x", "b": "x"})
    good = tmp_path / "tokens"
    good.write_text("# who may teach\nalice alice-secret\n\nbob bob-secret\n")
    assert read_tokens_file(good) == TOKENS
    bad = tmp_path / "bad"
    bad.write_text("alice\n")
    with pytest.raises(ValidationError, match="line 1: expected 'name token'"):
        read_tokens_file(bad)
    (tmp_path / "empty").write_text("# nobody\n")
    with pytest.raises(ValidationError, match="no 'name token' line"):
        read_tokens_file(tmp_path / "empty")


def test_serve_with_a_tokens_file(kb_path):
    """``taskkb serve --tokens FILE --token T``: every named token writes, as itself; T is
    "operator"; no token file is generated beside the KB."""
    import httpx

    from tests.service.test_cli import assert_one_line_failure, taskkb
    from tests.service.test_serve import serving
    tokens = kb_path.parent / "tokens"
    tokens.write_text("alice alice-secret\nbob bob-secret\n")
    with serving(kb_path, "--tokens", str(tokens), "--token", "op-secret") as server:
        for who, secret in (("alice", "alice-secret"), ("operator", "op-secret")):
            auth = {"Authorization": f"Bearer {secret}"}
            sid = httpx.post(server.url + "/dialog", json={}, headers=auth).json()["session"]
            for text in (f"When I say wave {who}", "say hi", "Thank you"):
                r = httpx.post(f"{server.url}/dialog/{sid}", json={"text": text}, headers=auth)
                assert r.status_code == 200, r.text
            body = httpx.get(f"{server.url}/activities/wave {who}").json()
            assert body["provenance"]["agent"] == who
        assert httpx.post(server.url + "/dialog", json={}).status_code == 401
    assert not kb_path.with_name(kb_path.name + ".token").exists()
    tokens.write_text("operator x\n")
    r = taskkb("serve", "--kb", str(kb_path), "--tokens", str(tokens), "--token", "y")
    assert_one_line_failure(r)
    assert "operator" in r.stderr
