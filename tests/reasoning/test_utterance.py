"""Classifying one utterance (seed 000 fig. 4's order, Tables I and II), against the real
repertoire of a real KB."""

from __future__ import annotations

import pytest

from kb import examples
from kb.structures import Condition
from reasoning.repertoire import repertoire
from reasoning.utterance import (classify, ground_label, interpret, nearest_label,
                                 parse_condition, parse_number, task_label, tidy)
from sim.worlds.lab import SCENARIO

LAB = SCENARIO["locations"]


@pytest.fixture
def rep(kb):
    kb.save(examples.sound_the_alert())
    kb.save(examples.talk_about_the_robots())
    return repertoire(kb)


@pytest.mark.parametrize("text, command, label", [
    ("When I say sound the alert", "teach", "sound the alert"),
    ("Let me show you what to do when\n  I say patrol the lab", "teach_observe",
     "patrol the lab"),
    ("Let me show you what to do when i say give the lab tour", "teach_observe",
     "give the lab tour"),
    ("Let\u2019s make a to-do list called talk about the robots", "todolist",
     "talk about the robots"),
    ("Let's make a todolist called chores", "todolist", "chores"),
    ("Describe patrol the lab", "describe", "patrol the lab"),
    ("What did you say?", "repeat", None),
    ("Can you repeat that?", "repeat", None),
    ("Where was I?", "where", None),
    ("Thank you", "thanks", None),
    ("\u201cIs that understood?\u201d", "understood", None),
    ("Yes", "yes", None),
    ("no.", "no", None),
    ("Come here", "come_here", None),
])
def test_special_commands(rep, text, command, label):
    u = classify(text, rep)
    assert (u.kind, u.command, u.label) == ("special", command, label)


@pytest.mark.parametrize("text, command, cond", [
    ("If you see Kevin", "if", Condition("sees", "Kevin", False, "you see Kevin")),
    ("While Kevin is not here", "while", Condition("present", "Kevin", True,
                                                   "Kevin is not here")),
    ("If Kevin is there", "if", Condition("present", "Kevin", False, "Kevin is there")),
    ("Meanwhile if you see someone", "meanwhile", Condition("sees", "someone", False,
                                                            "you see someone")),
    ("while kevin is around", "while", Condition("present", "Kevin", False,
                                                 "kevin is around")),
    ("If you don't see Paul", "if", Condition("sees", "Paul", True, "you don't see Paul")),
    ("If Paul isn't there", "if", Condition("present", "Paul", True, "Paul isn't there")),
    ("If nobody is here", "if", Condition("present", "someone", True, "nobody is here")),
    ("Otherwise", "otherwise", None),
    ("before", "before", None),
    ("After that", "after_that", None),
    ("Exit task", "exit", None),
    ("The task has failed", "fail", None),
])
def test_flow_commands(rep, text, command, cond):
    u = classify(text, rep)
    assert (u.kind, u.command, u.condition, u.error) == ("flow", command, cond, None)


def test_a_condition_the_robot_cannot_check(rep):
    u = classify("If it rains", rep)
    assert u.kind == "flow" and u.condition is None and "'it rains'" in u.error
    assert "the door is open / closed" in u.error  # the kinds it can check are listed
    assert parse_condition("it rains") is None
    assert parse_condition("the door is open") == Condition("door_open", "door", False,
                                                            "the door is open")


@pytest.mark.parametrize("text, activity, params", [
    ("say hi Kevin", "say", {"text": "hi Kevin"}),
    ("Say thank you for visiting", "say", {"text": "thank you for visiting"}),
    ("say 'Where is Kevin?'", "say", {"text": "Where is Kevin?"}),
    ("go to the door", "go to", {"location": "door"}),
    ("Go to the qrios", "go to", {"location": "QRIOs"}),
    ("go to lab center", "go to", {"location": "lab center"}),
    ("go to 3.5, 2", "go to", {"location": [3.5, 2.0]}),
    ("go to (-1 4)", "go to", {"location": [-1.0, 4.0]}),
    ("ask Kevin to talk about the QRIOs", "ask", {"person": "Kevin",
                                                  "text": "talk about the QRIOs"}),
    ("ask paul where the keys are", "ask", {"person": "Paul", "text": "where the keys are"}),
    ("follow Kevin", "follow", {"person": "Kevin"}),
    ("pick up the box", "pick up", {"object": "box"}),
    ("Sound the alert", "sound the alert", {}),
    ("talk about the robots", "talk about the robots", {}),
])
def test_activities_with_parameters(rep, text, activity, params):
    u = classify(text, rep, LAB)
    assert (u.kind, u.activity, u.params, u.error) == ("activity", activity, params, None)


@pytest.mark.parametrize("text, error", [
    ("say", "what shall I say"),
    ("go to", "where shall I go"),
    ("go to the kitchen", "I do not know a place called 'the kitchen'"),
    ("ask Kevin", "whom shall I ask"),
    ("follow", "whom shall I follow"),
])
def test_behaviors_missing_a_parameter(rep, text, error):
    u = classify(text, rep, LAB)
    assert u.kind == "activity" and error in u.error


def test_unrecognised_and_empty(rep):
    assert classify("Drive around the lab", rep).kind == "unrecognised"
    # a stored activity's label followed by more words is another activity
    assert classify("sound the alert loudly", rep).kind == "unrecognised"
    # ... unless the words are a count
    assert classify("sound the alert twice", rep).count == 2
    assert classify("  ?! ", rep).kind == "empty"
    # "say thank you ..." is the say behavior, not the end of training
    assert classify("say thank you", rep).activity == "say"


class Known:
    """A lexicon that knows the stored labels of the paper's examples."""

    def __init__(self, rep, extra):
        self.rep, self.extra = rep, {e.casefold(): e for e in extra}

    def exact(self, text):
        from reasoning.repertoire import Match
        hit = self.extra.get(" ".join(text.casefold().split()))
        return Match(hit, "task", 1.0) if hit else self.rep.exact(text)

    def prefix(self, text):
        return self.rep.prefix(text)


def _shape(text, lexicon):
    it = interpret(text, lexicon, LAB)
    assert not it.refusal and not it.ambiguous, (it.refusal, it.ambiguous)
    return [u.command or u.activity or u.text for u in it.commands]


def test_commands_of_the_paper_section_va(rep):
    lex = Known(rep, ["look for Paul", "do a dance", "charge batteries", "sing a song"])
    assert _shape("If you see Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' "
                  "before looking for Paul", lex) == [
        "if", "say", "otherwise", "say", "before", "look for Paul"]
    assert _shape("While Kevin is around, do a dance. After that charge batteries",
                  lex) == ["while", "do a dance", "after_that", "charge batteries"]
    assert _shape("Meanwhile if you see Paul, sing a song", lex) == ["meanwhile",
                                                                     "sing a song"]
    # one quotation is one argument, wherever its full stop is
    it = interpret("say 'hello. goodbye'", lex, LAB)
    assert [u.params for u in it.commands] == [{"text": "hello. goodbye"}]
    # "before" that ends nothing known stays in the words said
    it = interpret("say I come before noon", lex, LAB)
    assert [u.params for u in it.commands] == [{"text": "I come before noon"}]
    assert _shape("Let's make a to-do list called chores", lex) == ["todolist"]


@pytest.mark.parametrize("text, n", [("Two", 2), ("2", 2), ("twice", 2), ("three times", 3),
                                     ("5 tries", 5), ("once", 1), ("lots", None), ("0", None),
                                     ("two three", None)])
def test_numbers(text, n):
    assert parse_number(text) == n


def test_labels_and_places():
    assert task_label("Drive around the lab") == "drive around the lab"
    assert task_label("Give the QRIO tour") == "give the QRIO tour"
    assert task_label("QRIO dance") == "QRIO dance"
    assert tidy('  "Is that understood?" ') == "Is that understood"
    assert ground_label("the Lab Center", LAB) == "lab center"
    assert ground_label("the garden", LAB) is None
    assert ground_label("the garden", None) == "garden"
    assert nearest_label([9.1, 3.0], LAB) == "QRIOs"
    assert nearest_label([1.5, 1.4], LAB) == "door"
    assert nearest_label([5.2, 9.0], LAB) == "AIBOs"
