"""The seed-002 arena in pybullet: its props, a second robot, and pictures of a run.

* :func:`furnish` adds the bodies the delivery task needs beyond the targets (the box on its
  stand, :data:`sim.worlds.arena.PROPS`) to a :class:`~sim.world.World`.
* :class:`Base` is a second robot for robot-to-robot teaching: a Husky without the arm (seed
  002's robot pair had "a gripper (only for one of the robots)"), driven like
  :class:`~sim.robot.Robot`; :func:`sense_base` builds its :class:`~sim.activity.Sensors`
  from the simulation state.
* :func:`top_view_png` renders the arena from above and draws the trajectories over it
  (:func:`sim.pictures.scene.top_view`).
"""

from __future__ import annotations

from pathlib import Path

import pybullet as p

from sim.activity import Sensors
from sim.robot import Robot
from sim.world import TICK, World
from sim.worlds.arena import PROPS

def furnish(world: World, props=PROPS) -> None:
    """Add the box and its stand (or ``props``) to ``world``, unless already there."""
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
        try:
            from sim.robot import quiet_stdout
        except ImportError:  # older robot module
            from contextlib import nullcontext as quiet_stdout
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


def top_view_png(world: World, path: str | Path, trails=(), size: tuple[float, float] = (5.4, 6.6),
                 title: str | None = None) -> Path:
    """Picture ``world`` from straight above into ``path`` (``.png`` or ``.svg``), with each
    trajectory drawn over it: ``trails`` is a list of (x, y) lists, or a dict of them by name
    ("teacher", "learner"), which then label the legend. Returns the path."""
    from sim.pictures.scene import top_view
    if isinstance(trails, dict):
        names, trails = list(trails), list(trails.values())
    else:
        names, trails = None, list(trails)
    return top_view(world, path, trails, size=size, names=names, title=title)
