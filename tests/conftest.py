"""Shared fixtures: a real on-disk KB, the seed cases, the real FastAPI app; and the markers.

Each test's KB is its own real Oxigraph directory, a copy of one template made per session
(:func:`kb_template`, :func:`served_template`, :func:`new_kb`); tests that only read or are
refused may share one app per module (:func:`reader` on every backend, :func:`refuser`, or a
module's own app taught once, :func:`own_app`), which fails them if the KB changed
(:func:`unchanged`).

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
from contextlib import contextmanager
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


@pytest.fixture(scope="session")
def handwritten_lab(tmp_path_factory):
    """A KB holding the lab's hand-written tasks (kb/examples.py, sim/worlds/lab.py), open for
    the session: the seed-000 experiments run from it (:func:`lab_patrol`, :func:`lab_tour`)."""
    from sim.worlds.lab import lab_tasks
    with KnowledgeBase.open(tmp_path_factory.mktemp("lab") / "kb.sqlite3") as kb:
        for s in lab_tasks():
            kb.save(s)
        yield kb


@pytest.fixture(scope="session")
def lab_patrol(handwritten_lab):
    """Fig. 9: the hand-written "patrol the lab" run once per session in the lab with the
    paper's people (pybullet DIRECT, simulated time, deterministic), for
    tests/sim/test_lab.py to check against the paper and
    tests/reasoning/test_dialog_transcripts.py to compare the taught task with (one worker
    runs both modules under ``-n 2``: :data:`SHARED_SCOPES`)."""
    from sim.runner import run
    from sim.worlds.lab import PATROL_PEOPLE
    return run(handwritten_lab, "patrol the lab", {"world": "lab", "people": PATROL_PEOPLE},
               max_time=300)


@pytest.fixture(scope="session")
def lab_tour(handwritten_lab):
    """Fig. 15: the hand-written "give the lab tour" run once per session, as :func:`lab_patrol`."""
    from sim.runner import run
    from sim.worlds.lab import TOUR_PEOPLE
    return run(handwritten_lab, "give the lab tour",
               {"world": "lab", "robot": {"at": "door"}, "people": TOUR_PEOPLE}, max_time=300)


def quads_digest(kb) -> bytes:
    """What a KB holds, every graph and the bookkeeping included, as a digest of its sorted
    quads (to show a request changed nothing)."""
    import hashlib
    return hashlib.sha256(b"\n".join(sorted(kb.backend.dump().splitlines()))).digest()


@contextmanager
def own_app(tmp_path_factory, served_template: Path, location=None):
    """``with own_app(tmp_path_factory, served_template) as client``: the real app over a KB of
    its own (a copy of the served template in its store process, as :func:`client` gives a
    test; or over ``location``, a SPARQL server's URL), for a module-scoped fixture to start
    once and, where it must, teach once; its tests then go through :func:`unchanged`."""
    from fastapi.testclient import TestClient

    from service.app import create_app
    if location is None:
        location = new_kb(served_template, tmp_path_factory.mktemp("shared") / "kb")
    with TestClient(create_app(location, token=TOKEN)) as c:
        yield c


@contextmanager
def unchanged(client):
    """Around one test on a shared app: after it the KB must hold exactly what it held before
    (every quad, the bookkeeping too), or the test fails -- so a test on a shared app also
    shows that nothing it sent changed the KB. The app's SPARQL time limit is put back."""
    kb = client.app.state.kb
    limit = client.app.state.sparql_timeout
    before = quads_digest(kb)
    yield client
    client.app.state.sparql_timeout = limit
    assert quads_digest(kb) == before, "a test on a shared app changed its KB"


@pytest.fixture(scope="module",
                params=["embedded", pytest.param("remote", marks=pytest.mark.remote)])
def _reading_app(request, tmp_path_factory, served_template):
    """One app per module and backend for tests that only read (a copy of the served
    template in its store process, or a KB on an Oxigraph server of the module's own)."""
    from contextlib import ExitStack

    from service.oxigraph_server import OxigraphServer
    with ExitStack() as stack:
        location = None
        if request.param == "remote":
            location = stack.enter_context(OxigraphServer()).url
        yield stack.enter_context(own_app(tmp_path_factory, served_template, location))


@pytest.fixture
def reader(_reading_app):
    """The real app, on each backend in turn, shared by the tests of a module that only read
    or are refused: it is started once per module, and after each test the KB must hold
    exactly what it held before (:func:`unchanged`), or the test fails."""
    with unchanged(_reading_app):
        yield _reading_app


@pytest.fixture(scope="module")
def _refusing_app(tmp_path_factory, served_template):
    with own_app(tmp_path_factory, served_template) as c:
        yield c


@pytest.fixture
def refuser(_refusing_app):
    """The real app over a KB directory (the ``client`` fixture's app), shared by a module's
    tests whose requests are refused before any backend is reached (bad bodies, limits, the
    OpenAPI document): one app per module, and after each test the KB must hold exactly what
    it held before (:func:`unchanged`). ``reader`` is the one that runs on every backend."""
    with unchanged(_refusing_app):
        yield _refusing_app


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
                 "browser": ("browser",),
                 # a real `taskkb serve` process per backend, for SPARQLWrapper and rdflib
                 # (tests/service/test_sparql_endpoint.py; tests/reliability/test_limits.py)
                 "live": ("slow",)}

#: single tests that take over ~0.5 s of CPU in otherwise quick modules (module::name, every
#: parameter): whole robot runs, CLI subprocesses (a Python start each), servers of their own,
#: HermiT, schema and fuzz loops. Measured per test (CPU of the test and the processes it
#: waited for) in a `-m "not slow"` run on the shared 2-core machine at a load average of ~9,
#: 2026-12-17; the figure after each is that CPU time (a parametrized test: its mean)
TEST_MARKS = {
    "kb/test_backends.py::test_export_import_round_trip": ("slow",),
    "kb/test_backends.py::test_extension_ontology_is_kept": ("slow",),
    "kb/test_holder.py::test_a_directory_held_by_a_store_process_is_reached_through_it":
        ("slow",),  # 0.8 s
    "kb/test_holder.py::test_a_directory_held_in_another_process_names_it": ("slow",),  # 0.5 s
    "kb/test_holder.py::test_the_cli_on_a_directory_that_taskkb_serve_holds": ("slow",),  # 1.7 s
    "kb/test_migrate.py::test_the_command_converts_and_opening_the_old_file_names_it":
        ("slow",),  # 1.3 s
    "kb/test_roundtrip.py::test_acknowledged_write_survives_kill_9": ("slow",),
    "kb/test_roundtrip.py::test_round_trip_with_extension_terms": ("slow",),
    "kb/test_roundtrip.py::test_survives_the_process": ("slow",),
    "kb/test_sparql.py::test_update_is_applied_and_persisted": ("slow",),
    "kb/test_transfer.py::test_export_import_round_trip": ("slow",),
    "kb/test_validation.py::test_every_seed_structure_stored_conforms": ("slow",),  # 0.6 s x2
    "ontology/test_hermit.py::test_an_unsatisfiable_class_without_members_is_still_refused":
        ("slow",),  # 2.6 s
    "ontology/test_hermit.py::test_inconsistent_extension_is_refused_and_kb_untouched": ("slow",),
    "ontology/test_hermit.py::test_tbox_classifies_under_hermit": ("slow",),
    "reasoning/test_backtracking.py::test_objects_tree_and_fixture_taxonomy": ("slow",),
    "reasoning/test_behavior_network.py::test_learned_network_round_trips_through_the_store":
        ("slow",),
    "reasoning/test_describe.py::test_random_builder_scripts_always_read_back": ("slow",),
    "reasoning/test_describe.py::test_seed_examples_read_back": ("slow",),  # 0.6 s
    "reasoning/test_dialog.py::test_a_task_calls_a_todolist_and_a_contingency_taught_on_the_fly":
        ("slow",),  # 0.6 s
    "reasoning/test_dialog.py::test_arbitrary_text_never_crashes": ("slow",),  # 18.7 s
    "reasoning/test_dialog.py::test_if_inside_while_inside_if": ("slow",),  # 1.3 s
    "reasoning/test_dialog.py::test_nested_whiles_stack_their_permanent_preconditions":
        ("slow",),  # 1.2 s
    "reasoning/test_dialog.py::test_overlong_names_are_refused": ("slow",),  # 0.6 s
    "reasoning/test_dialog.py::test_paper_section_va_sentences_with_several_commands":
        ("slow",),  # 0.5 s
    "reasoning/test_dialog_phrases.py::test_a_helper_named_with_a_behavior_verb_is_trained_on_the_fly":
        ("slow",),  # 3.9 s
    "reasoning/test_dialog_phrases.py::test_one_utterance_with_first_next_finally_and_before_with_a_gerund":
        ("slow",),  # 4.2 s
    "reasoning/test_dialog_transcripts.py::test_describe_reads_the_taught_tasks_back":
        ("slow",),  # 0.5 s
    "reasoning/test_dialog_transcripts.py::test_fig13_give_the_lab_tour_calls_a_todolist":
        ("slow",),  # 0.5 s
    "reasoning/test_dialog_transcripts.py::test_taught_lab_tour_runs_like_the_handwritten_one_fig15":
        ("slow",),
    "reasoning/test_dialog_transcripts.py::test_taught_patrol_runs_like_the_handwritten_one_fig9":
        ("slow",),
    "reasoning/test_dialog_transcripts.py::test_unseen_task_taught_by_dialog_runs_on_the_robot":
        ("slow",),
    "reasoning/test_grammar.py::test_every_help_phrase_is_understood": ("slow",),  # 1.0 s
    "reasoning/test_grammar.py::test_the_fixed_phrase_fast_path_agrees_with_the_parser":
        ("slow",),  # 1.1 s
    # a dialog taught over HTTP, then run in the lab twice (door open, door shut): 0.3 s each
    "reasoning/test_own_words.py::test_http_the_lab_door_in_own_words_runs_both_ways":
        ("sim",),
    "reasoning/test_seed003_experiments.py::test_teaching_effort_with_and_without_inference":
        ("slow",),  # 0.5 s
    "reliability/test_corrupt_files.py::test_broken_ontology_files_are_refused_and_nothing_is_touched":
        ("slow",),  # 10.1 s
    "reliability/test_corrupt_files.py::test_corrupt_kb_files_are_refused_and_left_untouched":
        ("slow",),  # 9.1 s
    "reliability/test_found_bugs.py::test_a_graph_name_follows_the_label_rule_and_a_refused_one_stores_nothing":
        ("slow",),  # 0.5 s x3
    "service/test_app.py::test_hand_read_query_parameters_are_in_the_document": ("slow",),  # 0.6 s
    "service/test_cli.py::test_an_unreachable_server_is_one_line": ("slow",),  # 1.0 s
    "service/test_cli.py::test_bad_option_values": ("slow",),  # 1.3 s
    "service/test_cli.py::test_corrupt_kb_is_one_line": ("slow",),  # 0.8 s
    "service/test_cli.py::test_demo_names_its_scenarios_when_one_is_unknown": ("slow",),  # 0.8 s
    "service/test_cli.py::test_demo_writes_a_report": ("slow",),  # 1.2 s
    "service/test_cli.py::test_every_kb_command_takes_a_sparql_server_url": ("slow",),  # 3.8 s
    "service/test_cli.py::test_export_then_import": ("slow",),  # 3.4 s
    "service/test_cli.py::test_export_to_xml_stdout": ("slow",),  # 0.8 s
    "service/test_cli.py::test_import_of_malformed_file_is_one_line": ("slow",),  # 0.8 s
    "service/test_cli.py::test_malformed_query_is_one_line": ("slow",),  # 0.9 s
    "service/test_cli.py::test_sparql_ask_update_and_default_kb_from_env": ("slow",),  # 1.8 s
    "service/test_cli.py::test_sparql_select_on_a_fresh_kb": ("slow",),  # 0.8 s
    "service/test_cli.py::test_teach_from_a_pipe_prints_the_dialog_only": ("slow", "sim"),  # 3.0 s
    "service/test_cli.py::test_teach_on_a_terminal_edits_lines_keeps_history_and_no_banner":
        ("slow", "sim"),  # 3.8 s
    "service/test_console.py::test_console_in_headless_chromium": ("slow", "sim"),
    "service/test_console.py::test_world_endpoint_needs_no_token_and_changes_nothing":
        ("slow",),  # 0.6 s
    "service/test_console_broken.py::test_browse_shows_a_broken_structure": ("slow",),  # 6.7 s
    "service/test_dialog.py::test_bad_bodies_are_422_naming_the_field_and_change_nothing":
        ("slow",),  # 0.3 s x10
    "service/test_dialog.py::test_every_transcript_over_http_then_describe": ("slow",),  # 1.1 s
    "service/test_dialog.py::test_figs_6_and_7_over_http": ("slow",),  # 0.5 s
    "service/test_dialog.py::test_random_utterances_over_http_never_5xx": ("slow",),  # 2.7 s
    "service/test_dialog.py::test_saying_a_taught_task_runs_it_when_asked": ("slow",),  # 3.6 s
    "service/test_dialog.py::test_taskkb_teach_in_the_terminal": ("slow",),  # 6.5 s
    "service/test_dialog_world.py::test_a_zone_condition_picks_the_branch_from_both_start_states":
        ("slow",),  # 8.6 s
    "service/test_dialog_world.py::test_the_lab_door_has_a_state_a_scenario_can_change":
        ("slow",),  # 1.1 s
    "service/test_graphs.py::test_picture_of_an_activity_and_of_an_earlier_version":
        ("slow",),  # 0.6 s
    "service/test_networks.py::test_post_network_learns_stores_and_answers_the_contract_shape":
        ("slow",),  # 0.7 s
    "service/test_networks.py::test_post_run_executes_a_learned_network": ("slow",),  # 1.6 s
    "service/test_provenance_http.py::test_serve_with_a_tokens_file": ("slow",),  # 7.3 s
    "service/test_run.py::test_a_task_taught_over_http_runs_on_the_robot": ("slow",),  # 0.7 s
    "service/test_run.py::test_bad_behavior_params_are_a_422_not_a_crash": ("slow",),  # 0.5 s
    "service/test_run.py::test_max_time_has_a_default_and_a_cap": ("slow",),  # 0.6 s
    "service/test_run.py::test_run_a_primitive_behavior_and_time_out": ("slow",),  # 1.4 s
    "service/test_run.py::test_run_a_stored_task_in_a_scenario": ("slow",),  # 4.2 s
    "service/test_run.py::test_run_can_return_a_path_picture": ("slow",),  # 2.4 s
    "service/test_run.py::test_run_fails_when_the_expert_is_absent_and_does_not_change_the_kb":
        ("slow",),  # 2.5 s
    "service/test_run.py::test_run_needs_no_token_but_is_listed_in_openapi": ("slow",),  # 0.6 s
    "service/test_run_stream.py::test_closing_the_stream_ends_the_run": ("slow",),  # 5.4 s
    "service/test_run_stream.py::test_delete_stops_a_streaming_run": ("slow",),  # 5.3 s
    "service/test_run_stream.py::test_stream_gives_events_as_they_happen_and_the_result_last":
        ("slow",),  # 7.5 s
    "service/test_sparql_endpoint.py::test_openapi_document_is_valid": ("slow",),  # 3.0 s x2
    "service/test_sparql_endpoint.py::test_openapi_documents_sparql_formats_and_errors":
        ("slow",),  # 0.5 s x2
    "service/test_sparql_endpoint.py::test_openapi_errors_have_the_string_detail_shape":
        ("slow",),  # 0.8 s x2
    "service/test_sparql_endpoint.py::test_openapi_lists_every_contract_operation":
        ("slow",),  # 0.5 s x2
    "service/test_sparql_endpoint.py::test_runaway_query_is_cut_off_while_the_server_keeps_answering":
        ("slow",),  # 0.6 s x2
    "service/test_sparql_endpoint.py::test_sparqlwrapper_select_needs_no_prefix_declarations":
        ("slow",),  # 5.4 s x2
    "service/test_sparql_endpoint.py::test_time_limit_rolls_back_a_runaway_update":
        ("slow",),  # 0.7 s x2
    "service/test_sparql_endpoint.py::test_timeout_parameter_lowers_the_limit_but_never_raises_it":
        ("slow",),  # 0.9 s x2
    "service/test_sparql_endpoint.py::test_update_needs_the_token_and_a_refused_one_changes_nothing":
        ("slow",),  # 0.5 s x2
    "service/test_taskmaps.py::test_cli_demonstrate_rejects_bad_input_in_one_line_and_stores_nothing":
        ("slow",),  # 0.6 s x4
    "service/test_taskmaps.py::test_cli_demonstrate_stores_the_task_map": ("slow",),  # 0.7 s
    "service/test_taskmaps.py::test_fuzzed_bodies_never_get_a_5xx": ("slow",),  # 1.4 s
    "service/test_taskmaps.py::test_run_a_learned_task_map_in_the_kitchen": ("slow",),  # 6.1 s
    "service/test_taskmaps.py::test_run_with_an_object_missing_fails_naming_it":
        ("slow",),  # 0.7 s
    "service/test_validation_http.py::test_a_torn_structure_answers_422_naming_the_shape":
        ("slow",),  # 0.7 s x3
    "service/test_validation_http.py::test_an_update_that_would_break_a_structure_is_refused":
        ("slow",),  # 0.7 s
    "service/test_validation_http.py::test_validate_command": ("slow",),  # 2.9 s
    "sim/test_clear_ends.py::test_fail_and_timeout_carry_a_reason": ("slow",),  # 0.9 s
    "sim/test_cli_robot.py::test_learn_from_a_robot_teacher": ("slow",),  # 6.4 s
    "sim/test_cli_robot.py::test_run_with_faults_and_a_seed_is_reproducible": ("slow",),  # 11.2 s
    "sim/test_console_run.py::test_run_tab_sends_faults_and_seed": ("slow",),  # 10.2 s
    "sim/test_executor.py::test_contingency_ends_when_its_event_is_over": ("slow",),  # 1.0 s
    "sim/test_executor.py::test_contingency_is_edge_triggered_and_resumes": ("slow",),  # 0.8 s
    "sim/test_executor.py::test_enabling_precondition_checked_once_before_the_activity":
        ("slow",),  # 1.0 s
    "sim/test_executor.py::test_max_time_gives_timeout": ("slow",),  # 1.3 s
    "sim/test_executor.py::test_permanent_precondition_stops_a_while_loop_mid_activity":
        ("slow",),  # 0.5 s
    "sim/test_executor.py::test_someone_contingency_fires_again_for_a_newcomer":
        ("slow",),  # 1.0 s
    "sim/test_network_executor.py::test_noisy_perception_does_not_depend_on_string_hashing":
        ("slow",),  # 1.7 s
    "sim/test_picture_and_navigation.py::test_follow_a_walking_person": ("slow",),  # 3.6 s
    "sim/test_picture_and_navigation.py::test_follow_keeps_about_a_metre": ("slow",),  # 1.5 s
    "sim/test_picture_and_navigation.py::test_goto_drives_around_a_wall": ("slow",),  # 1.6 s
    "sim/test_picture_and_navigation.py::test_reactive_avoidance_passes_an_unmapped_pillar":
        ("slow",),  # 1.0 s x3
    "sim/test_picture_and_navigation.py::test_runs_are_deterministic": ("slow",),  # 6.0 s
    "sim/test_pictures.py::test_interrupts_are_marked_where_they_fired": ("slow",),  # 3.1 s
    "sim/test_pictures.py::test_path_picture_has_metres_time_scale_places_and_people":
        ("slow",),  # 2.2 s
    "sim/test_pictures.py::test_task_map_beside_its_execution_map": ("slow",),  # 0.6 s
    "sim/test_robot_teaching_http.py::test_a_robot_teacher_passes_the_visiting_task_on":
        ("slow",),  # 6.7 s
    "sim/test_scenario_http.py::test_a_closed_door_blocks_the_way_and_an_open_one_does_not":
        ("slow",),  # 5.4 s
    "sim/test_scenario_http.py::test_a_zone_without_a_pose_keeps_the_worlds_and_the_others_stay":
        ("slow",),  # 9.2 s
    "sim/test_scenario_http.py::test_faults_and_seed_from_http_give_the_same_run_twice":
        ("slow",),  # 15.8 s
    "sim/test_scenario_http.py::test_slips_on_the_way_are_replanned_and_reported":
        ("slow",),  # 10.1 s
    "sim/test_storeroom.py::test_clear_the_way_opens_the_door_and_pushes_the_crate":
        ("slow",),  # 2.6 s
    "sim/test_storeroom.py::test_the_closed_storeroom_door_opens_under_a_push_and_reads_open":
        ("slow",),  # 0.9 s
    "sim/test_track_search.py::test_fig5_network_from_a_far_corner_facing_away_finds_the_source":
        ("slow",),  # 7.2 s
    "sim/test_track_search.py::test_visiting_network_from_beyond_the_gate_goes_round_and_through_it":
        ("slow",),  # 8.5 s
    "test_docs.py::test_every_sparql_example_in_the_docs_gives_the_output_shown":
        ("slow",),  # 4.9 s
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


#: the modules that take longest on one of two workers (``pytest -n 2``), seconds of wall
#: time measured in a whole-suite run at a load average of 3-5, 2026-12-17: a worker starts
#: them first (:class:`LongestFirst`), so that none of them is left to run alone at the end
MODULE_SECONDS = {
    "sim/test_demo_lab.py": 135, "reasoning/test_dialog_transcripts.py": 71,
    "reliability/test_crash.py": 71, "sim/test_arena.py": 53, "sim/test_manipulation.py": 50,
    "w3c/test_w3c_sparql.py": 47, "service/test_sparql_endpoint.py": 42,
    "service/test_fleet.py": 37, "reliability/test_limits.py": 37,
    "reasoning/test_grammar.py": 36, "sim/test_scenario_http.py": 31,
    "service/test_serve.py": 30, "sim/test_track_search.py": 28,
    "reliability/test_concurrency.py": 27, "service/test_dialog.py": 26, "sim/test_lab.py": 25,
    "kb/test_backends.py": 24, "service/test_taskmaps.py": 24, "service/test_console.py": 23,
    "sim/test_inferred.py": 21, "service/test_run_stream.py": 21,
    "kb/test_virtuoso_protocol.py": 21,
    # in the fast loop: two robot runs, the last module of a run without this
    "service/test_dialog_counted.py": 9,
}


#: modules that share session fixtures' work, and so go to one worker under ``-n 2``
#: (:func:`pytest_xdist_make_scheduler`): the lab's hand-written runs (:func:`lab_patrol`)
SHARED_SCOPES = {"tests/reasoning/test_dialog_transcripts.py": "the lab's runs",
                 "tests/sim/test_lab.py": "the lab's runs"}


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """``--dist loadfile`` (pyproject.toml), with the modules of :data:`SHARED_SCOPES` made one
    unit of work, so that the session fixtures they share are made once."""
    if config.getvalue("dist") != "loadfile":
        return None
    from xdist.scheduler import LoadFileScheduling

    class Modules(LoadFileScheduling):
        def _split_scope(self, nodeid: str) -> str:
            module = super()._split_scope(nodeid)
            return SHARED_SCOPES.get(module, module)
    return Modules(config, log)


class LongestFirst:
    """Under pytest-xdist (``-n 2``, a module to a worker, ``--no-loadscope-reorder``) the
    modules go out in the order of the collection: this puts those of :data:`MODULE_SECONDS`
    first, longest first, then the rest, most tests first (xdist's own order). A module's
    tests keep their order; a run without ``-n`` keeps the collection's."""

    @pytest.hookimpl(trylast=True)  # after -m has deselected: only what runs is ordered
    def pytest_collection_modifyitems(self, items):
        counts: dict[str, int] = {}
        for item in items:
            where = _where(Path(str(item.path)))
            counts[where] = counts.get(where, 0) + 1

        def cost(item):
            where = _where(Path(str(item.path)))
            return (-MODULE_SECONDS.get(where, 0), -counts[where], where)
        items.sort(key=cost)


def pytest_configure(config):
    import os
    if os.environ.get("PYTEST_XDIST_WORKER"):  # a worker of `pytest -n N`
        config.pluginmanager.register(LongestFirst(), "taskkb-longest-first")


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
