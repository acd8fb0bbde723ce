"""The SHACL shapes of stored structures (``ontology/shapes.ttl``, ``kb/validation.py``).

Every seed structure, encoded as the store writes it, conforms; each shape's key constraints
fire on a structure broken by hand the way a raw SPARQL update could break it (test that each
validation fires), and every shape of the file is exercised by at least one break.
"""

from __future__ import annotations

from typing import Callable

import pytest
from rdflib import Graph, Literal, Namespace, URIRef
from rdflib.namespace import RDF, RDFS, SH

from kb import codec, examples, validation
from kb.structures import Condition, InferredTask, TaskItem
from ontology import TBOX_PATH
from ontology.vocab import NAMESPACE

TK = Namespace(NAMESPACE)
XSD_STRING = URIRef("http://www.w3.org/2001/XMLSchema#string")


@pytest.fixture(scope="module")
def tbox() -> Graph:
    return Graph().parse(TBOX_PATH, format="xml")


def _class_iri(name: str) -> str:
    return NAMESPACE + name


def inferred_task() -> InferredTask:
    """A seed-003 inferred task: items running activity classes, from the cooking graph."""
    return InferredTask("make the sandwich", [
        TaskItem("1", activity="Reach", params={"HasDestination": "plate"}, on_success="2"),
        TaskItem("2", activity="Take", on_success="3"),
        TaskItem("3", "exit")], first="1", graph="cooking")


CASES: dict[str, Callable] = {**examples.ALL, "inferred_task": inferred_task}


def encoded(name: str) -> tuple[URIRef, Graph]:
    root, triples = codec.encode(CASES[name](), _class_iri)
    return URIRef(root), validation.triples_graph(triples)


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_seed_structure_conforms(name, tbox):
    _root, g = encoded(name)
    assert validation.violations(g, tbox) == []


# --------------------------------------------------------------------------- hand-broken structures


def part(root: URIRef, *segments) -> URIRef:
    return URIRef("/".join([str(root), *map(str, segments)]))


def drop(g: Graph, s, p, o=None) -> None:
    assert (s, p, o) in g if o is not None else g.value(s, p) is not None, (s, p, o)
    g.remove((s, p, o))


def put(g: Graph, s, p, o) -> None:
    g.set((s, p, o))


#: (case, how it is broken, the shape and path a violation must name)
BREAKS = [
    # every root
    ("patrol_the_lab", lambda g, r: drop(g, r, RDFS.label), "tks:StructureShape", "rdfs:label"),
    ("patrol_the_lab", lambda g, r: put(g, r, TK.createdAt, Literal("yesterday")),
     "tks:StructureShape", "tk:createdAt"),
    ("talk_about_the_robots", lambda g, r: put(g, r, TK.learnedBy, Literal("magic")),
     "tks:StructureShape", "tk:learnedBy"),
    ("patrol_the_lab", lambda g, r: g.add((r, RDF.type, TK.Todolist)), "tks:OneKindShape", None),
    # tasks
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 2), RDF.type),
     "tks:TaskShape", "tk:hasItem"),
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 2), RDF.type),
     "tks:TaskItemShape", None),
    ("sound_the_alert", lambda g, r: put(g, r, TK.firstItem, part(r, "item", 9)),
     "tks:TaskItemShape", None),  # the first item is not an item of the task
    ("sound_the_alert", lambda g, r: drop(g, r, TK.hasItem, part(r, "item", 3)),
     "tks:TaskItemShape", "^tk:hasItem"),  # an orphan item
    ("sound_the_alert", lambda g, r: put(g, part(r, "item", 1), TK.onSuccess,
                                         URIRef(codec.root_iri("task", "other") + "/item/1")),
     "tks:TaskItemShape", None),  # a link into another task
    ("sound_the_alert", lambda g, r: put(g, part(r, "item", 2), TK.position, Literal("second")),
     "tks:TaskItemShape", "tk:position"),
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 2), TK.itemId),
     "tks:TaskItemShape", "tk:itemId"),
    ("sound_the_alert", lambda g, r: g.add((part(r, "item", 1), TK.onFailure, part(r, "item", 2))),
     "tks:TaskItemShape", "tk:onFailure"),  # two failure links
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 2), TK.activityLabel),
     "tks:ActivityItemShape", None),
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 1), TK.checks),
     "tks:ConditionalItemShape", "tk:checks"),
    ("patrol_the_lab", lambda g, r: put(g, part(r, "item", 1), TK.activityLabel, Literal("go")),
     "tks:ConditionalItemShape", "tk:activityLabel"),
    ("inferred_task", lambda g, r: put(g, part(r, "item", 3), TK.activityLabel, Literal("go")),
     "tks:EndItemShape", "tk:activityLabel"),
    ("inferred_task", lambda g, r: g.add((r, TK.fromGraph, Literal("another graph"))),
     "tks:InferredTaskShape", "tk:fromGraph"),
    ("sound_the_alert", lambda g, r: put(g, part(r, "item", 1, "condition"), TK.predicate,
                                         Literal("smells")), "tks:ConditionShape", "tk:predicate"),
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 1, "condition"), TK.negated),
     "tks:ConditionShape", "tk:negated"),
    ("sound_the_alert", lambda g, r: drop(g, part(r, "item", 1), TK.checks),
     "tks:ConditionShape", "^tk:checks|^tk:enablingPrecondition|^tk:permanentPrecondition|^tk:event"),
    ("patrol_the_lab", lambda g, r: drop(g, part(r, "contingency", 0), TK.resume),
     "tks:ContingencyShape", "tk:resume"),
    ("patrol_the_lab", lambda g, r: drop(g, part(r, "contingency", 0), TK.event),
     "tks:ContingencyShape", "tk:event"),
    # todolists
    ("talk_about_the_robots", lambda g, r: put(g, r, TK.maxNumTries, Literal(0)),
     "tks:TodolistShape", "tk:maxNumTries"),
    ("talk_about_the_robots", lambda g, r: drop(g, part(r, "item", 0), RDF.type),
     "tks:TodolistShape", "tk:hasTodoItem"),
    ("talk_about_the_robots", lambda g, r: drop(g, part(r, "item", 0), TK.activityLabel),
     "tks:TodoItemShape", "tk:activityLabel"),
    # task graphs
    ("cooking_graph", lambda g, r: drop(g, r, TK.demonstrations), "tks:TaskGraphShape",
     "tk:demonstrations"),
    ("cooking_graph", lambda g, r: g.add((r, TK.graphProperty, TK.NoSuchProperty)),
     "tks:TaskGraphShape", "tk:graphProperty"),
    ("cooking_graph", lambda g, r: put(g, part(r, "vertex", "Take"), TK.activityClass,
                                       TK.Teleport), "tks:GraphVertexShape", "tk:activityClass"),
    ("cooking_graph", lambda g, r: put(g, part(r, "transition", 0), TK.toVertex,
                                       part(r, "vertex", "Fly")),
     "tks:GraphVertexShape", "^tk:hasVertex"),  # a transition to no vertex of the graph
    ("cooking_graph", lambda g, r: put(g, part(r, "transition", 0), TK.weight, Literal(0)),
     "tks:TransitionShape", "tk:weight"),
    ("cooking_graph", lambda g, r: drop(g, part(r, "transition", 0), TK.fromVertex),
     "tks:TransitionShape", "tk:fromVertex"),
    ("cooking_graph", lambda g, r: drop(g, first_with(g, TK.TransitionProperty), TK.isVariable),
     "tks:TransitionPropertyShape", "tk:isVariable"),
    ("cooking_graph", lambda g, r: put(g, part(r, "demonstration", 0), TK.position,
                                       Literal(-1)), "tks:DemonstrationRecordShape", "tk:position"),
    ("set_the_table", lambda g, r: drop(g, part(r, "demonstration", 0),
                                        URIRef("http://www.w3.org/ns/prov#generatedAtTime")),
     "tks:DemonstrationRecordShape", "prov:generatedAtTime"),
    # behavior networks
    ("deliver_the_box", lambda g, r: drop(g, first_with(g, TK.NetworkNode), RDF.type),
     "tks:BehaviorNetworkShape", "tk:hasNode"),
    ("deliver_the_box", lambda g, r: put(g, first_with(g, TK.NetworkNode), TK.intervalStart,
                                         Literal(1e6)), "tks:NetworkNodeShape", "tk:intervalStart"),
    ("deliver_the_box", lambda g, r: put(g, first_with(g, TK.NetworkNode), TK.intervalEnd,
                                         Literal("late")), "tks:NetworkNodeShape", "tk:intervalEnd"),
    ("deliver_the_box", lambda g, r: drop(g, first_with(g, TK.NetworkNode), TK.salient),
     "tks:NetworkNodeShape", "tk:salient"),
    ("deliver_the_box", lambda g, r: put(g, part(r, "link", 0), TK.linkTo, part(r, "node", "X")),
     "tks:NetworkNodeShape", "^tk:hasNode"),  # a link to no node of the network
    ("deliver_the_box", lambda g, r: g.remove((part(r, "link", 0), RDF.type, link_type(g, r))),
     "tks:NetworkLinkShape", None),  # a link of no type
    ("deliver_the_box", lambda g, r: g.add((part(r, "link", 0), RDF.type, other_link_type(g, r))),
     "tks:NetworkLinkShape", None),  # a link of two types
    ("deliver_the_box", lambda g, r: drop(g, part(r, "link", 0), TK.linkFrom),
     "tks:NetworkLinkShape", "tk:linkFrom"),
    # task maps
    ("set_the_table", lambda g, r: drop(g, part(r, "step", 0), RDF.type),
     "tks:TaskMapShape", "tk:hasStep"),
    ("set_the_table", lambda g, r: put(g, part(r, "step", 0), TK.primitive, Literal("throw")),
     "tks:TaskMapStepShape", "tk:primitive"),
    ("set_the_table", lambda g, r: drop(g, part(r, "step", 1), TK.z),
     "tks:TaskMapStepShape", "tk:z"),
    ("set_the_table", lambda g, r: drop(g, first_with(g, TK.ZoneState), TK.zone),
     "tks:ZoneStateShape", "tk:zone"),
    ("set_the_table", lambda g, r: pose_without_yaw(g),
     "tks:ZonePoseShape", None),
    ("set_the_table", lambda g, r: put(g, first_with(g, TK.ObjectPlacement), TK.x,
                                       Literal("left")), "tks:ObjectPlacementShape", "tk:x"),
    ("set_the_table", lambda g, r: drop(g, first_with(g, TK.ObjectPlacement), TK.objectType),
     "tks:ObjectPlacementShape", "tk:objectType"),
]


def first_with(g: Graph, cls) -> URIRef:
    return min(g.subjects(RDF.type, cls))


def link_type(g: Graph, root) -> URIRef:
    return next(t for t in g.objects(part(root, "link", 0), RDF.type)
                if t in (TK.PermanentLink, TK.EnablingLink, TK.OrderingLink))


def other_link_type(g: Graph, root) -> URIRef:
    return next(t for t in (TK.PermanentLink, TK.EnablingLink, TK.OrderingLink)
                if t != link_type(g, root))


def pose_without_yaw(g: Graph) -> None:
    zone = first_with(g, TK.ZoneState)
    g.set((zone, TK.hasPose, Literal(True)))
    g.set((zone, TK.x, Literal(0.5)))
    g.set((zone, TK.y, Literal(0.5)))
    g.remove((zone, TK.yaw, None))


@pytest.mark.parametrize("name,breaking,shape,path", BREAKS,
                         ids=[f"{b[2]}-{b[3] or 'node'}-{n}" for n, b in enumerate(BREAKS)])
def test_each_constraint_fires(name, breaking, shape, path, tbox):
    root, g = encoded(name)
    breaking(g, root)
    found = validation.violations(g, tbox)
    assert any(v.shape == shape and v.path == path for v in found), \
        "\n".join(map(str, found)) or "no violation"
    assert all(v.message for v in found)


def test_every_shape_is_exercised_by_a_break():
    shapes = validation.shapes_graph()
    named = {validation.short(s) for s in shapes.subjects(RDF.type, SH.NodeShape)
             if isinstance(s, URIRef)}
    assert named - {b[2] for b in BREAKS} == set()


def test_a_violation_names_shape_focus_path_and_message(tbox):
    root, g = encoded("sound_the_alert")
    drop(g, part(root, "item", 2), TK.activityLabel)
    [v] = validation.violations(g, tbox)
    assert v.to_dict() == {"shape": "tks:ActivityItemShape", "focus": str(part(root, "item", 2)),
                           "path": None,
                           "message": "an activity item names the activity it runs "
                                      "(tk:activityLabel)"}


def test_strings_typed_or_plain_are_the_same(tbox):
    """Backends hand strings back as xsd:string or plain; both conform."""
    root, g = encoded("talk_about_the_robots")
    for s, p, o in list(g):
        if isinstance(o, Literal) and o.datatype is None and isinstance(o.value, str):
            g.set((s, p, Literal(str(o), datatype=XSD_STRING)))
    assert validation.violations(g, tbox) == []


def test_class_values_are_checked_against_the_ontology_given(tbox):
    """An extension class is fine when the ontology graph holds it, not otherwise."""
    root, g = encoded("cooking_graph")
    ext = URIRef("http://example.org/kitchen#Whisk")
    put(g, part(root, "vertex", "Take"), TK.activityClass, ext)
    assert validation.violations(g, tbox) != []
    extended = Graph() + tbox
    extended.add((ext, RDF.type, URIRef("http://www.w3.org/2002/07/owl#Class")))
    assert validation.violations(g, extended) == []


def test_a_condition_stands_in_for_the_seeds(tbox):
    """A task with every item kind and precondition list, beyond the seeds."""
    from kb.structures import Task
    task = Task("guard the door", [
        TaskItem("1", "while", condition=Condition("present", "Paul"), on_success="2",
                 on_failure="3"),
        TaskItem("2", activity="track", enabling=[Condition("sees", "someone")],
                 permanent=[Condition("present", "Paul")], on_success="1"),
        TaskItem("3", "fail")], first="1")
    _root, triples = codec.encode(task, _class_iri)
    assert validation.violations(validation.triples_graph(triples), tbox) == []


# --------------------------------------------------------------------------- stored structures


def raw_delete(store, pattern: str) -> None:
    """Delete what ``pattern`` matches wherever it is stored, as a raw update would: each
    structure is kept in a named graph, which an update without GRAPH does not touch."""
    store.sparql(f"DELETE {{ GRAPH ?g {{ {pattern} }} }} WHERE {{ GRAPH ?g {{ {pattern} }} }}")
    assert not store.sparql(f"ASK {{ {pattern} }}")


def test_every_seed_structure_stored_conforms(store):
    """As each backend hands the triples back (datatypes included), the seeds conform."""
    for make in CASES.values():
        store.save(make())
    reports = validation.check_kb(store)
    assert sorted(r.label for r in reports) == sorted(make().label for make in CASES.values())
    assert [r.to_dict() for r in reports if not r.ok] == []


def test_a_raw_update_that_tears_a_structure_is_named(store):
    store.save(examples.sound_the_alert())
    store.save(examples.talk_about_the_robots())
    item = codec.root_iri("task", "sound the alert") + "/item/2"
    raw_delete(store, f"<{item}> tk:activityLabel ?a")
    [bad] = [r for r in validation.check_kb(store) if not r.ok]
    assert (bad.label, bad.kind, bad.shapes) == ("sound the alert", "task",
                                                 ["tks:ActivityItemShape"])
    assert bad.violations[0].focus == item
    with pytest.raises(validation.BrokenStructureError, match="tks:ActivityItemShape") as err:
        validation.load(store, "sound the alert")
    assert err.value.status_code == 422 and err.value.violations == bad.violations
    assert validation.load(store, "talk about the robots").max_num_tries == 2
