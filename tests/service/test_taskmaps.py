"""``POST /taskmaps`` and ``POST /taskmaps/{label}/plan`` on the real app and the real KB."""

from __future__ import annotations

import pytest

from tests.conftest import TOKEN, own_app, unchanged

BOWL_SINK, GLASS_SINK = [-0.1326, 0.0051, 0.0100], [-0.0512, 0.0123, -0.0256]
BOWL_T, GLASS_T = [-0.0432, 0.0075, -0.0212], [-0.2226, 0.0148, -0.0164]


def obj(i, t, pos):
    return {"id": i, "type": t, "pos": pos}


SNAPSHOTS = [
    {"table": {"pose": [2.0, 0.0, 0.0], "objects": []},
     "sink": {"pose": [0.0, 2.0, 1.57], "objects": [obj("bowl", "bowl", BOWL_SINK),
                                                    obj("glass", "glass", GLASS_SINK)]}},
    {"table": {"objects": [obj("bowl", "bowl", BOWL_T)]},
     "sink": {"objects": [obj("glass", "glass", GLASS_SINK)]}},
    {"table": {"objects": [obj("bowl", "bowl", BOWL_T), obj("glass", "glass", GLASS_T)]},
     "sink": {"objects": []}},
]


def learn(client, auth, label="set the table", snapshots=SNAPSHOTS):
    return client.post("/taskmaps", json={"label": label, "snapshots": snapshots}, headers=auth)


def test_learn_returns_and_stores_the_map(client, auth):
    r = learn(client, auth)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["label"] == "set the table"
    assert [(s["primitive"], s["object"], s["zone"]) for s in body["steps"]] == [
        ("pick", "bowl", "sink"), ("place", "bowl", "table"),
        ("pick", "glass", "sink"), ("place", "glass", "table")]
    assert body["steps"][1]["pos"] == BOWL_T
    assert {o["id"] for o in body["final"]["table"]["objects"]} == {"bowl", "glass"}
    assert body["final"]["sink"]["objects"] == []
    stored = client.get("/activities/set the table").json()
    assert stored["kind"] == "taskmap" and stored["steps"] == body["steps"]
    hits = client.get("/repertoire", params={"q": "set the table"}).json()
    assert {"label": "set the table", "kind": "taskmap"} in [
        {"label": h["label"], "kind": h["kind"]} for h in hits]


def test_learning_needs_the_token(reader):
    r = reader.post("/taskmaps", json={"label": "x", "snapshots": SNAPSHOTS})
    assert r.status_code == 401
    assert reader.get("/activities/x").status_code == 404


@pytest.mark.parametrize("initial, expected", [
    # V-B first test: all on the sink -> the task map
    ({"table": {"objects": []}, "sink": {"objects": [obj("bowl", "bowl", [0.1, 0, 0]),
                                                     obj("glass", "glass", [0.2, 0, 0])]}},
     [("pick", "bowl", "sink"), ("place", "bowl", "table"), ("pick", "glass", "sink"),
      ("place", "glass", "table")]),
    # V-B second test (fig. 7): the bowl already on the table in the right position
    ({"table": {"objects": [obj("b9", "bowl", BOWL_T)]},
      "sink": {"objects": [obj("g9", "glass", [0.2, 0, 0])]}},
     [("pick", "g9", "sink"), ("place", "g9", "table")]),
])
def test_plan_from_the_papers_start_states(client, auth, initial, expected):
    learn(client, auth)
    before = client.get("/activities/set the table").json()
    r = client.post("/taskmaps/set the table/plan", json={"initial": initial})
    assert r.status_code == 200, r.text
    assert [(s["primitive"], s["object"], s["zone"]) for s in r.json()["steps"]] == expected
    assert client.get("/activities/set the table").json() == before  # planning stores nothing


BAD_LEARN = [
    ({"label": "x"}, 422, "snapshots: missing"),
    ({"snapshots": SNAPSHOTS}, 422, "label: missing"),
    ([1, 2], 422, "expected a JSON object"),
    ({"label": "x", "snapshots": {"table": {}}}, 422, "expected a list"),
    ({"label": "x", "snapshots": []}, 422, "at least two"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], SNAPSHOTS[0]]}, 422, "no change"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"fridge": {"objects": []}}]}, 422,
     "unknown zone 'fridge'"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": {"objects": [
        {"type": "bowl", "pos": [0, 0, 0]}]}}]}, 422, r"objects\[0\].id: missing"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": {"objects": [
        {"id": "b", "pos": [0, 0, 0]}]}}]}, 422, "type: missing"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": {"objects": [
        obj("b", "bowl", [0, 0, 0]), obj("b", "bowl", [1, 0, 0])]}}]}, 422, "not unique"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {
        "table": {"objects": [obj("bowl", "bowl", [0, 0, 0])]},
        "sink": {"objects": [obj("bowl", "bowl", [0, 0, 0])]}}]},
     422, "also in zone"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": {"objects": [
        obj("b", "bowl", [0, "a", 0])]}}]}, 422, r"pos\[1\]: expected a number"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": {"objects": [
        obj("b", "bowl", [0, 0])]}}]}, 422, "expected 3 numbers"),
    ({"label": "", "snapshots": SNAPSHOTS}, 422, "label: must not be empty"),
    ({"label": "x", "snapshots": [SNAPSHOTS[0], {"table": "full"}]}, 422, "expected a JSON object"),
]


@pytest.mark.parametrize("body, code, needle", BAD_LEARN)
def test_bad_demonstrations_are_rejected_and_store_nothing(reader, auth, body, code, needle):
    before = reader.get("/activities").json()
    r = reader.post("/taskmaps", json=body, headers=auth)
    assert r.status_code == code, r.text
    import re
    assert re.search(needle, r.json()["detail"]), r.json()["detail"]
    assert reader.get("/activities").json() == before


def test_non_finite_position_is_rejected(reader, auth):
    raw = ('{"label": "x", "snapshots": [{"table": {"objects": []}}, {"table": {"objects": '
           '[{"id": "b", "type": "bowl", "pos": [0, NaN, 0]}]}}]}')
    r = reader.post("/taskmaps", content=raw, headers=dict(auth, **{"content-type":
                                                                    "application/json"}))
    assert r.status_code == 422 and "finite" in r.json()["detail"]
    assert reader.get("/activities/x").status_code == 404


def test_a_rejected_relearn_keeps_the_old_map(client, auth):
    learn(client, auth)
    before = client.get("/activities/set the table").json()
    r = learn(client, auth, snapshots=[SNAPSHOTS[0], {"fridge": {"objects": []}}])
    assert r.status_code == 422
    assert client.get("/activities/set the table").json() == before


@pytest.fixture(scope="module")
def _learned_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        assert learn(c, {"Authorization": f"Bearer {TOKEN}"}).status_code == 200
        yield c


@pytest.fixture
def learned_once(_learned_app):
    """The app with "set the table" learned, once for the module's refused plan requests: the
    KB must be unchanged after each."""
    with unchanged(_learned_app):
        yield _learned_app


@pytest.mark.parametrize("label, body, code, needle", [
    ("nothing here", {"initial": {"table": {"objects": []}}}, 404, "nothing here"),
    ("set the table", {}, 422, "initial: missing"),
    ("set the table", {"initial": [1]}, 422, "expected an object of zones"),
    ("set the table", {"initial": {"fridge": {"objects": []}}}, 422, "unknown zone 'fridge'"),
    ("set the table", {"initial": {"table": {"objects": []}, "sink": {"objects": [
        obj("bowl", "bowl", [0, 0, 0])]}}}, 422, "glass"),
    ("set the table", {"initial": {"table": {"objects": [obj("bowl", "bowl", [0, 0, 0])]},
                                   "sink": {"objects": [obj("bowl", "bowl", [0, 0, 0])]}}},
     422, "also in zone"),
])
def test_bad_plan_requests(learned_once, label, body, code, needle):
    r = learned_once.post(f"/taskmaps/{label}/plan", json=body)
    assert r.status_code == code, r.text
    assert needle in r.json()["detail"]


def test_plan_for_an_activity_of_another_kind_is_404(client, auth, kb_path):
    r = client.post("/taskmaps/patrol the lab/plan", json={"initial": {}})
    assert r.status_code == 404


# --------------------------------------------------------------------------- taskkb demonstrate

def _cli(args, stdin):
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "service.cli", *args], input=stdin,
                          capture_output=True, text=True, timeout=120)


def demonstration_lines():
    import json
    return "\n".join([
        "# seed 001 section V-A", "Hello", "Follow me", "Stop",
        json.dumps({"table": SNAPSHOTS[0]["table"]}), "Follow me", "Stop",
        json.dumps({"sink": SNAPSHOTS[0]["sink"]}), "Watch", json.dumps(SNAPSHOTS[1]),
        "Watch", json.dumps(SNAPSHOTS[2]), "Completed", ""])


def test_cli_demonstrate_stores_the_task_map(tmp_path):
    kb_file = tmp_path / "kb.sqlite3"
    r = _cli(["demonstrate", "set the table", "--kb", str(kb_file)], demonstration_lines())
    assert r.returncode == 0, r.stderr
    assert "I saw Pick(bowl) in the sink" in r.stdout
    assert "stored task map 'set the table'" in r.stdout
    from kb import KnowledgeBase
    with KnowledgeBase.open(kb_file) as store:
        tm = store.load("set the table")
    assert [(s.primitive, s.object, s.zone) for s in tm.steps] == [
        ("pick", "bowl", "sink"), ("place", "bowl", "table"),
        ("pick", "glass", "sink"), ("place", "glass", "table")]


@pytest.mark.parametrize("lines, needle", [
    ("Hello\nWatch\n", "line 2: command: 'Watch' is out of order"),
    ("Hello\nFollow me\nStop\n{not json\n", "line 4: not a JSON zone state"),
    ("Hello\nFollow me\nStop\n" + '{"table": {"objects": []}}\nWatch\n'
     + '{"fridge": {"objects": []}}\n', "line 6: snapshots[1].fridge: unknown zone 'fridge'"),
    ("Hello\nFollow me\n", "ended without 'Completed'"),
])
def test_cli_demonstrate_rejects_bad_input_in_one_line_and_stores_nothing(tmp_path, lines,
                                                                          needle):
    kb_file = tmp_path / "kb.sqlite3"
    r = _cli(["demonstrate", "x", "--kb", str(kb_file)], lines)
    assert r.returncode == 1
    assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr
    if kb_file.exists():
        from kb import KnowledgeBase
        with KnowledgeBase.open(kb_file) as store:
            assert not store.exists("x")


# --------------------------------------------------------------------------- POST /run

def test_run_a_learned_task_map_in_the_kitchen(client, auth):
    """Learned over HTTP, run over HTTP: the events of the contract, in time order."""
    learn(client, auth)
    r = client.post("/run", json={"activity": "set the table", "world": "kitchen",
                                  "max_time": 300})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "success"
    moves = [(e["event"], e["object"], e["zone"]) for e in body["transcript"]
             if e["event"] in ("pick", "place")]
    assert moves == [("pick", "bowl", "sink"), ("place", "bowl", "table"),
                     ("pick", "glass", "sink"), ("place", "glass", "table")]
    ends = [e for e in body["transcript"] if e["event"] in ("pick_end", "place_end", "task_end")]
    assert ends and all(e["status"] == "success" for e in ends)
    times = [e["t"] for e in body["transcript"]]
    assert times == sorted(times)


def test_run_with_an_object_missing_fails_naming_it(client, auth):
    learn(client, auth)
    world = {"world": "kitchen", "zones": {
        "table": {"pose": [2.5, 0, 0], "objects": []},
        "sink": {"pose": [0, 2.5, 1.5708], "objects": [obj("bowl", "bowl", [0, 0, 0])]}}}
    r = client.post("/run", json={"activity": "set the table", "world": world, "max_time": 60})
    assert r.status_code == 200
    body = r.json()
    assert body["status"] == "fail"
    end = [e for e in body["transcript"] if e["event"] == "task_end"][0]
    assert "glass" in end["reason"]


def test_run_with_bad_zones_is_422(client, auth):
    learn(client, auth)
    world = {"world": "kitchen", "zones": {"table": {"objects": [{"id": "b", "type": "bowl",
                                                                  "pos": [0, 0]}]}}}
    r = client.post("/run", json={"activity": "set the table", "world": world})
    assert r.status_code == 422
    assert "pos" in r.json()["detail"]


def test_fuzzed_bodies_never_get_a_5xx(client, auth):
    """Seeded mutations of a good demonstration and of a plan request: every answer is 2xx or
    4xx with a detail, never a 5xx."""
    import json
    import random
    rng = random.Random(4)
    atoms = [None, True, 0, -1, 1.5, 1e308, "", "x", "table", [], {}, [0, 0, 0], [0, 0],
             ["a", 0, 0]]
    keys = ["id", "type", "pos", "objects", "pose", "table", "sink", "label", "snapshots",
            "initial", ""]

    def rand(depth=0):
        r = rng.random()
        if depth > 3 or r < 0.3:
            return rng.choice(atoms)
        if r < 0.6:
            return [rand(depth + 1) for _ in range(rng.randint(0, 3))]
        return {rng.choice(keys): rand(depth + 1) for _ in range(rng.randint(0, 4))}

    def mutate(value):
        value = json.loads(json.dumps(value))
        node = value
        while isinstance(node, (dict, list)) and node:
            key = rng.choice(list(node)) if isinstance(node, dict) else rng.randrange(len(node))
            if rng.random() < 0.3 or not isinstance(node[key], (dict, list)) or not node[key]:
                node[key] = rand()
                break
            node = node[key]
        return value

    good = {"label": "fuzzed", "snapshots": SNAPSHOTS}
    assert client.post("/taskmaps", json=good, headers=auth).status_code == 200
    for i in range(150):
        r = client.post("/taskmaps", json=mutate(good) if i % 2 else rand(), headers=auth)
        assert r.status_code < 500 and (r.status_code < 400 or r.json()["detail"])
        body = {"initial": mutate(SNAPSHOTS[0])} if i % 2 else rand()
        r = client.post("/taskmaps/fuzzed/plan", json=body)
        assert r.status_code < 500 and (r.status_code < 400 or r.json()["detail"])
