"""Shared fixtures: a real on-disk KB, the seed cases, the real FastAPI app; and the markers.

Markers (registered in pyproject.toml, documented in the README): ``sim`` -- runs the pybullet
simulator; ``browser`` -- drives headless Chromium; ``remote`` -- needs a SPARQL server
(Oxigraph, Virtuoso); ``slow`` -- left out of the fast loop (``pytest -m "not slow"``). They are
given here, by where a test lives and what it uses, so a new test in a marked module or using a
marked fixture is marked too: see :data:`MODULE_MARKS`, :data:`DIRECTORY_MARKS` and
:data:`FIXTURE_MARKS`. A module whose every test is deselected by ``-m`` is not even imported
(:func:`pytest_ignore_collect`), so the fast loop does not pay for hypothesis or schemathesis.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from kb import KnowledgeBase
from kb import examples

FIXTURES = Path(__file__).parent / "fixtures"
TOKEN = "test-token"


@pytest.fixture(scope="session")
def kb_template(tmp_path_factory) -> Path:
    """A KB directory made once per session from the shipped TBox, closed, never opened again:
    the tests' KBs are copies of it (:func:`new_kb`)."""
    from kb import embedded
    path = tmp_path_factory.mktemp("template") / "kb"
    with KnowledgeBase.open(path):
        pass
    # closed for good: RocksDB has let go of it (its lock, its last write flushed), so a copy
    # of the directory is a whole store
    assert not embedded.held_here(path) and embedded.read_holder(path) is None
    return path


@pytest.fixture(scope="session")
def served_template(tmp_path_factory) -> Path:
    """The same, made as the app makes a new KB (:meth:`KnowledgeBase.serve`, a store
    process): its opening write also leaves the change marks a shared store keeps, so an app
    over a copy sees exactly the triples it would have written itself."""
    from kb import embedded
    path = tmp_path_factory.mktemp("served-template") / "kb"
    with KnowledgeBase.serve(path):
        pass
    assert not embedded.held_here(path) and embedded.read_holder(path) is None
    return path


def new_kb(template: Path, path: Path) -> Path:
    """Make ``path`` a KB of its own: a copy of the closed template directory, which is what
    ``KnowledgeBase.open(path)`` of a new path would have built (the TBox, its hash, the
    format mark), in milliseconds instead of a load and a parse of the TBox. RocksDB's files
    are copied, not linked, so the copy and the template share nothing on disk."""
    shutil.copytree(template, path)
    return path


@pytest.fixture
def kb_path(tmp_path: Path) -> Path:
    """Where a test's KB goes; nothing is there yet (the ``kb`` and ``client`` fixtures put a
    copy of the template there; a test of its own may create a KB there itself)."""
    return tmp_path / "kb.sqlite3"


@pytest.fixture
def kb(kb_path: Path, kb_template: Path):
    """A real on-disk KB of this test's own, open (a copy of the session's template)."""
    with KnowledgeBase.open(new_kb(kb_template, kb_path)) as store:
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


@pytest.fixture(params=["embedded", "remote",
                        pytest.param("virtuoso", marks=[pytest.mark.remote, pytest.mark.slow])])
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
def store(location, kb_template: Path):
    """An open KB on each backend in turn (embedded: a copy of the session's template; a
    server: built there from the TBox)."""
    if isinstance(location, Path):
        new_kb(kb_template, location)
    with KnowledgeBase.open(location) as kb:
        yield kb


@pytest.fixture(params=sorted(examples.ALL))
def seed_case(request):
    """Each named seed structure (kb/examples.py) in turn."""
    return examples.ALL[request.param]()


@pytest.fixture
def client(kb_path: Path, served_template: Path):
    """The real app over a KB of this test's own (a copy of the served template, in the app's
    own store process, as ``taskkb serve`` keeps it)."""
    from fastapi.testclient import TestClient

    from service.app import create_app
    with TestClient(create_app(new_kb(served_template, kb_path), token=TOKEN)) as c:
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


# --------------------------------------------------------------------------- markers

TESTS = Path(__file__).parent

#: every test below these folders (relative to tests/) gets these markers
DIRECTORY_MARKS = {"sim": ("sim",)}

#: every test of these modules gets these markers: ``slow`` where a module's tests take seconds
#: each on a 2-core machine (whole demo scenarios, servers started per test, load and soak
#: tests, fuzzing), ``sim`` where they run the simulator outside tests/sim/
MODULE_MARKS = {
    "sim/test_demo_lab.py": ("slow",),  # the whole `taskkb demo`, once
    "sim/test_lab.py": ("slow",),
    "sim/test_arena.py": ("slow",),
    "sim/test_network_run.py": ("slow",),
    "sim/test_manipulation.py": ("slow",),
    "sim/test_inferred.py": ("slow",),
    "ontology/test_owl_dl_profile.py": ("slow",),  # the OWL API in Java, 15-20 s a test
    "kb/test_virtuoso_protocol.py": ("slow", "remote"),  # a Virtuoso server of its own
    "w3c/test_w3c_sparql.py": ("slow",),  # 1,600 tests on six surfaces (test_harness.py stays)
    "reliability/test_soak.py": ("slow", "sim"),
    "reliability/test_concurrency.py": ("slow",),
    "reliability/test_crash.py": ("slow",),
    "reliability/test_limits.py": ("slow", "sim"),
    "reliability/test_fuzz.py": ("slow", "sim"),
    "reliability/test_openapi_schemathesis.py": ("slow", "sim"),
    "reliability/test_remote.py": ("slow",),
    "service/test_fleet.py": ("slow", "sim"),
    "service/test_serve.py": ("slow",),
    "service/test_run.py": ("sim",),
    "service/test_networks.py": ("sim",),
    "service/test_taskmaps.py": ("sim",),
    "service/test_dialog.py": ("sim",),
    "reasoning/test_dialog_transcripts.py": ("sim",),
}

#: tests that use one of these fixtures get its markers (``location`` only for its remote
#: cases): Virtuoso takes 5-40 s to start and seconds per test after, so it is ``slow`` too
FIXTURE_MARKS = {"oxigraph_server": ("remote",), "remote_url": ("remote",),
                 "virtuoso_server": ("remote", "slow"), "virtuoso_url": ("remote", "slow"),
                 "browser": ("browser",)}

#: single tests that take seconds in otherwise quick modules (module::name, parameters aside)
TEST_MARKS = {
    "service/test_console.py::test_console_in_headless_chromium": ("slow", "sim"),
    # measured over 3 s each in a `-m "not slow"` run (on a loaded 2-core machine): whole runs
    # of the lab experiments, HermiT classification, whole-KB exports, processes killed
    "reasoning/test_dialog_transcripts.py::test_taught_lab_tour_runs_like_the_handwritten_one_fig15":
        ("slow",),
    "reasoning/test_dialog_transcripts.py::test_taught_patrol_runs_like_the_handwritten_one_fig9":
        ("slow",),
    "reasoning/test_dialog_transcripts.py::test_unseen_task_taught_by_dialog_runs_on_the_robot":
        ("slow",),
    "reasoning/test_backtracking.py::test_objects_tree_and_fixture_taxonomy": ("slow",),
    "kb/test_transfer.py::test_export_import_round_trip": ("slow",),
    "ontology/test_hermit.py::test_inconsistent_extension_is_refused_and_kb_untouched": ("slow",),
    "ontology/test_hermit.py::test_tbox_classifies_under_hermit": ("slow",),
    "kb/test_roundtrip.py::test_round_trip_with_extension_terms": ("slow",),
    "kb/test_roundtrip.py::test_acknowledged_write_survives_kill_9": ("slow",),
    "kb/test_roundtrip.py::test_survives_the_process": ("slow",),
    "kb/test_backends.py::test_extension_ontology_is_kept": ("slow",),
    "kb/test_backends.py::test_export_import_round_trip": ("slow",),
    "reasoning/test_behavior_network.py::test_learned_network_round_trips_through_the_store":
        ("slow",),
    "reasoning/test_describe.py::test_random_builder_scripts_always_read_back": ("slow",),
    "kb/test_sparql.py::test_update_is_applied_and_persisted": ("slow",),
    "service/test_cli.py::test_teach_on_a_terminal_edits_lines_keeps_history_and_no_banner":
        ("sim",),
    "service/test_cli.py::test_teach_from_a_pipe_prints_the_dialog_only": ("sim",),
}

MARKERS = ("slow", "sim", "browser", "remote", "w3c")


def _where(path: Path) -> str:
    try:
        return path.relative_to(TESTS).as_posix()
    except ValueError:
        return path.as_posix()


def _module_marks(where: str) -> set[str]:
    marks = set(MODULE_MARKS.get(where, ()))
    for folder, names in DIRECTORY_MARKS.items():
        if where.startswith(folder + "/"):
            marks.update(names)
    return marks


def pytest_collection_modifyitems(config, items):
    for item in items:
        where = _where(Path(str(item.path)))
        marks = _module_marks(where)
        marks.update(TEST_MARKS.get(f"{where}::{item.originalname}", ()))
        for fixture, names in FIXTURE_MARKS.items():
            if fixture in item.fixturenames:
                marks.update(names)
        callspec = getattr(item, "callspec", None)
        if callspec is not None and callspec.params.get("location") == "remote":
            marks.add("remote")
        if callspec is not None and callspec.params.get("location") == "virtuoso":
            marks.update(("remote", "slow"))
        for mark in sorted(marks):
            item.add_marker(mark)


def pytest_ignore_collect(collection_path, config):
    """Skip importing a module whose every test the ``-m`` expression deselects: it is false
    for the module's marks whatever other markers a test of it adds (``-m "not slow"`` skips a
    slow module; ``-m browser`` does not skip one whose tests may use the browser fixture)."""
    expr = config.getoption("markexpr", "")
    if not expr or collection_path.suffix != ".py" or not collection_path.name.startswith("test_"):
        return None
    marks = _module_marks(_where(collection_path))
    if not marks:
        return None
    from itertools import combinations

    from _pytest.mark.expression import Expression
    others = [m for m in MARKERS if m not in marks]
    try:
        compiled = Expression.compile(expr)
        for n in range(len(others) + 1):
            for extra in combinations(others, n):
                have = marks | set(extra)
                if compiled.evaluate(lambda name, **kw: name in have):
                    return None
    except Exception:  # an expression this cannot read: collect as usual
        return None
    return True
