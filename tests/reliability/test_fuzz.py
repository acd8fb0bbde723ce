"""Property-based fuzzing of every endpoint that parses a client's input (issue 7), with
hypothesis, through the real FastAPI app on a real on-disk KB.

Each property sends generated requests -- mostly near-valid (the contract's field names, real
class names, the seeds' utterances) with junk mixed in at every level, so the validators are
reached deep, not only at the first field -- and holds three things for every one of them:

* the answer is never a 5xx (the one 5xx allowed is the SPARQL time limit's 503, which is the
  limit doing its job; it is counted);
* it is JSON with a ``detail`` string when it is a 4xx;
* a rejected (4xx) request leaves the KB as it was: ``kb.triple_count()`` and the data version
  are unchanged.

Counts are bounded and the runs derandomized (a fixed seed), so CI sees the same inputs every
time; ``FUZZ_EXAMPLES`` (environment) raises the count for a longer local run.
"""

from __future__ import annotations

import json
import math
import os
from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings, strategies as st

from kb import KnowledgeBase, examples
from service.app import create_app
from tests.reliability.conftest import AUTH, TOKEN, snapshots, trace
from tests.reasoning.test_task_inference import PICK_AND_PLACE, UNWRAP

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "60"))
FUZZ = settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
TRIED: dict[str, int] = {}  # property -> requests sent (reported by the last test)
ACCEPTED: dict[str, int] = {}  # property -> of which answered 2xx


@pytest.fixture(scope="module")
def app_client(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "kb.sqlite3"
    with KnowledgeBase.open(path) as kb:
        for case in examples.ALL.values():
            kb.save(case())
    app = create_app(path, token=TOKEN)
    app.state.sparql_timeout = 1.0
    with TestClient(app, raise_server_exceptions=False) as client:
        client.post("/graphs/sandwich/demonstrations", json={"steps": PICK_AND_PLACE},
                    headers=AUTH)
        client.post("/taskmaps", json={"label": "set the table", "snapshots": snapshots(0)},
                    headers=AUTH)
        yield client


def send(client: TestClient, name: str, method: str, url: str, **kw):
    """Send one request and hold the three properties; answer the response."""
    kb = client.app.state.kb
    before = (kb.triple_count(), kb.data_version)
    if "json" in kw:  # NaN and Infinity on purpose: Python's JSON reader accepts them
        kw["content"] = json.dumps(kw.pop("json"), allow_nan=True).encode()
        kw["headers"] = {**kw.get("headers", {}), "Content-Type": "application/json"}
    r = client.request(method, url, **kw)
    TRIED[name] = TRIED.get(name, 0) + 1
    ACCEPTED[name] = ACCEPTED.get(name, 0) + (r.status_code < 400)
    if r.status_code == 503 and url.startswith("/sparql"):
        assert "time limit" in r.json()["detail"], r.text
        TRIED["sparql 503 (time limit)"] = TRIED.get("sparql 503 (time limit)", 0) + 1
    else:
        assert r.status_code < 500, f"{method} {url} {kw} -> {r.status_code} {r.text[:300]}"
    if 400 <= r.status_code < 500:
        detail = r.json().get("detail")
        assert isinstance(detail, str) and detail, r.text
        assert (kb.triple_count(), kb.data_version) == before, \
            f"a rejected request changed the KB: {method} {url} {kw} -> {r.text[:300]}"
    return r


# ------------------------------------------------------------------------------ strategies
JUNK = st.recursive(
    st.none() | st.booleans() | st.integers(-10**6, 10**6)
    | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner,
                                                               max_size=4),
    max_leaves=12)
NUMBER = st.floats(-5, 5, allow_nan=False) | st.integers(-3, 3) | JUNK
WORD = st.text(min_size=0, max_size=20)


def maybe(strategy, junk=JUNK):
    """Mostly the near-valid value, sometimes junk, sometimes missing (None)."""
    return st.one_of(strategy, strategy, strategy, junk)


def fields(required: dict, optional: dict | None = None):
    """A JSON object with some of ``required`` left out and an unknown field now and then."""
    @st.composite
    def build(draw):
        out = {}
        for k, v in required.items():
            if draw(st.integers(0, 9)):  # 1 in 10: the field is missing
                out[k] = draw(v)
        for k, v in (optional or {}).items():
            if draw(st.booleans()):
                out[k] = draw(v)
        if draw(st.integers(0, 14)) == 0:
            out[draw(st.text(max_size=6))] = draw(JUNK)
        return out
    return build()


def _paths(value, prefix=()):
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, prefix + (i,))


def perturbed(valid_bodies):
    """A valid body with one to three places deep inside replaced by junk or removed: the
    validators are reached at every depth, not only at the first field."""
    @st.composite
    def build(draw):
        body = json.loads(json.dumps(draw(st.sampled_from(valid_bodies))))
        for _ in range(draw(st.integers(1, 3))):
            paths = [p for p in _paths(body) if p]
            if not paths:
                break
            path = draw(st.sampled_from(paths))
            parent = body
            for key in path[:-1]:
                parent = parent[key]
            if draw(st.booleans()):
                parent[path[-1]] = draw(JUNK)
            elif isinstance(parent, dict):
                del parent[path[-1]]
            else:
                parent.pop(path[-1])
        return body
    return build()


ACTIVITY_CLASSES = ["Reach", "Take", "Release", "PutSomethingSomewhere", "Unwrap", "Wipe",
                    "Sweep", "Clean", "RemoveSomething", "Activity"]
OBJECT_CLASSES = ["Orange", "Plate", "Cheese", "Wrap", "Trash", "Box", "Food", "PhysicalObject"]
PROPERTIES = ["IsInHand", "HasDestination", "HasPosition", "IsWrapped", "UserDefinedProperty",
              "Property"]
CLASS = st.sampled_from(ACTIVITY_CLASSES + OBJECT_CLASSES + PROPERTIES) | WORD

OBSERVATION = fields(
    {"activity": maybe(st.sampled_from(ACTIVITY_CLASSES) | CLASS)},
    {"properties": maybe(st.dictionaries(maybe(st.sampled_from(PROPERTIES), WORD),
                                         st.booleans() | st.sampled_from(OBJECT_CLASSES)
                                         | NUMBER, max_size=3)),
     "objects": maybe(st.lists(maybe(st.sampled_from(OBJECT_CLASSES), CLASS), max_size=3))})
DEMONSTRATION = st.one_of(
    fields({"steps": maybe(st.lists(maybe(OBSERVATION), max_size=6))}),
    st.sampled_from([PICK_AND_PLACE, UNWRAP]).map(lambda s: {"steps": s}),
    perturbed([{"steps": PICK_AND_PLACE}, {"steps": UNWRAP}]),
    JUNK)

BEHAVIOR = st.sampled_from(["Track(green)", "Track(light-green)", "PickUp(box)", "Drop(box)",
                            "Track(a)", "Jump(a)", "Track()", "PickUp", "(box)"]) | WORD


@st.composite
def _frames(draw):
    n = draw(st.integers(0, 12))
    t0, dt = draw(st.floats(-1, 5, allow_nan=False)), draw(st.sampled_from([0.1, 0.5, 1, 0, -1]))
    ids = draw(st.lists(BEHAVIOR, min_size=1, max_size=3))
    frames = []
    for k in range(n):
        frame = {"t": round(t0 + k * dt, 3) if draw(st.integers(0, 9)) else draw(JUNK),
                 "effects": {b: draw(st.booleans()) if draw(st.integers(0, 9)) else draw(JUNK)
                             for b in ids}}
        if draw(st.booleans()):
            frame["params"] = {b: {"angle": draw(NUMBER), "distance": draw(NUMBER)}
                               for b in ids if draw(st.booleans())}
        if draw(st.booleans()):
            frame["salient"] = draw(maybe(st.booleans()))
        frames.append(frame)
    return frames


TRACE = maybe(fields({"dt": maybe(st.sampled_from([0.1, 0.5, 1.0]), NUMBER),
                      "frames": maybe(_frames())}))
NETWORK = st.one_of(
    fields({"label": maybe(WORD.filter(str.strip)), "trace": TRACE},
           {"epsilon": NUMBER, "min_duration": NUMBER, "max_distance": NUMBER}),
    st.integers(0, 3).map(lambda i: {"label": f"fuzzed {i}", "trace": trace(i)}),
    perturbed([{"label": "fuzzed", "trace": trace(0)}, {"label": "fuzzed", "trace": trace(1)}]),
    JUNK)

OBJECT = fields({"id": maybe(st.sampled_from(["bowl", "glass", "cup"]), WORD),
                 "type": maybe(st.sampled_from(["bowl", "glass"]), WORD),
                 "pos": maybe(st.lists(st.floats(-1, 1, allow_nan=False), min_size=3,
                                       max_size=3), st.lists(NUMBER, max_size=4))})
ZONE = fields({"objects": maybe(st.lists(maybe(OBJECT), max_size=3))},
              {"pose": maybe(st.lists(st.floats(-3, 3, allow_nan=False), min_size=3,
                                      max_size=3), st.lists(NUMBER, max_size=4))})
ZONES = st.dictionaries(maybe(st.sampled_from(["table", "sink"]), WORD), maybe(ZONE),
                        max_size=3)
TASKMAP = st.one_of(
    fields({"label": maybe(WORD.filter(str.strip)),
            "snapshots": maybe(st.lists(maybe(ZONES), max_size=4))}),
    st.integers(0, 3).map(lambda i: {"label": f"fuzzed map {i}", "snapshots": snapshots(i)}),
    perturbed([{"label": "fuzzed map", "snapshots": snapshots(0)}]),
    JUNK)

POINT = st.lists(st.floats(-20, 20, allow_nan=False), min_size=2, max_size=2)
SCENARIO = st.one_of(
    st.sampled_from(["lab", "kitchen", "arena", "sorting", "moon", ""]),
    fields({}, {"world": maybe(st.sampled_from(["lab", "kitchen", "moon"])),
                "locations": maybe(st.dictionaries(WORD, maybe(POINT), max_size=3)),
                "obstacles": maybe(st.lists(fields({"from": maybe(POINT), "to": maybe(POINT)}),
                                            max_size=3)),
                "robot": maybe(fields({"at": maybe(st.sampled_from(["door", "QRIOs"]) | POINT)})),
                "people": maybe(st.lists(fields(
                    {"name": maybe(st.sampled_from(["Kevin", "Paul"]), WORD),
                     "at": maybe(st.sampled_from(["door", "QRIOs"]) | POINT)},
                    {"from": NUMBER, "until": NUMBER, "talk": NUMBER}), max_size=2)),
                "zones": maybe(ZONES),
                "targets": maybe(st.lists(fields({"name": WORD, "color": WORD, "at": POINT}),
                                          max_size=2))}),
    JUNK)
RUN = st.one_of(
    fields({"activity": maybe(st.sampled_from(["say", "go to", "sound the alert",
                                               "check", "dance the tango", ""]))},
           {"world": SCENARIO,
            "max_time": maybe(st.floats(0.1, 3, allow_nan=False), NUMBER),
            "params": maybe(st.dictionaries(st.sampled_from(["text", "location", "person",
                                                             "condition"]) | WORD,
                                            maybe(st.sampled_from(["hi", "door", "Kevin"])),
                                            max_size=2)),
            "picture": maybe(st.just(False))}),
    JUNK,
    st.sampled_from([{"activity": "say", "params": {"text": "hi"}, "max_time": 1},
                     {"activity": "sound the alert", "world": "lab", "max_time": 2},
                     {"activity": "go to", "params": {"location": "door"}, "max_time": 1}]))
RUN_BOUNDED = RUN.filter(lambda b: not (isinstance(b, dict) and isinstance(
    b.get("max_time"), (int, float)) and not isinstance(b.get("max_time"), bool)
    and (not math.isfinite(b["max_time"]) or b["max_time"] > 3)))

UTTERANCES = ["When I say sound the alert", "If you see Kevin", "say hi Kevin", "Otherwise",
              "say intruder alert", "Thank you", "When I say patrol", "while Kevin is not here",
              "drive around the lab", "meanwhile if you see someone", "sound the alert",
              "and then resume", "after that", "before that", "go to the door", "come here",
              "this is the door", "exit", "fail", "describe sound the alert",
              "forget patrol", "Where was I?", "cancel", "yes", "no", "what can you do",
              "When I say", "If", "say", "go to", "When I say When I say", "¿qué?"]
UTTERANCE = st.sampled_from(UTTERANCES) | st.text(max_size=40) | st.builds(
    lambda a, b: f"{a} {b}", st.sampled_from(UTTERANCES), st.text(max_size=12))
TURN = st.one_of(
    fields({"text": maybe(UTTERANCE)},
           {"teacher_at": maybe(st.sampled_from(["door", "QRIOs", "nowhere"]) | POINT)}),
    JUNK)

SPARQL_PARTS = ["SELECT", "ASK", "CONSTRUCT", "DESCRIBE", "WHERE", "{", "}", "?s", "?p", "?o",
                "*", ".", ";", "a", "tk:Task", "rdfs:label", '"patrol the lab"', "FILTER",
                "(", ")", "regex(?o, \"a\")", "OPTIONAL", "UNION", "MINUS", "LIMIT 3",
                "ORDER BY ?s", "COUNT(*)", "AS ?n", "GROUP BY ?p", "BIND", "VALUES ?s { }",
                "tk:hasItem+", "rdfs:subClassOf*", "<http://x/y>", "undefined:thing", "42",
                "SERVICE <http://example.org/>", "FROM <file:///etc/passwd>", "#", "\\u0000"]
UPDATE_PARTS = ["INSERT DATA", "DELETE DATA", "DELETE", "INSERT", "WHERE", "{", "}",
                "kb:kevin", "a", "tk:Person", "rdfs:label", '"Kevin"', ".", ";", "?s", "?p",
                "?o", "LOAD <http://example.org/>", "CLEAR", "GRAPH <urn:x>", "WITH <urn:x>",
                "DROP", "SILENT", "CREATE", "tk:", ":", "<", ">", '"', "42"]


def _text_from(parts):
    return st.lists(st.sampled_from(parts) | st.text(max_size=6), min_size=1,
                    max_size=14).map(" ".join) | st.text(max_size=60)


VALID_QUERIES = ["SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean }",
                 'SELECT ?i ?a WHERE { ?t rdfs:label "patrol the lab" ; tk:hasItem ?i . '
                 'OPTIONAL { ?i tk:activityLabel ?a } }',
                 "ASK { ?t a tk:Task }", "CONSTRUCT { ?s a tk:Task } WHERE { ?s a tk:Task }",
                 "DESCRIBE tk:Wipe", "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }",
                 "SELECT ?s WHERE { ?s a tk:TaskMap MINUS { ?s rdfs:label ?l } }"]
VALID_UPDATES = ['INSERT DATA { kb:kevin a tk:Person ; rdfs:label "Kevin" }',
                 "DELETE DATA { kb:kevin a tk:Person }",
                 "DELETE { ?s tk:seen ?o } WHERE { ?s tk:seen ?o }"]


def _mutated(valid):
    """A valid text, as is or with a piece cut out or junk put in."""
    @st.composite
    def build(draw):
        text = draw(st.sampled_from(valid))
        how = draw(st.integers(0, 2))
        if how == 0:
            return text
        at = draw(st.integers(0, len(text)))
        if how == 1:
            return text[:at] + text[at + draw(st.integers(1, 8)):]
        return text[:at] + draw(st.text(max_size=4)) + text[at:]
    return build()


SPARQL_QUERY = _mutated(VALID_QUERIES) | _text_from(SPARQL_PARTS)
SPARQL_UPDATE = _mutated(VALID_UPDATES) | _text_from(UPDATE_PARTS)


# ------------------------------------------------------------------------------ properties
@FUZZ
@given(name=st.sampled_from(["sandwich", "fuzz graph"]) | WORD.filter(str.strip),
       body=DEMONSTRATION)
def test_fuzz_demonstration_validator(app_client, name, body):
    send(app_client, "demonstrations", "POST", f"/graphs/{quote(name, safe='')}/demonstrations",
         json=body, headers=AUTH)


@FUZZ
@given(body=NETWORK)
def test_fuzz_trace_validator(app_client, body):
    send(app_client, "networks", "POST", "/networks", json=body, headers=AUTH)


@FUZZ
@given(body=TASKMAP)
def test_fuzz_taskmap_snapshots(app_client, body):
    send(app_client, "taskmaps", "POST", "/taskmaps", json=body, headers=AUTH)


@FUZZ
@given(initial=st.one_of(fields({"initial": maybe(ZONES)}), JUNK, st.integers(0, 2).map(
    lambda i: {"initial": snapshots(i)[i]}), perturbed([{"initial": snapshots(0)[0]}])))
def test_fuzz_execution_map_initial_state(app_client, initial):
    send(app_client, "taskmap plans", "POST", "/taskmaps/set the table/plan", json=initial)


@settings(FUZZ, max_examples=max(10, EXAMPLES * 2 // 3))
@given(body=RUN_BOUNDED)
def test_fuzz_run_bodies(app_client, body):
    send(app_client, "run", "POST", "/run", json=body)


@FUZZ
@given(turns=st.lists(TURN, min_size=1, max_size=8))
def test_fuzz_dialog_parser(app_client, turns):
    sid = send(app_client, "dialog", "POST", "/dialog", json={}, headers=AUTH).json()["session"]
    for turn in turns:
        send(app_client, "dialog", "POST", f"/dialog/{sid}", json=turn, headers=AUTH)
    send(app_client, "dialog", "DELETE", f"/dialog/{sid}", headers=AUTH)


@FUZZ
@given(a=CLASS, b=CLASS, q=UTTERANCE, limit=st.none() | st.integers(-2, 60) | WORD)
def test_fuzz_similarity_and_repertoire_queries(app_client, a, b, q, limit):
    send(app_client, "similarity", "GET", "/similarity", params={"a": a, "b": b})
    params = {"q": q} if limit is None else {"q": q, "limit": limit}
    send(app_client, "repertoire", "GET", "/repertoire", params=params)
    send(app_client, "ontology", "GET", f"/ontology/classes/{quote(a, safe='')}")


@FUZZ
@given(query=SPARQL_QUERY, accept=st.sampled_from([
    "application/sparql-results+json", "application/sparql-results+xml", "text/csv",
    "text/tab-separated-values", "text/turtle", "application/rdf+xml", "*/*", "image/png"]))
def test_fuzz_sparql_queries(app_client, query, accept):
    send(app_client, "sparql queries", "GET", "/sparql", params={"query": query},
         headers={"Accept": accept})


@FUZZ
@given(update=SPARQL_UPDATE)
def test_fuzz_sparql_updates(app_client, update):
    send(app_client, "sparql updates", "POST", "/sparql", content=update.encode(),
         headers={**AUTH, "Content-Type": "application/sparql-update"})


INFER = st.one_of(
    fields({"key": maybe(st.sampled_from(ACTIVITY_CLASSES) | CLASS),
            "stop": maybe(st.sampled_from(ACTIVITY_CLASSES) | CLASS)},
           {"start": maybe(st.sampled_from(ACTIVITY_CLASSES) | CLASS),
            "properties": maybe(st.dictionaries(st.sampled_from(PROPERTIES) | WORD, JUNK,
                                                max_size=2)),
            "objects": maybe(st.lists(st.sampled_from(OBJECT_CLASSES) | CLASS, max_size=4))}),
    perturbed([{"key": "PutSomethingSomewhere", "stop": "Release",
                "objects": ["Orange", "Box", "Trash"]},
               {"key": "Wipe", "stop": "Release", "start": "Take"}]),
    JUNK)
SAVE = st.one_of(
    perturbed([{"label": "put the orange into the trash",
                "activities": ["Reach", "Take", "PutSomethingSomewhere", "Release"],
                "values": [{"activity": "PutSomethingSomewhere", "property": "HasDestination",
                            "value": "Trash"}], "object": "Orange"}]),
    fields({"label": maybe(WORD), "activities": maybe(st.lists(CLASS, max_size=5))},
           {"values": maybe(st.lists(JUNK, max_size=2)), "learn": maybe(st.booleans()),
            "object": maybe(CLASS)}),
    JUNK)
LABEL = st.sampled_from(["sound the alert", "patrol the lab", "set the table", "cooking",
                         "nothing stored", "..."]) | WORD


@FUZZ
@given(body=INFER)
def test_fuzz_task_inference_requests(app_client, body):
    send(app_client, "graph inference", "POST", "/graphs/sandwich/infer", json=body)


@FUZZ
@given(body=SAVE)
def test_fuzz_saving_inferred_tasks(app_client, body):
    send(app_client, "inferred tasks", "POST", "/graphs/sandwich/tasks", json=body,
         headers=AUTH)


@FUZZ
@given(label=LABEL)
def test_fuzz_activity_labels(app_client, label):
    path = f"/activities/{quote(label, safe='')}"
    send(app_client, "activities", "GET", path)
    send(app_client, "activities", "GET", path + "/description")
    if label not in ("sound the alert", "patrol the lab", "set the table"):  # keep the seeds
        send(app_client, "activities", "DELETE", path, headers=AUTH)


@FUZZ
@given(body=st.binary(max_size=200), path=st.sampled_from([
    "/networks", "/taskmaps", "/run", "/graphs/sandwich/demonstrations", "/dialog"]))
def test_fuzz_raw_bodies(app_client, body, path):
    send(app_client, "raw bodies", "POST", path, content=body,
         headers={**AUTH, "Content-Type": "application/json"})


def test_fuzz_report(app_client):
    """The figures of the properties above (docs/reliability.md)."""
    print("\nreliability/fuzz (sent/accepted): " + ", ".join(
        f"{k} {v}/{ACCEPTED.get(k, 0)}" for k, v in sorted(TRIED.items()))
          + f"; {sum(v for k, v in TRIED.items() if '503' not in k)} requests, no 5xx")
    kb = app_client.app.state.kb
    stored = kb.structures()
    for info in stored:  # whatever the accepted requests stored loads back whole
        structure = kb.load(info.label, kind=info.kind)
        assert type(structure).from_dict(structure.to_dict()) == structure
    assert len(stored) >= len(examples.ALL)
