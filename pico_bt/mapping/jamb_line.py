"""A side wall made of openings: the line through the near ends of what lies on that side.

``rooms.fit_rectangle`` takes a side wall from the nearest long wall line parallel to the
axis. Where a wall is doorways end to end (open bays side by side, a jamb stub of a few
centimetres between two of them, the rest of the wall far ahead at a grazing angle) no such
line is left: the nearest parallel line is the back wall of a bay, a hallway's width too far.
Yet everything on that side still begins at the wall's line: each jamb, each stub, each
divider between two bays ends on it, and nothing of the bays lies nearer. The scan's *near
envelope* on that side shows it.

``jamb_line`` cuts the side into bins along the axis (``JambLineParams.bin``) and takes the
nearest point of each; the wall is the nearest offset that bins touch (their nearest point
within ``same_wall`` of it) over at least ``min_span`` along the axis: in places apart (a
stub, a jamb, a stretch of wall: ``JambLine.pieces``) or along one stretch. A bay seen
through its opening shows its far walls (farther off), a divider between bays its near end
(on the line), clutter standing in the way less than ``min_span`` (nearer, alone). Missing
the line fails the mission at its start; a wrong one is no worse, so two places suffice.
Only the stretch of the side up to what crosses the robot's own track counts (``track``):
beyond the wall ahead (or behind) lies another space.

Pure numpy, global frame, metres and radians; the frame is the axis at the viewpoint, as in
``rooms.fit_rectangle`` (``u`` along ``angle``, ``v`` to its left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray


@dataclass(frozen=True)
class JambLineParams:
    bin: float = 0.25  # m along the axis: one bin per jamb stub or divider end
    min_span: float = 1.5  # m along the axis from the first touching bin to the last: more
    # than a piece of clutter (the course's maps: cabinets up to 1 m wide, lines up to 1.2 m)
    same_wall: float = 0.08  # m: a bin's nearest point this close to the line touches it
    min_distance: float = 0.25  # m: nearer lies the robot's own disc
    max_distance: float = 3.0  # m: farther is no side wall of the space the robot is in
    track: float = 0.25  # m: a point this close to the axis line crosses the robot's track
    ahead: float = 8.0  # m: farther along the axis the scan is too sparse and skewed
    behind: float = 1.0  # m: behind the robot its laser sees little of the side


@dataclass(frozen=True)
class JambLine:
    """A side wall found from the near envelope, in the viewpoint's axis frame (m)."""

    offset: float  # v of the wall line (signed: negative on the right)
    u_first: float  # the first touching bin's nearest point, along the axis
    u_last: float  # the last one's
    bins: int  # how many bins touch it
    pieces: int  # in how many places apart (runs of neighbouring bins)

    def segment(self, origin: FloatArray, angle: float) -> FloatArray:
        """The line as a global segment ``(1, 4)`` from the first touch to the last."""
        c, s = math.cos(angle), math.sin(angle)
        ax, nx = np.array([c, s]), np.array([-s, c])
        o = np.asarray(origin, dtype=float)
        a = o + self.u_first * ax + self.offset * nx
        b = o + self.u_last * ax + self.offset * nx
        return np.array([[a[0], a[1], b[0], b[1]]])


def jamb_line(
    points: FloatArray,
    viewpoint: FloatArray,
    angle: float,
    sign: float,
    params: JambLineParams = JambLineParams(),
) -> JambLine | None:
    """The side wall on the left (``sign`` +1) or right (-1) of the axis through
    ``viewpoint`` from global scan ``points`` ``(N, 2)`` (module docstring); None when no
    offset is touched by enough bins."""
    p = np.asarray(points, dtype=float).reshape(-1, 2) - np.asarray(viewpoint, dtype=float)
    c, s = math.cos(angle), math.sin(angle)
    u = p @ np.array([c, s])
    v = p @ np.array([-s, c])
    on_track = np.abs(v) < params.track
    ahead = u[on_track & (u > 0.0)]
    behind = u[on_track & (u < 0.0)]
    u_hi = min(params.ahead, float(ahead.min())) if len(ahead) else params.ahead
    u_lo = max(-params.behind, float(behind.max())) if len(behind) else -params.behind
    d = sign * v
    side = (d >= params.min_distance) & (d <= params.max_distance) & (u > u_lo) & (u < u_hi)
    if not side.any():
        return None
    us, ds = u[side], d[side]
    cell = np.floor((us - u_lo) / params.bin).astype(np.int64)
    order = np.lexsort((ds, cell))  # by bin, nearest first within each
    first = np.ones(len(order), dtype=bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    near_d = ds[order][first]  # each bin's nearest point: its offset ...
    near_u = us[order][first]  # ... and where along the axis it lies
    near_cell = cell[order][first]  # (ascending)
    for k in np.argsort(near_d, kind="stable"):
        touch = (near_d >= near_d[k]) & (near_d <= near_d[k] + params.same_wall)
        cells = near_cell[touch]
        pieces = 1 + int(np.count_nonzero(np.diff(cells) > 1))
        u_touch = near_u[touch]
        if float(u_touch.max() - u_touch.min()) < params.min_span:
            continue
        return JambLine(
            float(sign * np.mean(near_d[touch])),
            float(u_touch.min()),
            float(u_touch.max()),
            int(touch.sum()),
            pieces,
        )
    return None


def wall_axis(
    segments: FloatArray,
    viewpoint: FloatArray,
    angle: float,
    offset: float,
    *,
    same_wall: float = 0.08,
    tolerance: float = math.radians(8.0),
    min_length: float = 0.3,
) -> float:
    """The direction (rad, nearest ``angle``) of the wall lines among global ``segments``
    that lie along the axis within ``same_wall`` of ``offset``: one straight wall, not the
    mean of every wall in view (whose short pieces at odd angles skew it by a degree or
    two, a decimetre at 5 m); ``angle`` when none does."""
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    o = np.asarray(viewpoint, dtype=float)
    c, sn = math.cos(angle), math.sin(angle)
    normal = np.array([-sn, c])
    d = s[:, 2:4] - s[:, 0:2]
    length = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_u = np.abs(d @ np.array([c, sn])) / np.where(length > 0, length, 1.0)
    mid = 0.5 * (s[:, 0:2] + s[:, 2:4]) - o
    keep = (
        (length >= min_length)
        & (cos_u >= math.cos(tolerance))
        & (np.abs(mid @ normal - offset) <= same_wall)
    )
    if not keep.any():
        return float(angle)
    theta = np.arctan2(d[keep, 1], d[keep, 0])
    z = np.sum(length[keep] * np.exp(2j * (theta - angle)))  # a line's direction is modulo pi
    return float(angle + float(np.angle(z)) / 2.0) if abs(z) > 1e-9 else float(angle)
