"""The built-in ``cleaning``: the plate-cleaning scene of seed 003 (section IV-C).

A sponge on the ``sink``, a plate on the ``table``. The cleaning task reaches the sponge, takes
it, moves it above the plate, wipes the plate, moves the sponge back and releases it.
"""

import math

SCENARIO = {
    "locations": {"start": [0.0, 0.0], "table": [1.25, 0.0], "sink": [0.0, 1.25]},
    "obstacles": [
        {"from": [-1.5, -1.5], "to": [4.5, -1.5]},
        {"from": [4.5, -1.5], "to": [4.5, 4.5]},
        {"from": [4.5, 4.5], "to": [-1.5, 4.5]},
        {"from": [-1.5, 4.5], "to": [-1.5, -1.5]},
    ],
    "robot": {"at": "start", "yaw": 0.0},
    "people": [],
    "targets": [],
    "zones": {
        "table": {"pose": [2.5, 0.0, 0.0], "objects": [
            {"id": "plate", "type": "plate", "pos": [-0.05, 0.0, 0.0]}]},
        "sink": {"pose": [0.0, 2.5, round(math.pi / 2, 6)], "objects": [
            {"id": "sponge", "type": "sponge", "pos": [-0.1, 0.0, 0.0]}]},
    },
}
