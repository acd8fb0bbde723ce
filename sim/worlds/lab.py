"""The built-in ``lab``: the multi-robot lab of seed 000 (figs. 8-10, 14 and 16).

The paper shows the lab only as sketches with four labelled places: the door, the QRIOs, the
AIBOs and the lab center. Coordinates here (metres) are chosen so that driving between them at
the robot's speed takes about as long as the paper's transcripts show (fig. 9: door to QRIOs
~22 s, QRIOs to AIBOs ~17 s, AIBOs to door ~27 s). The room is 12 m x 11 m with the door gap in
the lower-left wall. Two partitions close off an office in the upper-right corner, and a
bookshelf stands left of the lab centre: people there are hidden from the robot ("the robot
cannot see people when an obstacle obstructs its view", section VII-A). No people by default:
a run's scenario schedules them (``{"world": "lab", "people": [...]}``).
"""

SCENARIO = {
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
}
