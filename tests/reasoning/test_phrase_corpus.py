"""The phrase corpus: teaching utterances in many people's wording, each with the commands it
must produce (seed 000 Tables I and II, section V; ``docs/dialog.md`` has the grammar).

Each entry is (utterance, shape). A shape lists the commands in order:
``teach:T`` / ``observe:T`` / ``todolist:T`` / ``describe:T`` (openers and describe), a special
command's name (``yes``, ``thanks``, ...), a flow command (``if:C``, ``while:C``,
``meanwhile:C`` with the condition as ``predicate subject [not] [@zone]``, ``otherwise``,
``before``, ``after_that``, ``exit``, ``fail``), an activity ``label:arguments`` (``xN`` when
repeated), ``new:WORDS`` for words offered as a new task, ``correct>...`` for a correction,
``?`` for an utterance the robot asks about, ``!`` for one it refuses.
"""

from __future__ import annotations

import pytest

from kb import KnowledgeBase, examples
from kb.structures import Task, TaskItem
from reasoning.dialog import Session
from reasoning.utterance import interpret
from sim.worlds.lab import SCENARIO

LAB = SCENARIO["locations"]
STORED = ["look for Paul", "do a dance", "charge batteries", "sing a song", "drive around the lab"]


@pytest.fixture(scope="module")
def lexicon(tmp_path_factory):
    with KnowledgeBase.open(tmp_path_factory.mktemp("corpus") / "kb") as kb:
        kb.save(examples.sound_the_alert())
        kb.save(examples.talk_about_the_robots())
        kb.save(examples.set_the_table())
        for label in STORED:
            kb.save(Task(label, [TaskItem("1", activity="say", params={"text": label})], "1"))
        yield Session(kb, LAB)


def shape(text, lexicon) -> list[str]:
    it = interpret(text, lexicon, LAB)
    if it.refusal:
        return ["!"]
    if it.ambiguous:
        return ["?"]
    return [_one(u) for u in it.commands]


def _cond(c) -> str:
    out = f"{c.predicate} {c.subject}"
    if c.negated:
        out += " not"
    if c.zone:
        out += f" @{c.zone}"
    return out


def _one(u) -> str:
    if u.kind == "unrecognised":
        return f"new:{u.text}"
    if u.kind == "activity":
        args = ",".join(str(v) for v in u.params.values())
        out = f"{u.activity}:{args}" if args else u.activity
        return out + (f" x{u.count}" if u.count > 1 else "")
    if u.command == "correct":
        return "correct>" + "|".join(_one(i) for i in u.inner)
    if u.command in ("teach", "teach_observe", "todolist", "describe"):
        name = {"teach_observe": "observe"}.get(u.command, u.command)
        return f"{name}:{u.label}"
    if u.kind == "flow" and u.condition is not None:
        return f"{u.command}:{_cond(u.condition)}"
    if u.kind == "flow" and u.error:
        return "!"
    return u.command


CORPUS = [
    # ---------------------------------------------------------------- openers (section V-A/B)
    ("When I say sound the alarm", ["teach:sound the alarm"]),
    ("when i say greet the visitor", ["teach:greet the visitor"]),
    ("Let me show you what to do when I say patrol the lab", ["observe:patrol the lab"]),
    ("Let me show you what I do when I say fetch", ["observe:fetch"]),
    ("I'll show you what to do when I say tidy up", ["observe:tidy up"]),
    ("Let's learn to patrol the lab", ["observe:patrol the lab"]),
    ("Let us learn how to water the plants", ["observe:water the plants"]),
    ("lets learn to wave", ["observe:wave"]),
    ("I'll teach you how to clean up", ["observe:clean up"]),
    ("I will teach you to make coffee", ["observe:make coffee"]),
    ("I want to teach you how to guard the door", ["observe:guard the door"]),
    ("Let me teach you how to greet guests", ["observe:greet guests"]),
    ("I'd like to teach you to sort the mail", ["observe:sort the mail"]),
    ("I'm going to teach you how to close up", ["observe:close up"]),
    ("Here's how to welcome people", ["observe:welcome people"]),
    ("Ok, let's learn to dance", ["observe:dance"]),
    ("So, when I say wake up", ["teach:wake up"]),
    ("When I say 'good night'", ["teach:good night"]),
    ("Let's make a to-do list called chores", ["todolist:chores"]),
    ("Let's make a todolist named errands", ["todolist:errands"]),
    ("let us make a to do list called the morning round", ["todolist:the morning round"]),
    ("Make a list called shopping", ["todolist:shopping"]),
    ("Please make a checklist called closing time", ["todolist:closing time"]),
    # ---------------------------------------------------------------- answers and closers
    ("Yes", ["yes"]), ("yeah", ["yes"]), ("yes please", ["yes"]), ("Sure", ["yes"]),
    ("that's right", ["yes"]), ("Correct.", ["yes"]), ("of course", ["yes"]),
    ("No", ["no"]), ("nope", ["no"]), ("no thanks", ["no"]), ("that's wrong", ["no"]),
    ("Thank you", ["thanks"]), ("thanks a lot", ["thanks"]), ("That's all", ["thanks"]),
    ("we're done", ["thanks"]), ("I'm done", ["thanks"]), ("that is it", ["thanks"]),
    ("Is that understood?", ["understood"]), ("do you understand?", ["understood"]),
    ("Got that?", ["understood"]), ("is that clear", ["understood"]),
    ("does that make sense?", ["understood"]),
    # ---------------------------------------------------------------- Table II helpers
    ("Describe patrol the lab", ["describe:patrol the lab"]),
    ("please describe sound the alert", ["describe:sound the alert"]),
    ("Tell me about talk about the robots", ["describe:talk about the robots"]),
    ("What did you say?", ["repeat"]), ("Can you repeat that?", ["repeat"]),
    ("could you say that again", ["repeat"]), ("pardon?", ["repeat"]),
    ("Where was I?", ["where"]), ("where were we", ["where"]),
    ("what have I taught you so far", ["where"]),
    ("help", ["help"]), ("What can I say?", ["help"]), ("what can you do", ["help"]),
    ("Come here", ["come_here"]), ("come over here", ["come_here"]), ("over here", ["come_here"]),
    ("come to me", ["come_here"]), ("please come here", ["come_here"]),
    # ---------------------------------------------------------------- activities and arguments
    ("say hi Kevin", ["say:hi Kevin"]), ("Say 'Hello there!'", ["say:Hello there!"]),
    ('say "Where is Kevin?"', ["say:Where is Kevin?"]),
    ("please say good morning", ["say:good morning"]),
    ("could you say welcome", ["say:welcome"]),
    ("can you please say hello", ["say:hello"]),
    ("say thank you for visiting", ["say:thank you for visiting"]),
    ("go to the door", ["go to:door"]), ("Go to the QRIOs please", ["go to:QRIOs"]),
    ("go to lab center", ["go to:lab center"]), ("go to 3.5, 2", ["go to:[3.5, 2.0]"]),
    ("I want you to go to the AIBOs", ["go to:AIBOs"]),
    ("you should go to the office", ["go to:office"]),
    ("ask Kevin to talk about the QRIOs", ["ask:Kevin,talk about the QRIOs"]),
    ("ask paul where the keys are", ["ask:Paul,where the keys are"]),
    ("follow Kevin", ["follow:Kevin"]), ("pick up the box", ["pick up:box"]),
    ("track the green target", ["track:green target"]),
    ("Sound the alert", ["sound the alert"]), ("talk about the robots", ["talk about the robots"]),
    ("set the table", ["set the table"]), ("Do a dance", ["do a dance"]),
    ("just sound the alert", ["sound the alert"]),
    # ---------------------------------------------------------------- unknown means new
    ("Drive around the lab slowly", ["new:Drive around the lab slowly"]),
    ("Check both corners", ["new:Check both corners"]),
    ("Track the visitors", ["new:Track the visitors"]),
    ("water the plants", ["new:water the plants"]),
    ("follow the visitors around the building", ["new:follow the visitors around the building"]),
    ("sound the alert loudly", ["new:sound the alert loudly"]),
    # what follows "say" is what to say unless all of it is known commands: quote to be sure
    ("say hi then wave goodbye", ["say:hi then wave goodbye"]),
    ("say 'hi' then wave goodbye", ["say:hi", "new:wave goodbye"]),
    # ---------------------------------------------------------------- sequencing
    ("say hi then go to the door", ["say:hi", "go to:door"]),
    ("say hi and then go to the door", ["say:hi", "go to:door"]),
    ("go to the door, then say hello", ["go to:door", "say:hello"]),
    ("Go to the door. Say hello. Go to the AIBOs.", ["go to:door", "say:hello", "go to:AIBOs"]),
    ("go to the door; say hello", ["go to:door", "say:hello"]),
    ("first go to the door, next say hi and finally go to the AIBOs",
     ["go to:door", "say:hi", "go to:AIBOs"]),
    ("First, go to the QRIOs. Then say these are the QRIOs. Finally, go to the door",
     ["go to:QRIOs", "say:these are the QRIOs", "go to:door"]),
    ("go to the door and say hello", ["go to:door", "say:hello"]),
    ("sound the alert and then do a dance", ["sound the alert", "do a dance"]),
    ("go to the door, say hi and then go to the QRIOs",
     ["go to:door", "say:hi", "go to:QRIOs"]),
    ("say salt and pepper", ["say:salt and pepper"]),
    ("say 'hi then bye'", ["say:hi then bye"]),
    ("then go to the door", ["go to:door"]),
    ("next, sound the alert", ["sound the alert"]),
    ("finally say goodbye", ["say:goodbye"]),
    ("and then charge batteries", ["charge batteries"]),
    # ---------------------------------------------------------------- before (Table I)
    ("before", ["before"]),
    ("If you see Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' before looking for Paul",
     ["if:sees Kevin", "say:Hi Kevin", "otherwise", "say:Where is Kevin?", "before",
      "look for Paul"]),
    ("say hi before going to the door", ["say:hi", "before", "go to:door"]),
    ("say 'one moment' before sounding the alert", ["say:one moment", "before",
                                                     "sound the alert"]),
    ("sing a song before charging batteries", ["sing a song", "before", "charge batteries"]),
    ("Before looking for Paul, say 'Where is Kevin?'",
     ["say:Where is Kevin?", "before", "look for Paul"]),
    ("say I come before noon", ["say:I come before noon"]),
    # ---------------------------------------------------------------- if / otherwise
    ("If you see Kevin", ["if:sees Kevin"]),
    ("if you see Kevin say hi", ["if:sees Kevin", "say:hi"]),
    ("If Kevin is there", ["if:present Kevin"]),
    ("if kevin is here, say hello kevin", ["if:present Kevin", "say:hello kevin"]),
    ("If you don't see Paul", ["if:sees Paul not"]),
    ("if you can't see anyone", ["if:sees someone not"]),
    ("If Paul isn't there", ["if:present Paul not"]),
    ("If nobody is here", ["if:present someone not"]),
    ("if someone is around", ["if:present someone"]),
    ("in case you see Paul, say hi Paul", ["if:sees Paul", "say:hi Paul"]),
    ("Otherwise", ["otherwise"]), ("otherwise, say intruder alert",
                                   ["otherwise", "say:intruder alert"]),
    ("else say bye", ["otherwise", "say:bye"]), ("if not, sound the alert",
                                                 ["otherwise", "sound the alert"]),
    ("or else go to the door", ["otherwise", "go to:door"]),
    ("If you see Kevin, say hi. Otherwise, say bye",
     ["if:sees Kevin", "say:hi", "otherwise", "say:bye"]),
    ("if you see Kevin say hi otherwise say bye",
     ["if:sees Kevin", "say:hi", "otherwise", "say:bye"]),
    ("say hi if you see Kevin", ["if:sees Kevin", "say:hi", "before"]),
    ("sound the alert if you see someone", ["if:sees someone", "sound the alert", "before"]),
    ("unless Kevin is here, sound the alert", ["if:present Kevin not", "sound the alert"]),
    ("sound the alert unless you see Kevin", ["if:sees Kevin not", "sound the alert",
                                              "before"]),
    ("if you see Kevin, say hi and go to the door",
     ["if:sees Kevin", "say:hi", "go to:door"]),
    # ---------------------------------------------------------------- world conditions
    ("if the door is open, say close the door", ["if:door_open door", "say:close the door"]),
    ("if the door is closed", ["if:door_open door not"]),
    ("if the door is shut, say it is shut", ["if:door_open door not", "say:it is shut"]),
    ("if the door isn't open", ["if:door_open door not"]),
    ("if the front door is open", ["if:door_open front door"]),
    ("if the cup is on the table", ["if:in_zone cup @table"]),
    ("if the bowl is on the sink, set the table, otherwise say the table is set",
     ["if:in_zone bowl @sink", "set the table", "otherwise", "say:the table is set"]),
    ("if the bowl is not in the sink", ["if:in_zone bowl not @sink"]),
    ("if there are dishes in the sink", ["if:in_zone dishes @sink"]),
    ("if there is a cup on the table", ["if:in_zone cup @table"]),
    ("if there are no dishes in the sink", ["if:in_zone dishes not @sink"]),
    ("if the table is empty, set the table", ["if:in_zone anything not @table",
                                              "set the table"]),
    ("if the sink is not empty", ["if:in_zone anything @sink"]),
    ("if nothing is on the table", ["if:in_zone anything not @table"]),
    ("if the sink has dishes", ["if:in_zone dishes @sink"]),
    ("if you are holding the cup", ["if:holding cup"]),
    ("if you have the box", ["if:holding box"]),
    ("if you are not holding the cup", ["if:holding cup not"]),
    ("if your hand is empty", ["if:holding anything not"]),
    ("if it is raining", ["!"]),
    ("If the moon is blue, say wow", ["!"]),
    ("while it rains, say hi", ["!"]),
    # ---------------------------------------------------------------- loops
    ("While Kevin is not here", ["while:present Kevin not"]),
    ("while you see someone, do a dance", ["while:sees someone", "do a dance"]),
    ("While Kevin is around, do a dance. After that charge batteries",
     ["while:present Kevin", "do a dance", "after_that", "charge batteries"]),
    ("as long as the door is open, say the door is open",
     ["while:door_open door", "say:the door is open"]),
    ("until you see Paul, drive around the lab", ["while:sees Paul not",
                                                  "drive around the lab"]),
    ("until the door is closed", ["while:door_open door"]),  # = while it is open
    ("drive around the lab until you see Kevin",
     ["while:sees Kevin not", "drive around the lab", "after_that"]),
    ("keep driving around the lab until Kevin is here",
     ["while:present Kevin not", "drive around the lab", "after_that"]),
    ("do a dance while Kevin is here", ["while:present Kevin", "do a dance", "after_that"]),
    ("While there are dishes in the sink, say wash the dishes",
     ["while:in_zone dishes @sink", "say:wash the dishes"]),
    ("After that", ["after_that"]), ("afterwards, say bye", ["after_that", "say:bye"]),
    ("after the loop go to the door", ["after_that", "go to:door"]),
    # ---------------------------------------------------------------- counted repetition
    ("say hi three times", ["say:hi x3"]), ("say hi 3 times", ["say:hi x3"]),
    ("sound the alert twice", ["sound the alert x2"]),
    ("go to the door once", ["go to:door"]),
    ("three times, say hello", ["say:hello x3"]),
    ("repeat do a dance twice", ["do a dance x2"]),
    # ---------------------------------------------------------------- contingencies
    ("Meanwhile if you see someone", ["meanwhile:sees someone"]),
    ("Meanwhile if you see Paul, sing a song", ["meanwhile:sees Paul", "sing a song"]),
    ("meanwhile, when you see Paul, sound the alert", ["meanwhile:sees Paul",
                                                       "sound the alert"]),
    ("whenever you see someone, sound the alert", ["meanwhile:sees someone",
                                                   "sound the alert"]),
    ("if at any time you see Paul, sing a song", ["meanwhile:sees Paul", "sing a song"]),
    ("at any time, if the door is open, say close it",
     ["meanwhile:door_open door", "say:close it"]),
    ("every time Kevin is here, say hi Kevin", ["meanwhile:present Kevin", "say:hi Kevin"]),
    ("sound the alert whenever you see someone", ["meanwhile:sees someone", "sound the alert"]),
    ("When you see Kevin, say hi", ["?"]),
    # ---------------------------------------------------------------- ending a task
    ("Exit task", ["exit"]), ("exit the task", ["exit"]), ("end the task", ["exit"]),
    ("stop the task", ["exit"]), ("The task has failed", ["fail"]), ("the task failed", ["fail"]),
    ("give up", ["fail"]),
    ("otherwise the task has failed", ["otherwise", "fail"]),
    ("if you see Paul, exit the task", ["if:sees Paul", "exit"]),
    # ---------------------------------------------------------------- corrections
    ("no, I meant go to the QRIOs", ["correct>go to:QRIOs"]),
    ("sorry, I meant say hello", ["correct>say:hello"]),
    ("I meant sound the alert", ["correct>sound the alert"]),
    ("no, make that go to the AIBOs", ["correct>go to:AIBOs"]),
    ("actually, I meant if you see Paul", ["correct>if:sees Paul"]),
    # ---------------------------------------------------------------- fillers and politeness
    ("ok, go to the door", ["go to:door"]), ("um, say hello", ["say:hello"]),
    ("well, sound the alert", ["sound the alert"]), ("now say goodbye", ["say:goodbye"]),
    ("alright, then go to the door", ["go to:door"]),
    ("please go to the door and then please say hello", ["go to:door", "say:hello"]),
    ("would you kindly go to the door", ["go to:door"]),
    ("Go to the door, please.", ["go to:door"]),
]


def test_the_corpus_is_large_enough():
    assert len(CORPUS) >= 150
    assert len({text for text, _ in CORPUS}) == len(CORPUS)  # no phrase twice


@pytest.mark.parametrize("text, expected", CORPUS, ids=[t for t, _ in CORPUS])
def test_phrase(lexicon, text, expected):
    assert shape(text, lexicon) == expected
