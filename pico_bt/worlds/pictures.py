"""Pictures of maps and runs: walls, objects, annotations, true and estimated trajectories.

Drawn with Pillow (PNG), y up, with a metre grid so distances can be read off the picture.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.worlds.maps import WorldMap

PIXELS_PER_M = 80  # picture scale: 1 cm = 0.8 px, enough to see a 0.15 m clearance
MARGIN_M = 0.6  # free border around the map, m
MAX_PICTURE_PX = 4000  # px: the longer side of a picture at most (beyond, the scale shrinks)

WALL = (30, 30, 30)
GRID = (232, 232, 232)
OBJECT = (150, 60, 200)
ROOM = (235, 244, 255)
CORRIDOR = (245, 245, 230)
DOOR = (40, 160, 220)
FINISH = (220, 40, 40)
PARKING = (230, 150, 20)
TRUE_PATH = (20, 120, 40)
EST_PATH = (200, 80, 20)
START = (20, 60, 200)


@dataclass(frozen=True)
class Track:
    """A trajectory to draw: ``(N, 2)`` or ``(N, 3)`` world x, y (, yaw)."""

    xy: FloatArray
    colour: tuple[int, int, int]
    label: str


def draw_map(
    world: WorldMap,
    out: str | Path,
    tracks: Sequence[Track] = (),
    title: str | None = None,
) -> Path:
    """Draw ``world`` with ``tracks`` to a PNG file; returns the path written."""
    xmin, ymin, xmax, ymax = world.bounds
    for t in tracks:
        if len(t.xy):
            xmin, ymin = min(xmin, float(t.xy[:, 0].min())), min(ymin, float(t.xy[:, 1].min()))
            xmax, ymax = max(xmax, float(t.xy[:, 0].max())), max(ymax, float(t.xy[:, 1].max()))
    xmin, ymin, xmax, ymax = xmin - MARGIN_M, ymin - MARGIN_M, xmax + MARGIN_M, ymax + MARGIN_M
    header = 24 if title or tracks else 0
    # a robot that drove far off (or a map hundreds of metres wide) scales the picture down
    scale = min(PIXELS_PER_M, MAX_PICTURE_PX / max(xmax - xmin, ymax - ymin, 1e-9))
    w = int((xmax - xmin) * scale) + 1
    h = int((ymax - ymin) * scale) + 1 + header
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)

    def px(x: float, y: float) -> tuple[float, float]:
        return (x - xmin) * scale, header + (ymax - y) * scale

    for gx in np.arange(np.ceil(xmin), xmax):
        d.line([px(gx, ymin), px(gx, ymax)], fill=GRID)
    for gy in np.arange(np.ceil(ymin), ymax):
        d.line([px(xmin, gy), px(xmax, gy)], fill=GRID)

    ann = world.annotations
    if ann.corridor:
        d.polygon([px(*p) for p in ann.corridor], fill=CORRIDOR)
    for room in ann.rooms:
        d.polygon([px(*p) for p in room.polygon], fill=ROOM)
        cx = float(np.mean([p[0] for p in room.polygon]))
        cy = float(np.mean([p[1] for p in room.polygon]))
        d.text(px(cx, cy), room.name, fill=(90, 90, 140))
    for room in ann.rooms:
        for a, b in room.doors:
            d.line([px(*a), px(*b)], fill=DOOR, width=3)
    if ann.finish_line:
        d.line([px(*ann.finish_line[0]), px(*ann.finish_line[1])], fill=FINISH, width=3)
    if ann.parking_wall:
        d.line([px(*ann.parking_wall[0]), px(*ann.parking_wall[1])], fill=PARKING, width=5)

    for x1, y1, x2, y2 in world.walls:
        d.line([px(x1, y1), px(x2, y2)], fill=WALL, width=2)
    for o in world.objects:
        if o.polygon is not None:
            d.polygon([px(*p) for p in o.polygon], outline=OBJECT, fill=(225, 205, 240))
        elif o.circle is not None:
            cx, cy = o.circle.center
            r = o.circle.radius
            d.ellipse(
                [px(cx - r, cy + r), px(cx + r, cy - r)], outline=OBJECT, fill=(225, 205, 240)
            )

    s = world.start
    sx, sy = px(s.x, s.y)
    rr = ROBOT_RADIUS * scale
    d.ellipse([sx - rr, sy - rr, sx + rr, sy + rr], outline=START, width=2)
    hx, hy = px(s.x + ROBOT_RADIUS * np.cos(s.yaw), s.y + ROBOT_RADIUS * np.sin(s.yaw))
    d.line([sx, sy, hx, hy], fill=START, width=2)

    for t in tracks:
        if len(t.xy) >= 2:
            d.line([px(float(x), float(y)) for x, y in t.xy[:, :2]], fill=t.colour, width=2)
        if len(t.xy):
            ex, ey = px(float(t.xy[-1, 0]), float(t.xy[-1, 1]))
            d.ellipse([ex - rr, ey - rr, ex + rr, ey + rr], outline=t.colour, width=2)

    x = 6
    if title:
        d.text((x, 6), title, fill=(0, 0, 0))
        x += int(d.textlength(title)) + 16
    for t in tracks:
        d.line([x, 12, x + 18, 12], fill=t.colour, width=3)
        d.text((x + 22, 6), t.label, fill=(0, 0, 0))
        x += 22 + int(d.textlength(t.label)) + 16

    path = Path(out)
    img.save(path)
    return path
