"""Whole dialogs in a teacher's own words, run on the simulated robot and checked by what it
says and where it goes (seed 000 sections V and VII; the wording is not the paper's)."""

from __future__ import annotations

from kb import examples
from reasoning.dialog import Session, apply_turn
from sim.runner import run
from sim.worlds.lab import SCENARIO

LAB = SCENARIO["locations"]


class Teacher:
    def __init__(self, kb):
        self.kb, self.session = kb, Session(kb, LAB)

    def __call__(self, text, at=None):
        turn = self.session.hear(text, at)
        apply_turn(self.kb, turn)
        self.turn = turn
        return turn.replies[0] if len(turn.replies) == 1 else turn.replies


def said_and_went(result):
    says = [e["text"] for e in result.transcript if e["event"] == "say"]
    gotos = [e["location"] for e in result.transcript if e["event"] == "goto"]
    return says, gotos


def test_a_helper_named_with_a_behavior_verb_is_trained_on_the_fly(kb):
    t = Teacher(kb)
    assert t("Let's learn to guard the lab") == "Ok, let's begin."
    assert t("Check both corners") == ("I don't understand. Did you want to teach me Check "
                                       "both corners?")
    assert t.turn.saves == []  # nothing applied while the offer is open
    assert t("Yes") == "Ok, please begin teaching me Check both corners."
    assert t("Come here", [9.1, 3.0]) == "Ok, the QRIOs."
    assert t("come over here", "AIBOs") == "Ok, the AIBOs."
    assert t("that's all") == "Thank you. Let's continue training guard the lab."
    assert t("then say all clear") == "Ok."
    assert t("Thank you") == "Task training is complete. Thank you."
    assert [i.activity for i in kb.load("guard the lab").items] == ["check both corners", "say"]
    says, gotos = said_and_went(run(kb, "guard the lab", "lab", max_time=120))
    assert gotos == ["QRIOs", "AIBOs"] and says == ["all clear"]


def test_one_utterance_with_first_next_finally_and_before_with_a_gerund(kb):
    kb.save(examples.sound_the_alert())
    t = Teacher(kb)
    assert t("I'll teach you how to open up") == "Ok, let's begin."
    assert t("First go to the door, next say 'good morning' and finally go to the lab "
             "center") == "Ok."
    assert t("If you see Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' before "
             "sounding the alert") == "Ok."
    assert t("Thank you") == "Task training is complete. Thank you."
    text = t("Describe open up")
    assert text.startswith("You said go to the door. Say good morning. Go to the lab center. "
                           "If you see Kevin, say Hi Kevin. Otherwise, say Where is Kevin?")
    assert "sound the alert" in text
    # nobody in the lab: the false branch, then the stored "sound the alert" (its own false
    # branch: intruder alert)
    says, gotos = said_and_went(run(kb, "open up", "lab", max_time=120))
    assert gotos == ["door", "lab center"]
    assert says == ["good morning", "Where is Kevin?", "intruder alert"]


def test_an_unknown_in_the_middle_applies_all_or_nothing(kb):
    t = Teacher(kb)
    t("When I say close up")
    reply = t("say 'bye' then lock the office and then go to the door")
    assert reply == "I don't understand. Did you want to teach me lock the office?"
    assert not kb.exists("close up")  # neither "say bye" nor "go to the door" yet
    t("Yes")  # "say bye" is applied, "lock the office" opens
    t("say locking")
    assert t("Thank you") == "Thank you. Let's continue training close up."
    t("Thank you")
    task = kb.load("close up")
    assert [(i.activity, i.params) for i in task.items] == [
        ("say", {"text": "bye"}), ("lock the office", {}), ("go to", {"location": "door"})]


def test_a_new_instruction_declines_an_offer_and_corrections_replace(kb):
    t = Teacher(kb)
    t("When I say greet")
    assert t("Wave at people").startswith("I don't understand. Did you want to teach me")
    # not an answer: the offer is dropped and the compound utterance applied whole
    assert t("If you see Kevin, say hi Kevin. Otherwise, say hello") == "Ok."
    assert t("no, I meant say hello there") == "Ok."
    t("Thank you")
    items = kb.load("greet").items
    assert [i.params.get("text") for i in items if i.kind == "activity"] == [
        "hi Kevin", "hello there"]


def test_replacing_a_stored_task_asks_first(kb):
    t = Teacher(kb)
    t("When I say greet")
    t("say hi")
    t("Thank you")
    ask = t("When I say greet")
    assert ask.startswith("I already know greet") and ask.endswith("Shall I replace it?")
    assert t("No") == "Ok, I keep the one I know. Please choose another name."
    assert t.turn.training is None
    assert t("When I say greet") == ask
    assert t("Yes") == "Ok, let's begin."
    t("say hello")
    t("Thank you")
    assert kb.load("greet").items[0].params == {"text": "hello"}
    assert len(kb.versions("greet")) == 2  # the first one is kept in the history


def test_help_and_not_understood(kb):
    t = Teacher(kb)
    assert t("help").startswith("You can ask me to do anything I know")
    assert "'Let's learn to patrol the lab'" in t("what can I say?")
    assert t("xyzzy plugh") == "I did not understand. Could you please repeat that?"
    assert t("describe patrol the lab") == "I do not know patrol the lab."
    assert t("come hre") == "I did not understand. Did you mean something like: come here?"
