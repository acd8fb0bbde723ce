"""schemathesis against the service's own OpenAPI document (issue 7, optional part).

For every operation of ``/openapi.json``, schemathesis's hypothesis strategy generates requests
from the operation's schema (bounded, derandomized); they go through the real app on a real
on-disk KB holding the seed cases, with the write token, and no answer may be a 5xx (the
SPARQL time limit's 503 excepted, as in ``test_fuzz.py``). The operations are driven with
schemathesis's strategies and our own client rather than its pytest plugin, which does not
load under this pytest, and the app runs inside one ``TestClient`` so the KB stays open.

It is in the ``[test]`` extra (it installs cleanly and this check takes ~5 s); where it is not
installed the test is skipped with that reason.
"""

from __future__ import annotations

import json

import pytest

schemathesis = pytest.importorskip("schemathesis", reason="schemathesis is optional "
                                   "(pip install schemathesis to run this check)")
from fastapi.testclient import TestClient  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from schemathesis.core import NotSet  # noqa: E402

from kb import KnowledgeBase, examples  # noqa: E402
from service.app import create_app  # noqa: E402
from tests.reliability.conftest import AUTH, TOKEN  # noqa: E402

EXAMPLES = 15  # per operation


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    path = tmp_path_factory.mktemp("schemathesis") / "kb.sqlite3"
    with KnowledgeBase.open(path) as kb:
        for case in examples.ALL.values():
            kb.save(case())
    app = create_app(path, token=TOKEN)
    app.state.sparql_timeout = 1.0
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def test_no_operation_answers_a_5xx(client):
    schema = schemathesis.openapi.from_dict(client.get("/openapi.json").json())
    tried: dict[str, int] = {}
    for result in schema.get_all_operations():
        operation = result.ok()

        @settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None,
                  suppress_health_check=list(HealthCheck))
        @given(case=operation.as_strategy())
        def check(case):
            body = None if isinstance(case.body, NotSet) else case.body
            if case.path == "/run" and isinstance(body, dict):
                body["max_time"] = 1  # a generated valid run is bounded in sim time too
            kw = {"params": case.query or None, "headers": {**AUTH, **(case.headers or {})}}
            if body is not None:
                kw["content"] = body if isinstance(body, (bytes, str)) else \
                    json.dumps(body, allow_nan=True)
                kw["headers"]["Content-Type"] = case.media_type or "application/json"
            r = client.request(case.method, case.formatted_path, **kw)
            tried[operation.label] = tried.get(operation.label, 0) + 1
            if r.status_code == 503 and case.path == "/sparql":
                assert "time limit" in r.json()["detail"]
                return
            assert r.status_code < 500, (case.method, case.formatted_path, kw, r.text[:300])
        check()
    assert len(tried) >= 15, tried
    print(f"\nreliability/schemathesis: {len(tried)} operations, {sum(tried.values())} "
          "generated requests, no 5xx")
