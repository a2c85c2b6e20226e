"""A picture of a recording: its scans laid down along the path, tracks and doors (PNG).

The points of every ``POINT_EVERY``-th scan are drawn where the localised pose (else the
odometry, else the robot at the origin) puts them, so a student sees at a glance whether
the map the scans make is straight; the raw odometry (grey), localised (orange) and
reference (green) tracks; the doors found (blue), as seen from their scan's pose.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from pico_bt.core.io import FloatArray
from pico_bt.mapping.localisation import compose, relative, transform_points
from pico_bt.recordings.frames import Recording

if TYPE_CHECKING:
    from pico_bt.recordings.perceive import Perceived

MAX_PIXELS = 1600  # px, the longer side of the picture
MAX_PIXELS_PER_M = 80  # px/m, a small recording is not blown up beyond this
MARGIN_PX = 20
POINT_EVERY = 5  # scans: enough to draw the building, few enough to stay light
MAX_POINT_RANGE = 15.0  # m: farther returns are too sparse to draw walls
POINTS = (60, 60, 60)
ODOMETRY = (150, 150, 150)
LOCALISED = (220, 110, 20)
REFERENCE = (20, 140, 50)
DOOR = (30, 120, 230)


def _poses(
    recording: Recording, kept: list[Perceived]
) -> tuple[FloatArray, FloatArray | None, FloatArray | None]:
    """Drawing poses per scan (localised, else odometry, else origin), odometry and reference."""
    n = len(kept)
    odo = None
    if recording.has_odometry and n:
        o = [p.scan.odometry for p in kept]
        start = kept[0].scan.reference if kept[0].scan.reference is not None else np.zeros(3)
        o0 = o[0]
        assert o0 is not None
        first = np.array([o0.x, o0.y, o0.a])
        odo = np.array(
            [
                compose(np.asarray(start, float), relative(first, np.array([q.x, q.y, q.a])))
                for q in o
                if q is not None
            ]
        )
    loc = [p.pose for p in kept]
    if n and all(p is not None for p in loc):
        draw = np.array(loc, dtype=float)
    elif odo is not None:
        draw = odo
    else:
        draw = np.zeros((n, 3))
    ref = np.array([p.scan.reference for p in kept]) if recording.has_reference else None
    return draw, odo, ref


def _door_ends(kept: list[Perceived], pose: FloatArray) -> FloatArray:
    """The jambs of every door found, in turn (first, second), placed with their scan's
    pose: ``transform_points`` for all doors at once, by the same arithmetic."""
    xy: list[FloatArray] = []
    c: list[float] = []
    s: list[float] = []
    tx: list[float] = []
    ty: list[float] = []
    for p, q in zip(kept, pose.tolist(), strict=True):
        if p.features.doors:
            k = 2 * len(p.features.doors)
            for door in p.features.doors:
                xy.extend((door.first, door.second))
            c.extend([math.cos(q[2])] * k)
            s.extend([math.sin(q[2])] * k)
            tx.extend([q[0]] * k)
            ty.extend([q[1]] * k)
    if not xy:
        return np.zeros((0, 2))
    pts = np.array(xy, dtype=np.float64)
    cc, ss = np.array(c), np.array(s)
    out = np.empty_like(pts)
    out[:, 0] = np.array(tx) + cc * pts[:, 0] - ss * pts[:, 1]
    out[:, 1] = np.array(ty) + ss * pts[:, 0] + cc * pts[:, 1]
    return out


def draw_recording(recording: Recording, kept: list[Perceived], path: Path) -> None:
    """Write the picture to ``path`` (module docstring)."""
    pose, odo, ref = _poses(recording, kept)
    clouds = []
    for p, q in zip(kept[::POINT_EVERY], pose[::POINT_EVERY], strict=False):
        las = p.scan.laser
        ok = las.valid & (las.ranges < MAX_POINT_RANGE)
        a = las.angles[ok]
        xy = np.column_stack([las.ranges[ok] * np.cos(a), las.ranges[ok] * np.sin(a)])
        clouds.append(transform_points(q, xy))
    pts = np.vstack(clouds) if clouds else np.zeros((0, 2))
    tracks = [t[:, :2] for t in (pose, odo, ref) if t is not None and len(t)]
    everything = np.vstack([pts, *tracks]) if len(pts) or tracks else np.zeros((1, 2))
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    span = np.maximum(hi - lo, 1.0)
    scale = min(MAX_PIXELS_PER_M, (MAX_PIXELS - 2 * MARGIN_PX) / float(span.max()))
    w, h = (np.ceil(span * scale) + 2 * MARGIN_PX).astype(int)
    img = Image.new("RGB", (int(w), int(h)), "white")
    d = ImageDraw.Draw(img)

    def px(xy: FloatArray) -> FloatArray:
        return np.column_stack(
            [(xy[:, 0] - lo[0]) * scale + MARGIN_PX, h - ((xy[:, 1] - lo[1]) * scale + MARGIN_PX)]
        )

    if len(pts):
        ij = np.round(px(pts)).astype(int)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
        arr = np.asarray(img).copy()
        arr[ij[inside, 1], ij[inside, 0]] = POINTS
        img = Image.fromarray(arr)
        d = ImageDraw.Draw(img)
    for track, colour in (
        (odo, ODOMETRY),
        (ref, REFERENCE),
        (pose if any(p.pose is not None for p in kept) else None, LOCALISED),
    ):
        if track is not None and len(track) > 1:
            d.line([tuple(v) for v in px(track[:, :2])], fill=colour, width=2)
    ends = px(_door_ends(kept, pose))  # first, second jamb of each door in turn
    for a, b in zip(ends[0::2].tolist(), ends[1::2].tolist(), strict=True):
        d.line([tuple(a), tuple(b)], fill=DOOR, width=2)
    tmp = path.with_name(path.name + ".part")
    img.save(tmp, format="PNG")
    tmp.replace(path)
