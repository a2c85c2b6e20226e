"""The ray caster's numpy form (``sim/laser.py`` at 9d83169), the reference its compiled loops
must match bit for bit (``test_laser_compiled.py``).

Vectorised: each segment's angular interval turned into its run of beams by a binary search
in the sorted beam angles, the distance computed for those (beam, segment) pairs only and
reduced per beam with ``np.minimum.at``. What was never compiled (the segments' preparation,
the circles, the beams' sort) is imported from ``sim/laser.py``, the same code on both sides.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray
from pico_bt.sim.laser import (  # not compiled: the same code on both sides
    BEARING_SLACK,
    _nearest_circle_hits,
    _prepare_segments,
    _SortedBeams,
)

IntArray = npt.NDArray[np.intp]


def _segment_distance_to_origin(
    ax: FloatArray, ay: FloatArray, ex: FloatArray, ey: FloatArray
) -> FloatArray:
    len2 = ex * ex + ey * ey
    t = (-(ax * ex + ay * ey) / len2).clip(0.0, 1.0)
    return np.asarray(np.hypot(ax + t * ex, ay + t * ey))


def _nearest_segment_hits(
    angles: FloatArray,
    cos: FloatArray,
    sin: FloatArray,
    ax: FloatArray,
    ay: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
) -> FloatArray:
    """Distance to the nearest segment along each beam, ``inf`` for none.

    ``angles``: beam bearings sorted ascending in [-pi, pi] (rad), with their ``cos`` and
    ``sin``; ``ax, ay``: segment starts relative to the ray origin; ``ex, ey``: segment
    vectors; all in the same frame.
    """
    best = np.full(len(angles), np.inf)
    num = ax * ey - ay * ex  # (a - o) x e; s = num / (d x e)
    seen = (num != 0.0).nonzero()[0]  # origin on a segment's line: only edge-on, ignore
    if len(seen) == 0:
        return best
    if len(seen) < len(num):  # (mostly every segment is seen: nothing to pick then)
        ax, ay, ex, ey, num = ax[seen], ay[seen], ex[seen], ey[seen], num[seen]
    # Bearing interval of each segment, split where it crosses +-pi.
    bearing_a = np.arctan2(ay, ax)
    bearing_b = np.arctan2(ay + ey, ax + ex)
    lo = np.minimum(bearing_a, bearing_b)
    hi = np.maximum(bearing_a, bearing_b)
    wrap = hi - lo > math.pi
    seg = np.arange(len(seen))
    if wrap.any():
        w = wrap.nonzero()[0]
        straight = ~wrap
        seg = np.concatenate([seg[straight], w, w])
        lo, hi = (
            np.concatenate([lo[straight], hi[w], np.full(len(w), -math.pi)]),
            np.concatenate([hi[straight], np.full(len(w), math.pi), lo[w]]),
        )
    first = np.searchsorted(angles, lo - BEARING_SLACK, side="left")
    count = np.searchsorted(angles, hi + BEARING_SLACK, side="right") - first
    some = count > 0
    if not some.all():
        seg, first, count = seg[some], first[some], count[some]
    # One (beam, segment) pair per beam inside a segment's interval.
    pair_seg = np.repeat(seg, count)
    starts = np.cumsum(count) - count
    pair_beam: IntArray = np.arange(int(count.sum())) - np.repeat(starts - first, count)
    cross = cos[pair_beam] * ey[pair_seg] - sin[pair_beam] * ex[pair_seg]  # d x e
    dist = num[pair_seg] / cross
    dist[~(dist > 0.0)] = np.inf  # only round-off at an interval's very edge could do this
    np.minimum.at(best, pair_beam, dist)
    return best


def cast_rays(
    origin: FloatArray,
    angles: FloatArray,
    segments: FloatArray,
    circles: FloatArray | None = None,
    max_range: float = np.inf,
) -> FloatArray:
    """Distance along each ray (world angles, rad) to the first hit; ``inf`` for no hit.

    ``segments`` is ``(M, 4)`` ``[x1, y1, x2, y2]``, ``circles`` is ``(K, 3)`` ``[cx, cy, r]``.
    For many scans of one world, ``RayCaster`` is faster (it prepares everything once).
    """
    ox, oy = float(origin[0]), float(origin[1])
    beams = _SortedBeams(angles)
    a, e = _prepare_segments(segments)
    ax = a[:, 0] - ox
    ay = a[:, 1] - oy
    ex, ey = e[:, 0], e[:, 1]
    if math.isfinite(max_range) and len(ax):
        near = _segment_distance_to_origin(ax, ay, ex, ey) <= max_range
        ax, ay, ex, ey = ax[near], ay[near], ex[near], ey[near]
    best = _nearest_segment_hits(beams.angles, beams.cos, beams.sin, ax, ay, ex, ey)
    if circles is not None and len(circles):
        circ = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        best = np.minimum(best, _nearest_circle_hits(beams.cos, beams.sin, circ, (ox, oy)))
    best[best > max_range] = np.inf
    return beams.unsort(best)


class RayCaster:
    """One world's segments and circles, prepared once, scanned from many poses.

    ``beam_angles`` are in the sensor frame (rad, e.g. PICO's -2..+2); ``scan(x, y, yaw)``
    returns the distance along each beam to the first hit, ``inf`` for none or beyond
    ``max_range`` (m). The geometry is rotated into the sensor frame per scan (one row per
    segment), so the sorted beam bearings are computed once.
    """

    def __init__(
        self,
        segments: FloatArray,
        beam_angles: FloatArray,
        circles: FloatArray | None = None,
        max_range: float = np.inf,
    ) -> None:
        ang = np.asarray(beam_angles, dtype=np.float64)
        if ang.ndim != 1 or len(ang) == 0:
            raise ValueError("beam_angles must be a non-empty 1-D array")
        self.max_range = float(max_range)
        self._beams = _SortedBeams(ang)
        self.set_geometry(segments, circles)

    @property
    def n_beams(self) -> int:
        return len(self._beams.angles)

    def set_geometry(self, segments: FloatArray, circles: FloatArray | None = None) -> None:
        """Replace the world geometry (e.g. when a hidden object appears)."""
        self._a, self._e = _prepare_segments(segments)
        self._circles = (
            np.zeros((0, 3))
            if circles is None
            else np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        )

    def scan(self, x: float, y: float, yaw: float) -> FloatArray:
        """Ranges along the beams from pose (x, y, yaw) in m, m, rad; ``inf`` for no hit."""
        c, s = math.cos(yaw), math.sin(yaw)
        px = self._a[:, 0] - x
        py = self._a[:, 1] - y
        ex0 = self._e[:, 0]
        ey0 = self._e[:, 1]
        # world -> sensor frame (rotate by -yaw)
        ax = c * px + s * py
        ay = c * py - s * px
        ex = c * ex0 + s * ey0
        ey = c * ey0 - s * ex0
        if math.isfinite(self.max_range) and len(ax):
            near = _segment_distance_to_origin(ax, ay, ex, ey) <= self.max_range
            ax, ay, ex, ey = ax[near], ay[near], ex[near], ey[near]
        b = self._beams
        best = _nearest_segment_hits(b.angles, b.cos, b.sin, ax, ay, ex, ey)
        if len(self._circles):
            cc = self._circles
            rx = cc[:, 0] - x
            ry = cc[:, 1] - y
            local = np.column_stack([c * rx + s * ry, c * ry - s * rx, cc[:, 2]])
            best = np.minimum(best, _nearest_circle_hits(b.cos, b.sin, local, (0.0, 0.0)))
        best[best > self.max_range] = np.inf
        return b.unsort(best)
