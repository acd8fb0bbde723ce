"""The built-in ``cleaning``: the plate-cleaning scene of seed 003 (section IV-C).

A sponge on the ``sink``, a plate on the ``table``. The cleaning task reaches the sponge, takes
it, moves it above the plate, wipes the plate, moves the sponge back and releases it.
"""

import copy
import math

from sim.worlds import kitchen

# the kitchen's room, furniture and places; a plate on the table and a sponge on the sink
SCENARIO = {**copy.deepcopy(kitchen.SCENARIO), "zones": {
    "table": {"pose": [2.5, 0.0, 0.0], "objects": [
        {"id": "plate", "type": "plate", "pos": [-0.05, 0.0, 0.0]}]},
    "sink": {"pose": [0.0, 2.5, round(math.pi / 2, 6)], "objects": [
        {"id": "sponge", "type": "sponge", "pos": [-0.1, 0.0, 0.0]}]},
}}
