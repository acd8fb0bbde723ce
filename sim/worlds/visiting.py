"""The built-in ``visiting``: the environment of seed 002's robot-to-robot experiment (section
4.1 "Learning from robots", fig. 6(a)), the arena set up for the visiting-targets task: a gate
of yellow and light orange, the light green target to visit, a return gate of pink and orange,
and two distractors (green at the top, yellow at the bottom right). The robot starts in front
of the first gate. The coordinates are :data:`sim.worlds.arena.VISITING`'s.
"""

import copy

from sim.worlds.arena import VISITING

SCENARIO = copy.deepcopy(VISITING)
