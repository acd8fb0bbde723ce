"""The size limits of the structures a client sends (issue 14 item 6, ``service/limits.py``),
through the real app and the real on-disk KB.

Each limit, just over: refused with 422 (or 413 for the body) whose detail names the field and
the limit, and nothing is stored. At the limit: the structure saves, reads back whole and
deletes. What it costs in time and on disk is measured by ``benchmarks/bench_limits.py``
(``docs/service.md``, "Limits of the structures"), not here: a timed test on two shared cores
would be flaky.
"""

from __future__ import annotations

import copy
import json

import pytest

from service.limits import (LIMITS, MAX_BODY, MAX_DEMONSTRATION_OBJECTS,
                            MAX_DEMONSTRATION_STEPS, MAX_FRAME_BEHAVIORS, MAX_NETWORK_NODES,
                            MAX_OBSERVATION_OBJECTS, MAX_OBSERVATION_PROPERTIES, MAX_SNAPSHOTS,
                            MAX_STATE_OBJECTS, MAX_TASKMAP_STEPS, MAX_TRACE_FRAMES,
                            MAX_ZONE_OBJECTS, MAX_ZONES)


def objects(n, prefix="o", y=0.0):
    return [{"id": f"{prefix}{i}", "type": "cup", "pos": [round(-0.45 + 0.009 * i, 4), y, 0.0]}
            for i in range(n)]


def moved(snapshot, zone, count, y):
    """``snapshot`` with the first ``count`` objects of ``zone`` moved to row ``y``."""
    out = copy.deepcopy(snapshot)
    for o in out[zone]["objects"][:count]:
        o["pos"][1] = y
    return out


# --------------------------------------------------------------------------- task maps


def widest_map():
    """The largest stored task map: a full zone state, every object moved (the most steps two
    snapshots make), so initial and final states and steps are all at their limits."""
    per = MAX_STATE_OBJECTS // 2
    first = {"table": {"pose": [2.0, 0.0, 0.0], "objects": objects(per, "t")},
             "sink": {"pose": [0.0, 2.0, 1.57], "objects": objects(per, "s")}}
    last = moved(moved(first, "table", per, 0.2), "sink", per, 0.2)
    return [first, last]


def longest_map():
    """The most snapshots, holding the most objects a demonstration may hold in all; one
    object moves between two snapshots (a Pick and a Place each)."""
    per = MAX_DEMONSTRATION_OBJECTS // MAX_SNAPSHOTS
    snaps = [{"table": {"objects": objects(per)}}]
    for k in range(1, MAX_SNAPSHOTS):
        snap = copy.deepcopy(snaps[-1])
        o = snap["table"]["objects"][k % per]
        o["pos"][1] = 0.1 if o["pos"][1] == 0.0 else 0.0
        snaps.append(snap)
    return snaps


def test_every_limit_is_listed_with_its_value():
    """Every MAX_ constant of service/limits.py is in LIMITS (what docs/service.md lists)."""
    import service.limits as limits
    listed = [v for v, _ in LIMITS.values()]
    consts = {k: getattr(limits, k) for k in dir(limits) if k.startswith("MAX_")}
    assert len(consts) == len(LIMITS)
    assert sorted(consts.values()) == sorted(listed)
    assert MAX_ZONE_OBJECTS <= MAX_STATE_OBJECTS <= MAX_DEMONSTRATION_OBJECTS


@pytest.mark.parametrize("make", [widest_map, longest_map])
def test_a_task_map_at_the_limits_saves_reads_back_and_deletes(client, auth, make):
    snaps = make()
    assert len(snaps) <= MAX_SNAPSHOTS
    assert sum(len(z["objects"]) for s in snaps for z in s.values()) <= MAX_DEMONSTRATION_OBJECTS
    r = client.post("/taskmaps", json={"label": "at the limit", "snapshots": snaps}, headers=auth)
    assert r.status_code == 200, r.text[:300]
    learned = r.json()
    assert len(learned["steps"]) <= MAX_TASKMAP_STEPS
    if make is widest_map:
        assert len(learned["steps"]) == MAX_TASKMAP_STEPS
        assert sum(len(z["objects"]) for z in learned["final"].values()) == MAX_STATE_OBJECTS
    got = client.get("/activities/at the limit")
    assert got.status_code == 200 and got.json()["steps"] == learned["steps"]
    r = client.post("/taskmaps/at the limit/plan", json={"initial": snaps[0]})
    assert r.status_code == 200 and 0 < len(r.json()["steps"]) <= len(learned["steps"])
    assert client.delete("/activities/at the limit", headers=auth).status_code == 204
    assert client.get("/activities/at the limit").status_code == 404


def _three_snapshots_of_202_steps():
    first = {"table": {"objects": objects(MAX_STATE_OBJECTS)}}
    second = moved(first, "table", MAX_STATE_OBJECTS, 0.2)
    return [first, second, moved(second, "table", 1, 0.0)]


def _final_state_put_together():
    """Zone by zone, each snapshot within the limit, the final state over it."""
    half = MAX_STATE_OBJECTS // 2 + 1
    return [{"a": {"objects": []}, "b": {"objects": []}},
            {"a": {"objects": objects(half, "a")}},
            {"b": {"objects": objects(half, "b")}}]


OVER_TASKMAP = [
    ("the issue's 20,000 objects",  # accepted before: 133 MB of KB and a 48 s delete
     [{"table": {"objects": objects(20_000)}}, {"table": {"objects": []}}],
     f"snapshots[0].table.objects: at most {MAX_ZONE_OBJECTS} allowed, got 20000"),
    ("zone objects",
     [{"table": {"objects": objects(MAX_ZONE_OBJECTS + 1)}}, {"table": {"objects": []}}],
     f"snapshots[0].table.objects: at most {MAX_ZONE_OBJECTS} allowed, got "
     f"{MAX_ZONE_OBJECTS + 1}"),
    ("state objects",
     [{"a": {"objects": objects(MAX_STATE_OBJECTS // 2 + 1, "a")},
       "b": {"objects": objects(MAX_STATE_OBJECTS // 2 + 1, "b")}}, {"a": {"objects": []}}],
     f"snapshots[0]: at most {MAX_STATE_OBJECTS} objects allowed in one zone state (all its "
     f"zones), got {2 * (MAX_STATE_OBJECTS // 2 + 1)}"),
    ("zones",
     [{f"z{i}": {"objects": []} for i in range(MAX_ZONES + 1)}, {"z0": {"objects": []}}],
     f"snapshots[0]: at most {MAX_ZONES} allowed, got {MAX_ZONES + 1}"),
    ("snapshots",
     [{"table": {"objects": objects(1, y=0.1 * (k % 2))}} for k in range(MAX_SNAPSHOTS + 1)],
     f"snapshots: at most {MAX_SNAPSHOTS} allowed, got {MAX_SNAPSHOTS + 1}"),
    ("demonstration objects",
     [{"table": {"objects": objects(MAX_STATE_OBJECTS, y=0.1 * (k % 2))}}
      for k in range(MAX_DEMONSTRATION_OBJECTS // MAX_STATE_OBJECTS + 1)],
     f"snapshots: at most {MAX_DEMONSTRATION_OBJECTS} objects allowed over all the snapshots "
     f"of one demonstration, got {MAX_DEMONSTRATION_OBJECTS + MAX_STATE_OBJECTS}"),
    ("task map steps", _three_snapshots_of_202_steps(),
     f"snapshots: at most {MAX_TASKMAP_STEPS} steps allowed in a task map, the demonstration "
     f"makes {MAX_TASKMAP_STEPS + 2}"),
    ("final state", _final_state_put_together(),
     f"snapshots: at most {MAX_STATE_OBJECTS} objects allowed in a task map's final state, the "
     f"demonstration leaves {2 * (MAX_STATE_OBJECTS // 2 + 1)}"),
]


@pytest.mark.parametrize("name, snapshots, detail", OVER_TASKMAP, ids=[c[0] for c in OVER_TASKMAP])
def test_a_task_map_over_a_limit_is_refused_naming_it_and_nothing_is_stored(
        refuser, auth, name, snapshots, detail):
    before = refuser.get("/activities").json()
    r = refuser.post("/taskmaps", json={"label": "too big", "snapshots": snapshots},
                     headers=auth)
    assert r.status_code == 422, r.text[:300]
    assert detail in r.json()["detail"]
    assert refuser.get("/activities/too big").status_code == 404
    assert refuser.get("/activities").json() == before


def test_a_plan_from_a_state_over_the_limit_is_refused(client, auth):
    assert client.post("/taskmaps", json={"label": "m", "snapshots": widest_map()},
                       headers=auth).status_code == 200
    crowded = {"table": {"objects": objects(MAX_ZONE_OBJECTS)},
               "sink": {"objects": objects(1, "s")}}
    r = client.post("/taskmaps/m/plan", json={"initial": crowded})
    assert r.status_code == 422
    assert r.json()["detail"] == (f"initial: at most {MAX_STATE_OBJECTS} objects allowed in one "
                                  f"zone state (all its zones), got {MAX_ZONE_OBJECTS + 1}")


def test_a_body_over_the_byte_limit_is_413_and_nothing_is_stored(refuser, auth):
    label = "x" * 100
    body = json.dumps({"label": "huge", "snapshots": [{"table": {"objects": [
        {"id": label + str(i), "type": "cup", "pos": [0.0, 0.0, 0.0]}
        for i in range(MAX_BODY // 100)]}}]})
    assert len(body) > MAX_BODY
    r = refuser.post("/taskmaps", content=body, headers={**auth,
                                                         "Content-Type": "application/json"})
    assert r.status_code == 413
    assert r.json()["detail"] == (f"request body of {len(body)} bytes is over the limit of "
                                  f"{MAX_BODY} bytes")
    assert refuser.get("/activities/huge").status_code == 404


# --------------------------------------------------------------------------- behavior networks


def sequence_trace(behaviors: int, frames: int, dt: float = 0.1) -> dict:
    """``behaviors`` Track behaviors one after another over ``frames`` frames, each frame
    naming only the one whose effect holds (an absent behavior is false)."""
    span = frames / behaviors
    return {"dt": dt, "frames": [{"t": round(i * dt, 3),
                                  "effects": {f"Track(t{int(i // span)})": True}}
                                 for i in range(frames)]}


def test_a_network_at_the_limits_saves_reads_back_and_deletes(client, auth):
    trace = sequence_trace(MAX_NETWORK_NODES, MAX_TRACE_FRAMES)
    r = client.post("/networks", json={"label": "long watch", "trace": trace}, headers=auth)
    assert r.status_code == 200, r.text[:300]
    net = r.json()
    assert len(net["nodes"]) == MAX_NETWORK_NODES + 1  # and Init
    n = MAX_NETWORK_NODES
    assert len(net["links"]) == n * (n - 1) // 2 + n  # every pair, and each one to Init
    got = client.get("/activities/long watch").json()
    assert got["nodes"] == net["nodes"] and got["links"] == net["links"]
    assert client.delete("/activities/long watch", headers=auth).status_code == 204
    assert client.get("/activities/long watch").status_code == 404


def test_a_frame_at_the_behavior_limit_is_learned(client, auth):
    """200 behaviors seen in one frame: accepted; each lasts one frame, so the filter drops
    them all (too short) and the network is Init alone."""
    trace = {"dt": 0.1, "frames": [
        {"t": 0.0, "effects": {f"Track(t{i})": True for i in range(MAX_FRAME_BEHAVIORS)}},
        {"t": 0.1, "effects": {}}]}
    r = client.post("/networks", json={"label": "a crowd", "trace": trace}, headers=auth)
    assert r.status_code == 200, r.text[:300]
    assert [n["id"] for n in r.json()["nodes"]] == ["Init"]
    assert len(r.json()["dropped"]) == MAX_FRAME_BEHAVIORS


OVER_NETWORK = [
    ("trace frames", {"dt": 0.1, "frames": [{"t": round(i * 0.1, 3)}
                                            for i in range(MAX_TRACE_FRAMES + 1)]},
     f"trace.frames: at most {MAX_TRACE_FRAMES} allowed, got {MAX_TRACE_FRAMES + 1}"),
    ("frame behaviors", {"dt": 1.0, "frames": [{"t": 0, "effects": {
        f"Track(t{i})": True for i in range(MAX_FRAME_BEHAVIORS + 1)}}]},
     f"trace.frames[0].effects: at most {MAX_FRAME_BEHAVIORS} allowed, got "
     f"{MAX_FRAME_BEHAVIORS + 1}"),
    ("network nodes", sequence_trace(MAX_NETWORK_NODES + 1, 30 * (MAX_NETWORK_NODES + 1)),
     f"trace: at most {MAX_NETWORK_NODES} behavior nodes allowed in a network, the trace makes "
     f"{MAX_NETWORK_NODES + 1}"),
]


@pytest.mark.parametrize("name, trace, detail", OVER_NETWORK, ids=[c[0] for c in OVER_NETWORK])
def test_a_trace_over_a_limit_is_refused_naming_it_and_nothing_is_stored(
        refuser, auth, name, trace, detail):
    r = refuser.post("/networks", json={"label": "too long", "trace": trace}, headers=auth)
    assert r.status_code == 422, r.text[:300]
    assert detail in r.json()["detail"]
    assert refuser.get("/activities/too long").status_code == 404


# --------------------------------------------------------------------------- task graphs

CYCLE = [
    {"activity": "Reach", "properties": {"IsInHand": False}, "objects": ["Orange"]},
    {"activity": "Take", "properties": {"IsInHand": True}, "objects": ["Orange"]},
    {"activity": "PutSomethingSomewhere", "properties": {"HasDestination": "Plate"},
     "objects": ["Orange"]},
    {"activity": "Release", "properties": {"IsInHand": False}, "objects": ["Orange"]},
]


def graph_iri(client, name):
    return next(g["iri"] for g in client.get("/graphs").json() if g["name"] == name)


def test_a_demonstration_at_the_limits_is_learned_and_the_graph_deletes(client, auth):
    steps = [copy.deepcopy(CYCLE[i % len(CYCLE)]) for i in range(MAX_DEMONSTRATION_STEPS)]
    steps[0]["objects"] = ["Orange"] * MAX_OBSERVATION_OBJECTS
    steps[0]["properties"] = {"IsInHand": False, **{"HasDestination": "Plate"}}
    r = client.post("/graphs/long/demonstrations", json={"steps": steps}, headers=auth)
    assert r.status_code == 200, r.text[:300]
    assert client.get("/graphs/long").json()["nodes"] == r.json()["nodes"]
    r = client.delete("/store", params={"graph": graph_iri(client, "long")}, headers=auth)
    assert r.status_code in (200, 204)
    assert client.get("/graphs/long").status_code == 404


OVER_GRAPH = [
    ("demonstration steps",
     [CYCLE[i % len(CYCLE)] for i in range(MAX_DEMONSTRATION_STEPS + 1)],
     f"steps: at most {MAX_DEMONSTRATION_STEPS} allowed, got {MAX_DEMONSTRATION_STEPS + 1}"),
    ("observation objects",
     [{"activity": "Reach", "objects": ["Orange"] * (MAX_OBSERVATION_OBJECTS + 1)}],
     f"steps[0].objects: at most {MAX_OBSERVATION_OBJECTS} allowed, got "
     f"{MAX_OBSERVATION_OBJECTS + 1}"),
    ("observation properties",
     [{"activity": "Reach", "properties": {f"P{i}": 1
                                           for i in range(MAX_OBSERVATION_PROPERTIES + 1)}}],
     f"steps[0].properties: at most {MAX_OBSERVATION_PROPERTIES} allowed, got "
     f"{MAX_OBSERVATION_PROPERTIES + 1}"),
]


@pytest.mark.parametrize("name, steps, detail", OVER_GRAPH, ids=[c[0] for c in OVER_GRAPH])
def test_a_demonstration_over_a_limit_is_refused_naming_it_and_nothing_is_stored(
        refuser, auth, name, steps, detail):
    r = refuser.post("/graphs/too long/demonstrations", json={"steps": steps}, headers=auth)
    assert r.status_code == 422, r.text[:300]
    assert detail in r.json()["detail"]
    assert refuser.get("/graphs/too long").status_code == 404


def test_the_openapi_document_shows_the_limits(refuser):
    doc = refuser.get("/openapi.json").json()
    schemas = doc["components"]["schemas"]
    assert schemas["Zone"]["properties"]["objects"]["maxItems"] == MAX_ZONE_OBJECTS
    snaps = schemas["TaskMapRequest"]["properties"]["snapshots"]
    assert snaps["maxItems"] == MAX_SNAPSHOTS
    assert snaps["items"]["maxProperties"] == MAX_ZONES
    assert snaps["items"]["x-max-objects"] == MAX_STATE_OBJECTS
    assert snaps["x-max-objects"] == MAX_DEMONSTRATION_OBJECTS
    assert schemas["Trace"]["properties"]["frames"]["maxItems"] == MAX_TRACE_FRAMES
    assert schemas["Frame"]["properties"]["effects"]["maxProperties"] == MAX_FRAME_BEHAVIORS
    assert schemas["Demonstration"]["properties"]["steps"]["maxItems"] == MAX_DEMONSTRATION_STEPS
