"""Pictures of a run: a top-down map with the robot's path, and a rendered view of the scene.

:func:`path_picture` draws the scenario from above (walls, labelled locations, people where
they stood and the routes they walked) and the robot's path coloured from blue (start) to red (end), with a ring where
each interrupt fired -- the kind of picture seed 000 figs. 10 and 16 show. It is rasterised
here with numpy (no plotting library); :func:`write_png` writes any RGB image with zlib.
:func:`scene_image` renders the pybullet scene with the TinyRenderer (works headless).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

# a 3x5 pixel font for labels: each glyph is 5 rows of 3 bits
_FONT = {
    "A": "010101111101101", "B": "110101110101110", "C": "011100100100011",
    "D": "110101101101110", "E": "111100110100111", "F": "111100110100100",
    "G": "011100101101011", "H": "101101111101101", "I": "111010010010111",
    "J": "001001001101010", "K": "101101110101101", "L": "100100100100111",
    "M": "101111111101101", "N": "110101101101101", "O": "010101101101010",
    "P": "110101110100100", "Q": "010101101110011", "R": "110101110101101",
    "S": "011100010001110", "T": "111010010010010", "U": "101101101101111",
    "V": "101101101101010", "W": "101101111111101", "X": "101101010101101",
    "Y": "101101010010010", "Z": "111001010100111", "0": "111101101101111",
    "1": "010110010010111", "2": "110001010100111", "3": "110001010001110",
    "4": "101101111001001", "5": "111100110001110", "6": "011100111101111",
    "7": "111001010010010", "8": "111101111101111", "9": "111101111001110",
    " ": "000000000000000", "-": "000000111000000", ".": "000000000000010",
    ",": "000000000010100", "'": "010010000000000", "/": "001001010100100",
    ":": "000010000010000", "(": "010100100100010", ")": "010001001001010",
}
PEOPLE = [(230, 77, 51), (51, 102, 230), (51, 179, 77), (204, 153, 25)]


def png_bytes(rgb: np.ndarray) -> bytes:
    """Encode an (h, w, 3) uint8 array as PNG (8-bit RGB, no filtering)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].astype(np.uint8).tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def write_png(path: str | Path, rgb: np.ndarray) -> Path:
    """Write an (h, w, 3) uint8 array as a PNG file."""
    path = Path(path)
    path.write_bytes(png_bytes(rgb))
    return path


class _Canvas:
    def __init__(self, xmin, ymin, xmax, ymax, scale=50, margin=30):
        self.scale, self.margin = scale, margin
        self.xmin, self.ymax = xmin, ymax
        self.w = int((xmax - xmin) * scale) + 2 * margin
        self.h = int((ymax - ymin) * scale) + 2 * margin
        self.img = np.full((self.h, self.w, 3), 255, np.uint8)

    def px(self, x, y):
        return (int(round((x - self.xmin) * self.scale)) + self.margin,
                int(round((self.ymax - y) * self.scale)) + self.margin)

    def dot(self, cx, cy, r, color):
        y0, y1 = max(cy - r, 0), min(cy + r + 1, self.h)
        x0, x1 = max(cx - r, 0), min(cx + r + 1, self.w)
        if y0 >= y1 or x0 >= x1:
            return
        yy, xx = np.ogrid[y0:y1, x0:x1]
        mask = (yy - cy) ** 2 + (xx - cx) ** 2 <= r * r
        self.img[y0:y1, x0:x1][mask] = color

    def ring(self, cx, cy, r, color, width=2):
        y0, y1 = max(cy - r - width, 0), min(cy + r + width + 1, self.h)
        x0, x1 = max(cx - r - width, 0), min(cx + r + width + 1, self.w)
        yy, xx = np.ogrid[y0:y1, x0:x1]
        d = np.sqrt((yy - cy) ** 2 + (xx - cx) ** 2)
        self.img[y0:y1, x0:x1][np.abs(d - r) <= width / 2] = color

    def line(self, a, b, color, width=2):
        (x0, y0), (x1, y1) = self.px(*a), self.px(*b)
        n = max(abs(x1 - x0), abs(y1 - y0), 1)
        for i in range(n + 1):
            self.dot(int(x0 + (x1 - x0) * i / n), int(y0 + (y1 - y0) * i / n), width, color)

    def text(self, x, y, s, color=(30, 30, 30), size=2):
        for ch in s.upper():
            glyph = _FONT.get(ch, _FONT[" "])
            for k, bit in enumerate(glyph):
                if bit == "1":
                    r, c = divmod(k, 3)
                    y0, x0 = y + r * size, x + c * size
                    if 0 <= y0 < self.h - size and 0 <= x0 < self.w - size:
                        self.img[y0:y0 + size, x0:x0 + size] = color
            x += 4 * size


def path_picture(result, path: str | Path, title: str | None = None) -> Path:
    """Draw ``result`` (a :class:`sim.runner.RunResult`) from above into the PNG ``path``."""
    return write_png(path, path_image(result, title))


def path_image(result, title: str | None = None) -> np.ndarray:
    """The top-down picture of ``result`` as an (h, w, 3) array."""
    sc = result.scenario
    xs = [p[0] for ob in sc.obstacles for p in ob] + [v[0] for v in sc.locations.values()] + \
        [p[1] for p in result.path]
    ys = [p[1] for ob in sc.obstacles for p in ob] + [v[1] for v in sc.locations.values()] + \
        [p[2] for p in result.path]
    cv = _Canvas(min(xs) - 0.5, min(ys) - 0.5, max(xs) + 0.5, max(ys) + 0.5)
    for a, b in sc.obstacles:
        cv.line(a, b, (110, 100, 90), 3)
    for i, person in enumerate(sc.people):
        x, y = sc.position(person.at)
        route = [(x, y)] + [sc.position(place) for _, place in person.walk]
        for a, b in zip(route, route[1:]):
            cv.line(a, b, PEOPLE[i % len(PEOPLE)], 0)
        for _, place in person.walk:
            cv.ring(*cv.px(*sc.position(place)), 5, PEOPLE[i % len(PEOPLE)], 1)
        cx, cy = cv.px(x, y)
        cv.dot(cx, cy, 9, PEOPLE[i % len(PEOPLE)])
        until = "END" if person.until is None else f"{person.until:g}"
        cv.text(cx + 12, cy + 4, f"{person.name} {person.start:g}-{until}",
                PEOPLE[i % len(PEOPLE)])
    n = max(len(result.path) - 1, 1)
    for i, (a, b) in enumerate(zip(result.path, result.path[1:])):
        f = i / n
        cv.line(a[1:], b[1:], (int(40 + 200 * f), 60, int(230 - 200 * f)), 1)
    for label, (x, y) in sc.locations.items():
        cx, cy = cv.px(x, y)
        cv.dot(cx, cy, 5, (20, 20, 20))
        cv.text(cx + 8, cy - 14, label)
    for ev in result.events("interrupt"):
        near = min(result.path, key=lambda p: abs(p[0] - ev["t"]), default=None)
        if near:
            cv.ring(*cv.px(near[1], near[2]), 14, (220, 30, 30), 3)
            cx, cy = cv.px(near[1], near[2])
            cv.text(cx + 16, cy + 10, f"{ev['t']:.0f}S", (220, 30, 30))
    if result.path:
        cv.dot(*cv.px(result.path[0][1], result.path[0][2]), 6, (40, 60, 230))
        cv.dot(*cv.px(result.path[-1][1], result.path[-1][2]), 6, (240, 60, 30))
    cv.text(8, 8, title or f"{result.activity} ({result.status} at {result.sim_time:.0f}S)")
    return cv.img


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
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER,
                                        physicsClientId=world.client)
    return np.reshape(np.asarray(rgba, np.uint8), (height, width, 4))[:, :, :3]

