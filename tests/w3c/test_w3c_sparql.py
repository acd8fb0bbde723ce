"""The W3C SPARQL 1.1 query and update evaluation tests (Approved), on every surface and backend.

Issue 12 item 10: the tests of ``../shared/w3c-sparql11`` run against ``kb.execute()`` and against
``/sparql`` (with ``/store`` for the data), on the embedded store, on an Oxigraph server and, when
its fixture exists, on Virtuoso; the target is >= 97% of the query tests and of the update tests on
the first two. The references ``pyoxigraph`` and ``oxigraph-serve`` check the harness itself. A
test in :data:`KNOWN_FAILURES` that fails is an xfail with its reason; any other failure on a
strict backend fails. Rates per surface are printed at the end of the run and written to
docs/performance.md by ``benchmarks/w3c_rate.py``.
"""

from __future__ import annotations

import pytest

from tests.w3c.backends import TALLY, measured_only
from tests.w3c.manifest import SUITE, approved_tests
from tests.w3c.surfaces import run_test

pytestmark = [pytest.mark.w3c,
              pytest.mark.skipif(not SUITE.is_dir(), reason=f"the W3C SPARQL 1.1 suite is not at "
                                                            f"{SUITE} (set TASKKB_W3C_SUITE)")]

TESTS = approved_tests() if SUITE.is_dir() else []

# test id -> why Oxigraph (under every surface) answers otherwise than the suite expects
KNOWN_FAILURES = {
    "functions/bnode01": "Oxigraph's BNODE(str) gives the same blank node for the same string in "
                         "every solution; SPARQL 1.1 section 17.4.2.9 wants a new one per solution",
    "csv-tsv-res/csv03": "Oxigraph keeps a numeric literal as its value, not as written: "
                         "\"1.0E6\"^^xsd:double reads back as \"1000000\", so its CSV cell is not "
                         "the lexical form the test expects",
    "csv-tsv-res/tsv03": "Oxigraph keeps a numeric literal as its value: \"-3\"^^xsd:negativeInteger "
                         "reads back as \"-3\"^^xsd:integer (the derived datatype is lost)",
}


# test id -> why the HTTP endpoint answers otherwise, by its own choice (docs/service.md)
HTTP_REFUSALS = {
    "update-silent/load-silent": "the endpoint refuses LOAD (400): it would make the server "
                                 "fetch another resource for the client",
    "update-silent/load-into-silent": "the endpoint refuses LOAD (400): it would make the "
                                      "server fetch another resource for the client",
}


@pytest.mark.parametrize("case", TESTS, ids=[t.id for t in TESTS])
def test_w3c(w3c_surface, case):
    failure = run_test(w3c_surface, case)
    TALLY.record(w3c_surface.name, case, failure is None)
    if failure is None:
        return
    if case.id in KNOWN_FAILURES:
        pytest.xfail(KNOWN_FAILURES[case.id])
    if w3c_surface.name.startswith("http-") and case.id in HTTP_REFUSALS:
        pytest.xfail(HTTP_REFUSALS[case.id])
    if measured_only(w3c_surface.name):
        pytest.xfail(f"{w3c_surface.name} is measured, not held to the rate: {failure[:300]}")
    pytest.fail(f"{case.name} ({case.action.path.name}) on {w3c_surface.name}:\n{failure}",
                pytrace=False)


def test_known_failures_are_real_and_few():
    """Each known failure names a test of the suite, and together they stay under 3% of it."""
    ids = {t.id for t in TESTS}
    assert set(KNOWN_FAILURES) <= ids
    known = [t for t in TESTS if t.id in KNOWN_FAILURES]
    queries = [t for t in TESTS if t.kind != "update"]
    updates = [t for t in TESTS if t.kind == "update"]
    assert (len(queries), len(updates)) == (178, 93)  # the Approved tests of the copied suite
    assert sum(t.kind != "update" for t in known) <= 0.03 * len(queries)
    assert sum(t.kind == "update" for t in known) <= 0.03 * len(updates)
