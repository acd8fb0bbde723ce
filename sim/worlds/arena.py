"""The built-in ``arena``: seed 002's 5.4 m x 6.6 m arena, set up for the object-delivery task
(section 4.1, fig. 4(a)).

The paper shows the arena only as a photograph with coloured targets: the source (light
green) with the orange box near it, a gate of two targets (light orange on the left, yellow on
the right as the robot drives up), the destination (dark green), and two distractors on the
left (orange and yellow; the yellow one is named ``left-yellow`` here so it is a different
Track target from the gate's). Coordinates (metres, origin in the lower-left corner) are
chosen for our robot, a Husky about 1 m long: the gate is 2 m wide so it passes 1 m from each
post, and the source is reached across open floor. The box starts on a thin stand beside the
source, at the height the arm reaches; :data:`PROPS` lists the box and the stand, and the
SCENARIO carries them as ``props``.

:data:`VISITING` is fig. 6(a), the environment of the robot-to-robot experiment: a gate of
yellow and light orange, the light green target to visit, a return gate of pink and orange,
and two distractors (green at the top, yellow at the bottom right).
"""

from sim.worlds import room

W, H = 5.4, 6.6

WALLS = room(0.0, 0.0, W, H)

#: bodies the delivery task needs beyond the targets: (name, shape, centre, size, rgba, mass)
PROPS = [
    ("stand", "cylinder", (3.72, 0.62, 0.25), (0.06, 0.5), (0.5, 0.5, 0.5, 1), 0.0),
    ("box", "box", (3.72, 0.62, 0.56), (0.06, 0.06, 0.06), (1.0, 0.5, 0.0, 1), 0.15),
]

SCENARIO = {
    "locations": {
        "start": [1.5, 1.1],
        "source": [4.3, 1.1],
        "gate": [2.7, 3.4],
        "destination": [2.7, 6.0],
    },
    "obstacles": WALLS,
    "robot": {"at": "start", "yaw": 0.0},
    "people": [],
    "targets": [
        {"name": "light-green", "color": "light-green", "at": [4.3, 1.1]},
        {"name": "light-orange", "color": "light-orange", "at": [1.7, 3.4]},
        {"name": "yellow", "color": "yellow", "at": [3.7, 3.4]},
        {"name": "dark-green", "color": "dark-green", "at": [2.7, 6.0]},
        {"name": "orange", "color": "orange", "at": [0.5, 2.3]},
        {"name": "left-yellow", "color": "yellow", "at": [0.5, 5.2]},
    ],
}

SCENARIO["props"] = [
    {"name": name, "shape": shape, "at": list(at), "size": list(size), "color": list(rgba),
     "mass": mass} for name, shape, at, size, rgba, mass in PROPS]

VISITING = {
    "locations": {"start": [4.05, 1.95], "gate": [4.05, 3.15], "visit": [4.05, 6.0],
                  "return gate": [1.0, 4.2]},
    "obstacles": WALLS,
    "robot": {"at": "start", "yaw": 1.5708},
    "people": [],
    "targets": [
        {"name": "yellow", "color": "yellow", "at": [5.0, 3.15]},
        {"name": "light-orange", "color": "light-orange", "at": [3.1, 3.15]},
        {"name": "light-green", "color": "light-green", "at": [4.05, 6.0]},
        {"name": "pink", "color": "pink", "at": [0.3, 4.2]},
        {"name": "orange", "color": "orange", "at": [1.7, 4.2]},
        {"name": "green", "color": "green", "at": [0.3, 6.35]},
        {"name": "bottom-yellow", "color": "yellow", "at": [1.8, 0.5]},
    ],
}

#: where a learner starts in the visiting task: behind its teacher (who starts at "start")
VISITING_LEARNER = {"at": [4.05, 0.6], "yaw": 1.5708}
