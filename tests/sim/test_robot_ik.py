"""The one inverse kinematics (``Robot.arm_ik``): joint limits, rest posture, and a check of
the solution by forward kinematics that agrees with pybullet's own link state."""

from __future__ import annotations

import math
import random

import pybullet as p

from sim import robot as robot_mod
from sim.activity import Command
from sim.scenario import scenario_from
from sim.world import World


def _world() -> World:
    return World(scenario_from({"locations": {"o": [0, 0]}, "robot": {"at": "o"}}))


def test_forward_kinematics_matches_pybullet():
    with _world() as w:
        w.step(0.5)
        arm, c = w.robot.arm, w.client
        rng = random.Random(14)
        for _ in range(5):
            q = [rng.uniform(-1.5, 1.5) for _ in w.robot.arm_joints]
            for j, v in zip(w.robot.arm_joints, q):
                p.resetJointState(arm, j, v, physicsClientId=c)
            link = p.getLinkState(arm, robot_mod.EE_LINK, computeForwardKinematics=True,
                                  physicsClientId=c)
            assert math.dist(w.robot.forward(q), link[4]) < 1e-5


def test_arm_ik_keeps_the_limits_and_says_whether_it_reaches():
    with _world() as w:
        w.step(0.5)
        first = w.robot.arm_ik((0.6, 0.0, 0.7))  # from the folded arm: close, maybe not there
        assert first.error < 0.1
        for _ in range(10):  # solved again as the arm moves, the solution is there
            w.act(Command(arm_target=(0.6, 0.0, 0.7)))
            w.step(0.1)
        near = w.robot.arm_ik((0.6, 0.0, 0.7))
        assert near.within
        assert all(lo - 1e-6 <= q <= hi + 1e-6 for q, lo, hi in
                   zip(near.joints, robot_mod.IK_LOWER, robot_mod.IK_UPPER))
        far = w.robot.arm_ik((3.0, 0.0, 0.7))  # 3 m away: beyond the arm's 1.3 m
        assert not far.within and far.error > 1.0


def test_every_arm_target_goes_through_it_and_the_arm_gets_there():
    with _world() as w:
        target = (0.6, 0.1, 0.7)
        for _ in range(30):
            w.act(Command(arm_target=target))
            w.step(0.1)
        reach = w.sense().extra["reach"]
        assert reach is w.reach and reach.target == target and reach.within
        assert math.dist(w.robot.end_effector(), target) < 0.03
