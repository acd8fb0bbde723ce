"""The built-in ``kitchen``: the kitchen-like set-up of seed 001 section V.

Two zones of interest, the sink and the table, each a piece of furniture with its own frame
(the paper's markers): object positions are in that frame (eq. 2), so moving a zone (give
``"zones": {"table": {"pose": [x, y, yaw], ...}}``) moves its furniture and its objects and a
learned task map still applies. The robot works a zone from its -x edge, or from its +x edge
for what lies beyond the arm's reach from there. The start state is the paper's first perform test: the bowl and the glass on the
sink at the printed positions (section V-A), the table empty. The room is 6 m x 6 m.
"""

import math

from sim.worlds import room

SCENARIO = {
    "locations": {
        "start": [0.0, 0.0],
        "table": [1.25, 0.0],  # where the robot stands to look at the table
        "sink": [0.0, 1.25],
    },
    "obstacles": room(-1.5, -1.5, 4.5, 4.5),
    "robot": {"at": "start", "yaw": 0.0},
    "people": [],
    "targets": [],
    "zones": {
        "table": {"pose": [2.5, 0.0, 0.0], "objects": []},
        "sink": {"pose": [0.0, 2.5, round(math.pi / 2, 6)], "objects": [
            {"id": "bowl", "type": "bowl", "pos": [-0.1326, 0.0051, 0.0]},
            {"id": "glass", "type": "glass", "pos": [-0.0512, 0.0123, 0.0]},
        ]},
    },
}
