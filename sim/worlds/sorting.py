"""The built-in ``sorting``: the orange-sorting set-up of seed 003 (section IV-B, fig. 4).

Four zones of interest, each a top the arm works from its frame's -x side: the ``table`` with
the oranges, the ``squeeze_area`` where an orange's quality is checked, the ``box`` for good
oranges and the ``trash`` for bad ones. A destination value of an inferred task names a zone
by class (``Box`` -> ``box``, ``SqueezeArea`` -> ``squeeze_area``, ``Trash`` -> ``trash``).
An orange is good (rigid when squeezed) unless its id says ``bad`` or ``soft``.
"""

import math

from sim.worlds import room

SCENARIO = {
    "locations": {"start": [0.0, 0.0], "table": [1.25, 0.0], "box": [0.0, 1.25],
                  "trash": [0.0, -1.25], "squeeze area": [-1.25, 0.0]},
    "obstacles": room(-4.0, -4.0, 4.0, 4.0),
    "robot": {"at": "start", "yaw": 0.0},
    "people": [],
    "targets": [],
    "zones": {
        "table": {"pose": [2.5, 0.0, 0.0], "objects": [
            {"id": "good_orange", "type": "orange", "pos": [-0.1, 0.0, 0.0]},
            {"id": "bad_orange", "type": "orange", "pos": [-0.1, 0.2, 0.0]},
        ]},
        "box": {"pose": [0.0, 2.5, round(math.pi / 2, 6)], "objects": []},
        "trash": {"pose": [0.0, -2.5, round(-math.pi / 2, 6)], "objects": []},
        "squeeze_area": {"pose": [-2.5, 0.0, round(math.pi, 6)], "objects": []},
    },
}
