"""Task inference (seed 003, Algorithm 2) and saving inferred tasks, on the real store."""

import pytest

from kb import TaskGraph, Transition, examples
from ontology.errors import UnknownTermError, ValidationError
from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import GraphIndex, InferenceError, infer_task, save_inferred_task

PICK_AND_PLACE = [
    {"activity": "Reach", "properties": {"IsInHand": False}, "objects": ["Orange"]},
    {"activity": "Take", "properties": {"IsInHand": True}, "objects": ["Orange"]},
    {"activity": "PutSomethingSomewhere", "properties": {"HasDestination": "Plate"},
     "objects": ["Orange"]},
    {"activity": "Release", "properties": {"IsInHand": False}, "objects": ["Orange"]},
]
UNWRAP = [
    {"activity": "Reach", "objects": ["Cheese"]},
    {"activity": "Take", "properties": {"IsInHand": True}, "objects": ["Cheese"]},
    {"activity": "PutSomethingSomewhere", "properties": {"HasDestination": "CuttingBoard"},
     "objects": ["Cheese"]},
    {"activity": "Unwrap", "properties": {"IsWrapped": False}, "objects": ["Cheese"]},
    {"activity": "PutSomethingSomewhere", "properties": {"HasDestination": "Trash"},
     "objects": ["Wrap"]},
    {"activity": "Release", "properties": {"IsInHand": False}, "objects": ["Wrap"]},
]
SORTING_SCENE = ["Orange", "Box", "Trash", "SqueezeArea", "Table"]


@pytest.fixture
def sandwich(kb):
    learn_demonstrations(kb, "sandwich", [PICK_AND_PLACE, UNWRAP, PICK_AND_PLACE])
    return kb


def test_pick_and_place_structure_for_sorting(sandwich):
    """Fig. 5: key PutSomethingSomewhere, stop Release -> Reach, Take, Put, Release, with the
    destination a variable whose candidates are what the robot sees."""
    inf = infer_task(sandwich, "sandwich", "PutSomethingSomewhere", "Release",
                     scene=SORTING_SCENE)
    assert inf.activities == ["Reach", "Take", "PutSomethingSomewhere", "Release"]
    assert inf.key_match.similarity == 1.0 and inf.stop_match.activity == "Release"
    (var,) = inf.variables
    assert (var.activity, var.property) == ("PutSomethingSomewhere", "HasDestination")
    assert var.candidates == ["Box", "Trash", "SqueezeArea"]


def test_cleaning_scenario_finds_the_unwrapping_structure(sandwich):
    """Seed 003 IV-C: no cleaning activity in the graph; Wipe backtracks to Unwrap (0.4)."""
    inf = infer_task(sandwich, "sandwich", "Wipe", "Release", properties={"IsInHand": True})
    assert inf.start == "Take"  # what the current properties point to
    assert inf.key_match.activity == "Unwrap"
    assert inf.key_match.similarity == pytest.approx(0.4)
    assert inf.key_match.method == "backtrack"
    assert inf.key_match.path == ("Wipe", "Clean", "RemoveSomething")
    assert inf.activities == ["Take", "PutSomethingSomewhere", "Unwrap",
                              "PutSomethingSomewhere", "Release"]


def test_wipe_matches_sweep_when_the_graph_has_it(kb):
    """Seed 003 III-D on the graph of fig. 3c: Sim(Sweep, Wipe) = 0.67 wins over Unwrap."""
    kb.save(examples.cooking_graph())
    inf = infer_task(kb, "cooking", "Wipe", "Release", start="Take")
    assert inf.key_match.activity == "Sweep"
    assert round(inf.key_match.similarity, 2) == 0.67
    assert inf.key_match.method == "sibling"
    assert inf.activities == ["Take", "Sweep", "Release"]


def test_fewest_hops_then_greatest_weight():
    g = TaskGraph("w", ["Reach", "Take", "Cut", "Release"], [
        Transition("Reach", "Take", 1), Transition("Reach", "Cut", 5),
        Transition("Take", "Release", 1), Transition("Cut", "Release", 5),
        Transition("Reach", "Release", 1)])
    idx = GraphIndex(g)
    assert idx.path("Reach", "Release") == ["Reach", "Release"]  # one hop beats heavier two
    g.transitions.pop()
    idx = GraphIndex(g)
    assert idx.path("Reach", "Release") == ["Reach", "Cut", "Release"]  # tie: heavier
    assert idx.path("Take", "Take") == ["Take"]


def test_errors_name_the_problem(sandwich, kb):
    with pytest.raises(UnknownTermError, match="Wpie"):
        infer_task(sandwich, "sandwich", "Wpie", "Release")
    with pytest.raises(InferenceError, match="no vertex .* similar to 'Goto'"):
        infer_task(sandwich, "sandwich", "Goto", "Release")
    with pytest.raises(InferenceError, match="start activity 'Sweep' is not a vertex"):
        infer_task(sandwich, "sandwich", "Take", "Release", start="Sweep")
    with pytest.raises(InferenceError, match="no path from 'Release' to 'Unwrap'"):
        infer_task(sandwich, "sandwich", "Unwrap", "Release", start="Release")
    from ontology.errors import NotFoundError
    with pytest.raises(NotFoundError, match="nothing"):
        infer_task(sandwich, "nothing", "Take", "Release")
    with pytest.raises(ValidationError, match="key"):
        infer_task(sandwich, "sandwich", 3, "Release")


def test_candidates_include_kb_individuals(sandwich):
    sandwich.sparql("INSERT DATA { kb:blue_box a tk:Box . kb:kevin a tk:Person }")
    inf = infer_task(sandwich, "sandwich", "PutSomethingSomewhere", "Release", scene=["Trash"])
    assert inf.variables[0].candidates == ["Trash", "blue_box"]


def test_replace_and_save_makes_a_task_and_grows_the_graph(sandwich):
    """Fig. 5b: take the unwrapping structure, replace Unwrap by Wipe, save it."""
    inf = infer_task(sandwich, "sandwich", "Wipe", "Release", properties={"IsInHand": True})
    acts = ["Reach"] + ["Wipe" if a == "Unwrap" else a for a in inf.activities]
    values = [{"position": 2, "property": "HasDestination", "value": "Plate"},
              {"position": 4, "property": "HasDestination", "value": "Sink"}]
    task = save_inferred_task(sandwich, "sandwich", "clean the plate", acts, values)
    stored = sandwich.load("clean the plate")
    assert stored == task and stored.kind == "inferred" and stored.graph == "sandwich"
    assert [i.params["class"] for i in stored.items] == acts
    assert stored.items[2].params["HasDestination"] == "Plate"
    graph = sandwich.load("sandwich", kind="graph")
    assert "Wipe" in graph.vertices and graph.demonstrations == 4
    # and now Wipe is found exactly
    assert infer_task(sandwich, "sandwich", "Wipe", "Release").key_match.method == "exact"


def test_saving_requires_every_variable(sandwich):
    with pytest.raises(ValidationError, match="fill in HasDestination of PutSomethingSomewhere"):
        save_inferred_task(sandwich, "sandwich", "t", ["Reach", "Take", "PutSomethingSomewhere",
                                                       "Release"], [])
    assert not sandwich.exists("t")
