"""Rendered scenes: what pybullet's camera sees, shown with matplotlib.

:func:`camera_image` is the one camera: every view of the pybullet scene is its
``getCameraImage`` with pybullet's TinyRenderer, which works headless. :func:`scene_image`
renders a :class:`sim.world.World` from above one corner, and :func:`zone_image` a close view
of one zone (a table, a sink: seed 001 fig. 7); :func:`zone_picture` writes the latter. :func:`scene_figure` frames such an image with a title.
:func:`top_view` renders the scene from straight above and draws trajectories over it with
axes in metres (the arena pictures of seed 002 fig. 5): the camera looks down from far away
with a narrow field of view, so the image is close to a map and the picture's extent in
metres follows from the field of view.

A camera image costs about 40 ms (DESIGN.md, facts measured), so pictures are drawn only
when asked for.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sim.pictures import encode, figure, write_picture

TRAILS = ["#1c3fd6", "#d6338a", "#222222", "#0b8a8a"]


def camera_image(client: int, view, proj, width: int, height: int) -> np.ndarray:
    """What pybullet's camera sees in ``client`` with the ``view`` and ``proj`` matrices, as
    an (h, w, 3) array."""
    import pybullet as p
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.reshape(np.asarray(rgba, np.uint8), (height, width, 4))[:, :, :3]


def scene_image(world, width: int = 480, height: int = 360) -> np.ndarray:
    """An (h, w, 3) render of ``world`` (a :class:`sim.world.World`) from above one corner."""
    import pybullet as p
    xs = [c for ob in world.obstacles for c in (ob[0][0], ob[1][0])] or [0.0]
    ys = [c for ob in world.obstacles for c in (ob[0][1], ob[1][1])] or [0.0]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    span = max(max(xs) - min(xs), max(ys) - min(ys), 4.0)
    view = p.computeViewMatrix((cx, cy - span * 0.9, span * 0.9), (cx, cy, 0), (0, 0, 1),
                               physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(60, width / height, 0.1, 100,
                                        physicsClientId=world.client)
    return camera_image(world.client, view, proj, width, height)


def zone_image(world, zone: str | None = None, width: int = 480, height: int = 360
               ) -> np.ndarray:
    """A render of the manipulation scene: around ``zone`` when given, else all zones and the
    robot, seen from above one side."""
    import pybullet as p
    layer = world.zone_layer
    if zone is not None:
        g = layer.geometry[zone]
        target, dist, yaw, pitch = (g.x, g.y, g.height), 1.3, math.degrees(g.yaw) + 90, -55
    else:
        xs = [g.x for g in layer.geometry.values()] + [world.robot.pose()[0]]
        ys = [g.y for g in layer.geometry.values()] + [world.robot.pose()[1]]
        target, dist, yaw, pitch = (sum(xs) / len(xs), sum(ys) / len(ys), 0.3), 5.5, 45, -50
    view = p.computeViewMatrixFromYawPitchRoll(target, dist, yaw, pitch, 0, 2,
                                               physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(55, width / height, 0.05, 30,
                                        physicsClientId=world.client)
    return camera_image(world.client, view, proj, width, height)


def scene_figure(rgb: np.ndarray, title: str | None = None):
    """A rendered image framed as a figure with a title (no axes: a camera view has none)."""
    h, w = rgb.shape[:2]
    fig = figure(w / 100 + 0.2, h / 100 + (0.5 if title else 0.2))
    ax = fig.add_subplot()
    ax.imshow(rgb, interpolation="nearest")
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return fig


def scene_bytes(rgb: np.ndarray, fmt: str = "png", title: str | None = None) -> bytes:
    """A rendered image (an (h, w, 3) array) as PNG or SVG bytes, with ``title`` over it."""
    return encode(scene_figure(rgb, title), fmt)


def scene_picture(rgb: np.ndarray, path: str | Path, title: str | None = None) -> Path:
    """Write a rendered image to ``path`` (``.png`` or ``.svg``); returns the path."""
    return write_picture(path, lambda fmt: scene_bytes(rgb, fmt, title))


def zone_picture(world, path: str | Path, zone: str | None = None, width: int = 480,
                 height: int = 360, title: str | None = None) -> Path:
    """Render the manipulation scene (around ``zone`` when given: :func:`zone_image`) and
    write it to ``path`` (``.png`` or ``.svg``); returns the path."""
    return scene_picture(zone_image(world, zone, width, height), path, title)


def top_view(world, path: str | Path, trails=(), size: tuple[float, float] = (5.4, 6.6),
             names: list[str] | None = None, title: str | None = None,
             pixels: tuple[int, int] = (540, 660)) -> Path:
    """Render ``world`` from straight above over the rectangle (0, 0)-``size`` (metres) and
    draw each trail (a list of (x, y)) over it in its own colour; write ``path``.

    ``trails`` is a list of them, or a dict by name ("teacher", "learner"), whose names then
    label the legend; else ``names`` do (default: robot 1, robot 2, ...)."""
    import pybullet as p
    if isinstance(trails, dict):
        names, trails = list(trails), list(trails.values())
    trails = list(trails)
    width, height = pixels
    cx, cy = size[0] / 2, size[1] / 2
    above = 25.0
    half_h = size[1] / 2 + 0.2
    fov = 2 * math.degrees(math.atan(half_h / above))
    view = p.computeViewMatrix((cx, cy, above), (cx, cy, 0), (0, 1, 0),
                               physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(fov, width / height, 1.0, above + 5.0,
                                        physicsClientId=world.client)
    rgb = camera_image(world.client, view, proj, width, height)
    half_w = half_h * width / height
    fig = figure(6.0, 6.0 * height / width + 0.3)
    ax = fig.add_subplot()
    ax.imshow(rgb, extent=(cx - half_w, cx + half_w, cy - half_h, cy + half_h),
              interpolation="bilinear")
    for i, trail in enumerate(trails):
        if not trail:
            continue
        xy = np.asarray(trail, float)[:, :2]
        name = names[i] if names and i < len(names) else f"robot {i + 1}"
        ax.plot(xy[:, 0], xy[:, 1], color=TRAILS[i % len(TRAILS)], lw=2, label=name)
        ax.plot(*xy[0], "s", color=TRAILS[i % len(TRAILS)], ms=6)
        ax.plot(*xy[-1], "X", color=TRAILS[i % len(TRAILS)], ms=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if any(trails):
        ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    if title:
        ax.set_title(title)
    return write_picture(path, lambda fmt: encode(fig, fmt))
