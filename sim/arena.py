"""The seed-002 arena in pybullet: its props, a second robot, and pictures of a run.

* :func:`furnish` adds the bodies the delivery task needs beyond the targets (the box on its
  stand, :data:`sim.worlds.arena.PROPS`) to a :class:`~sim.world.World`.
* :class:`Base` is a second robot for robot-to-robot teaching: a Husky without the arm (seed
  002's robot pair had "a gripper (only for one of the robots)"), driven like
  :class:`~sim.robot.Robot`; :func:`sense_base` builds its :class:`~sim.activity.Sensors`
  from the simulation state.
* :func:`top_view_png` renders the arena from above with pybullet's TinyRenderer (headless)
  and draws trajectories as breadcrumbs of small visual spheres, so the picture needs no
  plotting library; :func:`write_png` is a minimal PNG encoder (zlib).
"""

from __future__ import annotations

import math
import struct
import zlib
from pathlib import Path

import pybullet as p

from sim.activity import Sensors
from sim.robot import Robot
from sim.world import TICK, World
from sim.worlds.arena import PROPS

#: colours of trajectory breadcrumbs, by path index
TRAIL_COLORS = [(0.1, 0.2, 0.9, 1), (0.9, 0.1, 0.6, 1), (0.1, 0.1, 0.1, 1), (0.0, 0.6, 0.6, 1)]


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


def write_png(path: str | Path, width: int, height: int, rgba) -> None:
    """Write an RGBA pixel buffer (flat, row-major, 0-255) as a PNG file."""
    raw = bytearray()
    data = bytes(int(v) & 0xFF for v in rgba) if not isinstance(rgba, (bytes, bytearray)) \
        else bytes(rgba)
    stride = width * 4
    for row in range(height):
        raw.append(0)
        raw.extend(data[row * stride:(row + 1) * stride])

    def chunk(tag: bytes, body: bytes) -> bytes:
        return (struct.pack(">I", len(body)) + tag + body
                + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6,
                                                               0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


def top_view_png(world: World, path: str | Path, trails: list[list[tuple[float, float]]] = (),
                 size: tuple[float, float] = (5.4, 6.6), width: int = 540, height: int = 660,
                 spacing: float = 0.08) -> Path:
    """Render the arena from straight above into ``path`` (PNG), with each trail (a list of
    (x, y)) drawn as small spheres in its own colour. Returns the path."""
    c = world.client
    crumbs = []
    for i, trail in enumerate(trails):
        rgba = TRAIL_COLORS[i % len(TRAIL_COLORS)]
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=0.035, rgbaColor=rgba,
                                  physicsClientId=c)
        last = None
        for xy in trail:
            if last is None or math.dist(last, xy) >= spacing:
                crumbs.append(p.createMultiBody(0, -1, vis, (xy[0], xy[1], 0.02),
                                                physicsClientId=c))
                last = xy
    cx, cy = size[0] / 2, size[1] / 2
    height_above = 25.0
    fov = 2 * math.degrees(math.atan((size[1] / 2 + 0.2) / height_above))
    view = p.computeViewMatrix((cx, cy, height_above), (cx, cy, 0), (0, 1, 0))
    proj = p.computeProjectionMatrixFOV(fov, width / height, 1.0, height_above + 5.0)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=c)
    for b in crumbs:
        p.removeBody(b, physicsClientId=c)
    write_png(path, width, height, rgba if not hasattr(rgba, "tobytes") else rgba.tobytes())
    return Path(path)
