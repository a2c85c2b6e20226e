"""Vectorised 2-D ray casting: all beams against all segments and circles at once.

Ray-segment intersection by the 2-D cross-product form (Antonio, "Faster line segment
intersection", Graphics Gems III): for a ray o + s d and a segment a + t e,
s = ((a - o) x e) / (d x e) and t = ((a - o) x d) / (d x e), hit when s > 0 and 0 <= t <= 1.

Speed (``bench/bench_laser.py``): the numerator of s is one number per segment, so each
segment is first flipped to make it positive; then s > 0 is d x e > 0, the hit test
0 <= t <= 1 is 0 <= (a - o) x d <= d x e without a division, and the nearest hit is the
largest ``(d x e) / ((a - o) x e)`` = 1 / s over the segments, one reduction per beam.
The (beams x segments) work runs in float32 on coordinates relative to the ray origin
(relative error ~1e-7, i.e. micrometres at 10 m; grazing beams lose a factor 1/sin of the
incidence angle, still well under 1 mm above 1e-3 rad). ``RayCaster`` keeps a world's
segments and, per scan, culls those out of range or wholly in the laser's blind cone.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import numpy.typing as npt

from pico_bt.io import FloatArray

# Segments are lengthened by this much at both ends so that a beam through the shared
# vertex of two wall segments cannot slip between them on float32 round-off.
VERTEX_OVERLAP = 1e-5  # m

Float32Array = npt.NDArray[np.float32]
BoolArray = npt.NDArray[np.bool_]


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


class _Workspace:
    """Reusable buffers for the (beams x segments) arrays: no allocation per scan.

    Freshly allocated, each 1000 x 60 float32 temporary (240 kB) would exceed glibc's mmap
    threshold (128 kB) and pay an mmap/munmap and page faults: a third of the scan time.
    """

    def __init__(self) -> None:
        self._size = 0
        self._grow(1)

    def _grow(self, size: int) -> None:
        self._size = size
        self.f1 = np.empty(size, dtype=np.float32)
        self.f2 = np.empty(size, dtype=np.float32)
        self.f3 = np.empty(size, dtype=np.float32)
        self.b1 = np.empty(size, dtype=np.bool_)
        self.b2 = np.empty(size, dtype=np.bool_)

    def views(
        self, rows: int, cols: int
    ) -> tuple[Float32Array, Float32Array, Float32Array, BoolArray, BoolArray]:
        size = rows * cols
        if size > self._size:
            self._grow(size)
        shape = (rows, cols)
        return (
            self.f1[:size].reshape(shape),
            self.f2[:size].reshape(shape),
            self.f3[:size].reshape(shape),
            self.b1[:size].reshape(shape),
            self.b2[:size].reshape(shape),
        )


_local = threading.local()


def _thread_workspace() -> _Workspace:
    work: _Workspace | None = getattr(_local, "work", None)
    if work is None:
        work = _local.work = _Workspace()
    return work


def _nearest_segment_hits(
    dx: Float32Array,
    dy: Float32Array,
    ax: FloatArray,
    ay: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
    work: _Workspace | None = None,
) -> Float32Array:
    """1 / (distance to the nearest hit) per beam (0 for none), float32, shape (N,).

    ``dx, dy``: beam unit vectors (N,); ``ax, ay``: segment starts relative to the origin;
    ``ex, ey``: segment vectors; all in the same frame. ``work``: reusable buffers (default:
    this thread's).
    """
    n = len(dx)
    out = np.zeros(n, dtype=np.float32)
    if len(ax) == 0:
        return out
    num = ax * ey - ay * ex  # (a - o) x e, one per segment; s = num / (d x e)
    sign = np.sign(num)
    keep = sign != 0.0  # origin on a segment's line: only edge-on hits, ignore
    sign = sign[keep]
    m = int(keep.sum())
    if m == 0:
        return out
    f32 = np.float32
    ex_ = (ex[keep] * sign).astype(f32)
    ey_ = (ey[keep] * sign).astype(f32)
    ax_ = (ax[keep] * sign).astype(f32)
    ay_ = (ay[keep] * sign).astype(f32)
    inv_num = (1.0 / np.abs(num[keep])).astype(f32)
    if work is None:
        work = _thread_workspace()
    dxc = dx[:, None]
    dyc = dy[:, None]
    cross_de, cross_ad, tmp, inside, below = work.views(n, m)
    np.multiply(dxc, ey_, out=cross_de)  # d x e (flipped): > 0 when the hit is in front
    np.multiply(dyc, ex_, out=tmp)
    cross_de -= tmp
    np.multiply(dyc, ax_, out=cross_ad)  # (a - o) x d (flipped) = t (d x e)
    np.multiply(dxc, ay_, out=tmp)
    cross_ad -= tmp
    np.greater_equal(cross_ad, 0.0, out=inside)
    np.less_equal(cross_ad, cross_de, out=below)
    inside &= below
    cross_de *= inv_num  # = 1 / s
    cross_de *= inside
    cross_de.max(axis=1, out=out)
    return out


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


def _to_range(inv_s: Float32Array) -> FloatArray:
    """1 / s back to ranges; a beam with no hit (0, possibly -0.0) becomes +inf."""
    with np.errstate(divide="ignore"):
        return np.asarray(1.0 / np.abs(inv_s.astype(np.float64)))


def cast_rays(
    origin: FloatArray,
    angles: FloatArray,
    segments: FloatArray,
    circles: FloatArray | None = None,
    max_range: float = np.inf,
) -> FloatArray:
    """Distance along each ray (world angles, rad) to the first hit; ``inf`` for no hit.

    ``segments`` is ``(M, 4)`` ``[x1, y1, x2, y2]``, ``circles`` is ``(K, 3)`` ``[cx, cy, r]``.
    For many scans of one world, ``RayCaster`` is faster (it prepares the segments once).
    """
    ox, oy = float(origin[0]), float(origin[1])
    ang = np.asarray(angles, dtype=np.float64)
    a, e = _prepare_segments(segments)
    ax = a[:, 0] - ox
    ay = a[:, 1] - oy
    if math.isfinite(max_range) and len(ax):
        near = _segment_distance_to_origin(ax, ay, e[:, 0], e[:, 1]) <= max_range
        ax, ay, e = ax[near], ay[near], e[near]
    cos, sin = np.cos(ang), np.sin(ang)
    best = _to_range(
        _nearest_segment_hits(
            cos.astype(np.float32), sin.astype(np.float32), ax, ay, e[:, 0], e[:, 1]
        )
    )
    if circles is not None and len(circles):
        best = np.minimum(
            best, _nearest_circle_hits(cos, sin, np.asarray(circles, float), (ox, oy))
        )
    best[best > max_range] = np.inf
    return best


def _segment_distance_to_origin(
    ax: FloatArray, ay: FloatArray, ex: FloatArray, ey: FloatArray
) -> FloatArray:
    len2 = ex * ex + ey * ey
    t = np.clip(-(ax * ex + ay * ey) / len2, 0.0, 1.0)
    return np.asarray(np.hypot(ax + t * ex, ay + t * ey))


class RayCaster:
    """One world's segments and circles, prepared once, scanned from many poses.

    ``beam_angles`` are in the sensor frame (rad, e.g. PICO's -2..+2); ``scan(x, y, yaw)``
    returns the distance along each beam to the first hit, ``inf`` for none or beyond
    ``max_range`` (m). The geometry is rotated into the sensor frame per scan (cheap: one
    row per segment), so the beam directions are fixed float32 arrays.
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
        # Beams relative to the middle of their span, so the blind cone is |angle| > half.
        self._centre = 0.5 * (float(ang.min()) + float(ang.max()))
        self._half_span = 0.5 * (float(ang.max()) - float(ang.min()))
        rel = ang - self._centre
        self._cos = np.cos(rel)
        self._sin = np.sin(rel)
        self._cos32 = self._cos.astype(np.float32)
        self._sin32 = self._sin.astype(np.float32)
        self._work = _Workspace()
        self.set_geometry(segments, circles)

    @property
    def n_beams(self) -> int:
        return len(self._cos)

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
        heading = yaw + self._centre
        c, s = math.cos(heading), math.sin(heading)
        px = self._a[:, 0] - x
        py = self._a[:, 1] - y
        ex0 = self._e[:, 0]
        ey0 = self._e[:, 1]
        # world -> sensor frame (rotate by -heading)
        ax = c * px + s * py
        ay = c * py - s * px
        ex = c * ex0 + s * ey0
        ey = c * ey0 - s * ex0
        keep = self._visible(ax, ay, ex, ey)
        if keep is not None:
            ax, ay, ex, ey = ax[keep], ay[keep], ex[keep], ey[keep]
        best = _to_range(
            _nearest_segment_hits(self._cos32, self._sin32, ax, ay, ex, ey, self._work)
        )
        if len(self._circles):
            cc = self._circles
            rx = cc[:, 0] - x
            ry = cc[:, 1] - y
            local = np.column_stack([c * rx + s * ry, c * ry - s * rx, cc[:, 2]])
            best = np.minimum(best, _nearest_circle_hits(self._cos, self._sin, local, (0.0, 0.0)))
        best[best > self.max_range] = np.inf
        return best

    def _visible(
        self, ax: FloatArray, ay: FloatArray, ex: FloatArray, ey: FloatArray
    ) -> npt.NDArray[np.bool_] | None:
        """Mask of segments a beam may hit: within range and not wholly in the blind cone."""
        keep: npt.NDArray[np.bool_] | None = None
        if math.isfinite(self.max_range):
            keep = _segment_distance_to_origin(ax, ay, ex, ey) <= self.max_range
        # The blind cone |angle| > half_span is convex when the beams span at least pi:
        # a segment with both ends in it lies wholly in it.
        if self._half_span >= 0.5 * math.pi:
            h = self._half_span
            blind_a = np.abs(np.arctan2(ay, ax)) > h
            blind_b = np.abs(np.arctan2(ay + ey, ax + ex)) > h
            seen = ~(blind_a & blind_b)
            keep = seen if keep is None else keep & seen
        return keep
