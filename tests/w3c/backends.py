"""Opening each surface on each backend, and tallying pass rates (shared by the pytest module and
``benchmarks/w3c_rate.py``).

Surfaces are named ``<surface>-<backend>``: ``kb-embedded``, ``http-oxigraph``, ... plus the
references ``pyoxigraph`` and ``oxigraph-serve`` (always) and ``virtuoso-serve`` (the bare server of
the virtuoso backend, when there is one). A backend is a KB location, what
``KnowledgeBase.open`` takes: a directory for ``embedded``, a server URL for the others.
"""

from __future__ import annotations

from collections import defaultdict
from contextlib import contextmanager
from pathlib import Path

from tests.w3c.manifest import W3CTest
from tests.w3c.surfaces import KBSurface, ProtocolSurface, PyoxigraphSurface

TOKEN = "w3c-token"
REFERENCES = ("pyoxigraph", "oxigraph-serve")
SURFACE_KINDS = ("kb", "http")
BACKENDS = ("embedded", "oxigraph", "virtuoso")
# backends whose failures are reported (xfail, and the rate printed) rather than held to the
# target: Virtuoso's own conformance is partial (issue 12). Every other surface must pass every
# test outside the known failures.
MEASURED_ONLY = {"virtuoso"}
# a bare server through the protocols, on a backend's server: what the server itself answers
SERVER_REFERENCES = {"virtuoso-serve": "virtuoso"}


def measured_only(surface: str) -> bool:
    """Whether a surface's failures are reported rather than held to the target."""
    return bool(MEASURED_ONLY & set(surface.split("-")))


def store_api_merged() -> bool:
    """Whether the KB has the dataset-level API the kb/http surfaces need (issue 12)."""
    from kb import KnowledgeBase
    return hasattr(KnowledgeBase, "graph_put")


@contextmanager
def pyoxigraph_surface():
    yield PyoxigraphSurface()


@contextmanager
def oxigraph_serve_surface():
    """A bare ``oxigraph serve`` of its own, in memory, standard default graph (no union)."""
    import httpx

    from service.oxigraph_server import OxigraphServer
    with OxigraphServer(union_default_graph=False) as server, \
            httpx.Client(base_url=server.url, timeout=30) as client:
        yield ProtocolSurface("oxigraph-serve", client, "/query", "/update", "/store")


@contextmanager
def virtuoso_serve_surface(url: str):
    """A bare Virtuoso by the protocols: ``/sparql`` and its Graph Store ``/sparql-graph-crud``.
    It has no plain default graph, so the tests that load one fail. ``Connection: close``: Virtuoso
    7.2 answered 501 to the request after an error on the same keep-alive connection."""
    import httpx
    with httpx.Client(base_url=url, timeout=60, headers={"Connection": "close"}) as client:
        yield ProtocolSurface("virtuoso-serve", client, "/sparql", "/sparql", "/sparql-graph-crud",
                              graph_param="graph-uri", plain_default_graph=False)


@contextmanager
def kb_surface(name: str, location: str | Path):
    from kb import KnowledgeBase
    with KnowledgeBase.open(location) as kb:
        yield KBSurface(name, kb)


@contextmanager
def http_surface(name: str, location: str | Path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with TestClient(create_app(location, token=TOKEN)) as client:
        yield ProtocolSurface(name, client, headers={"Authorization": f"Bearer {TOKEN}"})


def open_surface(name: str, location: str | Path | None = None):
    """The context manager that opens surface ``name`` (``location`` for kb-*/http-*)."""
    if name == "pyoxigraph":
        return pyoxigraph_surface()
    if name == "oxigraph-serve":
        return oxigraph_serve_surface()
    if name == "virtuoso-serve":
        return virtuoso_serve_surface(location)
    kind = name.split("-", 1)[0]
    return (kb_surface if kind == "kb" else http_surface)(name, location)


class Tally:
    """Passes per surface and test kind (query: query and CSV tests; update)."""

    def __init__(self) -> None:
        self.counts: dict[str, dict[str, list[int]]] = defaultdict(
            lambda: {"query": [0, 0], "update": [0, 0]})

    def record(self, surface: str, test: W3CTest, passed: bool) -> None:
        cell = self.counts[surface]["update" if test.kind == "update" else "query"]
        cell[0] += int(passed)
        cell[1] += 1

    def lines(self) -> list[str]:
        out = []
        for surface, kinds in self.counts.items():
            parts = []
            for kind, (passed, total) in kinds.items():
                if total:
                    parts.append(f"{kind} {passed}/{total} ({100 * passed / total:.1f}%)")
            out.append(f"{surface}: " + ", ".join(parts))
        return out


TALLY = Tally()
