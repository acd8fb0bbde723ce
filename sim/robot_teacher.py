"""A robot teaching another robot by demonstration (seed 002 sections 3.1 and 5).

A robot teacher is a robot running a learned network (:class:`~sim.network_executor.
NetworkActivity`); it broadcasts a one-bit signal each time it achieves one of the network's
behaviors, and the learner marks those moments salient: "The marker and the binary message
carry the same information" (section 3.1). The learner -- an arm-less base starting behind
its teacher -- does nothing with its wheels but follow; its behaviors watch and every tick
becomes one frame of a TRACE (:class:`sim.learner.Learner`), learned into a network at the
end. :func:`robot_teaches` is one transmission; :func:`learn_from_robot` is what
``POST /networks`` with a ``teacher`` runs. Section 5.2's chains of transmissions are in
:mod:`sim.experiments`.

Choices (``docs/networks.md``): the learner retraces its teacher's path
(:class:`sim.follow.TrailFollower`) from ``FOLLOW_DISTANCE`` behind, so it sees each target
from about where the teacher did; the teacher's body hides targets behind it
(``ROBOT_RADIUS``); the one-bit signal stays in force ``SIGNAL_HOLD`` seconds, like a marker
held up; sightings up to ``ROBOT_EPSILON`` apart are merged (the teacher hides targets for
seconds at a time); the learner watches ``AFTER`` seconds more while the finished teacher
drives on out of its way.
"""

from __future__ import annotations

import math
import time

from kb.structures import BehaviorNetwork
from reasoning.behavior_network import learn_network
from reasoning.network_structure import same_task
from sim.activity import ActivitySelector, Command
from sim.arena import Base, sense_base
from sim.behaviors import AvoidObstacles
from sim.episodes import Episode, draw, target_names, world_for
from sim.follow import FOLLOW_DISTANCE, TrailFollower
from sim.learner import Learner
from sim.network_executor import NetworkActivity
from sim.world import TICK

#: what of a teacher robot hides targets from its follower: its base is 0.39 m high and the
#: targets 0.6 m, so only the folded arm above the base (a column about 0.12 m in radius) does
ROBOT_RADIUS = 0.12
ROBOT_EPSILON = 5.0  # s: a robot teacher hides targets from its follower for seconds
AFTER = 6.0  # s the learner keeps watching after its teacher is done (the teacher drives on)
SIGNAL_HOLD = 4.0  # s a robot's one-bit "pay attention" message stays in force, like a marker


def robot_teaches(network: BehaviorNetwork, scenario, label: str, seed: int = 0,
                  noise: tuple[float, float] = (0.0, 0.0), max_time: float = 200.0,
                  picture=None, epsilon: float = ROBOT_EPSILON) -> Episode:
    """One robot-to-robot transmission: the teacher runs ``network`` (and signals each achieved
    behavior); the learner, an arm-less base starting behind it, follows and learns. Both
    robots' trackers get ``noise`` (deg, m), seeded apart."""
    wall = time.perf_counter()
    with world_for(scenario, seed, props=False) as w:
        targets = target_names(w.scenario)
        act = NetworkActivity(network, {"seed": seed, "angle_noise": noise[0],
                                        "distance_noise": noise[1], "targets": targets})
        x, y, yaw = w.robot.pose()
        learner_base = Base(w, (x - FOLLOW_DISTANCE * math.cos(yaw),
                                y - FOLLOW_DISTANCE * math.sin(yaw)), yaw)
        learner = Learner(targets, (), seed + 1000, noise[0], noise[1])
        follower = TrailFollower()
        selector = ActivitySelector()
        selector.start(act, 0)
        selector.start(AvoidObstacles(), 10)
        status, transcript, tpath, lpath = "timeout", [], [], []
        finished_at = heard = None
        while w.t < max_time:
            sensors = w.sense()
            if finished_at is None:
                cmd = selector.tick(sensors)
            else:  # done: the teacher goes on its way, out of the learner's view
                cmd = Command()
                cmd.drive(0.35, 0.0, "leave")
                AvoidObstacles()(sensors, cmd)
            transcript += [{"t": round(sensors.t, 1), **e} for e in cmd.events]
            if any(e["event"] == "signal" for e in cmd.events):
                heard = sensors.t
            signal = heard is not None and sensors.t - heard < SIGNAL_HOLD - 1e-9
            w.act(cmd)
            lsens = sense_base(w, learner_base)
            learner.observe(lsens, signal, [(sensors.pose[:2], ROBOT_RADIUS)])
            lpath.append(lsens.pose[:2])
            if not tpath or math.dist(tpath[-1], sensors.pose[:2]) > 0.05:
                tpath.append(sensors.pose[:2])
            v, wz = follower(lsens.pose, sensors.pose[:2], tpath)
            learner_base.drive(v, wz)
            done = [s for a, s in selector.finished if a is act]
            if done and finished_at is None:
                status, finished_at = done[0].word, w.t
            if finished_at is not None and w.t - finished_at >= AFTER - 1e-9:
                break
            w.step(TICK)
        paths = {"teacher": tpath, "learner": lpath}
        wall += draw(w, picture, paths)
        sim_time = w.t
    trace = learner.trace()
    learned = learn_network(trace, label, epsilon=epsilon)
    return Episode(status, sim_time, time.perf_counter() - wall, trace, learned, paths,
                   transcript, list(act.signals))


def learn_from_robot(network: BehaviorNetwork, world="arena", label: str | None = None,
                     seed: int = 0, max_time: float = 200.0) -> tuple[Episode, bool]:
    """Robot-to-robot teaching as ``POST /networks`` with a ``teacher`` asks for it (seed 002
    section 5): in ``world`` (a built-in world's name or a SCENARIO, default the ``arena``) a
    teacher robot runs ``network`` and signals each behavior it achieves; a learner follows,
    records its trace and learns a network labelled ``label``. Returns the episode and whether
    the learner's network *reproduces* the teacher's (the same task,
    :func:`reasoning.network_structure.same_task`, and the teacher completed its run). The
    learner has no gripper (seed 002's pair had one), so PickUp and Drop are not observed by
    it: a delivery network is not passed on whole, as in the paper, which taught robots only
    the visiting task."""
    ep = robot_teaches(network, world, label or network.label, seed=seed, max_time=max_time)
    reproduces = ep.status == "success" and same_task(ep.network, network)
    return ep, reproduces
