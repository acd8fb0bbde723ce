"""Teaching in a teacher's own words, as an outside program would (issue 13: "Programs outside
this repository will keep teaching it dialogs in their own words; build for that").

None of these utterances is in the phrase corpus (``test_phrase_corpus.py``; the first test
checks), and none is the paper's: they are what people say when nobody gave them the keyphrases
of seed 000's Tables I and II. Each entry is (utterance, shape) in the corpus's notation
(``test_phrase_corpus.py``'s docstring). Then whole dialogs, through
:class:`reasoning.dialog.Session` over a real KB and through ``POST /dialog`` of the real app,
each checked by the structure it stores and by what the robot says.
"""

from __future__ import annotations

import pytest

from kb import examples
from reasoning.dialog import Session, apply_turn
from tests.reasoning.test_phrase_corpus import CORPUS, LAB, lexicon, shape  # noqa: F401

OWN_WORDS = [
    # ---------------------------------------------------------------- answers and closers
    ("Yes, that's right", ["yes"]),
    ("yes that is correct", ["yes"]),
    ("Sure, go ahead", ["yes"]),
    ("yes please do", ["yes"]),
    ("No, that's wrong", ["no"]),
    ("nope, not quite", ["no"]),
    ("Thanks, that's all", ["thanks"]),
    ("That's all. Thank you.", ["thanks"]),
    ("That will be all", ["thanks"]),
    ("that's all for now", ["thanks"]),
    ("I'm finished", ["thanks"]),
    ("we are finished", ["thanks"]),
    # ---------------------------------------------------------------- openers
    ("Okay so, let's learn to lock up", ["observe:lock up"]),
    ("I want to show you how to feed the cat", ["observe:feed the cat"]),
    ("Let me show you how to guard the lab", ["observe:guard the lab"]),
    ("Hey robot, when I say time for bed", ["teach:time for bed"]),
    ("I would like to teach you how to greet a guest", ["observe:greet a guest"]),
    ("We'll make a to-do list called weekend jobs", ["todolist:weekend jobs"]),
    # ---------------------------------------------------------------- politeness and fillers
    ("please, go to the AIBOs", ["go to:AIBOs"]),
    ("hmm, go to the door", ["go to:door"]),
    ("er, say hello", ["say:hello"]),
    ("right, go to the door", ["go to:door"]),
    ("Oh, and do a dance", ["do a dance"]),
    ("um, could you go to the door", ["go to:door"]),
    ("Okay, so, first go to the door and then say hello", ["go to:door", "say:hello"]),
    ("Can you go to the QRIOs, please?", ["go to:QRIOs"]),
    # ---------------------------------------------------------------- describe and help
    ("can you describe sound the alert", ["describe:sound the alert"]),
    ("could you please describe set the table", ["describe:set the table"]),
    ("what does sound the alert do", ["describe:sound the alert"]),
    ("what does patrol the lab mean", ["describe:patrol the lab"]),
    ("what do you do when I say sound the alert", ["describe:sound the alert"]),
    ("remind me how to set the table", ["describe:set the table"]),
    ("help me", ["help"]), ("help please", ["help"]), ("What do I say?", ["help"]),
    ("what are my options", ["help"]), ("can you help", ["help"]),
    ("could you come here", ["come_here"]),
    # ---------------------------------------------------------------- sequencing in one utterance
    ("say hello, then go to the door, then say goodbye", ["say:hello", "go to:door",
                                                          "say:goodbye"]),
    ("go to the QRIOs and then say these are the QRIOs and then go to the door",
     ["go to:QRIOs", "say:these are the QRIOs", "go to:door"]),
    ("go to the door after which say hello", ["go to:door", "say:hello"]),
    ("First say hi. Next go to the door. Finally say bye.", ["say:hi", "go to:door", "say:bye"]),
    ("First of all go to the door, secondly say hi, and lastly go to the AIBOs",
     ["go to:door", "say:hi", "go to:AIBOs"]),
    ("sing a song and then do a dance and then charge batteries",
     ["sing a song", "do a dance", "charge batteries"]),
    ("say hi, and before that go to the door", ["go to:door", "say:hi"]),
    ("go to the door before you say hello", ["go to:door", "before", "say:hello"]),
    ("go to the door before doing a dance", ["go to:door", "before", "do a dance"]),
    ("before singing a song, go to the door", ["go to:door", "before", "sing a song"]),
    ("before you go to the door, say 'on my way'", ["say:on my way", "before", "go to:door"]),
    ("before that, say hello", ["!", "say:hello"]),  # before what was taught: refused
    # ---------------------------------------------------------------- counted repetition
    ("sing a song three times over", ["sing a song x3"]),
    ("say hello five times please", ["say:hello x5"]),
    ("do a dance twice in a row", ["do a dance x2"]),
    ("say 'hip hip hooray' three times", ["say:hip hip hooray x3"]),
    ("go to the QRIOs, say hello three times and then go to the door",
     ["go to:QRIOs", "say:hello x3", "go to:door"]),
    ("twice, say hello", ["say:hello x2"]),
    ('say "hello" 3x', ["say:hello x3"]),
    ("do that again", ["again"]), ("do it twice", ["again"]), ("do this once more", ["again"]),
    ("go to the door, then the QRIOs, then the AIBOs", ["go to:door", "go to:QRIOs",
                                                        "go to:AIBOs"]),
    ("go to the door, the QRIOs and the AIBOs", ["go to:door", "go to:QRIOs", "go to:AIBOs"]),
    ("head to the QRIOs", ["go to:QRIOs"]),
    ("After that, go back to the door", ["after_that", "go to:door"]),
    ("go to the lab center and then come back here", ["go to:lab center", "come_here"]),
    # ---------------------------------------------------------------- while / until
    ("keep saying hello until Kevin is here", ["while:present Kevin not", "say:hello",
                                               "after_that"]),
    ("go on driving around the lab until you see Paul",
     ["while:sees Paul not", "drive around the lab", "after_that"]),
    ("So long as Kevin is around, do a dance", ["while:present Kevin", "do a dance"]),
    ("repeat drive around the lab until you see Kevin",
     ["while:sees Kevin not", "drive around the lab", "after_that"]),
    ("when you are done, say finished", ["after_that", "say:finished"]),
    ("While you don't see Paul, drive around the lab. Afterwards, say found him",
     ["while:sees Paul not", "drive around the lab", "after_that", "say:found him"]),
    # ---------------------------------------------------------------- ending a branch
    ("if you see Paul, stop", ["if:sees Paul", "exit"]),
    ("if the door is closed then fail", ["if:door_open door not", "fail"]),
    ("otherwise stop here", ["otherwise", "exit"]),
    # ---------------------------------------------------------------- quoted speech
    ('Say, "hello there"', ["say:hello there"]),
    ("say: good morning", ["say:good morning"]),
    ('say "Good morning, everyone!"', ["say:Good morning, everyone!"]),
    ("say 'It's nice to see you'", ["say:It's nice to see you"]),
    ("say \u201cWelcome to the lab\u201d", ["say:Welcome to the lab"]),
    ("say \u2018Hi Kevin\u2019 then go to the door", ["say:Hi Kevin", "go to:door"]),
    ("say 'if you see Kevin'", ["say:if you see Kevin"]),
    ('say "then"', ["say:then"]),
    ('ask Kevin to "talk about the AIBOs"', ["ask:Kevin,talk about the AIBOs"]),
    # ---------------------------------------------------------------- negated conditions
    ("unless the door is closed, go to the door", ["if:door_open door", "go to:door"]),
    ("say hello unless nobody is here", ["if:present someone", "say:hello", "before"]),
    ("Unless you see Paul, say where is Paul", ["if:sees Paul not", "say:where is Paul"]),
    ("unless there are dishes in the sink, say the sink is clean",
     ["if:in_zone dishes not @sink", "say:the sink is clean"]),
    # ---------------------------------------------------------------- conditions on the world
    ("If the door's open, say close it", ["if:door_open door", "say:close it"]),
    ("if the door's not closed, say hi", ["if:door_open door", "say:hi"]),
    ("if the door opens, say hello", ["if:door_open door", "say:hello"]),
    ("if the door closes, say bye", ["if:door_open door not", "say:bye"]),
    ("if the lab door is closed, say the door is closed",
     ["if:door_open lab door not", "say:the door is closed"]),
    ("if there's a cup on the table, say there is a cup",
     ["if:in_zone cup @table", "say:there is a cup"]),
    ("if there's no bowl in the sink, say done", ["if:in_zone bowl not @sink", "say:done"]),
    ("if there aren't any dishes in the sink, say all clean",
     ["if:in_zone dishes not @sink", "say:all clean"]),
    ("if the table has a bowl on it, say ok", ["if:in_zone bowl @table", "say:ok"]),
    ("if the table is clear, set the table", ["if:in_zone anything not @table",
                                              "set the table"]),
    ("if the sink contains a bowl, say wash the bowl", ["if:in_zone bowl @sink",
                                                        "say:wash the bowl"]),
    ("if the cup is on the table then say hi", ["if:in_zone cup @table", "say:hi"]),
    ("if you're holding the cup, say I have it", ["if:holding cup", "say:I have it"]),
    ("if you're not holding anything, pick up the cup", ["if:holding anything not",
                                                        "pick up:cup"]),
    ("if you are carrying the box, say heavy", ["if:holding box", "say:heavy"]),
    ("if your gripper is empty, say ready", ["if:holding anything not", "say:ready"]),
    ("as long as you are holding the cup, say I have the cup",
     ["while:holding cup", "say:I have the cup"]),
    ("if you see Kevin then say hi", ["if:sees Kevin", "say:hi"]),
    ("if Paul is in the lab, say hi", ["if:present Paul", "say:hi"]),
    ("if there is no one here, sound the alert", ["if:present someone not",
                                                  "sound the alert"]),
    ("if nobody's here, sound the alert", ["if:present someone not", "sound the alert"]),
    ("while Kevin's here, do a dance", ["while:present Kevin", "do a dance"]),
    ("if Paul's not around, sound the alert", ["if:present Paul not", "sound the alert"]),
    ("if the cup's on the table, say found it", ["if:in_zone cup @table", "say:found it"]),
    ("if Paul shows up, say hi Paul", ["if:sees Paul", "say:hi Paul"]),
    ("else if Kevin is here, say hi Kevin", ["otherwise", "if:present Kevin", "say:hi Kevin"]),
    # ---------------------------------------------------------------- conditions it cannot check
    ("if it's raining, say take an umbrella", ["!"]),
    ("if the lights are on, say hello", ["!"]),
    ("if Kevin is in the office, say hi", ["!"]),
    ("if you see Kevin and Paul, say hi", ["!"]),
    ("if Kevin is here dance a jig", ["if:present Kevin", "new:dance a jig"]),  # no comma
    ("while the kettle is boiling, wait", ["!"]),
    # ---------------------------------------------------------------- corrections
    ("no no, I meant say hi", ["correct>say:hi"]),
    ("I meant to say hello", ["correct>say:hello"]),
    ("No, say hello instead", ["correct>say:hello"]),
    ("Actually, go to the AIBOs instead", ["correct>go to:AIBOs"]),
    ("actually, instead say hi", ["correct>say:hi"]),
    ("No wait, I meant do a dance", ["correct>do a dance"]),
    ("oops, I meant go to the door", ["correct>go to:door"]),
    # ---------------------------------------------------------------- contingencies
    ("If at any point you see Paul, say hi Paul", ["meanwhile:sees Paul", "say:hi Paul"]),
    ("Meanwhile, if Kevin is here, sing a song", ["meanwhile:present Kevin", "sing a song"]),
    ("whenever you are holding the cup, say careful", ["meanwhile:holding cup", "say:careful"]),
    ("each time you see someone, say hello", ["meanwhile:sees someone", "say:hello"]),
    ("if ever you see Paul, sound the alert", ["meanwhile:sees Paul", "sound the alert"]),
    ("whenever the door opens, say someone is coming",
     ["meanwhile:door_open door", "say:someone is coming"]),
    ("whenever there is a cup on the table, say there is a cup",
     ["meanwhile:in_zone cup @table", "say:there is a cup"]),
    ("say hello every time you see someone", ["meanwhile:sees someone", "say:hello"]),
    ("as soon as the door opens, say hello", ["?"]),  # once, or every time?
    # ---------------------------------------------------------------- requests with a tail
    ("come over here please", ["come_here"]),
    ("where was I, please", ["where"]),
    ("describe sound the alert please", ["describe:sound the alert"]),
    ("Could you do a dance for me", ["do a dance"]),
    ("could you go to the door for me", ["go to:door"]),
    ("go to the AIBOs now", ["go to:AIBOs"]),
    ("say this is for me", ["say:this is for me"]),  # what to say keeps every word
    # ---------------------------------------------------------------- unknown means new
    ("greet the guests warmly", ["new:greet the guests warmly"]),
    ("Check the windows", ["new:Check the windows"]),
    ("follow the visitor", ["follow:the visitor"]),
    ("track the intruders", ["new:track the intruders"]),
    ("pick up the pieces of the broken vase", ["new:pick up the pieces of the broken vase"]),
    ("do a little dance", ["new:do a little dance"]),
]


def test_none_of_these_is_in_the_corpus():
    assert len(OWN_WORDS) >= 80
    corpus = {text.casefold() for text, _ in CORPUS}
    mine = [text.casefold() for text, _ in OWN_WORDS]
    assert not [t for t in mine if t in corpus]
    assert len(set(mine)) == len(mine)


@pytest.mark.parametrize("text, expected", OWN_WORDS, ids=[t for t, _ in OWN_WORDS])
def test_own_words(lexicon, text, expected):  # noqa: F811 - the corpus's lexicon fixture
    assert shape(text, lexicon) == expected


#: the own words the pruned parser is held against the whole grammar on (as test_grammar.py
#: does for the corpus): every one the robot refuses or asks about -- the lenient grammar's
#: cases -- and every third of the others (the whole grammar takes ~0.1 s an utterance; the
#: lenient one only where a condition may start, as ``grammar.readings`` uses it)
CHECKED = [t for n, (t, shape_) in enumerate(OWN_WORDS) if shape_[:1] in (["!"], ["?"])
           or "!" in shape_ or n % 3 == 0]


@pytest.mark.parametrize("text", CHECKED)
def test_the_pruned_parser_reads_these_like_the_whole_grammar(text):
    from reasoning import grammar

    def reading_set(prune, **kw):
        try:
            return {repr(r) for r in grammar.readings(text, prune=prune, **kw)}
        except grammar.ParseFailure:
            return "not a sentence"

    for lenient in (False, True) if grammar._COND_START.search(text) else (False,):
        grammar.parse_sentence.cache_clear()
        assert reading_set(True, lenient=lenient) == reading_set(False, lenient=lenient), text


# --------------------------------------------------------------------------- dialogs


class Teacher:
    """A session over ``kb`` whose turns are applied to the KB, as the service applies them."""

    def __init__(self, kb, locations=LAB):
        self.kb, self.session = kb, Session(kb, locations)

    def __call__(self, text, at=None):
        self.turn = self.session.hear(text, at)
        apply_turn(self.kb, self.turn)
        return self.turn.replies[0] if len(self.turn.replies) == 1 else self.turn.replies


def steps(task) -> list:
    """A task's items as (kind, activity or condition text, params, on_success, on_failure)."""
    return [(i.kind, i.activity or (i.condition.text if i.condition else None), i.params,
             i.on_success, i.on_failure) for i in task.items]


def test_one_closer_in_other_words_ends_one_training(kb):
    """ "Thanks, that's all" said at the end of a helper trained on the fly ended the helper
    and the task it interrupted (two closers, two trainings)."""
    t = Teacher(kb)
    assert t("When I say guard the lab") == "Ok, let's begin."
    assert t("Check both corners").endswith("Did you want to teach me Check both corners?")
    assert t("Sure, go ahead") == "Ok, please begin teaching me Check both corners."
    assert t("go to the QRIOs then go to the AIBOs") == "Ok."
    assert t("Thanks, that's all") == "Thank you. Let's continue training guard the lab."
    assert t.turn.training == "guard the lab"
    assert t("say all clear") == "Ok."
    assert t("That's all. Thank you.") == "Task training is complete. Thank you."
    assert [s[1] for s in steps(kb.load("guard the lab"))] == ["check both corners", "say"]
    assert [s[2] for s in steps(kb.load("check both corners"))] == [
        {"location": "QRIOs"}, {"location": "AIBOs"}]


def test_answers_in_other_words(kb):
    t = Teacher(kb)
    t("When I say check in")
    t("If you see Kevin, say hi Kevin")
    assert t("Is that understood?") == ("Yes. You said if you see Kevin, say hi Kevin. Is this "
                                        "correct?")
    # one answer, said twice over: the readback is confirmed, the otherwise question asked
    assert t("Yes, that's right") == "What shall I do if you do not see Kevin?"
    assert t("say where is Kevin") == "Task training is complete. Thank you."
    t("When I say check in")
    assert t("No, that's wrong") == "Ok, I keep the one I know. Please choose another name."
    assert steps(kb.load("check in"))[2][2] == {"text": "where is Kevin"}


def test_ok_thanks_when_nothing_was_asked_ends_the_training(kb):
    t = Teacher(kb)
    t("When I say wave")
    t("say hello")
    assert t("ok thanks") == "Task training is complete. Thank you."
    assert t.turn.mode == "execution"
    assert t("okay, thank you") == "You are welcome."
    t("When I say wave")
    assert t("ok thanks") == "Ok, let's begin."  # asked: it is the answer


def test_describe_help_and_a_stored_label_in_other_words(kb):
    for make in (examples.sound_the_alert, examples.set_the_table,
                 examples.talk_about_the_robots):
        kb.save(make())
    t = Teacher(kb)
    alert = "You said if you see Kevin, say hi Kevin. Otherwise, say intruder alert."
    for ask in ("can you describe sound the alert", "what does sound the alert do",
                "what do you do when I say sound the alert", "describe the task sound the alert",
                "remind me how to sound the alert"):
        assert t(ask) == alert, ask
    assert t("could you describe the task map set the table").startswith(
        "set the table is a task map learned from a demonstration: pick the bowl from the sink")
    assert t("describe the task fly to the moon") == "I do not know the task fly to the moon."
    assert t("help me").startswith("You can ask me to do anything I know")
    # a label stored by the Python API (nobody named) is asked about without "taught by local"
    assert t("When I say sound the alert") == ("I already know sound the alert. Shall I "
                                               "replace it?")
    assert t("No, that's wrong") == "Ok, I keep the one I know. Please choose another name."
    assert t("When I say set the table") == ("set the table is already a task map. Please "
                                             "choose another name.")
    assert t("I'll teach you how to talk about the robots") == (
        "talk about the robots is already a to-do list. Please choose another name.")
    assert t.turn.saves == [] and t.turn.mode == "execution"
    assert t("Let me show you how to guard the lab") == "Ok, let's begin."
    assert t("what should I say").startswith("You can say, while teaching:")
    assert t.turn.training == "guard the lab" and t.turn.saves == []


def test_sequences_counts_and_loops_in_one_utterance_each(kb):
    t = Teacher(kb)
    assert t("Okay so, let's learn to open the shop") == "Ok, let's begin."
    assert t("First of all go to the door, secondly say hi, and lastly go to the AIBOs") == "Ok."
    assert t("say 'welcome', and before that go to the QRIOs") == "Ok."
    assert t("say hello five times please") == "Ok."
    assert t("keep saying 'anyone here?' until Kevin is here") == "Ok."
    assert t("if you see Paul, stop") == "Ok."
    # the goodbye would follow the stop on the True branch, where no run gets to it
    assert t("Before that, say 'one moment'") == (
        "I cannot put a step before what you have already taught me. Please tell me the steps "
        "in the order I do them (no, I meant ... changes the last one).")
    assert t.turn.saves == []
    assert t("Say, \u201cgoodbye\u201d") == (
        "I would never get to that: the task ends on this branch before it. Say otherwise to "
        "teach what I do if you do not see Paul, or before to go on after the if.")
    assert t.turn.saves == []
    assert t("Check both corners").startswith("I would never get to that")
    assert t("otherwise, Say, \u201cgoodbye\u201d") == "Ok."
    assert t("That will be all") == "Task training is complete. Thank you."
    got = steps(kb.load("open the shop"))
    said = [(kind, what, params) for kind, what, params, _, _ in got]
    assert said == [
        ("activity", "go to", {"location": "door"}), ("activity", "say", {"text": "hi"}),
        ("activity", "go to", {"location": "AIBOs"}),
        ("activity", "go to", {"location": "QRIOs"}), ("activity", "say", {"text": "welcome"}),
        *[("activity", "say", {"text": "hello"})] * 5,
        ("while", "Kevin is here", {}), ("activity", "say", {"text": "anyone here?"}),
        ("if", "you see Paul", {}), ("exit", None, {}), ("activity", "say", {"text": "goodbye"})]
    loop, body = got[10], got[11]
    assert body[3] == "11" and loop[4] == "13"  # the say loops back; the loop ends at the if
    assert kb.load("open the shop").item("11").condition.negated  # until = while not
    assert got[12][3] == "14" and got[12][4] == "15"  # stop on seeing Paul, else goodbye
    assert t("When I say wrap up") == "Ok, let's begin."
    assert t("If you see Kevin, exit the task. Otherwise, the task has failed. Before") == "Ok."
    assert t("say bye") == ("I would never get to that: every way through the task ends before "
                            "it. Say thank you to finish, or no, I meant ... to change the last "
                            "step.")
    assert t("no, I meant say bye") == "Ok."  # the fail replaced
    assert [s[0] for s in steps(kb.load("wrap up"))] == ["if", "exit", "activity"]
    assert t("describe open the shop").startswith(
        "You said go to the door. Say hi. Go to the AIBOs. Go to the QRIOs. Say welcome.")


def test_conditions_on_the_world_and_ones_it_cannot_check(kb):
    kb.save(examples.set_the_table())
    t = Teacher(kb)
    assert t("Alright, when I say tidy the kitchen") == "Ok, let's begin."
    assert t("if there's nothing on the table and the door's open, set the table").startswith(
        "I do not know how to check")
    assert t.turn.saves == []
    refusal = t("if you see Kevin and Paul, say hi both")
    assert refusal.startswith("I do not know how to check 'you see Kevin and Paul'. I check one "
                              "condition at a time: please teach it as two ifs. I can check:")
    refusal = t("if Kevin is in the office, say hi")
    assert refusal.startswith("I do not know how to check 'Kevin is in the office'. I can check:")
    assert "you are holding OBJECT" in refusal
    assert t.turn.saves == [] and not kb.exists("tidy the kitchen")
    assert t("if the table is clear, set the table, otherwise say the table is already set") \
        == "Ok."
    assert t("before, whenever the door opens, say someone is coming") == (
        "Ok. When I'm finished with that shall I resume tidy the kitchen?")
    assert t("yes please") == "Ok."
    assert t("if you're holding the glass, say careful") == "Ok."
    assert t("I'm finished") == "Task training is complete. Thank you."
    task = kb.load("tidy the kitchen")
    cond = [i.condition.to_dict() for i in task.items if i.condition is not None]
    assert [(c["predicate"], c["subject"], c["negated"], c.get("zone")) for c in cond] == [
        ("in_zone", "anything", True, "table"), ("holding", "glass", False, None)]
    (c,) = task.contingencies
    assert (c.event.predicate, c.event.subject, c.event.negated, c.resume) == (
        "door_open", "door", False, True)
    assert t("describe tidy the kitchen") == (
        "You said if the table is clear, set the table. Otherwise, say the table is already "
        "set. Then, in either case, if you're holding the glass, say careful. Meanwhile, if the "
        "door opens, say someone is coming, then resume tidy the kitchen.")


def test_a_correction_of_words_offered_as_new_replaces_them_not_the_step_before(kb):
    """ "No, I meant X" (or "no, X instead") to "Did you want to teach me W?" undid the step
    taught before W, which the teacher never took back, and W's neighbours were lost."""
    t = Teacher(kb)
    t("When I say close up")
    t("say hi")
    assert t("say 'bye' then lock the office and then go to the door") == (
        "I don't understand. Did you want to teach me lock the office?")
    assert t("no, I meant go to the office") == "Ok."
    assert t("Wave at people").endswith("Did you want to teach me Wave at people?")
    assert t("No, say hello instead") == "Ok."
    assert t("Thank you") == "Task training is complete. Thank you."
    assert [s[2] for s in steps(kb.load("close up"))] == [
        {"text": "hi"}, {"text": "bye"}, {"location": "office"}, {"location": "door"},
        {"text": "hello"}]
    # with no offer open, the correction replaces the last step, as before
    t("When I say close up")
    t("yes")
    t("say hi")
    assert t("actually, go to the AIBOs instead") == "Ok."
    t("thanks")
    assert [s[2] for s in steps(kb.load("close up"))] == [{"location": "AIBOs"}]


def test_observation_mode_and_a_helper_taught_on_the_fly_in_other_words(kb):
    kb.save(examples.sound_the_alert())
    t = Teacher(kb)
    assert t("Let me show you how to welcome visitors") == "Ok, let's begin."
    assert t("come over here please").startswith("I do not know where you are standing yet.")
    assert t("come over here please", "door") == "Ok, the door."
    assert t("say 'welcome'") == "Ok."
    assert t("greet the guests warmly") == (
        "I don't understand. Did you want to teach me greet the guests warmly?")
    assert t("yes please") == "Ok, please begin teaching me greet the guests warmly."
    assert t("please come here", [9.1, 3.0]) == "Ok, the QRIOs."
    assert t("say hello guests") == "Ok."
    assert t("where was I, please") == ("You previously said go to the QRIOs, say hello guests. "
                                        "What shall I do next?")
    assert t("that's all for now") == "Thank you. Let's continue training welcome visitors."
    assert t("Meanwhile, if you see Paul") == "Ok."
    assert t("could you sound the alert for me") == (
        "Ok. When I'm finished with that shall I resume welcome visitors?")
    assert t("nope") == "Ok."
    assert t("Thanks a lot") == "Task training is complete. Thank you."
    assert [s[2] for s in steps(kb.load("greet the guests warmly"))] == [
        {"location": "QRIOs"}, {"text": "hello guests"}]
    task = kb.load("welcome visitors")
    assert [s[1] for s in steps(task)] == ["go to", "say", "greet the guests warmly"]
    assert [(c.event.subject, c.activity, c.resume) for c in task.contingencies] == [
        ("Paul", "sound the alert", False)]
    # in execution mode
    assert t("could you please welcome visitors") == "Ok, I will welcome visitors."
    assert t.turn.run == {"activity": "welcome visitors", "params": {}}
    assert t("welcome the visitors twice") == "Ok, I will welcome visitors twice."
    assert t.turn.run["count"] == 2
    assert t("sound teh alert") == ("I did not understand. Did you mean sound the alert? Please "
                                    "say it again.")
    assert t("dance a jig for me") == "I did not understand. Could you please repeat that?"
    assert t.turn.run is None and t.turn.saves == []


def test_a_slip_of_a_keyphrase_is_asked_about_not_offered_as_a_new_task(kb):
    """ "thnak you" in training was "Did you want to teach me thnak you?"."""
    t = Teacher(kb)
    t("When I say greet")
    t("If you see Kevin, say hi Kevin")
    assert t("otherwsie") == "I don't understand. Did you mean otherwise?"
    assert t.turn.saves == []
    assert t("yes") == "Ok."
    assert t("say bye") == "Ok."
    assert t("thnak you") == "I don't understand. Did you mean thank you?"
    assert t("no") == "Did you want to teach me thnak you?"
    assert t("nope") == "Ok. Please say it another way."
    assert t("is that understod") == "I don't understand. Did you mean is that understood?"
    assert t("Yes") == ("Yes. You said if you see Kevin, say hi Kevin. Otherwise, say bye. Is "
                        "this correct?")
    assert t("yes") == "Task training is complete. Thank you."
    assert [s[2] for s in steps(kb.load("greet"))] == [{}, {"text": "hi Kevin"}, {"text": "bye"}]


# --------------------------------------------------------------------------- over HTTP


def _open(client, headers, world=None) -> str:
    r = client.post("/dialog", json={"world": world} if world else {}, headers=headers)
    assert r.status_code == 200, r.text
    return r.json()["session"]


def _say(client, headers, sid, text, teacher_at=None) -> dict:
    body = {"text": text} if teacher_at is None else {"text": text, "teacher_at": teacher_at}
    r = client.post(f"/dialog/{sid}", json=body, headers=headers)
    assert r.status_code == 200, r.text
    return r.json()


@pytest.fixture
def two_teachers(kb_path, served_template):
    """The real app over a KB of this test's own, with a token each for alice and bob."""
    from fastapi.testclient import TestClient

    from service.app import create_app
    from tests.conftest import new_kb
    app = create_app(new_kb(served_template, kb_path), token={"alice": "a-token",
                                                              "bob": "b-token"})
    with TestClient(app) as c:
        yield c, {"Authorization": "Bearer a-token"}, {"Authorization": "Bearer b-token"}


def test_http_a_kitchen_task_in_own_words_and_a_second_teacher(two_teachers):
    client, alice, bob = two_teachers
    client.app.state.kb.save(examples.set_the_table())
    sid = _open(client, alice, "kitchen")
    said = [(_say(client, alice, sid, text)) for text in (
        "Hey robot, I'd like to teach you how to tidy up",
        "um, if there's a bowl in the sink, set the table",
        "if it's raining, say take an umbrella",
        "otherwise, say 'the table is set'",
        "Is that understood?",
        "Yes, that's right")]
    assert [b["replies"] for b in said] == [
        ["Ok, let's begin."], ["Ok."],
        ["I do not know how to check \"it's raining\". I can check: you see NAME (or someone); "
         "NAME is here / there / around (or not); the door is open / closed; the OBJECT is on / "
         "in the ZONE; there are OBJECTS in the ZONE; the ZONE is empty; you are holding "
         "OBJECT."],
        ["Ok."],
        ["Yes. You said if there's a bowl in the sink, set the table. Otherwise, say the table "
         "is set. Is this correct?"],
        ["Task training is complete. Thank you."]]
    assert [b["saved"] for b in said] == [[], ["tidy up"], [], ["tidy up"], [], []]
    assert said[-1]["mode"] == "execution"
    items = client.get("/activities/tidy up").json()["items"]
    assert items[0]["condition"] == {"predicate": "in_zone", "subject": "bowl", "negated": False,
                                     "text": "there's a bowl in the sink", "zone": "sink"}
    assert (items[1]["activity"], items[2]["params"]) == ("set the table",
                                                         {"text": "the table is set"})

    # bob is asked before alice's task is replaced, and told whose it is
    sid = _open(client, bob, "kitchen")
    ask = "I already know tidy up, taught by alice. Shall I replace it?"
    assert _say(client, bob, sid, "When I say tidy up")["replies"] == [ask]
    assert _say(client, bob, sid, "no, that's wrong")["replies"] == [
        "Ok, I keep the one I know. Please choose another name."]
    assert client.get("/activities/tidy up").json()["items"] == items
    assert _say(client, bob, sid, "When I say tidy up")["replies"] == [ask]
    assert _say(client, bob, sid, "Sure, go ahead")["replies"] == ["Ok, let's begin."]
    assert _say(client, bob, sid, "say 'nothing to tidy'")["saved"] == ["tidy up"]
    done = _say(client, bob, sid, "thanks, that's all")
    assert done["replies"] == ["Task training is complete. Thank you."]
    assert done["mode"] == "execution"
    assert [i["params"] for i in client.get("/activities/tidy up").json()["items"]] == [
        {"text": "nothing to tidy"}]
    assert len(client.get("/activities/tidy up/versions").json()) == 2


def test_http_the_lab_door_in_own_words_runs_both_ways(client, auth):
    sid = _open(client, auth)
    for text, reply in (
            ("Okay, so when I say mind the door", "Ok, let's begin."),
            ("if the door's open, say \u201cplease close the door\u201d. If not, say 'thank you for "
             "closing it'", "Ok."),
            ("and then, whenever someone comes in, say hello", (
                "Ok. When I'm finished with that shall I resume mind the door?")),
            ("yep", "Ok."),
            ("That's all. Thanks.", "Task training is complete. Thank you.")):
        assert _say(client, auth, sid, text)["replies"] == [reply], text
    assert client.get("/activities/mind the door/description").json()["text"] == (
        "You said if the door's open, say please close the door. Otherwise, say thank you for "
        "closing it. Meanwhile, if someone comes in, say hello, then resume mind the door.")

    def says(world):
        r = client.post("/run", json={"activity": "mind the door", "world": world,
                                      "max_time": 20})
        assert r.status_code == 200 and r.json()["status"] == "success", r.text
        return [e["text"] for e in r.json()["transcript"] if e["event"] == "say"]

    assert says({"world": "lab", "people": []}) == ["please close the door"]
    assert says({"world": "lab", "people": [], "doors": {"door": {"open": False}}}) == [
        "thank you for closing it"]
    # said in execution mode, in the teacher's words: run at once
    r = client.post(f"/dialog/{sid}", json={"text": "could you mind the door for me",
                                            "execute": True, "max_time": 20}, headers=auth)
    body = r.json()
    assert body["replies"] == ["Ok, I will mind the door."]
    assert body["run"] == {"activity": "mind the door", "params": {}}
    assert body["result"]["status"] == "success"


def test_http_bad_input_in_own_words_is_refused_and_nothing_is_stored(client, auth):
    sid = _open(client, auth)
    assert _say(client, auth, sid, "thnak you")["replies"] == [
        "I did not understand. Did you mean something like: thank you?"]
    assert _say(client, auth, sid, "Otherwise, say bye")["replies"] == [
        "We are not training anything right now. Say when I say and a name to teach me a task."]
    assert _say(client, auth, sid, "I'll teach you how to wait for the bus")["replies"] == [
        "Ok, let's begin."]
    for text, reply in (
            ("wibble wobble", "I don't understand. Did you want to teach me wibble wobble?"),
            ("nope", "Ok. Please say it another way."),
            ("otherwise, say bye", "I cannot do that: there is no if to add an otherwise to."),
            ("if the bus is late, say hurry", None),
            ("while it's snowing, say brr", None),
            ("if you see Kevin and the bus, say hi", None),
            ("go to the bus stop", "Sorry, I do not know a place called 'the bus stop'. I know: "
             "AIBOs, door, lab center, office, QRIOs."),
            ("say", "Sorry, what shall I say? Say say and the words."),
            ("say hi 30 times", "Sorry, I can repeat something at most 20 times in a row. Please "
             "teach me a loop instead."),
            ("Is that understood?", "You have not taught me anything for wait for the bus yet."),
            ("When I say something else", "We are still training wait for the bus. Say thank you "
             "to finish it first.")):
        body = _say(client, auth, sid, text)
        assert body["saved"] == [] and body["training"] == "wait for the bus", text
        if reply is None:
            assert body["replies"][0].startswith("I do not know how to check"), text
            assert body["replies"][0].endswith("you are holding OBJECT."), text
        else:
            assert body["replies"] == [reply], text
    assert client.get("/activities/wait for the bus").status_code == 404
    for bad in ({"text": ["say", "hi"]}, {"text": "say hi", "teacher_at": "the bus stop"}):
        r = client.post(f"/dialog/{sid}", json=bad, headers=auth)
        assert r.status_code == 422, bad
    assert client.get("/activities/wait for the bus").status_code == 404
    assert _say(client, auth, sid, "I'm finished")["replies"] == [
        "You did not teach me anything, so I have not learned wait for the bus."]


def test_the_robot_asks_when_a_reading_is_ambiguous_and_hears_the_answer(kb):
    """ "When C, A" is an if or a contingency: the robot asked "Please say it again in other
    words" and "I meant whenever ..." was then refused ("nothing I can correct yet")."""
    t = Teacher(kb)
    t("When I say greet")
    asked = t("When you see Kevin, say hi")
    assert asked == ("I am not sure what you meant: if you see Kevin, say hi; or whenever you "
                     "see Kevin, say hi? Say the first or the second, or say it again in other "
                     "words.")
    assert t.turn.saves == []
    assert t("I meant whenever you see Kevin, say hi") == (
        "Ok. When I'm finished with that shall I resume greet?")
    assert t("yes") == "Ok."
    assert t("When you see Paul, say hi Paul").startswith("I am not sure what you meant")
    assert t("yes") == "Please say which: the first or the second."
    assert t("the first one") == "Ok."
    assert t("as soon as the door opens, say close it").startswith("I am not sure")
    assert t("the latter") == "Ok. When I'm finished with that shall I resume greet?"
    assert t("no") == "Ok."
    assert t("Thank you") == "Task training is complete. Thank you."
    task = kb.load("greet")
    assert [s[:2] for s in steps(task)] == [("if", "you see Paul"), ("activity", "say")]
    assert [(c.event.predicate, c.event.subject, c.resume) for c in task.contingencies] == [
        ("sees", "Kevin", True), ("door_open", "door", False)]


def test_an_offer_the_teacher_talked_past_is_not_taken_up_by_a_later_yes(kb):
    t = Teacher(kb)
    t("Let's make a to-do list called the morning round")
    assert t("sing a song") == "I don't understand. Did you want to teach me sing a song?"
    assert t("what did you say?") == "I don't understand. Did you want to teach me sing a song?"
    assert t("if you see Kevin, say hi") == ("A to-do list has no if, while or otherwise: tell "
                                             "me its items.")
    assert t("yes that is correct") == "I have not asked you anything."
    assert t.turn.training == "the morning round"
    assert t("sing a song") == "I don't understand. Did you want to teach me sing a song?"
    assert t("Sure") == "Ok, please begin teaching me sing a song."
    assert t("say 'la la la', and then say 'la la la'") == "Ok."
    assert t("That's all") == "Thank you. Let's continue training the morning round."
    assert t("first sing a song, then say good morning") == "Ok."
    assert t("Is that understood?") == ("Yes. You said sing a song. Sing a song. Say good "
                                        "morning. Is this correct?")
    assert t("yes") == "How many times shall I attempt each item before giving up?"
    assert t("try twice") == "Ok. To-do list training is complete. Thank you."
    todo = kb.load("the morning round")
    assert [i.activity for i in todo.items] == ["sing a song", "sing a song", "say"]
    assert todo.max_num_tries == 2


def test_a_patrol_in_a_teachers_words(kb):
    """Fig. 7's task taught as a new teacher would say it: the loop, the helper and the
    contingency in other words, the places listed after one "go to"."""
    kb.save(examples.sound_the_alert())
    t = Teacher(kb)
    assert t("ok so I'll teach you how to guard the building") == "Ok, let's begin."
    assert t("as long as nobody's here") == "Ok."
    assert t("do the rounds") == "I don't understand. Did you want to teach me do the rounds?"
    assert t("yeah") == "Ok, please begin teaching me do the rounds."
    assert t("go to the door, then the QRIOs, then the AIBOs and head back to the lab "
             "center") == "Ok."
    assert t("I'm done") == "Thank you. Let's continue training guard the building."
    assert t("when you are done, say all quiet") == "Ok."
    assert t("if at any point someone comes in, sound the alert") == (
        "Ok. When I'm finished with that shall I resume guard the building?")
    assert t("yes") == "Ok."
    assert t("is that clear?") == (
        "Yes. You said while nobody's here, do the rounds. After that, say all quiet. "
        "Meanwhile, if someone comes in, sound the alert, then resume guard the building. Is "
        "this correct?")
    assert t("yep") == "Task training is complete. Thank you."
    assert [s[2] for s in steps(kb.load("do the rounds"))] == [
        {"location": p} for p in ("door", "QRIOs", "AIBOs", "lab center")]
    got = steps(kb.load("guard the building"))
    assert got[0][:2] == ("while", "nobody's here") and got[1][1:4] == ("do the rounds", {}, "1")
    assert got[0][4] == "3" and got[2][2] == {"text": "all quiet"}
    loop = kb.load("guard the building").item("1").condition
    assert (loop.predicate, loop.subject, loop.negated) == ("present", "someone", True)


def test_counts_said_loosely_and_do_that_again(kb):
    """ "say hello two or three times" said "hello two or" three times; "do that twice" was
    offered as the new task "do that"."""
    t = Teacher(kb)
    how_many = "How many times exactly? Please say one number, like say hello 3 times."
    assert t("say hello a few times") == how_many
    t("When I say greet everyone")
    assert t("say hello two or three times") == how_many
    assert t("say hello a couple of times") == how_many
    assert t.turn.saves == []
    assert t("do that again") == "There is no step I can do again yet. Please say what to do."
    assert t("go to the door, then say 'hello' 2x") == "Ok."
    assert t("do it twice") == "Ok."
    assert t("go to the QRIOs") == "Ok."
    assert t("do that again") == "Ok."
    assert t("that's all") == "Task training is complete. Thank you."
    assert [s[2] for s in steps(kb.load("greet everyone"))] == [
        {"location": "door"}, *[{"text": "hello"}] * 4, {"location": "QRIOs"},
        {"location": "QRIOs"}]
    assert t("do that again") == "Please tell me what to do, and I will do it."
