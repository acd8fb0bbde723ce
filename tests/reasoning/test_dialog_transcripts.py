"""The seed's training transcripts, utterance by utterance (seed 000 figs. 6, 7, 11, 12, 13).

Each user line is the paper's, verbatim; each expected reply is the robot's line from the
transcript where it prints one, and "Ok." where the paper omits the acknowledgement ("For
brevity, the 'ok' feedback from the robot after every user utterance is omitted"). The stored
structures are then compared with the hand-written ones of kb/examples.py and
sim/worlds/lab.py (the item ``text`` aside: it holds the words as said), and finally the taught
tasks are run on the simulated robot and must do exactly what the hand-written ones do.
"""

from __future__ import annotations

import pytest

from kb import KnowledgeBase, examples
from reasoning.dialog import Session, apply_turn
from sim.worlds.lab import SCENARIO, give_the_aibo_tour, give_the_lab_tour

LAB = SCENARIO["locations"]
OK = "Ok."

# (user line, where the teacher stands or None, the robot's reply)
FIG6 = [
    ("When I say sound the alert", None, "Ok, let's begin."),
    ("If you see Kevin", None, OK),
    ("say hi Kevin", None, OK),
    ("Otherwise", None, OK),
    ("say intruder alert", None, OK),
    ("Thank you", None, "Task training is complete. Thank you."),
]
FIG7 = [
    ("Let me show you what to do when I say patrol the lab", None, "Ok, let's begin."),
    ("While Kevin is not here", None, OK),
    ("Drive around the lab", None,
     "I don't understand. Did you want to teach me Drive around the lab?"),
    ("Yes", None, "Ok, please begin teaching me Drive around the lab."),
    # the paper omits the robot's "ok"s; ours names the place it grounded "here" to
    ("Come here", [1.5, 1.4], "Ok, the door."),  # Kevin walks to the door
    ("Come here", [9.1, 3.0], "Ok, the QRIOs."),  # ... to the QRIOs
    ("Come here", [5.2, 9.0], "Ok, the AIBOs."),  # ... to the AIBOs
    ("Is that understood?", None,
     "Yes. You said go to the door. Go to the QRIOs. Go to the AIBOs. Is this correct?"),
    ("Yes", None, "Thank you. Let's continue training patrol the lab."),
    ("Where was I?", None,
     "You previously said while Kevin is not here, drive around the lab. What shall I do next?"),
    ("Meanwhile if you see someone", None, OK),
    ("sound the alert", None, "Ok. When I'm finished with that shall I resume patrol the lab?"),
    ("Yes", None, OK),
]


def tour(who: str, what: str) -> list:
    """Fig. 11 (Kevin, QRIO); the AIBO tour is "trained similarly" with Paul (section VII-B)."""
    return [
        (f"Let me show you what to do when I say give the {what} tour", None, "Ok, let's begin."),
        ("Come here", f"{what}s", f"Ok, the {what}s."),  # Kevin goes to the QRIOs
        (f"Say these are the {what}s", None, OK),
        (f"If {who} is there", None, OK),
        (f"ask {who} to talk about the {what}s", None, OK),
        ("Otherwise", None, OK),
        (f"say unfortunately {who} is not around to talk about the {what}s", None, OK),
        ("The task has failed", None, OK),
        ("before", None, OK),
        (f"say that concludes the {what}s tour", None, OK),
    ]


FIG11 = tour("Kevin", "QRIO")
AIBO = tour("Paul", "AIBO")
FIG12 = [
    ("Let's make a to-do list called talk about the robots", None, "Ok, let's begin."),
    ("Give the QRIO tour", None, OK),
    ("Give the AIBO tour", None, OK),
    ("Is that understood?", None,
     "Yes. You said give the QRIO tour. Give the AIBO tour. Is this correct?"),
    ("Yes", None, "How many times shall I attempt each item before giving up?"),
    ("Two", None, "Ok. To-do list training is complete. Thank you."),
]
FIG13 = [
    ("Let me show you what to do when i say give the lab tour", None, "Ok, let's begin."),
    ("Come here", [1.0, 1.5], "Ok, the door."),  # Kevin goes to the door
    ("Say welcome to the multi-robot lab", None, OK),
    ("Talk about the robots", None, OK),
    ("Come here", [5.6, 4.8], "Ok, the lab center."),  # Kevin goes to the lab center
    ("Say thank you for visiting", None, OK),
]
#: every transcript in the order the paper trains them; each one is its own session
ALL = [("fig6", FIG6), ("fig7", FIG7), ("fig11", FIG11), ("aibo", AIBO), ("fig12", FIG12),
       ("fig13", FIG13)]


class Teacher:
    """Talks to a :class:`Session` and applies what it taught to the KB, as service/ does."""

    def __init__(self, kb, locations=LAB) -> None:
        self.kb = kb
        self.locations = locations
        self.session = Session(kb, locations)

    def new_session(self) -> None:
        self.session = Session(self.kb, self.locations)

    def say(self, text, teacher_at=None):
        turn = self.session.hear(text, teacher_at)
        apply_turn(self.kb, turn)
        self.turn = turn
        return turn.replies

    def reply(self, text, teacher_at=None) -> str:
        replies = self.say(text, teacher_at)
        assert len(replies) == 1, replies
        return replies[0]

    def transcript(self, lines) -> None:
        self.new_session()
        for text, at, expected in lines:
            assert self.reply(text, at) == expected, text


def without_text(structure) -> dict:
    d = structure.to_dict()
    for item in d.get("items", []):
        item.pop("text", None)
    return d


@pytest.fixture
def teacher(kb):
    return Teacher(kb)


def test_fig6_sound_the_alert(teacher, kb):
    teacher.transcript(FIG6)
    assert teacher.turn.mode == "execution" and teacher.turn.training is None
    assert without_text(kb.load("sound the alert")) == without_text(examples.sound_the_alert())


def test_fig7_patrol_the_lab_with_drive_around_the_lab_on_the_fly(teacher, kb):
    teacher.transcript(FIG6)
    teacher.new_session()
    modes = []
    for text, at, expected in FIG7:
        assert teacher.reply(text, at) == expected, text
        modes.append(teacher.turn.training)
    # the on-the-fly task is trained between "Yes" and the verification's "Yes"
    assert modes[3:8] == ["drive around the lab"] * 5
    assert modes[8:] == ["patrol the lab"] * 5
    assert without_text(kb.load("drive around the lab")) == \
        without_text(examples.drive_around_the_lab())
    assert without_text(kb.load("patrol the lab")) == without_text(examples.patrol_the_lab())
    # the transcript ends without "Thank you": the task is stored as it was taught
    assert teacher.turn.mode == "training"


def test_fig11_give_the_qrio_tour_with_before_and_fail(teacher, kb):
    teacher.transcript(FIG11)
    assert without_text(kb.load("give the QRIO tour")) == \
        without_text(examples.give_the_qrio_tour())


def test_aibo_tour_trained_similarly(teacher, kb):
    teacher.transcript(AIBO)
    assert without_text(kb.load("give the AIBO tour")) == without_text(give_the_aibo_tour())


def test_fig12_talk_about_the_robots_two_tries(teacher, kb):
    teacher.transcript(FIG11)
    teacher.transcript(AIBO)
    teacher.transcript(FIG12)
    assert kb.load("talk about the robots") == examples.talk_about_the_robots()
    assert teacher.turn.mode == "execution"


def test_fig13_give_the_lab_tour_calls_a_todolist(teacher, kb):
    for _, lines in ALL:
        teacher.transcript(lines)
    assert without_text(kb.load("give the lab tour")) == without_text(give_the_lab_tour())
    assert kb.load("give the lab tour").item("3").activity == "talk about the robots"


def test_describe_reads_the_taught_tasks_back(teacher, kb):
    for _, lines in ALL:
        teacher.transcript(lines)
    assert teacher.reply("Describe patrol the lab") == (
        "You said while Kevin is not here, drive around the lab. Meanwhile, if you see someone, "
        "sound the alert, then resume patrol the lab.")
    assert teacher.reply("Describe drive around the lab") == (
        "You said go to the door. Go to the QRIOs. Go to the AIBOs.")
    assert teacher.reply("Describe sound the alert") == (
        "You said if you see Kevin, say hi Kevin. Otherwise, say intruder alert.")
    assert teacher.reply("Describe talk about the robots") == (
        "You said give the QRIO tour. Give the AIBO tour. I attempt each item at most 2 times.")
    assert teacher.reply("describe give the lab tour") == (
        "You said go to the door. Say welcome to the multi-robot lab. Talk about the robots. "
        "Go to the lab center. Say thank you for visiting.")


# --------------------------------------------------------------------------- on the robot


def _events(result):
    return [(e["event"], e.get("location") or e.get("text") or e.get("activity"),
             round(e["t"], 3)) for e in result.transcript]


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    with KnowledgeBase.open(tmp_path_factory.mktemp("taught") / "kb.sqlite3") as kb:
        t = Teacher(kb)
        for _, lines in ALL:
            t.transcript(lines)
        yield kb


def test_taught_lab_tour_runs_like_the_handwritten_one_fig15(taught, lab_tour):
    """The taught tour against the hand-written one's run (``lab_tour``, tests/conftest.py:
    made once per session, tests/sim/test_lab.py checks it against the paper)."""
    from sim.runner import run
    from sim.worlds.lab import TOUR_PEOPLE
    world = {"world": "lab", "robot": {"at": "door"}, "people": TOUR_PEOPLE}
    a = run(taught, "give the lab tour", world, max_time=300)
    b = lab_tour
    assert a.status == b.status == "success"
    assert _events(a) == _events(b)
    says = [e["text"] for e in a.transcript if e["event"] == "say"]
    assert says[-1] == "thank you for visiting"
    assert any(e["event"] == "retry" for e in a.transcript)


def test_taught_patrol_runs_like_the_handwritten_one_fig9(taught, lab_patrol):
    """The taught patrol against the hand-written one's whole run (``lab_patrol``): both
    interrupts, then the loop's end when Kevin is here."""
    from sim.runner import run
    from sim.worlds.lab import PATROL_PEOPLE
    world = {"world": "lab", "people": PATROL_PEOPLE}
    a = run(taught, "patrol the lab", world, max_time=300)
    b = lab_patrol
    assert a.status == b.status == "success"
    assert _events(a) == _events(b)
    says = [e["text"] for e in a.transcript if e["event"] == "say"]
    assert says[:2] == ["hi Kevin", "intruder alert"]


#: an unseen task combining the constructs: an if (with exit) inside a while, "before" joining
#: the if's False branch to the rest of the loop body, "After that" leaving the loop
CHECK_THE_LAB = [
    ("When I say check the lab", None, "Ok, let's begin."),
    ("While you do not see Paul", None, OK),
    ("go to the QRIOs", None, OK),
    ("If you see Kevin", None, OK),
    ("say hello Kevin", None, OK),
    ("Exit task", None, OK),
    ("before", None, OK),
    ("go to the AIBOs", None, OK),
    ("After that", None, OK),
    ("say hello Paul", None, OK),
    ("Thank you", None, "Task training is complete. Thank you."),
]


@pytest.mark.parametrize("people, status, says, places", [
    # Kevin waits at the QRIOs: the if's True branch exits the task with success
    ([{"name": "Kevin", "at": [10.3, 2.3], "from": 0}], "success", ["hello Kevin"], ["QRIOs"]),
    # Paul stands in view of the lab center from the start: the loop is never entered
    ([{"name": "Paul", "at": [6.5, 5.0], "from": 0}], "success", ["hello Paul"], []),
    # nobody: the loop drives QRIOs -> AIBOs -> QRIOs ... until the time runs out
    ([], "timeout", [], ["QRIOs", "AIBOs", "QRIOs", "AIBOs"]),
])
def test_unseen_task_taught_by_dialog_runs_on_the_robot(kb, people, status, says, places):
    from sim.runner import run
    t = Teacher(kb)
    t.transcript(CHECK_THE_LAB)
    result = run(kb, "check the lab", {"world": "lab", "people": people}, max_time=90)
    assert result.status == status
    assert [e["text"] for e in result.transcript if e["event"] == "say"] == says
    gotos = [e["location"] for e in result.transcript if e["event"] == "goto"]
    assert gotos[:len(places)] == places and (places or not gotos)
