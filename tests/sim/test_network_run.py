"""A behavior network learned by following the teacher runs through POST /run in the built-in
arena world (seed 002 figs. 4-5): the world built by name carries the box on its stand."""

from fastapi.testclient import TestClient

from kb import KnowledgeBase
from service.app import create_app
from sim.scenario import scenario_from
from sim.human_teacher import delivery_script, human_teaches
from sim.worlds.arena import SCENARIO


def test_a_world_given_by_name_keeps_its_name():
    assert scenario_from("arena").world == "arena"
    assert scenario_from({"world": "arena"}).world == "arena"


def test_delivery_network_runs_through_post_run(tmp_path):
    episode = human_teaches(SCENARIO, delivery_script(), "deliver the box")
    path = tmp_path / "kb.sqlite3"
    with KnowledgeBase.open(path) as kb:
        kb.save(episode.network)
    with TestClient(create_app(path)) as client:
        body = client.post("/run", json={"activity": "deliver the box", "world": "arena",
                                         "max_time": 300}).json()
    assert body["status"] == "success", body["transcript"][-3:]
    events = [e["event"] for e in body["transcript"]]
    assert "pickup" in events and "drop" in events
    assert events.index("pickup") < events.index("drop")
