"""One schema for each shape (service/schemas.py): the routes' bodies are the contract's models,
the OpenAPI document describes them, and a body that does not fit answers 422 naming the path."""

from __future__ import annotations

import pytest

from service import schemas

#: POST routes of DESIGN.md's HTTP table with a JSON body, and the model their body is
BODIES = {
    "/dialog": "DialogOpen",
    "/dialog/{session_id}": "Utterance",
    "/run": "RunRequest",
    "/taskmaps": "TaskMapRequest",
    "/taskmaps/{label}/plan": "PlanRequest",
    "/graphs/{name}/demonstrations": "Demonstration",
    "/graphs/{name}/infer": "InferRequest",
    "/networks": "NetworkRequest",
}


@pytest.fixture(scope="module")
def document():
    from fastapi.testclient import TestClient

    from service.app import create_app
    with TestClient(create_app()) as c:
        return c.get("/openapi.json").json()


def _resolve(doc, schema):
    for alt in schema.get("anyOf", [schema]):
        if "$ref" in alt:
            return doc["components"]["schemas"][alt["$ref"].rsplit("/", 1)[1]]
    return schema


@pytest.mark.parametrize("path, model", BODIES.items())
def test_each_request_body_is_its_model_in_the_document(document, path, model):
    body = document["paths"][path]["post"]["requestBody"]
    schema = body["content"]["application/json"]["schema"]
    assert _resolve(document, schema) == document["components"]["schemas"][model]
    assert document["components"]["schemas"][model]["properties"], model


def test_taskmaps_body_is_described_field_by_field(document):
    doc = document["components"]["schemas"]
    learn = doc["TaskMapRequest"]
    assert learn["required"] == ["label", "snapshots"]
    zone = doc["Zone"]
    assert zone["required"] == ["objects"]
    obj = doc["ObjectState"]
    assert set(obj["required"]) == {"id", "type", "pos"}
    assert obj["properties"]["pos"]["minItems"] == obj["properties"]["pos"]["maxItems"] == 3
    answer = document["paths"]["/taskmaps"]["post"]["responses"]["200"]
    assert answer["content"]["application/json"]["schema"]["$ref"].endswith("/TaskMapOut")
    step = doc["Step"]
    assert set(step["properties"]) == {"primitive", "object", "zone", "pos"}


def test_scenario_has_every_field_of_the_contract(document):
    fields = set(document["components"]["schemas"]["Scenario"]["properties"])
    # every field of DESIGN.md's SCENARIO (extra ones are welcome: props)
    assert fields >= {"world", "locations", "obstacles", "robot", "people", "zones", "targets",
                      "doors", "faults", "seed"}
    faults = document["components"]["schemas"]["Faults"]["properties"]
    assert set(faults) == {"crowded_grasp", "drop", "slip"}
    assert faults["drop"]["maximum"] == 1
    person = document["components"]["schemas"]["Person"]["properties"]
    assert {"name", "at", "from", "until", "talk"} <= set(person)
    trace = document["components"]["schemas"]["Trace"]
    assert set(trace["required"]) == {"dt", "frames"}
    assert {"t", "event"} <= set(document["components"]["schemas"]["Event"]["properties"])


@pytest.mark.parametrize("body, words", [
    ({"activity": "say", "world": {"world": "lab", "people": [
        {"name": "K", "at": "door"}, {"name": "L", "at": "door", "until": "soon"}]}},
     "world.people[1].until: expected a number, got a string"),
    ({"activity": "say", "world": {"doors": {"front": {"open": "yes"}}}},
     "world.doors.front.open: expected true or false"),
    ({"activity": "say", "world": {"faults": {"drop": 1.5}}},
     "world.faults.drop: must be at most 1, got 1.5"),
    ({"activity": "say", "world": {"faults": {"fire": 0.1}}}, "world.faults.fire: unknown field"),
    ({"activity": "say", "world": {"seed": -1}}, "world.seed: must be at least 0"),
    ({"activity": "say", "world": {"seed": 1.5}}, "world.seed: expected a whole number"),
    ({"activity": "say", "world": {"zones": {"table": {"objects": [
        {"id": "b", "type": "bowl", "pos": [0, 0]}]}}}},
     "world.zones.table.objects[0].pos: expected 3 numbers"),
    ({"activity": "say", "world": {"robot": {"at": [1, 2, 3]}}},
     "world.robot.at: expected 2 numbers [x, y], got 3"),
    ({"activity": "say", "max_time": "5"}, "max_time: expected a number, got a string"),
    ({"activity": "say", "picture": "true"}, "picture: expected true or false"),
])
def test_a_bad_run_body_names_the_path(reader, body, words):
    r = reader.post("/run", json=body)
    assert r.status_code == 422, r.text
    assert words in r.json()["detail"]


def test_a_scenario_with_doors_faults_and_seed_passes_the_model():
    # the semantics of doors, faults and seed are sim/scenario.py's; the model accepts them
    body = schemas.RunRequest.model_validate({"activity": "say", "world": {
        "world": "lab", "doors": {"door": {"open": False}},
        "faults": {"crowded_grasp": 0.2, "drop": 0, "slip": 1}, "seed": 7}})
    assert schemas.plain(body)["world"] == {"world": "lab", "doors": {"door": {"open": False}},
                                            "faults": {"crowded_grasp": 0.2, "drop": 0,
                                                       "slip": 1}, "seed": 7}


def test_plain_passes_on_the_clients_words_without_defaults():
    body = schemas.TaskMapRequest.model_validate({"label": "x", "snapshots": [
        {"table": {"objects": [{"id": "b", "type": "bowl", "pos": [0, 0, 0], "note": "kept"}]}}]})
    assert schemas.plain(body) == {"label": "x", "snapshots": [
        {"table": {"objects": [{"id": "b", "type": "bowl", "pos": [0, 0, 0], "note": "kept"}]}}]}


@pytest.mark.parametrize("loc, path", [
    (("body", "steps", 2, "zone"), "steps[2].zone"),
    (("body", "world", "~scenario", "people", 0, "at", "~point"), "world.people[0].at"),
    (("body",), "body"),
    (("query", "b"), "b"),
])
def test_where_names_the_path_like_the_lower_layers(loc, path):
    assert schemas.where(loc) == path
