"""The simulated mobile manipulator: a Clearpath Husky with a Kuka iiwa arm, in pybullet.

Seed 000 section VI runs on CMAssist, a wheeled base that navigates, speaks and perceives
people; later seeds need an arm. Both are one robot here: ``husky/husky.urdf`` from
pybullet_data with ``kuka_iiwa/model_free_base.urdf`` mounted on its top plate by a fixed
constraint 0.5 m above the base frame, as bullet3's ``examples/pybullet/examples/
inverse_kinematics_husky_kuka.py`` does (``model.urdf`` has a static base and cannot ride).

Driving is by wheel velocity (skid steer) in simulated physics, so obstacles stop the base.
A skid-steered base slips when it turns; :meth:`Robot.drive` uses an effective track width
three times the wheel separation, so a commanded yaw rate is roughly the one obtained.
Top speed is 0.4 m/s, an indoor service robot's pace (the paper's transcripts imply about
0.4-0.5 m/s between the lab's locations).

The gripper is a fixed constraint between the arm's last link and the grasped object (made
only when the object is within ``GRASP_REACH`` of the end effector); the arm is position
controlled towards joint targets. :meth:`Robot.arm_ik` is the one inverse kinematics every arm
motion goes through (a ``Command.arm_target``: the task-map executor's reaches, the networks'
PickUp and Drop): pybullet's ``calculateInverseKinematics`` in its null-space form, with the
iiwa's joint limits and a rest posture reaching forward and down (``IK_LOWER`` ...
``IK_REST``; without them the solver drifts into folded solutions far from a table-top
target), and a check of the solution: :meth:`Robot.forward` puts the end effector where those
joints would (the arm's own kinematic chain, read once from pybullet), and the
:class:`Reach` says how far that is from the target and whether it is within
``IK_TOLERANCE``. These are the hooks the manipulation executors build on.
"""

from __future__ import annotations

import math
import os
import sys
from contextlib import contextmanager
from dataclasses import dataclass

import pybullet as p
import pybullet_data

WHEELS = (2, 3, 4, 5)  # front-left, front-right, rear-left, rear-right
WHEEL_RADIUS = 0.165
EFFECTIVE_HALF_TRACK = 0.555 / 2 * 3.0
WHEEL_FORCE = 100.0
MAX_SPEED = 0.4  # m/s
MAX_TURN = 1.2  # rad/s
ARM_MOUNT = (0.0, 0.0, 0.5)  # kuka base in the husky base frame
ARM_HOME = (0.0, 0.6, 0.0, -1.6, 0.0, 0.9, 0.0)  # folded above the top plate
EE_LINK = 6
GRASP_REACH = 0.15
DOWN = p.getQuaternionFromEuler((0, -math.pi, 0))  # the gripper pointing down
#: the robot's footprint radius (m), used by the planner to keep clear of walls
RADIUS = 0.55

#: null-space inverse kinematics for the Kuka iiwa: joint limits and a rest posture reaching
#: forward and down, so a target on a table top gets one consistent elbow-up solution
IK_LOWER = [-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05]
IK_UPPER = [-v for v in IK_LOWER]
IK_RANGE = [5.8, 4.0, 5.8, 4.0, 5.8, 4.0, 6.0]
IK_REST = [0.0, 0.9, 0.0, -1.2, 0.0, 1.0, 0.0]
IK_ITERATIONS = 200
IK_RESIDUAL = 1e-4
#: m between a target and where the solution puts the end effector for it to count as reached
IK_TOLERANCE = 0.02


@dataclass(frozen=True)
class Reach:
    """An inverse-kinematics solution: the joint targets for ``target`` and ``error``, the
    distance (m) from ``target`` at which those joints put the end effector."""

    target: tuple[float, float, float]
    joints: list[float]
    error: float

    @property
    def within(self) -> bool:
        """Whether the solution reaches the target (``error`` within ``IK_TOLERANCE``)."""
        return self.error <= IK_TOLERANCE


@contextmanager
def quiet_stdout():
    """Silence the C-level stdout while loading URDFs (the Husky's links without inertia make
    pybullet print warnings that would drown transcripts)."""
    try:
        sys.stdout.flush()
    except (AttributeError, OSError, ValueError):
        pass
    fd = 1
    try:
        saved = os.dup(fd)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


class Robot:
    """The Husky+Kuka in one pybullet client; ``body`` is the base, ``arm`` the Kuka."""

    def __init__(self, client: int, xy: tuple[float, float], yaw: float = 0.0) -> None:
        self.client = client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        orn = p.getQuaternionFromEuler((0, 0, yaw))
        with quiet_stdout():
            self.body = p.loadURDF("husky/husky.urdf", [xy[0], xy[1], 0.15], orn,
                                   physicsClientId=client)
        mount = p.multiplyTransforms([xy[0], xy[1], 0.15], orn, ARM_MOUNT, [0, 0, 0, 1])
        self.arm = p.loadURDF("kuka_iiwa/model_free_base.urdf", mount[0], mount[1],
                              physicsClientId=client)
        self.mount = p.createConstraint(self.body, -1, self.arm, -1, p.JOINT_FIXED, [0, 0, 0],
                                        [0, 0, 0], [-ARM_MOUNT[0], -ARM_MOUNT[1], -ARM_MOUNT[2]],
                                        [0, 0, 0, 1], physicsClientId=client)
        p.changeConstraint(self.mount, maxForce=1e5, physicsClientId=client)
        self.arm_joints = list(range(p.getNumJoints(self.arm, physicsClientId=client)))
        for j, q in zip(self.arm_joints, ARM_HOME):
            p.resetJointState(self.arm, j, q, physicsClientId=client)
        self.set_arm(list(ARM_HOME))
        # the arm's kinematic chain, for forward(): each joint's frame in its parent's centre
        # of mass frame (pybullet reports the rotation inverted), its axis, each link's
        # centre of mass in its own frame
        self._chain = []
        for j in self.arm_joints:
            info = p.getJointInfo(self.arm, j, physicsClientId=client)
            inertial = p.getDynamicsInfo(self.arm, j, physicsClientId=client)[3:5]
            orn = p.invertTransform((0, 0, 0), info[15])[1]
            self._chain.append((info[14], orn, info[13], inertial))
        self.held: int | None = None
        self.held_name: str | None = None
        self._grip: int | None = None

    # -- the base
    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the base in the world frame."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return pos[0], pos[1], p.getEulerFromQuaternion(orn)[2]

    def speed(self) -> float:
        lin, _ = p.getBaseVelocity(self.body, physicsClientId=self.client)
        return math.hypot(lin[0], lin[1])

    def drive(self, v: float, w: float) -> None:
        """Command forward speed ``v`` (m/s) and yaw rate ``w`` (rad/s), clamped to the limits."""
        v = max(-MAX_SPEED, min(MAX_SPEED, v))
        w = max(-MAX_TURN, min(MAX_TURN, w))
        left = (v - w * EFFECTIVE_HALF_TRACK) / WHEEL_RADIUS
        right = (v + w * EFFECTIVE_HALF_TRACK) / WHEEL_RADIUS
        for joint, vel in zip(WHEELS, (left, right, left, right)):
            p.setJointMotorControl2(self.body, joint, p.VELOCITY_CONTROL, targetVelocity=vel,
                                    force=WHEEL_FORCE, physicsClientId=self.client)

    # -- the arm
    def set_arm(self, joints: list[float]) -> None:
        """Drive the arm's joints towards ``joints`` (position control)."""
        for j, q in zip(self.arm_joints, joints):
            p.setJointMotorControl2(self.arm, j, p.POSITION_CONTROL, targetPosition=q,
                                    force=300, physicsClientId=self.client)

    def arm_ik(self, target: tuple[float, float, float],
               orientation: tuple[float, float, float, float] | None = None) -> Reach:
        """The joint positions that put the end effector at ``target`` (world frame), pointing
        down unless ``orientation`` says otherwise, within the joint limits and near the rest
        posture; the :class:`Reach` says how close they come."""
        if orientation is None:
            orientation = DOWN
        sol = p.calculateInverseKinematics(
            self.arm, EE_LINK, target, orientation, lowerLimits=IK_LOWER, upperLimits=IK_UPPER,
            jointRanges=IK_RANGE, restPoses=IK_REST, maxNumIterations=IK_ITERATIONS,
            residualThreshold=IK_RESIDUAL, physicsClientId=self.client)
        joints = list(sol[:len(self.arm_joints)])
        target = tuple(target)
        return Reach(target, joints, math.dist(self.forward(joints), target))

    def forward(self, joints: list[float]) -> tuple[float, float, float]:
        """Where the end effector (its link frame) would be with the arm at ``joints``, the
        arm's base where it is now (forward kinematics; the simulation is not touched)."""
        c = self.client
        pos, orn = p.getBasePositionAndOrientation(self.arm, physicsClientId=c)
        frame = pos
        for (jpos, jorn, axis, inertial), q in zip(self._chain, joints):
            jp, jo = p.multiplyTransforms(pos, orn, jpos, jorn)
            frame, fo = p.multiplyTransforms(jp, jo, (0, 0, 0),
                                             p.getQuaternionFromAxisAngle(axis, q))
            pos, orn = p.multiplyTransforms(frame, fo, inertial[0], inertial[1])
        return tuple(frame)

    def end_effector(self) -> tuple[float, float, float]:
        state = p.getLinkState(self.arm, EE_LINK, computeForwardKinematics=True,
                               physicsClientId=self.client)
        return tuple(state[4])

    # -- the gripper
    def grasp(self, body: int, name: str | None = None) -> bool:
        """Attach ``body`` to the gripper if it is within reach; whether it was grasped."""
        if self._grip is not None:
            return False
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        ee = p.getLinkState(self.arm, EE_LINK, physicsClientId=self.client)
        if math.dist(pos, ee[4]) > GRASP_REACH:
            return False
        inv = p.invertTransform(ee[4], ee[5])
        rel = p.multiplyTransforms(inv[0], inv[1], pos, orn)
        self._grip = p.createConstraint(self.arm, EE_LINK, body, -1, p.JOINT_FIXED, [0, 0, 0],
                                        rel[0], [0, 0, 0], rel[1], physicsClientId=self.client)
        self.held, self.held_name = body, name
        return True

    def release(self) -> None:
        if self._grip is not None:
            p.removeConstraint(self._grip, physicsClientId=self.client)
        self._grip, self.held, self.held_name = None, None, None

    def body_ids(self) -> tuple[int, int]:
        return self.body, self.arm
