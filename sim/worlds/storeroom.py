"""The built-in ``storeroom``: a world for seed 002's two behaviors no arena task uses,
OpenDoor and Push (section 4.1: the robots "open doors, pick up, drop, and push objects").

Two rooms, 8 m x 5 m together, split by a wall at x = 4 with a 1.2 m doorway closed by the
``door`` (hinged at its lower post, opening into the far room); in the far room a light crate
(``crate``, 0.4 m cube, 4 kg) stands on the floor in front of the doorway. The task
:func:`clear_the_way` (a dialog-style task: open the door, push the crate, go to the
``loading bay``) uses both behaviors. Coordinates are metres, origin in the lower-left corner.
"""

from sim.worlds import room

SCENARIO = {
    "locations": {"start": [1.2, 2.1], "doorway": [3.1, 2.1], "far room": [5.2, 2.1],
                  "loading bay": [6.8, 3.9]},
    "obstacles": room(0.0, 0.0, 8.0, 5.0) + [
        {"from": [4.0, 0.0], "to": [4.0, 1.5]},
        {"from": [4.0, 2.7], "to": [4.0, 5.0]},
    ],
    "robot": {"at": "start", "yaw": 0.0},
    "people": [],
    "targets": [],
    "doors": {"door": {"from": [4.0, 1.55], "to": [4.0, 2.65], "open": False}},
    "props": [{"name": "crate", "shape": "box", "at": [5.6, 2.1, 0.2],
               "size": [0.2, 0.2, 0.2], "color": [0.75, 0.55, 0.3, 1.0], "mass": 4.0}],
}


def clear_the_way():
    """Open the door, push the crate out of the doorway's line, drive to the loading bay."""
    from kb.structures import Task, TaskItem
    return Task("clear the way", [
        TaskItem("1", activity="go to", params={"location": "doorway"}, on_success="2"),
        TaskItem("2", activity="open the door", params={"door": "door"}, on_success="3"),
        TaskItem("3", activity="push", params={"target": "crate"}, on_success="4"),
        TaskItem("4", activity="go to", params={"location": "loading bay"}),
    ], first="1")
