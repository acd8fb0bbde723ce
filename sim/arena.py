"""Seed 002's robot pair in pybullet: a second robot, and what the arena's runs need of a world.

* :class:`Base` is a second robot for robot-to-robot teaching: a Husky without the arm (seed
  002's robot pair had "a gripper (only for one of the robots)"), driven like
  :class:`~sim.robot.Robot`; :func:`sense_base` builds its :class:`~sim.activity.Sensors`
  from the simulation state.
* :func:`furnish` adds bodies beyond the scenario's own to a :class:`~sim.world.World`. A
  scenario carries its props (the built-in ``arena``'s box and stand are in its SCENARIO,
  :mod:`sim.worlds.arena`), which the World adds itself, so by default there is nothing to add:
  this module imports no built-in world.
* :func:`top_view_png` is :func:`sim.pictures.scene.top_view`, the one top view of a run.
"""

from __future__ import annotations

import pybullet as p

from sim.activity import Sensors
from sim.robot import Robot, quiet_stdout
from sim.world import TICK, World


def furnish(world: World, props=()) -> None:
    """Add ``props`` (rows of name, shape, centre, size, rgba, mass) to ``world``, each unless
    a body of that name is already there (the scenario's own props always are)."""
    for name, shape, pos, size, rgba, mass in props:
        if name not in world.objects:
            world.add_object(name, pos, shape=shape, size=size, color=rgba, mass=mass)


class Base:
    """A Husky base without an arm, in ``world``'s client; drives like :class:`Robot`."""

    pose = Robot.pose
    speed = Robot.speed
    drive = Robot.drive

    def __init__(self, world: World, xy: tuple[float, float], yaw: float = 0.0) -> None:
        self.client = world.client
        orn = p.getQuaternionFromEuler((0, 0, yaw))
        with quiet_stdout():
            self.body = p.loadURDF("husky/husky.urdf", [xy[0], xy[1], 0.15], orn,
                                   physicsClientId=self.client)
        self.held_name = None
        self.path: list[tuple[float, float, float]] = []


def sense_base(world: World, base: Base) -> Sensors:
    """What the arm-less second robot perceives this tick (pose, objects; no arm, no people)."""
    objects = {}
    for name, body in world.objects.items():
        pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=world.client)
        objects[name] = tuple(pos)
    return Sensors(t=world.t, dt=TICK, pose=base.pose(), speed=base.speed(),
                   locations=dict(world.locations), obstacles=list(world.obstacles),
                   objects=objects, holding=None)


def top_view_png(world: World, path, trails=(), **options):
    """:func:`sim.pictures.scene.top_view` (imported when first drawn: matplotlib is heavy),
    the one top view of a run with the robots' trails; ``sim.teacher`` draws with it."""
    from sim.pictures.scene import top_view
    return top_view(world, path, trails, **options)
