"""Vectorised 2-D ray casting: all beams against all segments and circles at once.

Ray-segment intersection by the 2-D cross-product form (Antonio, "Faster line segment
intersection", Graphics Gems III): for a ray o + s d and a segment a + t e,
s = ((a - o) x e) / (d x e), and the ray hits the segment exactly when its direction lies
between the bearings of the segment's two ends seen from o (the segment subtends less
than pi from any point off its line).

Speed (``bench/bench_laser.py``): rather than testing every beam against every segment,
each segment's angular interval is turned into the run of beams inside it by a binary
search in the sorted beam angles (intervals through the +-pi bearing are split in two),
and s is computed for those (beam, segment) pairs only, then reduced per beam with
``np.minimum.at``. The work grows with the number of segments each beam's line crosses,
not with beams x segments, and stays in float64. ``RayCaster`` prepares a world's
segments once and culls the ones beyond ``max_range`` per scan.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit, types

from pico_bt.core.io import FloatArray

IntArray = npt.NDArray[np.intp]

# Segments are lengthened by this much at both ends so that a beam through the shared
# vertex of two wall segments falls inside both angular intervals despite round-off.
VERTEX_OVERLAP = 1e-5  # m
# Slack on the bearing intervals (round-off of atan2), far below a beam spacing.
BEARING_SLACK = 1e-12  # rad

# The compiled loops' argument types: compiled when this module is imported (read from
# numba's cache after the first time), not at their first call inside a run; read-only
# inputs or not, any strides; another dtype is refused rather than compiled anew.
_VALUES = types.Array(types.float64, 1, "A", readonly=True)
_ROWS = types.Array(types.float64, 2, "A", readonly=True)
_F = types.float64


def _prepare_segments(segments: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Start points ``a`` (M, 2) and direction vectors ``e`` (M, 2), slightly overlapped."""
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    a = segs[:, 0:2].copy()
    e = segs[:, 2:4] - a
    length = np.hypot(e[:, 0], e[:, 1])
    ok = length > 0.0
    a, e, length = a[ok], e[ok], length[ok]
    stretch = VERTEX_OVERLAP / length
    a -= e * stretch[:, None]
    e *= (1.0 + 2.0 * stretch)[:, None]
    return a, e


@njit(cache=True)
def _clip01(t: float) -> float:
    """``np.clip(t, 0.0, 1.0)`` for one value, as numpy 2 clips (a NaN and a -0 stay)."""
    if t < 0.0:
        return 0.0
    if t > 1.0:
        return 1.0
    return t


@njit((_ROWS, _ROWS, _F, _F, types.boolean, _F, _F, _F), cache=True)
def _segments_in_range(
    a: FloatArray,
    e: FloatArray,
    x: float,
    y: float,
    rotate: bool,
    c: float,
    s: float,
    max_range: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The segments (start ``a``, vector ``e``, world frame) relative to a sensor at (x, y),
    with ``rotate`` turned into its frame (``c``, ``s``: cosine and sine of its yaw), and
    kept where they come within ``max_range`` of it (all when it is not finite):
    ``ax, ay, ex, ey``."""
    m = a.shape[0]
    ax = np.empty(m)
    ay = np.empty(m)
    ex = np.empty(m)
    ey = np.empty(m)
    cull = math.isfinite(max_range)
    kept = 0
    for i in range(m):
        px = a[i, 0] - x
        py = a[i, 1] - y
        e0 = e[i, 0]
        e1 = e[i, 1]
        sx, sy, vx, vy = px, py, e0, e1
        if rotate:  # world -> sensor frame (rotate by -yaw)
            sx = c * px + s * py
            sy = c * py - s * px
            vx = c * e0 + s * e1
            vy = c * e1 - s * e0
        if cull:
            len2 = vx * vx + vy * vy
            t = _clip01(-(sx * vx + sy * vy) / len2)
            if not (math.hypot(sx + t * vx, sy + t * vy) <= max_range):
                continue
        ax[kept] = sx
        ay[kept] = sy
        ex[kept] = vx
        ey[kept] = vy
        kept += 1
    return ax[:kept], ay[:kept], ex[:kept], ey[:kept]


@njit(cache=True)
def _first_at_least(values: FloatArray, v: float) -> int:
    """``np.searchsorted(values, v, side="left")`` (``values`` sorted ascending)."""
    lo, hi = 0, len(values)
    while lo < hi:
        mid = (lo + hi) // 2
        if values[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _first_above(values: FloatArray, v: float) -> int:
    """``np.searchsorted(values, v, side="right")`` (``values`` sorted ascending)."""
    lo, hi = 0, len(values)
    while lo < hi:
        mid = (lo + hi) // 2
        if values[mid] <= v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _hits_between(
    best: FloatArray,
    angles: FloatArray,
    cos: FloatArray,
    sin: FloatArray,
    lo: float,
    hi: float,
    num: float,
    ex: float,
    ey: float,
) -> None:
    """Lower ``best`` of the beams with bearings in [lo, hi] (with ``BEARING_SLACK``) to
    their distance along the beam to a segment (``num = (a - o) x e``; the distance is
    ``num / (d x e)``, positive only)."""
    first = _first_at_least(angles, lo - BEARING_SLACK)
    end = _first_above(angles, hi + BEARING_SLACK)
    for b in range(first, end):
        dist = num / (cos[b] * ey - sin[b] * ex)  # d x e
        if dist > 0.0 and dist < best[b]:  # (<= 0: round-off at an interval's very edge)
            best[b] = dist


@njit((_VALUES,) * 9, cache=True)
def _segment_hits(
    angles: FloatArray,
    cos: FloatArray,
    sin: FloatArray,
    ax: FloatArray,
    ay: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
    bearing_a: FloatArray,
    bearing_b: FloatArray,
) -> FloatArray:
    """``_nearest_segment_hits`` with the bearings of the segments' ends given."""
    best = np.full(len(angles), np.inf)
    for j in range(len(ax)):
        num = ax[j] * ey[j] - ay[j] * ex[j]  # (a - o) x e; s = num / (d x e)
        if num == 0.0:  # origin on the segment's line: only edge-on, ignore
            continue
        lo = min(bearing_a[j], bearing_b[j])
        hi = max(bearing_a[j], bearing_b[j])
        if hi - lo > math.pi:  # the interval crosses +-pi: split in two
            _hits_between(best, angles, cos, sin, hi, math.pi, num, ex[j], ey[j])
            _hits_between(best, angles, cos, sin, -math.pi, lo, num, ex[j], ey[j])
        else:
            _hits_between(best, angles, cos, sin, lo, hi, num, ex[j], ey[j])
    return best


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
    vectors; all in the same frame. The bearings of the segments' ends are numpy's
    ``arctan2`` (its SIMD form is not the C library's ``atan2`` a compiled loop calls: they
    differ in the last bit), the rest a compiled loop.
    """
    bearing_a = np.arctan2(ay, ax)
    bearing_b = np.arctan2(ay + ey, ax + ex)
    return _segment_hits(angles, cos, sin, ax, ay, ex, ey, bearing_a, bearing_b)


def _nearest_circle_hits(
    dx: FloatArray, dy: FloatArray, circles: FloatArray, origin: tuple[float, float]
) -> FloatArray:
    """Distance along each beam to the nearest circle (outside or inside), ``inf`` if none."""
    cx = circles[:, 0] - origin[0]
    cy = circles[:, 1] - origin[1]
    r = circles[:, 2]
    b = dx[:, None] * cx + dy[:, None] * cy  # projection of the centre on the beam
    c = cx * cx + cy * cy - r * r
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    s1 = b - root
    s2 = b + root
    s = np.where(s1 > 0, s1, np.where(s2 > 0, s2, np.inf))
    s[disc < 0] = np.inf
    return np.asarray(s.min(axis=1))


class _SortedBeams:
    """Beam bearings wrapped to [-pi, pi] and sorted, with the way back to beam order."""

    def __init__(self, angles: FloatArray) -> None:
        wrapped = (
            np.remainder(np.asarray(angles, dtype=np.float64) + math.pi, 2 * math.pi) - math.pi
        )
        self.order: IntArray = np.argsort(wrapped, kind="stable")
        self.angles: FloatArray = wrapped[self.order]
        self.cos: FloatArray = np.cos(self.angles)
        self.sin: FloatArray = np.sin(self.angles)
        self.sorted_already = bool((self.order == np.arange(len(self.order))).all())

    def unsort(self, values: FloatArray) -> FloatArray:
        if self.sorted_already:
            return values
        out = np.empty_like(values)
        out[self.order] = values
        return out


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
    ax, ay, ex, ey = _segments_in_range(a, e, ox, oy, False, 1.0, 0.0, float(max_range))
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
        ax, ay, ex, ey = _segments_in_range(self._a, self._e, x, y, True, c, s, self.max_range)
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
