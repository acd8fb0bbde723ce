"""The dialog beyond the seed's transcripts: nesting, verification, helpers, refusals, modes.

Real store on disk (the ``kb`` fixture); each test teaches through :class:`Teacher`, which
applies every turn's saves and deletes to the KB as the service does.
"""

from __future__ import annotations

import random

import pytest

from kb import examples
from kb.structures import Condition
from ontology.errors import ValidationError
from reasoning.dialog import Session
from tests.reasoning.test_dialog_transcripts import AIBO, FIG6, FIG11, LAB, Teacher

OK = "Ok."


@pytest.fixture
def t(kb):
    return Teacher(kb)


def teach(t: Teacher, label: str, *lines: str) -> None:
    """A small task taught in dialog-only mode and ended with "Thank you"."""
    t.new_session()
    assert t.reply(f"When I say {label}") == "Ok, let's begin."
    for line in lines:
        assert t.reply(line) == OK, line
    assert t.reply("Thank you") == "Task training is complete. Thank you."


def links(task) -> dict:
    return {i.id: (i.kind, i.activity or (i.condition.text if i.condition else None),
                   i.on_success, i.on_failure, [c.text for c in i.permanent])
            for i in task.items}


# --------------------------------------------------------------------------- flow nesting


def test_if_inside_while_inside_if(t, kb):
    t.new_session()
    t.say("When I say nest")
    for line in ("If you see Kevin", "While Kevin is here", "If Paul is there", "say hi both",
                 "Otherwise", "say hi Kevin", "After that", "say bye", "Otherwise",
                 "say where is everyone"):
        assert t.reply(line) == OK, line
    assert t.reply("Thank you") == "Task training is complete. Thank you."
    task = kb.load("nest")
    assert [i.id for i in task.items] == ["1", "2", "3", "4", "5", "6", "7"]
    got = links(task)
    assert got["1"] == ("if", "you see Kevin", "2", "7", [])
    assert got["2"] == ("while", "Kevin is here", "3", "6", [])
    assert got["3"] == ("if", "Paul is there", "4", "5", ["Kevin is here"])
    assert got["4"] == ("activity", "say", "2", None, ["Kevin is here"])
    assert got["5"] == ("activity", "say", "2", None, ["Kevin is here"])
    assert got["6"] == ("activity", "say", None, None, [])
    assert got["7"] == ("activity", "say", None, None, [])
    assert task.item("7").params == {"text": "where is everyone"}


def test_nested_whiles_stack_their_permanent_preconditions(t, kb):
    teach(t, "wait twice", "While Kevin is here", "While you see Paul", "say hello",
          "After that", "say Paul left", "After that", "say Kevin left")
    task = kb.load("wait twice")
    assert [c.text for c in task.item("3").permanent] == ["Kevin is here", "you see Paul"]
    assert task.item("3").on_success == "2"          # inner loop back
    assert task.item("2").on_failure == "4"          # inner "After that"
    assert [c.text for c in task.item("4").permanent] == ["Kevin is here"]
    assert task.item("4").on_success == "1"          # outer loop back
    assert task.item("1").on_failure == "5" and task.item("5").permanent == []


def test_paper_section_va_sentences_with_several_commands(t, kb):
    for label, line in (("looking for Paul", "say Paul where are you"),
                        ("do a dance", "say la la la"), ("charge batteries", "go to the door"),
                        ("sing a song", "say do re mi")):
        teach(t, label, line)
    t.new_session()
    t.say("When I say greet")
    assert t.say("If you see Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' before "
                 "looking for Paul") == [OK]
    assert t.say("While Kevin is around, do a dance. After that charge batteries") == [OK]
    assert t.reply("Meanwhile if you see Paul, sing a song") == \
        "Ok. When I'm finished with that shall I resume greet?"
    assert t.reply("No") == OK
    task = kb.load("greet")
    got = links(task)
    assert got["1"] == ("if", "you see Kevin", "2", "3", [])
    assert task.item("2").params == {"text": "Hi Kevin"}
    assert task.item("3").params == {"text": "Where is Kevin?"}
    assert got["2"][2] == got["3"][2] == "4" and got["4"][1] == "looking for Paul"
    assert got["5"] == ("while", "Kevin is around", "6", "7", [])
    assert got["6"] == ("activity", "do a dance", "5", None, ["Kevin is around"])
    assert got["7"][1] == "charge batteries"
    assert [(c.event.subject, c.activity, c.resume) for c in task.contingencies] == \
        [("Paul", "sing a song", False)]


def test_exit_task_and_fail_end_their_branch(t, kb):
    teach(t, "check door", "If you see Kevin", "Exit task", "Otherwise", "The task has failed",
          "before")
    got = links(kb.load("check door"))
    assert got["2"][0] == "exit" and got["3"][0] == "fail"
    assert got["2"][2:4] == (None, None) and got["3"][2:4] == (None, None)


# --------------------------------------------------------------------------- verification


def test_is_that_understood_no_restarts_and_forgets_the_draft(t, kb):
    t.new_session()
    t.say("When I say wave")
    t.say("say hello")
    assert kb.exists("wave")  # stored as it is taught
    assert t.reply("Is that understood?") == "Yes. You said say hello. Is this correct?"
    assert t.reply("No") == "Ok, let's start again. Please teach me wave from the beginning."
    assert not kb.exists("wave") and t.turn.deletes == ["wave"]
    assert t.turn.training == "wave"
    t.say("say goodbye")
    assert t.reply("Is that understood?") == "Yes. You said say goodbye. Is this correct?"
    assert t.reply("Yes") == "Task training is complete. Thank you."
    assert kb.load("wave").items[0].params == {"text": "goodbye"}


def test_restart_of_a_retrained_task_puts_the_old_one_back(t, kb):
    kb.save(examples.sound_the_alert())
    t.new_session()
    ask = t.reply("When I say sound the alert")
    # who taught it is the stored provenance; the embedded KB's own agent ("local", nobody
    # said who) is no one to name
    assert ask == "I already know sound the alert. Shall I replace it?"
    assert t.turn.saves == [] and t.turn.training is None  # nothing happens before the answer
    assert t.reply("Yes") == "Ok, let's begin."
    t.say("say everybody out")
    assert kb.load("sound the alert").items[0].params == {"text": "everybody out"}
    t.say("Is that understood?")
    t.say("No")
    assert kb.load("sound the alert") == examples.sound_the_alert()


def test_unspecified_otherwise_cases_are_asked_after_yes(t, kb):
    t.new_session()
    t.say("When I say greet visitors")
    for line in ("If you see Kevin", "say hi Kevin", "before", "If Paul is not here",
                 "say where is Paul", "before", "say welcome"):
        assert t.reply(line) == OK
    t.say("Is that understood?")
    assert t.reply("Yes") == "What shall I do if you do not see Kevin?"
    assert t.reply("say hello stranger") == "Ok. What shall I do if Paul is here?"
    assert t.reply("Nothing") == "Task training is complete. Thank you."
    task = kb.load("greet visitors")
    got = links(task)
    # the answer sits on the False branch and rejoins where the if's branches met
    assert got["1"][3] == "6" and task.item("6").params == {"text": "hello stranger"}
    assert got["6"][2] == "3" and got["2"][2] == "3"
    assert got["3"][3] == "5"  # "Nothing": skip to the join
    assert t.turn.mode == "execution"


def test_otherwise_question_inside_a_loop_rejoins_the_loop(t, kb):
    t.new_session()
    t.say("When I say guard")
    for line in ("While Kevin is not here", "If you see someone", "say stop"):
        t.say(line)
    t.say("Is that understood?")
    assert t.reply("Yes") == "What shall I do if you do not see someone?"
    assert t.reply("The task has failed") == "Task training is complete. Thank you."
    task = kb.load("guard")
    assert task.item("2").on_failure == "4" and task.item("4").kind == "fail"
    assert [c.text for c in task.item("4").permanent] == ["Kevin is not here"]
    assert task.item("3").on_success == "1"


def test_thank_you_keeps_an_unspecified_otherwise_as_is(t, kb):
    teach(t, "maybe greet", "If you see Kevin", "say hi Kevin")
    item = kb.load("maybe greet").item("1")
    assert item.on_failure is None  # the False branch ends the task


def test_otherwise_answer_taught_on_the_fly(t, kb):
    t.new_session()
    t.say("When I say welcome")
    t.say("If you see Kevin")
    t.say("say hi Kevin")
    t.say("Is that understood?")
    assert t.reply("Yes") == "What shall I do if you do not see Kevin?"
    assert t.reply("Look for Kevin") == \
        "I don't understand. Did you want to teach me Look for Kevin?"
    assert t.reply("Yes") == "Ok, please begin teaching me Look for Kevin."
    t.say("go to the AIBOs")
    assert t.reply("Thank you") == "Thank you. Let's continue training welcome. " \
                                   "Task training is complete. Thank you."
    assert kb.load("welcome").item("1").on_failure == "3"
    assert kb.load("welcome").item("3").activity == "look for Kevin"


# --------------------------------------------------------------------------- helpers


def test_what_did_you_say_and_can_you_repeat_that(t):
    t.transcript(FIG6[:1])
    assert t.reply("What did you say?") == "Ok, let's begin."
    assert t.reply("Can you repeat that?") == "Ok, let's begin."
    t.say("If Kevin is here")
    assert t.reply("what did you say") == OK


def test_where_was_i_with_one_or_no_items(t):
    t.new_session()
    t.say("When I say tidy")
    assert t.reply("Where was I?") == \
        "You have not told me anything for tidy yet. What shall I do first?"
    t.say("go to the lab center")
    assert t.reply("Where was I?") == \
        "You previously said go to the lab center. What shall I do next?"


def test_describe_in_both_modes_and_for_unknown_labels(t, kb):
    t.transcript(FIG6)
    assert t.reply("Describe sound the alert").startswith("You said if you see Kevin")
    t.new_session()
    t.say("When I say patrol")
    assert t.reply("Describe patrol") == "You have not taught me anything for patrol yet."
    t.say("say hello")
    assert t.reply("Describe patrol") == "You said say hello."
    assert t.reply("Describe make coffee") == "I do not know make coffee."
    assert t.reply("Describe sound the alrt") == \
        "I do not know sound the alrt. Did you mean sound the alert?"


# --------------------------------------------------------------------------- unrecognised


def test_unrecognised_in_execution_mode(t):
    assert t.reply("Make me a sandwich") == "I did not understand. Could you please repeat that?"
    assert t.turn.mode == "execution" and t.turn.saves == []


def test_unrecognised_near_a_label_asks_did_you_mean(t, kb):
    t.transcript(FIG6)
    t.new_session()
    t.say("When I say patrol")
    assert t.reply("sound the alerts") == "I don't understand. Did you mean sound the alert?"
    assert t.reply("Yes") == OK
    assert kb.load("patrol").items[0].activity == "sound the alert"
    assert t.reply("ring the bell") == "I don't understand. Did you want to teach me ring the bell?"
    assert t.reply("No") == "Ok. Please say it another way."
    assert len(kb.load("patrol").items) == 1


def test_on_the_fly_nests_to_any_depth(t, kb):
    t.new_session()
    t.say("When I say level one")
    for depth in ("level two", "level three", "level four"):
        assert t.reply(depth).endswith(f"Did you want to teach me {depth}?")
        assert t.reply("Yes") == f"Ok, please begin teaching me {depth}."
    assert t.turn.training == "level four"
    t.say("say deep down")
    for parent in ("level three", "level two", "level one"):
        assert t.reply("Thank you") == f"Thank you. Let's continue training {parent}."
    assert t.reply("Thank you") == "Task training is complete. Thank you."
    for label, first in (("level one", "level two"), ("level two", "level three"),
                         ("level three", "level four"), ("level four", "say")):
        assert kb.load(label).items[0].activity == first


def test_a_todolist_item_taught_on_the_fly(t, kb):
    t.new_session()
    t.say("Let's make a to-do list called chores")
    assert t.reply("water the plants").endswith("Did you want to teach me water the plants?")
    t.say("Yes")
    t.say("go to the office")
    assert t.reply("Thank you") == "Thank you. Let's continue training chores."
    t.say("say all done")
    assert t.reply("Thank you") == "To-do list training is complete. Thank you."
    todo = kb.load("chores")
    assert [(i.activity, i.params) for i in todo.items] == \
        [("water the plants", {}), ("say", {"text": "all done"})]
    assert todo.max_num_tries == 1


def test_a_task_calls_a_todolist_and_a_contingency_taught_on_the_fly(t, kb):
    t.transcript(FIG11)
    t.transcript(AIBO)
    t.new_session()
    t.say("Let's make a to-do list called tours")
    t.say("give the QRIO tour")
    t.say("Give the AIBO tour")
    t.say("Is that understood?")
    t.say("Yes")
    assert t.reply("three times") == "Ok. To-do list training is complete. Thank you."
    t.new_session()
    t.say("When I say show around")
    t.say("tours")
    t.say("Meanwhile if you see Paul")
    assert t.reply("wave at Paul").endswith("Did you want to teach me wave at Paul?")
    t.say("Yes")
    t.say("say hi Paul")
    assert t.reply("Thank you") == ("Thank you. Let's continue training show around. Ok. When "
                                    "I'm finished with that shall I resume show around?")
    assert t.reply("yes") == OK
    task = kb.load("show around")
    assert task.items[0].activity == "tours" and kb.load("tours").max_num_tries == 3
    assert task.contingencies[0].activity == "wave at Paul" and task.contingencies[0].resume


# --------------------------------------------------------------------------- refusals


@pytest.mark.parametrize("line, says", [
    ("Otherwise", "I cannot do that: there is no if to add an otherwise to."),
    ("If the moon is blue", "I do not know how to check 'the moon is blue'. I can check: you see"),
    ("If you see Kevin, say hi. Otherwise say", "Sorry, what shall I say?"),
    ("say", "Sorry, what shall I say?"),
    ("go to the kitchen", "Sorry, I do not know a place called 'the kitchen'."),
    ("Come here", "I do not know where you are standing yet. Show me where you are"),
])
def test_refusals_change_nothing(t, kb, line, says):
    t.new_session()
    t.say("Let me show you what to do when I say errand")
    t.say("say hello")
    before = kb.load("errand")
    reply = t.reply(line)
    assert reply.startswith(says), reply
    assert kb.load("errand") == before and t.turn.saves == []
    assert t.reply("Where was I?") == "You previously said say hello. What shall I do next?"


def test_an_utterance_is_all_or_nothing(t, kb):
    t.new_session()
    t.say("When I say errand")
    t.say("say hello")
    assert t.reply("say one. say two. Otherwise").startswith("I cannot do that")
    assert len(kb.load("errand").items) == 1


def test_come_here_needs_the_observation_mode(t):
    t.new_session()
    t.say("When I say fetch")
    assert t.reply("Come here", "door").startswith("I am not following you")


def test_flow_and_answers_outside_training(t):
    assert t.reply("If you see Kevin").startswith("We are not training anything right now.")
    assert t.reply("Yes") == "I have not asked you anything."
    assert t.reply("Where was I?") == "We are not training anything right now."
    assert t.reply("Thank you") == "You are welcome."


def test_execution_mode_acknowledges_known_activities(t):
    t.transcript(FIG6)
    assert t.reply("Sound the alert") == "Ok, I will sound the alert."
    assert t.turn.run == {"activity": "sound the alert", "params": {}}
    assert t.reply("go to the QRIOs") == "Ok, I will go to the QRIOs."
    assert t.turn.run == {"activity": "go to", "params": {"location": "QRIOs"}}
    assert t.reply("come here", [5.0, 9.0]) == "Ok, I will go to the AIBOs."


def test_names_that_are_taken(t, kb):
    kb.save(examples.talk_about_the_robots())
    assert t.reply("When I say talk about the robots") == \
        "talk about the robots is already a to-do list. Please choose another name."
    assert t.reply("When I say say") == "say is one of my behaviors. Please choose another name."
    t.say("When I say job")
    assert t.reply("When I say other job").startswith("We are still training job.")


def test_questions_insist_on_their_answer(t):
    t.transcript(FIG6)
    t.new_session()
    t.say("When I say patrol")
    t.say("Meanwhile if you see someone")
    assert t.reply("Thank you").startswith("First tell me what to do when you see someone")
    t.say("sound the alert")
    assert t.reply("say hi").startswith("Please answer yes or no")
    t.new_session()
    t.say("Let's make a to-do list called errands")
    t.say("sound the alert")
    t.say("Is that understood?")
    t.say("Yes")
    assert t.reply("lots").startswith("Please tell me a number.")
    assert t.reply("2") == "Ok. To-do list training is complete. Thank you."


def test_bad_teacher_position_is_a_validation_error_and_changes_nothing(kb):
    s = Session(kb, LAB)
    s.hear("Let me show you what to do when I say errand")
    for bad in ("kitchen", [1.0], [1.0, float("nan")], {"x": 1}, ""):
        with pytest.raises(ValidationError, match="teacher_at"):
            s.hear("Come here", bad)
    assert s.hear("Where was I?").replies[0].startswith("You have not told me anything")
    with pytest.raises(ValidationError, match="text"):
        s.hear(42)
    with pytest.raises(ValidationError, match="text"):
        s.hear("x" * 5000)
    assert s.hear("   ").replies == ["I did not hear anything."]


def test_without_a_map_places_are_taken_as_said(kb):
    s = Session(kb, None)
    s.hear("Let me show you what to do when I say errand")
    turn = s.hear("go to the kitchen")
    assert turn.saves[-1].items[0].params == {"location": "kitchen"}
    with pytest.raises(ValidationError, match="no map"):
        s.hear("Come here", [1.0, 2.0])
    turn = s.hear("Come here", "garden")
    assert turn.saves[-1].items[1].params == {"location": "garden"}


def test_arbitrary_text_never_crashes(kb):
    """Seeded random utterances from the keyphrase vocabulary and noise: every reply is a
    list of strings and the stored task is always a valid structure."""
    from kb.structures import Task
    words = ("if while otherwise before after that meanwhile yes no thank you is understood "
             "when i say let me show you what to do let's make a to-do list called describe "
             "where was i come here say go to ask kevin follow paul the door QRIOs exit task "
             "has failed two you see someone is not here ' \" , . ? !").split()
    rng = random.Random(1234)
    s = Session(kb, LAB)
    for n in range(400):
        text = " ".join(rng.choice(words) for _ in range(rng.randint(1, 9)))
        turn = s.hear(text, rng.choice([None, "door", [3.0, 4.0]]))
        assert turn.replies and all(isinstance(r, str) and r for r in turn.replies)
        assert turn.mode in ("training", "execution")
        for structure in turn.saves:
            kb.save(structure)
            if isinstance(structure, Task):
                Task.from_dict(structure.to_dict())  # links all point at items
    alphabet = "abcdefghij KLMNOP'\"‘’“”.,;:?!-0123456789éß\t\n\u200b"
    for n in range(300):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40)))
        turn = s.hear(text)
        assert turn.replies and all(isinstance(r, str) and r for r in turn.replies)
        for structure in turn.saves:
            kb.save(structure)


def test_conditions_from_the_paper(t, kb):
    teach(t, "watch", "If Kevin is around", "say a", "before", "While you do not see Paul",
          "say b")
    task = kb.load("watch")
    assert task.item("1").condition == Condition("present", "Kevin", False, "Kevin is around")
    assert task.item("3").condition == Condition("sees", "Paul", True, "you do not see Paul")


def test_todolist_readback_no_restarts(t, kb):
    t.new_session()
    t.say("Let's make a to-do list called errands")
    t.say("say one")
    assert t.reply("Is that understood?") == "Yes. You said say one. Is this correct?"
    assert t.reply("No") == "Ok, let's start again. Please teach me errands from the beginning."
    assert not kb.exists("errands")
    t.say("say two")
    t.say("Thank you")
    assert [i.params for i in kb.load("errands").items] == [{"text": "two"}]


def test_the_teacher_position_is_remembered(t, kb):
    t.new_session()
    t.say("Let me show you what to do when I say errand")
    assert t.reply("Otherwise", [9.0, 3.0]).startswith("I cannot do that")  # refused ...
    assert t.reply("Come here") == "Ok, the QRIOs."  # ... but the robot saw where the teacher went
    assert kb.load("errand").items[0].params == {"location": "QRIOs"}


def test_overlong_names_are_refused(t, kb):
    assert t.reply("When I say " + "very " * 60 + "long").startswith("Sorry, that name is too long")
    assert t.turn.mode == "execution"
    t.new_session()
    t.say("When I say short")
    assert t.reply("do " + "many " * 60 + "things").startswith("I don't understand")
    assert t.reply("Yes").startswith("Sorry, that name is too long")
    assert t.turn.training == "short"


def test_where_was_i_while_a_question_is_open(t):
    t.transcript(FIG6)
    t.new_session()
    t.say("When I say patrol")
    t.say("go to the door")
    t.say("Meanwhile if you see someone")
    assert t.reply("Where was I?") == ("You previously said go to the door. What shall I do "
                                       "when you see someone?")
    t.say("sound the alert")
    assert t.reply("Where was I?") == ("You previously said go to the door. When I'm finished "
                                       "with sound the alert, shall I resume patrol?")
    assert t.reply("Yes") == OK


# ---------------------------------------------------------------- versions (issue 15 item 6)
def _teach(kb, session, *lines):
    from reasoning.dialog import apply_turn
    for line in lines:
        apply_turn(kb, session.hear(line))


def _items(structure):
    return [(i.activity, i.params) for i in structure.items]


def test_a_task_has_one_version_per_time_it_was_taught(kb):
    """Drafts are stored after every utterance, but only a new teaching keeps the version it
    replaces: two teachings of four and two sentences are two versions, the first one what
    the first teaching ended with."""
    session = Session(kb, LAB)
    _teach(kb, session, "When I say greet", "say hello", "say how are you", "go to the door",
           "Thank you")
    assert [v.reason for v in kb.versions("greet")] == ["current"]
    first = kb.load("greet")
    _teach(kb, session, "When I say greet", "yes", "say hi", "Thank you")
    versions = kb.versions("greet")
    assert [(v.number, v.reason) for v in versions] == [(1, "replaced"), (2, "current")]
    assert _items(kb.load_version("greet", 1)) == _items(first)
    assert _items(kb.load("greet")) == [("say", {"text": "hi"})]


def test_no_to_the_readback_keeps_no_draft(kb):
    """"No" puts back what the label held (or forgets a new label): the drafts of the
    refused training leave no version behind."""
    session = Session(kb, LAB)
    _teach(kb, session, "When I say wave", "say hello", "Is that understood?", "No")
    assert not kb.exists("wave")
    with pytest.raises(Exception, match="no stored"):
        kb.versions("wave")
    _teach(kb, session, "say bye", "Thank you")
    _teach(kb, session, "When I say wave", "yes", "say hi", "say ho", "Is that understood?",
           "No", "Thank you")
    assert [v.reason for v in kb.versions("wave")] == ["replaced", "current"]
    assert _items(kb.load("wave")) == _items(kb.load_version("wave", 1))
