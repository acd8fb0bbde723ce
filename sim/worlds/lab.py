"""The built-in ``lab``: the multi-robot lab of seed 000 (figs. 8-10, 14 and 16).

The paper shows the lab only as sketches with four labelled places: the door, the QRIOs, the
AIBOs and the lab center. Coordinates here (metres) are chosen so that driving between them at
the robot's speed takes about as long as the paper's transcripts show (fig. 9: door to QRIOs
~22 s, QRIOs to AIBOs ~17 s, AIBOs to door ~27 s). The room is 12 m x 11 m with the door gap in
the lower-left wall. Two partitions close off an office in the upper-right corner, and a
bookshelf stands left of the lab centre: people there are hidden from the robot ("the robot
cannot see people when an obstacle obstructs its view", section VII-A). The ``door`` is a
hinged panel in that gap, open by default (it swings out of the room); a scenario closes it
with ``"doors": {"door": {"open": false}}``. No people by default:
a run's scenario schedules them (``{"world": "lab", "people": [...]}``).
"""

SCENARIO = {
    # the lab's door (the gap in the bottom wall) is open unless a scenario shuts it
    "locations": {
        "door": [1.2, 1.2],
        "QRIOs": [9.5, 3.2],
        "AIBOs": [5.0, 9.5],
        "lab center": [5.5, 5.0],
        "office": [10.5, 8.8],
    },
    "obstacles": [
        # the walls (the door is the gap between x = 0 and x = 2.2 on the bottom wall)
        {"from": [2.2, 0.0], "to": [12.0, 0.0]},
        {"from": [12.0, 0.0], "to": [12.0, 11.0]},
        {"from": [12.0, 11.0], "to": [0.0, 11.0]},
        {"from": [0.0, 11.0], "to": [0.0, 0.0]},
        # the office partitions (upper right)
        {"from": [8.8, 7.0], "to": [12.0, 7.0]},
        {"from": [8.8, 7.0], "to": [8.8, 9.6]},
        # a bookshelf left of the lab centre
        {"from": [1.8, 6.2], "to": [2.8, 7.6]},
    ],
    "robot": {"at": "lab center", "yaw": 0.0},
    "people": [],
    "targets": [],
    "doors": {"door": {"from": [2.2, 0.0], "to": [0.05, 0.0], "open": True}},
}


def give_the_aibo_tour():
    """Seed 000 section VII-B: "trained similarly" to the QRIO tour (fig. 11), with Paul."""
    from kb.structures import Condition, Task, TaskItem
    return Task("give the AIBO tour", [
        TaskItem("1", activity="go to", params={"location": "AIBOs"}, on_success="2",
                 text="come here"),
        TaskItem("2", activity="say", params={"text": "these are the AIBOs"}, on_success="3"),
        TaskItem("3", "if", condition=Condition("present", "Paul", text="Paul is there"),
                 on_success="4", on_failure="5"),
        TaskItem("4", activity="ask", params={"person": "Paul", "text": "talk about the AIBOs"},
                 on_success="7"),
        TaskItem("5", activity="say", params={"text": "unfortunately Paul is not around to "
                                                      "talk about the AIBOs"}, on_success="6"),
        TaskItem("6", "fail"),
        TaskItem("7", activity="say", params={"text": "that concludes the AIBOs tour"}),
    ], first="1")


def give_the_lab_tour():
    """Seed 000 fig. 13: come here (the door), welcome, talk about the robots, come here (the
    lab center), thank you for visiting."""
    from kb.structures import Task, TaskItem
    return Task("give the lab tour", [
        TaskItem("1", activity="go to", params={"location": "door"}, on_success="2",
                 text="come here"),
        TaskItem("2", activity="say", params={"text": "welcome to the multi-robot lab"},
                 on_success="3"),
        TaskItem("3", activity="talk about the robots", on_success="4"),
        TaskItem("4", activity="go to", params={"location": "lab center"}, on_success="5",
                 text="come here"),
        TaskItem("5", activity="say", params={"text": "thank you for visiting"}),
    ], first="1")


def lab_tasks() -> list:
    """Every structure the lab experiments run, in an order that can be stored one by one:
    kb/examples.py's seed tasks and the two written out here."""
    from kb import examples
    return [examples.sound_the_alert(), examples.drive_around_the_lab(),
            examples.patrol_the_lab(), examples.give_the_qrio_tour(), give_the_aibo_tour(),
            examples.talk_about_the_robots(), give_the_lab_tour()]


#: Who is where, and when, in the seed's execution runs (fig. 9: Kevin walks in while the robot
#: drives from the QRIOs to the AIBOs in the second round, Paul while it drives to the door; then
#: Kevin comes to the QRIOs and stays, which ends the while loop; Manuela sits in the office
#: behind the partitions all along. Fig. 15: Paul waits at the AIBOs; Kevin reaches the QRIOs
#: only after the first visit). Shared by the demo and the tests.
PATROL_PEOPLE = [
    {"name": "Kevin", "at": [8.3, 10.2], "from": 108, "until": 116},
    {"name": "Paul", "at": [0.8, 6.0], "from": 130, "until": 137},
    {"name": "Kevin", "at": [10.3, 2.3], "from": 150},
    {"name": "Manuela", "at": "office", "from": 0},
]
TOUR_PEOPLE = [
    {"name": "Paul", "at": [5.8, 10.3], "from": 0, "until": 90, "talk": 8},
    {"name": "Kevin", "at": [10.3, 2.3], "from": 50, "talk": 8},
]
