"""The dry run of a SPARQL update (``kb/dry_run.py``): the exact delta, and nothing changes."""

from __future__ import annotations

from rdflib import Literal, URIRef

from kb import codec, dry_run, examples, validation
from ontology.vocab import NAMESPACE

ITEM = codec.root_iri("task", "sound the alert") + "/item/2"
TEXT = URIRef(NAMESPACE + "text")


def test_delta_of_each_operation_kind(kb):
    kb.save(examples.sound_the_alert())
    root = codec.root_iri("task", "sound the alert")
    before = set(validation.structure_graph(kb, root))
    i = URIRef(ITEM)
    added, removed = dry_run.update_delta(kb, f"DELETE WHERE {{ <{ITEM}> tk:text ?t }}")
    assert (added, removed) == (set(), {(i, TEXT, Literal("say hi Kevin"))})
    added, removed = dry_run.update_delta(
        kb, f"DELETE {{ <{ITEM}> tk:text ?t }} INSERT {{ <{ITEM}> tk:text 'hello' }} "
            f"WHERE {{ <{ITEM}> tk:text ?t }}")
    assert added == {(i, TEXT, Literal("hello"))}
    assert removed == {(i, TEXT, Literal("say hi Kevin"))}
    # later operations see the earlier ones: inserted then deleted is no change at all
    added, removed = dry_run.update_delta(
        kb, f"INSERT DATA {{ <{ITEM}> tk:text 'hello' }} ; "
            f"DELETE DATA {{ <{ITEM}> tk:text 'hello' }}")
    assert (added, removed) == (set(), set())
    # a delete then the same insert leaves the stored triple: no net removal
    added, removed = dry_run.update_delta(
        kb, f"DELETE DATA {{ <{ITEM}> tk:text 'say hi Kevin' }} ; "
            f"INSERT DATA {{ <{ITEM}> tk:text 'say hi Kevin' }}")
    assert removed == set()
    assert set(validation.structure_graph(kb, root)) == before  # nothing was written


def test_updates_naming_graphs_are_not_modelled(kb):
    assert dry_run.update_delta(kb, "INSERT DATA { GRAPH kb:g { kb:a kb:b kb:c } }") is None
    assert dry_run.update_delta(kb, "CLEAR ALL") is None
    # the word inside a string or an IRI is not a keyword
    assert dry_run.update_delta(kb, "INSERT DATA { kb:a tk:text 'GRAPH paper' }") is not None
