"""Seed 003's experiments as named cases: sandwich training, orange sorting 1-5, plate cleaning."""

import pytest

from kb import KnowledgeBase, examples
from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import infer_task
from reasoning.teaching_effort import summary, teach_cleaning, teach_sorting


@pytest.fixture
def trained(kb):
    learn_demonstrations(kb, "sandwich", examples.sandwich_demonstrations())
    return kb


def test_sandwich_training_set(trained):
    demos = examples.sandwich_demonstrations()
    assert len(demos) == 9  # 3 participants x 3 trials
    used = {o["activity"] for d in demos for o in d}
    assert used == set(examples.SANDWICH_ACTIVITIES) and len(used) == 14
    g = trained.load("sandwich", kind="graph")
    assert g.demonstrations == 9 and set(g.vertices) == used
    assert examples.sandwich_demonstrations() == demos  # seeded: the same every time


def test_pick_and_place_is_inferred_for_sorting(trained):
    inf = infer_task(trained, "sandwich", "PutSomethingSomewhere", "Release",
                     scene=examples.SORTING_SCENE)
    assert inf.activities == ["Reach", "Take", "PutSomethingSomewhere", "Release"]
    assert inf.variables[0].candidates == ["Box", "Trash", "SqueezeArea"]


def test_cleaning_finds_unwrapping_by_backtracking(trained):
    inf = infer_task(trained, "sandwich", "Wipe", "Release", start="Reach")
    assert inf.key_match.activity == "Unwrap" and inf.key_match.method == "backtrack"
    assert "Unwrap" in inf.activities


def test_teaching_effort_with_and_without_inference(tmp_path):
    results = {}
    for inference in (False, True):
        with KnowledgeBase.open(tmp_path / f"{inference}.sqlite3") as kb:
            learn_demonstrations(kb, "sandwich", examples.sandwich_demonstrations())
            results[inference] = (teach_sorting(kb, inference=inference),
                                  teach_cleaning(kb, inference=inference))
            if inference:
                trash = kb.load("put the bad orange into the trash")
                assert trash.items[2].params == {"class": "PutSomethingSomewhere",
                                                 "HasDestination": "Trash", "object": "bad_orange"}
                plate = kb.load("clean the plate")
                assert [i.params["class"] for i in plate.items] == \
                    ["Reach", "Take", "PutSomethingSomewhere", "Wipe",
                     "PutSomethingSomewhere", "Release"]
    without, with_ = results[False], results[True]
    assert [e.method for e in with_[0]] == ["inference"] * 3 + [
        "demonstration (structure unknown)", "inference"]
    sorting = summary(without[0], with_[0])
    cleaning = summary([without[1]], [with_[1]])
    assert sorting["without"]["steps"] == 22 and sorting["with"]["steps"] == 5
    assert cleaning["without"]["steps"] == 6 and cleaning["with"]["steps"] == 1
    assert sorting["reduction_total"] > 0.3 and cleaning["reduction_total"] > 0.3
