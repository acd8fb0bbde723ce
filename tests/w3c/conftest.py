"""One surface at a time for the W3C module: each ``w3c_surface`` is opened once per module and
reset between tests (``DROP`` of what the test wrote), so the matrix runs in seconds per surface.

A backend is a fixture that gives a server (an object with ``url`` and ``clear()``) or a URL, at
session or module scope; ``BACKEND_FIXTURES`` says which. A backend whose fixture is not defined is
skipped with a reason: that is the hook for Virtuoso (define ``virtuoso_server`` in tests/conftest.py).
"""

from __future__ import annotations

import os

import pytest

from tests.w3c.backends import (BACKENDS, REFERENCES, SERVER_REFERENCES, SURFACE_KINDS, TALLY,
                                open_surface, store_api_merged)

BACKEND_FIXTURES = {"oxigraph": "oxigraph_server", "virtuoso": "virtuoso_server"}
# the bare Virtuoso reference (45 s of CI time) is measured by benchmarks/w3c_rate.py, not here;
# TASKKB_W3C_SERVER_REFERENCES=1 adds it
SURFACES = (list(REFERENCES)
            + (list(SERVER_REFERENCES) if os.environ.get("TASKKB_W3C_SERVER_REFERENCES") else [])
            + [f"{kind}-{backend}" for kind in SURFACE_KINDS for backend in BACKENDS
               # Virtuoso is measured, not held to the rate: 9 minutes of CI for a figure that
               # benchmarks/w3c_rate.py --virtuoso reports; TASKKB_W3C_VIRTUOSO=1 runs it here
               if backend != "virtuoso" or os.environ.get("TASKKB_W3C_VIRTUOSO")])


def _location(request, backend: str, tmp_path_factory):
    if backend == "embedded":
        return tmp_path_factory.mktemp("w3c") / "kb"
    fixture = BACKEND_FIXTURES[backend]
    try:
        server = request.getfixturevalue(fixture)
    except pytest.FixtureLookupError:
        pytest.skip(f"no {backend} backend: the fixture {fixture!r} is not defined")
    if hasattr(server, "clear"):
        server.clear()
    url = getattr(server, "url", server)
    return url + "/sparql" if backend == "virtuoso" else url


@pytest.fixture(scope="module", params=SURFACES)
def w3c_surface(request, tmp_path_factory):
    name = request.param
    location = None
    if name in SERVER_REFERENCES:
        location = _location(request, SERVER_REFERENCES[name], tmp_path_factory)
    elif name not in REFERENCES:
        if not store_api_merged():
            pytest.skip("store API not merged yet")
        location = _location(request, name.split("-", 1)[1], tmp_path_factory)
    with open_surface(name, location) as surface:
        yield surface


def pytest_terminal_summary(terminalreporter):
    lines = TALLY.lines()
    if lines:
        terminalreporter.write_sep("-", "W3C SPARQL 1.1 evaluation tests (Approved), passed")
        for line in lines:
            terminalreporter.write_line(line)
