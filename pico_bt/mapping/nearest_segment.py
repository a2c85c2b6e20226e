"""The nearest wall segment of each query point, as compiled loops (numba).

The same arithmetic as the vectorised numpy form it replaced (kept as the reference in
``tests/pico_bt/mapping/test_nearest_segment.py``, which checks them bit for bit): per point
and candidate segment, the foot point's parameter ``t = ((q - a) . d) / |d|^2`` clipped to
[0, 1] as ``np.clip`` clips it (NaN and -0 kept), the squared distance to the foot point,
the first smallest one (``argmin``), and from it the closest point, the distance and the
residual direction (the segment's normal where the foot point lies inside it, the unit
vector from the end point beyond it). Each IEEE operation is the one numpy did, in the same
order, and none is fused or reassociated (``njit`` without ``fastmath``), so every bit is
the same; it only saves numpy's per-call overhead on small arrays (~180 points against ~20
walls, tenth sitting: most of ``nearest_walls``' time was that).

``terms`` is ``localisation.segment_terms``' table (``TERMS`` rows, one column per segment or
per wall sample); its rows are named by the constants below, which must match it.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit, types

from pico_bt.core.io import FloatArray

# rows of ``localisation.segment_terms`` (start, vector, squared length, index, unit normal)
AX, AY, DX, DY, DEN, SEG, NX, NY = range(8)
# a point this close (m) to its closest point has no direction of its own: the normal serves
DIRECTION_MIN = 1e-6
NORM_FLOOR = 1e-12  # m, what the direction's length is floored at before dividing

# The entry points are compiled for these argument types when this module is imported (read
# from numba's cache after the first time), not at their first call inside a run: inputs
# read-only or not, any strides; another dtype is refused rather than compiled anew.
_POINTS = types.Array(types.float64, 2, "A", readonly=True)
_INDICES = types.Array(types.int64, 2, "A", readonly=True)


@njit(cache=True)
def _clip01(t: float) -> float:
    """``np.clip(t, 0.0, 1.0)`` for one value, as numpy 2 clips: a bound replaces only a
    value beyond it (a NaN and a -0 stay)."""
    if t < 0.0:
        return 0.0
    if t > 1.0:
        return 1.0
    return t


@njit(cache=True)
def _finish(
    i: int,
    qx: float,
    qy: float,
    t: float,
    d2: float,
    col: int,
    hit: bool,
    terms: FloatArray,
    seg: npt.NDArray[np.int64],
    closest: FloatArray,
    normal: FloatArray,
    dist: FloatArray,
) -> None:
    """Point ``i``'s outputs from its nearest candidate (``col`` of ``terms``)."""
    d = math.sqrt(d2)
    dist[i] = d if hit else math.inf
    seg[i] = np.int64(terms[SEG, col]) if hit else -1
    cx = terms[AX, col] + t * terms[DX, col]
    cy = terms[AY, col] + t * terms[DY, col]
    closest[i, 0] = cx
    closest[i, 1] = cy
    to_x = qx - cx
    to_y = qy - cy
    lq = math.hypot(to_x, to_y)
    use_dir = (t <= 0.0 or t >= 1.0) and lq > DIRECTION_MIN
    if not (lq >= NORM_FLOOR) and lq == lq:  # np.maximum(lq, NORM_FLOOR)
        lq = NORM_FLOOR
    if use_dir:
        normal[i, 0] = to_x / lq
        normal[i, 1] = to_y / lq
    else:
        normal[i, 0] = terms[NX, col]
        normal[i, 1] = terms[NY, col]


@njit(cache=True)
def _within(d2: float, reach: float) -> bool:
    """The numpy form's ``hit``: ``sqrt(d2) <= reach``, or finite when ``reach`` is not."""
    d = math.sqrt(d2)
    if not math.isfinite(reach):
        return math.isfinite(d)
    return d <= reach


@njit(cache=True)
def _foot(qx: float, qy: float, terms: FloatArray, col: int) -> tuple[float, float]:
    """The clipped foot parameter on candidate ``col`` and the squared distance to it."""
    dx = terms[DX, col]
    dy = terms[DY, col]
    t = _clip01(((qx - terms[AX, col]) * dx + (qy - terms[AY, col]) * dy) / terms[DEN, col])
    ex = qx - (terms[AX, col] + t * dx)
    ey = qy - (terms[AY, col] + t * dy)
    return t, ex * ex + ey * ey


@njit((_POINTS, _POINTS, types.float64), cache=True)
def nearest_among_all(
    q: FloatArray, terms: FloatArray, reach: float
) -> tuple[npt.NDArray[np.int64], FloatArray, FloatArray, FloatArray]:
    """Every segment of ``terms`` tried for every point of ``q`` (N, 2): (segment, closest,
    normal, distance), -1 / ``inf`` where none is within ``reach``."""
    n = q.shape[0]
    m = terms.shape[1]
    seg = np.empty(n, dtype=np.int64)
    closest = np.empty((n, 2))
    normal = np.empty((n, 2))
    dist = np.empty(n)
    for i in range(n):
        qx = q[i, 0]
        qy = q[i, 1]
        best_t, best_d2 = _foot(qx, qy, terms, 0)
        best = 0
        for j in range(1, m):
            t, d2 = _foot(qx, qy, terms, j)
            if d2 < best_d2 or (d2 != d2 and best_d2 == best_d2):  # argmin: first min or NaN
                best_t, best_d2, best = t, d2, j
        hit = _within(best_d2, reach)
        _finish(i, qx, qy, best_t, best_d2, best if hit else 0, hit, terms, seg, closest,
                normal, dist)  # fmt: skip
    return seg, closest, normal, dist


@njit((_POINTS, _POINTS, _INDICES, types.float64), cache=True)
def nearest_among_candidates(
    q: FloatArray, sample_terms: FloatArray, idx: npt.NDArray[np.int64], reach: float
) -> tuple[npt.NDArray[np.int64], FloatArray, FloatArray, FloatArray]:
    """The segments of each point's candidate wall samples ``idx`` (N, K) tried; an index
    of ``sample_terms``' last column (the k-d tree's "no sample") is never nearest."""
    n = q.shape[0]
    k = idx.shape[1]
    none = sample_terms.shape[1] - 1
    seg = np.empty(n, dtype=np.int64)
    closest = np.empty((n, 2))
    normal = np.empty((n, 2))
    dist = np.empty(n)
    for i in range(n):
        qx = q[i, 0]
        qy = q[i, 1]
        best_t = 0.0
        best_d2 = 0.0
        best = 0
        for j in range(k):
            col = idx[i, j]
            t, d2 = _foot(qx, qy, sample_terms, col)
            if col >= none:
                d2 = math.inf
            if j == 0 or d2 < best_d2 or (d2 != d2 and best_d2 == best_d2):
                best_t, best_d2, best = t, d2, col
        hit = _within(best_d2, reach)
        _finish(i, qx, qy, best_t, best_d2, best if hit else none, hit, sample_terms, seg,
                closest, normal, dist)  # fmt: skip
    return seg, closest, normal, dist
