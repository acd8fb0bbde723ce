"""Where seed 002's teaching parts live (kept so ``from sim import teacher`` still works).

``sim/teacher.py`` once held all of them; each concept now has its module (issue #14 item 8):

* following a leader (section 3.1): :mod:`sim.follow` -- ``follow``, ``TrailFollower``;
* recording the learner's TRACE (section 3.1): :mod:`sim.learner` -- ``Learner``;
* the scripted human and its demonstrations (sections 3.1, 4.1; figs. 4, 6):
  :mod:`sim.human_teacher` -- ``HumanTeacher``, ``human_teaches``, the scripts;
* a robot teaching a robot (sections 3.1, 5): :mod:`sim.robot_teacher` -- ``robot_teaches``,
  ``learn_from_robot``;
* one run and what it produced: :mod:`sim.episodes` -- ``Episode``, ``run_network``;
* the experiments and their statistics (sections 4.1, 5.2): :mod:`sim.experiments`;
* the structural inspection of a learned network (section 4.1): :mod:`reasoning.
  network_structure` -- ``steps``, ``same_task``, ``sequence``.

New code imports from those modules; this one only re-exports their public names.
"""

from reasoning.network_structure import same_task, sequence, steps  # noqa: F401
from sim.episodes import Episode, run_network  # noqa: F401
from sim.experiments import (Chain, base_case, binomial_ci, geometric_ci,  # noqa: F401
                             learning_from_humans, transfer_chain)
from sim.follow import FOLLOW_DISTANCE, TrailFollower, follow  # noqa: F401
from sim.human_teacher import (WAIT_FOR_ROBOT, WALK, HumanTeacher, Step,  # noqa: F401
                               delivery_script, human_teaches, jittered, visiting_script)
from sim.learner import Learner  # noqa: F401
from sim.robot_teacher import (AFTER, ROBOT_EPSILON, ROBOT_RADIUS, SIGNAL_HOLD,  # noqa: F401
                               learn_from_robot, robot_teaches)
