"""Task-graph learning (seed 003, Algorithm 1), on the real store."""

import pytest

from kb import KnowledgeBase, TaskGraph
from ontology.errors import ValidationError
from reasoning import taxonomy
from reasoning.task_graph import TaskGraphLearner, common_class, learn_demonstrations
from tests.conftest import FIXTURES

# Fig. 3a/3c: the abstract sequences {a1,a2,a3,a5,a1} and {a3,a4,a1} with a_k replaced by
# detected activities (a1 Reach, a2 Take, a3 PutSomethingSomewhere, a4 Sweep, a5 Release).
A = {"a1": "Reach", "a2": "Take", "a3": "PutSomethingSomewhere", "a4": "Sweep",
     "a5": "Release"}


def steps(*names, **props):
    return [{"activity": A.get(n, n), "properties": props.get(n, {})} for n in names]


def test_figure_3_sequences(kb):
    g = learn_demonstrations(kb, "fig3", [steps("a1", "a2", "a3", "a5", "a1")])
    g = learn_demonstrations(kb, "fig3", [steps("a3", "a4", "a1")])
    assert g.vertices == ["Reach", "Take", "PutSomethingSomewhere", "Release", "Sweep"]
    edges = {(t.source, t.target): t.weight for t in g.transitions}
    assert edges == {("Reach", "Take"): 1, ("Take", "PutSomethingSomewhere"): 1,
                     ("PutSomethingSomewhere", "Release"): 1, ("Release", "Reach"): 1,
                     ("PutSomethingSomewhere", "Sweep"): 1, ("Sweep", "Reach"): 1}
    assert g.demonstrations == 2
    assert kb.load("fig3", kind="graph") == g


def test_weights_count_occurrences_and_properties_are_changes(kb):
    demo = [{"activity": "Reach", "properties": {"IsInHand": False, "HandMotion": "move"},
             "objects": ["Orange"]},
            {"activity": "Take", "properties": {"IsInHand": True}, "objects": ["Orange"]}]
    learn_demonstrations(kb, "g", [demo])
    g = learn_demonstrations(kb, "g", [demo])
    (t,) = g.transitions
    assert t.weight == 2
    # HandMotion did not change (the state persists), IsInHand did
    assert [(p.property, p.before, p.after, p.variable) for p in t.properties] == \
        [("IsInHand", False, True, False)]
    assert g.properties == ["HandMotion", "IsInHand"]


def test_user_defined_property_becomes_a_variable(kb):
    demo = [{"activity": "Take", "objects": ["Orange"]},
            {"activity": "PutSomethingSomewhere", "properties": {"HasDestination": "Box"},
             "objects": ["Orange"]}]
    learn_demonstrations(kb, "g", [demo])
    demo[1]["properties"]["HasDestination"] = "Trash"
    g = learn_demonstrations(kb, "g", [demo])
    (t,) = g.transitions
    (p,) = t.properties
    assert p.property == "HasDestination" and p.variable and p.before is None
    assert p.after == ["Box", "Trash"]  # the values seen, kept as examples


def test_extension_subclass_of_user_defined_property_changes_learning(tmp_path):
    """A class added below tk:UserDefinedProperty in an OWL file makes a variable, no code."""
    demo = [{"activity": "Take", "objects": ["Sponge"]},
            {"activity": "Mop", "properties": {"HasSurface": "kitchen floor"},
             "objects": ["Floor"]}]
    with KnowledgeBase.open(tmp_path / "a.sqlite3") as kb:  # without the extension
        with pytest.raises(ValidationError, match="Mop"):
            learn_demonstrations(kb, "g", [demo])
    with KnowledgeBase.open(tmp_path / "b.sqlite3", ontology=FIXTURES / "extension.ttl") as kb:
        g = learn_demonstrations(kb, "g", [demo])
        assert g.transitions[0].properties[0].variable is True


def test_objects_generalise_to_the_common_class(kb):
    tax = taxonomy(kb)
    assert common_class(tax, "Orange", "Apple") == "Fruit"
    assert common_class(tax, "Orange", "Cheese") == "Food"
    assert common_class(tax, "Orange", "Orange") == "Orange"
    for obj in ("Orange", "Apple", "Cheese"):
        g = learn_demonstrations(kb, "g", [[{"activity": "Reach", "objects": [obj]},
                                            {"activity": "Take", "objects": [obj]}]])
    assert g.transitions[0].objects == ["Food"]


def test_objects_may_be_individuals_of_the_kb(kb):
    kb.sparql("INSERT DATA { kb:orange7 a tk:Orange }")
    g = learn_demonstrations(kb, "g", [[{"activity": "Reach", "objects": ["orange7"]},
                                        {"activity": "Take", "objects": ["orange7"]}]])
    assert g.transitions[0].objects == ["Orange"]


@pytest.mark.parametrize("demo,where", [
    ([{"properties": {}}], r"steps\[0\].activity: missing"),
    ([{"activity": "Reach", "properties": ["IsInHand"]}], r"steps\[0\].properties"),
    ([{"activity": "Orange"}], r"steps\[0\].activity: 'Orange' is not an activity class"),
    ([{"activity": "Teleport"}], r"steps\[0\].activity: unknown class 'Teleport'"),
    ([{"activity": "Reach", "properties": {"Wipe": 1}}], r"properties.Wipe.*not a property"),
    ([{"activity": "Reach", "objects": ["unicorn"]}], r"objects\[0\]: 'unicorn'"),
    ([], "non-empty list"),
    ("Reach", "non-empty list"),
])
def test_malformed_demonstrations_change_nothing(kb, demo, where):
    good = learn_demonstrations(kb, "g", [steps("a1", "a2")])
    with pytest.raises(ValidationError, match=where):
        learn_demonstrations(kb, "g", [demo])
    assert kb.load("g", kind="graph") == good


def test_incremental_store_matches_a_full_save(kb):
    for demo in (steps("a1", "a2", "a3", "a5"), steps("a1", "a2", "a4", "a5"),
                 steps("a3", "a4", "a1", "a2")):
        g = learn_demonstrations(kb, "inc", [demo])
    full = TaskGraph.from_dict(g.to_dict())
    full.name = "full"
    kb.save(full)
    assert kb.load("inc", kind="graph").to_dict()["edges"] == \
        kb.load("full", kind="graph").to_dict()["edges"]


def test_learner_is_independent_of_the_store(kb):
    """The pure learner alone reproduces Algorithm 1 on plain data."""
    from reasoning.task_graph import parse_demonstration
    tax = taxonomy(kb)
    learner = TaskGraphLearner(TaskGraph("x"), tax)
    ch = learner.learn(parse_demonstration(steps("a1", "a2", "a1"), tax))
    assert ch.vertices == {"Reach", "Take"} and ch.transitions == {0, 1} and not ch.weights
    ch = learner.learn(parse_demonstration(steps("a2", "a1"), tax))
    assert ch.vertices == set() and ch.transitions == set() and ch.weights == {1}
    assert learner.graph.transitions[1].weight == 2
