"""One suite, both backends: the embedded owlready2 store and the remote SPARQL server (Oxigraph).

Every test takes ``location`` (a file path, or the URL of a real, emptied Oxigraph server) or
``store`` (a KB open there), so what the layers above rely on is held to the same behaviour.
"""

from __future__ import annotations

import pytest
from rdflib import Graph

from kb import KnowledgeBase, TaskGraph, Transition, TransitionProperty, examples
from kb.codec import encode, root_iri
from ontology.errors import ConflictError, NotFoundError, SparqlError, UnknownTermError
from tests.conftest import FIXTURES


def _kind(structure):
    return "graph" if structure.kind == "graph" else None


def test_every_kind_round_trips_and_survives_reopening(location):
    cases = [f() for _, f in sorted(examples.ALL.items())]
    with KnowledgeBase.open(location) as kb:
        for case in cases:
            assert kb.save(case) == root_iri(case.kind, case.label)
            assert kb.load(case.label, kind=_kind(case)) == case
    with KnowledgeBase.open(location) as kb:
        for case in cases:
            assert kb.load(case.label, kind=_kind(case)) == case
        assert {(a.label, a.kind) for a in kb.structures()} == \
            {(c.label, c.kind) for c in cases}
        assert {a.label for a in kb.structures("task")} == \
            {c.label for c in cases if c.kind == "task"}


def test_labels_are_case_and_space_insensitive(store):
    store.save(examples.patrol_the_lab())
    assert store.load("  PATROL   the lab.") == examples.patrol_the_lab()
    assert store.exists("patrol the lab") and not store.exists("patrol the kitchen")


def test_replacing_keeps_no_stale_parts(store):
    store.save(examples.give_the_qrio_tour())
    smaller = examples.sound_the_alert()
    smaller.label = examples.give_the_qrio_tour().label
    store.save(smaller)
    assert store.load(smaller.label) == smaller
    rows = store.values(f"SELECT ?s WHERE {{ ?s ?p ?o FILTER(STRSTARTS(STR(?s), "
                        f"\"{root_iri('task', smaller.label)}/\")) }}")
    _, triples = encode(smaller, store.class_iri)
    root = root_iri("task", smaller.label)
    assert {r[0] for r in rows} == {t[0] for t in triples if t[0].startswith(root + "/")}


def _graph(store, root: str) -> set:
    rows = store.values(f"SELECT ?s ?p ?o WHERE {{ GRAPH <{root}> {{ ?s ?p ?o }} }}")
    return {tuple(str(v) for v in r) for r in rows if "generatedAtTime" not in str(r[1])
            and "createdAt" not in str(r[1])}


def test_saving_again_rewrites_what_changed_and_leaves_what_a_whole_save_leaves(store):
    """A dialog saves its draft after every utterance; save rewrites only the (subject,
    predicate) pairs that changed. Growing, changing and shrinking a task must leave exactly
    the graph a save into an empty KB leaves."""
    from kb.structures import Task, TaskItem

    def task(texts):
        return Task("say them", [TaskItem(str(n + 1), activity="say", params={"text": t},
                                          on_success=str(n + 2) if n + 1 < len(texts) else None)
                                 for n, t in enumerate(texts)], "1")

    root = root_iri("task", "say them")
    steps = [["hi"], ["hi", "ho"], ["hi", "ho", "hum"], ["hi", "HA", "hum"], ["hum"],
             ["a", "b", "c", "d", "e", "f"], ["a", "b", "c", "d", "e", "f", "g"]]
    for texts in steps:
        store.save(task(texts))
        assert store.load("say them") == task(texts)
        store.save(task(texts))  # nothing changed: still the same
        got = _graph(store, root)
        store.delete("say them")
        store.save(task(texts))
        assert got == _graph(store, root), texts
    assert len(store.versions("say them")) > len(steps)  # every replaced one is archived


def test_a_label_belongs_to_one_kind(store):
    store.save(examples.talk_about_the_robots())
    task = examples.sound_the_alert()
    task.label = examples.talk_about_the_robots().label
    with pytest.raises(ConflictError, match="already used by a stored todolist"):
        store.save(task)
    assert store.load(task.label).kind == "todolist"  # the refused write changed nothing


def test_delete_removes_the_structure_whole(store):
    store.save(examples.patrol_the_lab())
    before = store.data_version
    store.delete("patrol the lab")
    assert store.data_version > before
    assert not store.exists("patrol the lab")
    assert store.sparql("ASK { ?s ?p ?o FILTER(STRSTARTS(STR(?s), "
                        f"\"{root_iri('task', 'patrol the lab')}\")) }}") is False
    with pytest.raises(NotFoundError, match="no stored activity with label 'patrol the lab'"):
        store.delete("patrol the lab")


def test_label_changes_follow_writes(store):
    start = store.label_version
    store.save(examples.patrol_the_lab())
    store.save(examples.sound_the_alert())
    store.delete("patrol the lab")
    assert store.label_changes(start) == [("add", "patrol the lab", "task"),
                                          ("add", "sound the alert", "task"),
                                          ("remove", "patrol the lab", "task")]


def test_incremental_graph_learning_matches_a_whole_save(location, tmp_path):
    """Algorithm 1 through ``update_graph`` stores the graph a whole save would."""
    from reasoning.task_graph import learn_demonstrations
    demos = examples.sandwich_demonstrations()
    with KnowledgeBase.open(location) as kb:
        for demo in demos:
            learned = learn_demonstrations(kb, "sandwich", [demo])
        expected = TaskGraph.from_dict(learned.to_dict())
    with KnowledgeBase.open(location) as kb:
        assert kb.load("sandwich", kind="graph") == expected
    with KnowledgeBase.open(tmp_path / "whole.sqlite3") as whole:
        whole.save(expected)
        assert whole.load("sandwich", kind="graph") == expected


def test_the_tbox_is_there(store):
    from reasoning import wu_palmer
    info = store.class_info("tk:Wipe")
    assert info.parents == ("Clean",) and info.iri.endswith("#Wipe")
    assert store.class_name(info.iri) == "Wipe"
    assert wu_palmer(store, "Wipe", "Sweep") == pytest.approx(wu_palmer(store, "Sweep", "Wipe"))
    assert 0 < wu_palmer(store, "Wipe", "Unwrap") < wu_palmer(store, "Wipe", "Sweep") < 1
    with pytest.raises(UnknownTermError, match="did you mean Wipe"):
        store.class_info("Wipee")
    assert store.class_annotations("HasDestination", "http://taskkb.org/ontology#valueClass")


def test_individuals_added_by_sparql_are_found(store):
    store.sparql("INSERT DATA { kb:orange7 a tk:Orange ; rdfs:label \"orange seven\" }")
    assert store.individual_class("orange7") == "Orange"
    assert store.individual_class("orange seven") == "Orange"
    assert store.individual_class("nobody") is None
    assert store.instances_of(["Orange", "Box"]) == {"orange7": "Orange"}


def test_sparql_forms(store):
    store.save(examples.patrol_the_lab())
    rows = store.values("SELECT ?l WHERE { ?t a tk:Task ; rdfs:label ?l }")
    assert rows == [["patrol the lab"]]
    assert store.sparql("ASK { tk:Wipe rdfs:subClassOf* tk:RemoveSomething }") is True
    graph = store.sparql("CONSTRUCT { ?c rdfs:subClassOf tk:Clean } "
                         "WHERE { ?c rdfs:subClassOf tk:Clean }")
    assert isinstance(graph, Graph) and len(graph) == 2
    names, rows = store.sparql_select("SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean } "
                                      "ORDER BY DESC(?c)")
    assert names == ["c"] and [r[0].rsplit("#")[1] for r in rows] == ["Wipe", "Sweep"]
    with pytest.raises(SparqlError, match="line 1"):
        store.sparql("SELECT ?x WHERE { ?x ?y }")


def test_a_sparql_update_is_seen_by_a_second_connection(location):
    with KnowledgeBase.open(location) as a, KnowledgeBase.open(location) as b:
        a.sparql("INSERT DATA { kb:sponge2 a tk:Sponge }")
        assert b.sparql("ASK { kb:sponge2 a tk:Sponge }") is True


def test_export_import_round_trip(location, tmp_path):
    cases = [examples.patrol_the_lab(), examples.set_the_table(), examples.cooking_graph()]
    with KnowledgeBase.open(location) as kb:
        for c in cases:
            kb.save(c)
        dump = tmp_path / "dump.ttl"
        dump.write_bytes(kb.export("turtle"))
        changed = examples.sound_the_alert()
        changed.label = "patrol the lab"
        kb.save(changed)
        kb.import_file(dump)  # the file's version replaces the stored one whole
        for c in cases:
            assert kb.load(c.label, kind=_kind(c)) == c
    with KnowledgeBase.open(tmp_path / "fresh.sqlite3") as fresh:
        fresh.import_file(dump)
        assert fresh.load("patrol the lab") == examples.patrol_the_lab()
    assert b"kb/meta" not in dump.read_bytes()  # the remote store's bookkeeping stays out


def test_extension_ontology_is_kept(location):
    graph = TaskGraph("floor care", ["Take", "Mop", "Release"], [
        Transition("Take", "Mop", 1, [TransitionProperty("HasSurface", None, None, True)],
                   ["Floor"]),
        Transition("Mop", "Release", 1, [], ["Sponge"])], ["HasSurface"], 1)
    with KnowledgeBase.open(location, ontology=FIXTURES / "extension.ttl") as kb:
        kb.save(graph)
    with KnowledgeBase.open(location) as kb:
        assert kb.class_info("Mop").name == "Mop"
        assert kb.load("floor care", kind="graph") == graph


def test_unknown_class_in_a_graph_writes_nothing(store):
    bad = TaskGraph("bad", ["Take", "Levitate"], [Transition("Take", "Levitate", 1, [], [])],
                    [], 1)
    with pytest.raises(UnknownTermError, match="Levitate"):
        store.save(bad)
    assert not store.exists("bad", kind="graph")


# ---------------------------------------------------------------- the remote backend only
def test_a_failed_update_request_changes_nothing(remote_url):
    """The server applies one request whole or not at all: what every write relies on."""
    with KnowledgeBase.open(remote_url) as kb:
        with pytest.raises(SparqlError, match="refused the update"):
            kb.sparql("INSERT DATA { kb:orange8 a tk:Orange } ; "
                      "LOAD <http://127.0.0.1:1/nothing-here> INTO GRAPH <urn:x>")
        assert kb.sparql("ASK { kb:orange8 a tk:Orange }") is False


def test_a_server_that_ignores_from_is_refused_with_the_reason():
    from ontology.errors import KBFileError
    from tests.oxigraph import OxigraphServer
    with OxigraphServer(union_default_graph=True) as server:
        with pytest.raises(KBFileError, match="--union-default-graph"):
            KnowledgeBase.open(server.url)


def test_an_unreachable_server_is_a_clear_error():
    from ontology.errors import BackendUnavailableError
    from tests.oxigraph import free_port
    url = f"http://127.0.0.1:{free_port()}"
    with pytest.raises(BackendUnavailableError, match=f"SPARQL server at {url} is not answering"):
        KnowledgeBase.open(url)


def test_peek_answers_as_select_and_outlives_a_dropped_connection(location):
    """The change marks are read with :meth:`Backend.peek` (a cheap kept-alive request on a
    server): the same rows as ``select``, also after the server dropped the connection."""
    from kb.store import META_GRAPH
    query = f"SELECT ?p ?o WHERE {{ GRAPH <{META_GRAPH}> {{ ?s ?p ?o }} }} ORDER BY ?p"
    with KnowledgeBase.open(location) as kb:
        kb.save(examples.patrol_the_lab())
        backend = kb.backend
        assert backend.peek(query) == backend.select(query)
        assert backend.peek(query)[1]  # the marks are there
        conn = getattr(backend, "_peek_conn", None)
        if conn is not None and conn.sock is not None:
            conn.sock.close()  # as a server's idle timeout would
        assert backend.peek(query) == backend.select(query)


def test_a_save_after_another_connections_write_leaves_no_stale_parts(location):
    """A KB saving a structure it saved last trusts what it wrote only while nobody else
    wrote: a second connection's save in between is read, not overwritten blind."""
    from kb.structures import Task, TaskItem

    def task(*words):
        items = [TaskItem(id=str(i), activity="say", params={"text": w})
                 for i, w in enumerate(words, 1)]
        return Task("greet", items, first="1")
    with KnowledgeBase.open(location) as a, KnowledgeBase.open(location) as b:
        a.save(task("hi", "how are you", "bye"))
        b.save(task("one", "two", "three", "four", "five"))
        a.save(task("hi", "ciao"))
        def parts():  # the structure's triples, less when it was stored and created (clock
            # readings to the second: the delete and the save below may fall in the next one)
            return {tuple(t) for t in a.structure_triples("greet")[1]
                    if not t[1].endswith(("generatedAtTime", "createdAt"))}
        whole = parts()
        assert a.load("greet").to_dict() == b.load("greet").to_dict() == task("hi",
                                                                              "ciao").to_dict()
        b.delete("greet")
        b.save(task("hi", "ciao"))  # a whole save from nothing: the same triples
        assert parts() == whole
