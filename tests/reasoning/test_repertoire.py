"""The repertoire: labels to activities across every kind, tolerant of small differences."""

import pytest

from kb import examples
from ontology.errors import ValidationError
from reasoning.repertoire import lookup, normalize, repertoire


@pytest.fixture
def stocked(kb):
    for make in examples.ALL.values():
        kb.save(make())
    return kb


def test_kinds_and_exact_matches(stocked):
    assert lookup(stocked, "go to")[0].to_dict() == {"label": "go to", "kind": "behavior",
                                                     "score": 1.0}
    assert lookup(stocked, "Patrol the lab")[0].kind == "task"
    assert lookup(stocked, "talk about the robots")[0].kind == "todolist"
    assert lookup(stocked, "set the table")[0].kind == "taskmap"
    assert lookup(stocked, "deliver the box")[0].kind == "network"
    kinds = {m.kind for m in repertoire(stocked).lookup("pick up")}
    assert "behavior" in kinds


@pytest.mark.parametrize("text", ["PATROL THE LAB", "patrol lab", "Patrol the lab!",
                                  "  patrol   the   lab ", "patrol a lab"])
def test_case_articles_and_punctuation(stocked, text):
    m = lookup(stocked, text)[0]
    assert (m.label, m.score) == ("patrol the lab", 1.0)


def test_did_you_mean(stocked):
    near = lookup(stocked, "patrl the lab")
    assert near[0].label == "patrol the lab" and 0.6 <= near[0].score < 1.0
    near = lookup(stocked, "drive round the lab")
    assert near[0].label == "drive around the lab"
    assert lookup(stocked, "xylophone concerto") == []


def test_inferred_tasks_are_kind_graph(stocked):
    from kb.structures import InferredTask, TaskItem
    stocked.save(InferredTask("put the orange into the trash",
                              [TaskItem("1", activity="reach")], "1", [], "sandwich"))
    assert lookup(stocked, "put the orange into the trash")[0].kind == "graph"


def test_prefix_gives_the_parameters_as_written(stocked):
    rep = repertoire(stocked)
    m, rest = rep.prefix("Go to the door")
    assert (m.label, rest) == ("go to", "the door")
    m, rest = rep.prefix("say Hi Kevin")
    assert (m.label, rest) == ("say", "Hi Kevin")
    m, rest = rep.prefix("Give the QRIO tour")
    assert (m.label, m.kind, rest) == ("give the QRIO tour", "task", "")
    assert rep.prefix("dance a jig") is None


def test_index_follows_the_kb(kb):
    assert lookup(kb, "sound the alert") == [] or lookup(kb, "sound the alert")[0].score < 1
    kb.save(examples.sound_the_alert())
    assert lookup(kb, "sound the alert")[0].score == 1.0
    kb.delete("sound the alert")
    assert not lookup(kb, "sound the alert") or lookup(kb, "sound the alert")[0].score < 1


def test_empty_query_is_a_client_error(kb):
    with pytest.raises(ValidationError, match="q:"):
        lookup(kb, "  the ")
    assert normalize("Go to the Door!") == "go to door"


def test_index_follows_changes_without_rebuilding(kb):

    rep = repertoire(kb)
    kb.save(examples.sound_the_alert())
    kb.save(examples.talk_about_the_robots())
    assert repertoire(kb) is rep  # updated in place
    assert lookup(kb, "sound the alert")[0].kind == "task"
    renamed = examples.sound_the_alert()
    renamed.label = "Sound The Alert"
    kb.save(renamed)  # same key, new spelling
    assert lookup(kb, "sound the alert")[0].label == "Sound The Alert"
    kb.delete("sound the alert")
    assert not lookup(kb, "sound the alert") or lookup(kb, "sound the alert")[0].score < 1
    # a stored activity named like a behavior shadows it until deleted
    shadow = examples.sound_the_alert()
    shadow.label = "say"
    kb.save(shadow)
    assert lookup(kb, "say")[0].kind == "task"
    kb.delete("say")
    assert lookup(kb, "say")[0].kind == "behavior"
    kb.sparql('INSERT DATA { kb:x rdfs:label "x" }')  # a wholesale change: rebuilt
    assert repertoire(kb) is not rep
    assert lookup(kb, "talk about the robots")[0].kind == "todolist"

