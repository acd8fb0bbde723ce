"""Regressions for what the reliability suite found (docs/reliability.md, "Found").

* ``POST /graphs/{name}/demonstrations`` took the graph name from the path as it came: a name
  with no letters or digits ("...", "!!!") was stored -- and every such name mapped to one and
  the same graph IRI --, a name over the store's 200-character label limit was stored, and
  whitespace was kept as sent, so the stored graph did not survive its own
  ``TaskGraph.from_dict(to_dict())`` (found by ``test_fuzz.py`` with the name "a\\x0cb").
  The name now goes through the shared label rule of ``kb/structures.py``.
"""

from __future__ import annotations

from urllib.parse import quote

import pytest

from kb import TaskGraph
from tests.reliability.conftest import AUTH
from tests.reasoning.test_task_inference import PICK_AND_PLACE


@pytest.fixture
def app(tmp_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    from tests.reliability.conftest import TOKEN
    with TestClient(create_app(tmp_path / "kb.sqlite3", token=TOKEN)) as c:
        yield c


@pytest.mark.parametrize("name,words", [("...", "has no letters or digits"),
                                        ("!!!", "has no letters or digits"),
                                        ("g" * 201, "longer than 200 characters")])
def test_a_graph_name_follows_the_label_rule_and_a_refused_one_stores_nothing(app, name, words):
    kb = app.app.state.kb
    before = kb.triple_count()
    r = app.post(f"/graphs/{quote(name, safe='')}/demonstrations",
                 json={"steps": PICK_AND_PLACE}, headers=AUTH)
    assert r.status_code == 422 and r.json()["detail"].startswith("name: ")
    assert words in r.json()["detail"]
    assert kb.triple_count() == before and app.get("/graphs").json() == []


def test_a_graph_name_is_stored_with_its_whitespace_collapsed(app):
    path = quote("pick a\x0cnd  place", safe="")
    r = app.post(f"/graphs/{path}/demonstrations",
                 json={"steps": PICK_AND_PLACE}, headers=AUTH)
    assert r.status_code == 200 and r.json()["name"] == "pick a nd place"
    stored = app.app.state.kb.load("pick a nd place", kind="graph")
    assert TaskGraph.from_dict(stored.to_dict()) == stored
    again = app.post("/graphs/pick a nd place/demonstrations", json={"steps": PICK_AND_PLACE},
                     headers=AUTH)
    assert again.json()["edges"][0]["weight"] == 2  # the same graph, learned twice
