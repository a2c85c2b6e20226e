"""The furthest point of one laser scan: where to drive when no exit is in sight.

The furthest point is the farthest of at least ``min_beams`` consecutive valid beams whose
ranges agree (the team's rule: at least 5 consecutive consistent beams). ``furthest_points``
gives the furthest of each angular sector of the scan, farthest first: the directions a
search may choose among when the farthest one leads back where it has been. The closest
point (collision avoidance) is ``pico_bt.core.scan.closest_point``.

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


def _windows(points: ScanPoints, params: FurthestPointParams) -> tuple[np.ndarray, np.ndarray]:
    """(ok, lo): per window of ``min_beams`` points, whether it is consistent and its
    shortest range."""
    k = params.min_beams
    n = len(points)
    idx = points.index
    consecutive = (idx[k - 1 :] - idx[: n - k + 1]) == k - 1  # no invalid beam inside
    # the shortest and longest range of each window, as the window's shifted slices' running
    # minimum and maximum (exact operations: the same numbers as reducing each window, in
    # k - 1 whole-array calls instead of a reduction over strided windows)
    r = points.ranges
    m = n - k + 1
    lo, hi = r[:m].copy(), r[:m].copy()
    for s in range(1, k):
        np.minimum(lo, r[s : s + m], out=lo)
        np.maximum(hi, r[s : s + m], out=hi)
    ok = consecutive & ((hi - lo) <= params.range_tolerance)
    return ok, lo


def _at(points: ScanPoints, w: int, lo: np.ndarray, k: int) -> FurthestPoint:
    c = w + k // 2
    return FurthestPoint(
        xy=points.xy[c].copy(),
        distance=float(points.ranges[c]),
        bearing=float(points.angles[c]),
        index=c,
        window_min=float(lo[w]),
    )


def furthest_point(
    points: ScanPoints, params: FurthestPointParams = FurthestPointParams()
) -> FurthestPoint | None:
    """The centre of the farthest window of ``min_beams`` consecutive consistent beams."""
    k = params.min_beams
    if len(points) < k:
        return None
    ok, lo = _windows(points, params)
    if not ok.any():
        return None
    w = int(np.argmax(np.where(ok, lo, -np.inf)))
    return _at(points, w, lo, k)


def furthest_points(
    points: ScanPoints, params: FurthestPointParams = FurthestPointParams(), sectors: int = 16
) -> list[FurthestPoint]:
    """The furthest point of each of ``sectors`` equal angular sectors of the scan that has
    one, farthest first (the first is ``furthest_point``)."""
    k = params.min_beams
    if len(points) < k:
        return []
    ok, lo = _windows(points, params)
    if not ok.any():
        return []
    centre = points.index[k // 2 : len(points) - k + 1 + k // 2]
    sector = np.minimum((centre * sectors) // max(points.n_beams, 1), sectors - 1)
    score = np.where(ok, lo, -np.inf)
    out = []
    for s in np.unique(sector[ok]):
        mine = np.flatnonzero(sector == s)
        w = int(mine[np.argmax(score[mine])])
        out.append(_at(points, w, lo, k))
    out.sort(key=lambda f: -f.window_min)
    return out
