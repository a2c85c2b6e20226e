"""The furthest point of one laser scan: where to drive when no exit is in sight.

The furthest point is the farthest of at least ``min_beams`` consecutive valid beams whose
ranges agree (the team's rule: at least 5 consecutive consistent beams). The closest point
(collision avoidance) is ``pico_bt.core.scan.closest_point``.

Frames: the robot frame (x forward, y left), metres and radians, beam order = increasing
angle (right to left).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import (
    ScanPoints,
)


@dataclass(frozen=True)
class FurthestPointParams:
    # the team's rule: at least 5 consecutive valid beams ...
    min_beams: int = 5
    # m, ... whose ranges lie within this of each other (one surface, not a stray beam).
    range_tolerance: float = 0.1


@dataclass(frozen=True)
class FurthestPoint:
    xy: FloatArray  # (2,), robot frame, m
    distance: float  # m, range of the window's centre beam
    bearing: float  # rad, robot frame
    index: int  # position in ScanPoints of the window's centre beam
    window_min: float  # m, the shortest range of the consistent window


def furthest_point(
    points: ScanPoints, params: FurthestPointParams = FurthestPointParams()
) -> FurthestPoint | None:
    """The centre of the farthest window of ``min_beams`` consecutive consistent beams."""
    k = params.min_beams
    n = len(points)
    if n < k:
        return None
    idx = points.index
    consecutive = (idx[k - 1 :] - idx[: n - k + 1]) == k - 1  # no invalid beam inside
    win = np.lib.stride_tricks.sliding_window_view(points.ranges, k)
    lo = win.min(axis=1)
    ok = consecutive & ((win.max(axis=1) - lo) <= params.range_tolerance)
    if not ok.any():
        return None
    w = int(np.argmax(np.where(ok, lo, -np.inf)))
    c = w + k // 2
    return FurthestPoint(
        xy=points.xy[c].copy(),
        distance=float(points.ranges[c]),
        bearing=float(points.angles[c]),
        index=c,
        window_min=float(lo[w]),
    )
