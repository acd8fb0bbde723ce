"""``POST /networks`` through the real app: the learned network, storage, auth, bad input."""


import pytest

from reasoning.behavior_network import trace_from_intervals
from tests.reasoning.test_behavior_network import delivery_trace


def test_post_network_learns_stores_and_answers_the_contract_shape(client, auth):
    r = client.post("/networks", json={"label": "deliver the box", "trace": delivery_trace()},
                    headers=auth)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["label"] == "deliver the box"
    assert set(body["nodes"][0]) >= {"id", "behavior", "params", "interval", "salient"}
    assert {lk["type"] for lk in body["links"]} == {"permanent", "enabling", "ordering"}
    links = {(lk["from"], lk["to"]): lk["type"] for lk in body["links"]}
    assert links[("PickUp(box)", "Track(dark-green)")] == "permanent"
    assert links[("Track(light-green)#1", "PickUp(box)")] == "enabling"
    assert any(n["id"] == "Init" for n in body["nodes"])
    assert {d["reason"] for d in body["dropped"]} == {"short", "far", "not salient"}
    stored = client.get("/activities/deliver the box").json()
    assert stored["kind"] == "network"
    assert stored["nodes"] == body["nodes"] and stored["links"] == body["links"]


def test_options_and_defaults(client, auth):
    trace = trace_from_intervals({"Track(a)": [(0, 1.5, {"distance": 2.5})]}, 0.5, 3)
    r = client.post("/networks", json={"label": "n", "trace": trace}, headers=auth)
    assert [n["id"] for n in r.json()["nodes"]] == ["Init"]  # 1.5 s < 2 s, 2.5 m > 2 m
    r = client.post("/networks", json={"label": "n", "trace": trace, "min_duration": 1,
                                       "max_distance": 3, "epsilon": 0.5}, headers=auth)
    assert [n["id"] for n in r.json()["nodes"]] == ["Init", "Track(a)"]


def test_needs_the_token(reader):
    r = reader.post("/networks", json={"label": "x", "trace": delivery_trace()})
    assert r.status_code == 401
    assert reader.get("/activities/x").status_code == 404


OK = {"t": 0, "effects": {"Track(a)": True}}


@pytest.mark.parametrize("body,field", [
    ({"label": "x", "trace": {"dt": 0.1, "frames": "nope"}}, "trace.frames"),
    ({"label": "x", "trace": {"dt": 0.1, "frames": [OK, OK]}}, "trace.frames[1].t"),
    ({"label": "x", "trace": {"dt": 0.1, "frames": [{"t": 0, "effects": {"Track(a)": "yes"}}]}},
     "trace.frames[0].effects.Track(a)"),
    ({"label": "x", "trace": {"dt": 0.1, "frames": [{"t": 0, "effects": {"Jump(a)": True}}]}},
     "Jump"),
    ({"label": "x", "trace": {"dt": 0, "frames": [OK]}}, "trace.dt"),
    ({"label": "x", "trace": {"dt": -0.1, "frames": [OK]}}, "trace.dt"),
    ({"label": "x", "trace": [1, 2]}, "trace"),
    ({"trace": {"dt": 0.1, "frames": [OK]}}, "label"),
    ({"label": "x"}, "trace"),
    ({"label": 5, "trace": {"dt": 0.1, "frames": [OK]}}, "label"),
    ({"label": "x", "trace": {"dt": 0.1, "frames": [OK]}, "epsilon": "big"}, "epsilon"),
    ({"label": "x", "trace": {"dt": 0.1, "frames": [OK]}, "max_distance": -2}, "max_distance"),
    ([1, 2], "body"),
])
def test_bad_input_is_4xx_naming_the_field_and_stores_nothing(reader, auth, body, field):
    r = reader.post("/networks", json=body, headers=auth)
    assert 400 <= r.status_code < 500, r.text
    assert field in r.json()["detail"]
    assert reader.get("/activities/x").status_code == 404


def test_non_finite_numbers_are_rejected(reader, auth):
    raw = ('{"label": "x", "trace": {"dt": 0.1, "frames": [{"t": 0, "effects": {}, '
           '"params": {"Track(a)": {"angle": NaN}}}]}}')
    r = reader.post("/networks", content=raw, headers={**auth, "Content-Type": "application/json"})
    assert 400 <= r.status_code < 500
    if r.status_code != 400 or "JSON" not in r.json()["detail"]:
        assert "angle" in r.json()["detail"]
    assert reader.get("/activities/x").status_code == 404
    r = reader.post("/networks", content="{not json", headers={**auth,
                                                               "Content-Type": "application/json"})
    assert r.status_code == 422 and "JSON" in r.json()["detail"]


def test_label_of_another_kind_is_a_conflict_and_nothing_changes(client, auth, kb_path):
    from kb import examples
    app_kb = client.app.state.kb
    app_kb.save(examples.talk_about_the_robots())
    r = client.post("/networks", json={"label": "talk about the robots",
                                       "trace": delivery_trace()}, headers=auth)
    assert r.status_code == 409
    assert client.get("/activities/talk about the robots").json()["kind"] == "todolist"


def visiting_trace():
    """Fig. 6's visiting-targets demonstration as intervals (the arena's VISITING layout)."""
    spans = {
        "Track(light-orange)": [(0, 8.8, {"angle": 179.1, "distance": 0.95})],
        "Track(yellow)": [(0, 8.8, {"angle": 0.9, "distance": 0.95})],
        "Track(light-green)": [(11.5, 16.0, {"angle": 90.0, "distance": 1.14})],
        "Track(orange)": [(27.3, 34.9, {"angle": 179.3, "distance": 0.66})],
        "Track(pink)": [(28.0, 35.1, {"angle": 0.5, "distance": 0.74})],
        "Track(green)": [(20, 26, {"angle": 60, "distance": 2.6})],  # a distractor, far
    }
    return trace_from_intervals(spans, dt=0.1, end=36, salient=[8, 13, 34])


def test_post_run_executes_a_learned_network(client, auth):
    from sim.worlds import arena
    r = client.post("/networks", json={"label": "visit the targets", "trace": visiting_trace()},
                    headers=auth)
    assert r.status_code == 200, r.text
    assert "Track(green)" not in {n["behavior"] for n in r.json()["nodes"]}
    r = client.post("/run", json={"activity": "visit the targets", "world": arena.VISITING,
                                  "max_time": 120})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "success", body["transcript"][-3:]
    signals = [e["node"] for e in body["transcript"] if e["event"] == "signal"]
    assert set(signals) == {"Track(light-orange)", "Track(yellow)", "Track(light-green)",
                            "Track(orange)", "Track(pink)"}
    assert signals.index("Track(light-green)") < signals.index("Track(pink)")
    times = [e["t"] for e in body["transcript"]]
    assert times == sorted(times)
