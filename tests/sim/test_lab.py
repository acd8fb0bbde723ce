"""The seed-000 experiments on the simulated robot in the built-in lab (section VII).

Fig. 9 (Patrol the lab) and fig. 15 (Give the lab tour), run from the stored structures of
kb/examples.py (plus "give the AIBO tour" and "give the lab tour", sim/worlds/lab.py), with
people scheduled as in the paper. Simulated time, pybullet DIRECT, deterministic. Each run is
made once per session (``lab_patrol`` and ``lab_tour`` in tests/conftest.py): the tasks taught
by dialog are compared with the same runs (tests/reasoning/test_dialog_transcripts.py).
"""

from __future__ import annotations

import pytest

#: fig. 9's "Goto" timestamps (s), first two rounds
PAPER_PATROL = [("door", 0), ("QRIOs", 13), ("AIBOs", 35), ("door", 52), ("QRIOs", 79),
                ("AIBOs", 103)]


@pytest.fixture
def patrol(lab_patrol):
    """The run of the hand-written task, made once per session (tests/conftest.py)."""
    return lab_patrol


@pytest.fixture
def tour(lab_tour):
    return lab_tour


def _seq(result, names=("goto", "say", "ask", "interrupt", "resume", "retry")):
    out = []
    for e in result.transcript:
        if e["event"] in names:
            out.append((e["event"], e.get("location") or e.get("text") or e.get("activity")))
    return out


def test_patrol_the_lab_fig9_route_and_timing(patrol):
    gotos = [(e["location"], e["t"]) for e in patrol.events("goto")]
    assert [g for g, _ in gotos[:6]] == [g for g, _ in PAPER_PATROL]
    for (place, t), (_, paper_t) in zip(gotos, PAPER_PATROL):
        assert abs(t - paper_t) <= 0.2 * paper_t + 4, (place, t, paper_t)


def test_patrol_the_lab_fig9_interrupts_greet_kevin_and_alarm_on_paul(patrol):
    seq = _seq(patrol)
    i = seq.index(("interrupt", "sound the alert"))
    # Kevin walks in on the way to the AIBOs: the robot stops, greets him, resumes that Goto
    assert seq[i - 1] == ("goto", "AIBOs")
    assert seq[i + 1:i + 3] == [("say", "hi Kevin"), ("resume", "sound the alert")]
    assert seq[i + 3] == ("goto", "door")
    j = seq.index(("interrupt", "sound the alert"), i + 1)
    assert seq[j - 1] == ("goto", "door")
    assert seq[j + 1:j + 3] == [("say", "intruder alert"), ("resume", "sound the alert")]
    assert seq[j + 3] == ("goto", "QRIOs")
    first = patrol.events("interrupt")[0]["t"]
    assert 108 <= first <= 109
    # the robot stood still while it spoke
    say_t = [e["t"] for e in patrol.events("say")][0]
    speeds = [p for p in patrol.path if say_t + 0.3 <= p[0] <= say_t + 1.0]
    assert speeds and max(abs(a[1] - b[1]) + abs(a[2] - b[2])
                          for a, b in zip(speeds, speeds[1:])) < 0.03


def test_patrol_the_lab_obstacles_hide_people(patrol):
    said = [e["text"] for e in patrol.events("say")]
    assert "intruder alert" in said
    # Manuela, in the office behind the partitions the whole run, never triggered an alert:
    # exactly Kevin (twice: walking in, then at the QRIOs) and Paul were seen
    assert said == ["hi Kevin", "intruder alert", "hi Kevin"]


def test_patrol_the_lab_while_loop_stops_when_kevin_is_here(patrol):
    assert patrol.status == "success"
    pre = patrol.events("precondition")
    assert pre and pre[-1]["condition"] == "Kevin is not here" and pre[-1]["kind"] == "permanent"
    end = patrol.transcript[-1]
    assert end["event"] == "task_end" and end["label"] == "patrol the lab"
    assert end["status"] == "success"
    assert patrol.sim_time < 200


def test_give_the_lab_tour_fig15(tour):
    seq = _seq(tour, ("goto", "say", "ask", "retry"))
    assert seq == [
        ("goto", "door"), ("say", "welcome to the multi-robot lab"),
        ("goto", "QRIOs"), ("say", "these are the QRIOs"),
        ("say", "unfortunately Kevin is not around to talk about the QRIOs"),
        ("goto", "AIBOs"), ("say", "these are the AIBOs"),
        ("ask", "Paul, could you please talk about the AIBOs?"),
        ("say", "that concludes the AIBOs tour"),
        ("retry", "give the QRIO tour"), ("goto", "QRIOs"), ("say", "these are the QRIOs"),
        ("ask", "Kevin, could you please talk about the QRIOs?"),
        ("say", "that concludes the QRIOs tour"),
        ("goto", "lab center"), ("say", "thank you for visiting"),
    ]
    assert tour.status == "success"
    ends = {(e["label"], e["status"]) for e in tour.events("task_end")}
    assert ("give the QRIO tour", "fail") in ends and ("give the QRIO tour", "success") in ends
    assert ("talk about the robots", "success") in ends
    ask = tour.events("ask")
    assert [a["person"] for a in ask] == ["Paul", "Kevin"]
    # Paul talked for his 8 s before the tour went on
    paul_end = next(e for e in tour.events("ask_end") if e["person"] == "Paul")
    assert paul_end["status"] == "success" and paul_end["t"] - ask[0]["t"] >= 8
    assert 60 <= tour.sim_time <= 200  # the paper's tour took 106 s


def test_transcripts_are_in_time_order(patrol, tour):
    for r in (patrol, tour):
        ts = [e["t"] for e in r.transcript]
        assert ts == sorted(ts)
