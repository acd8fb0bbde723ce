"""Shared fixtures: a real on-disk KB, the seed cases, the real FastAPI app."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from kb import KnowledgeBase
from kb import examples

FIXTURES = Path(__file__).parent / "fixtures"
TOKEN = "test-token"


@pytest.fixture
def kb_path(tmp_path: Path) -> Path:
    return tmp_path / "kb.sqlite3"


@pytest.fixture
def kb(kb_path: Path):
    with KnowledgeBase.open(kb_path) as store:
        yield store


@pytest.fixture(scope="session")
def oxigraph_server():
    """A real Oxigraph server on loopback for the session (tests/oxigraph.py)."""
    from tests.oxigraph import OxigraphServer
    with OxigraphServer() as server:
        yield server


@pytest.fixture
def remote_url(oxigraph_server) -> str:
    """The URL of an emptied Oxigraph server: ``KnowledgeBase.open(remote_url)``."""
    oxigraph_server.clear()
    return oxigraph_server.url


@pytest.fixture(scope="session")
def virtuoso_server():
    """A real OpenLink Virtuoso 7.2 server on loopback for the session (tests/virtuoso.py),
    started from an empty database (4-7 s on an idle machine, 15-40 s on a busy one); the tests
    that use it are skipped when Debian's ``virtuoso-opensource`` is not installed."""
    from tests.virtuoso import VirtuosoServer, virtuoso_binaries
    if virtuoso_binaries() is None:
        pytest.skip("Virtuoso is not installed (virtuoso-t, isql-vt: apt-get install "
                    "virtuoso-opensource-7-bin)")
    with VirtuosoServer() as server:
        yield server


@pytest.fixture
def virtuoso_url(virtuoso_server) -> str:
    """The base URL of an emptied Virtuoso server (its own system graphs kept); queries and
    updates go to ``<url>/sparql``, the Graph Store Protocol to ``<url>/sparql-graph-crud``."""
    virtuoso_server.clear()
    return virtuoso_server.url


@pytest.fixture(params=["embedded", "remote", pytest.param("virtuoso", marks=pytest.mark.remote)])
def location(request, kb_path: Path):
    """Where a KB lives, once per backend: a directory, or the URL of an emptied SPARQL server
    (Oxigraph; Virtuoso, whose URL ends in ``/sparql``). ``KnowledgeBase.open(location)`` opens
    it; the shared suite (tests/kb/test_backends.py) runs every test on each."""
    if request.param == "embedded":
        return kb_path
    if request.param == "virtuoso":
        return request.getfixturevalue("virtuoso_url") + "/sparql"
    return request.getfixturevalue("remote_url")


@pytest.fixture
def store(location):
    """An open KB on each backend in turn."""
    with KnowledgeBase.open(location) as kb:
        yield kb


@pytest.fixture(params=sorted(examples.ALL))
def seed_case(request):
    """Each named seed structure (kb/examples.py) in turn."""
    return examples.ALL[request.param]()


@pytest.fixture
def client(kb_path: Path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with TestClient(create_app(kb_path, token=TOKEN)) as c:
        yield c


@pytest.fixture
def auth() -> dict:
    return {"Authorization": f"Bearer {TOKEN}"}


@pytest.fixture
def fixture_copy(tmp_path: Path):
    """Copy a fixture file into tmp_path (so a test can check it is left untouched)."""
    def copy(name: str) -> Path:
        dst = tmp_path / name
        shutil.copy(FIXTURES / name, dst)
        return dst
    return copy


def file_digest(path: Path) -> bytes:
    """What a KB holds, to show that a refused operation changed nothing: a file's bytes, or
    a KB directory's quads (RocksDB rewrites its own log files on every open, so the
    directory's bytes are not the measure)."""
    import hashlib
    if path.is_dir():
        import pyoxigraph as ox
        store = ox.Store.read_only(str(path))
        lines = sorted(store.dump(format=ox.RdfFormat.N_QUADS).splitlines())
        del store
        return hashlib.sha256(b"\n".join(lines)).digest()
    return hashlib.sha256(path.read_bytes()).digest()
