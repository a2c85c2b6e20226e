"""One laser scan as points, and the robust closest point (collision avoidance).

Pure functions on numpy arrays. ``scan_to_points`` drops invalid beams (``LaserData.valid``:
below range_min, as the EMC simulator's 0 for "no hit" and a Hokuyo's error codes, or at
range_max and beyond, as a Hokuyo's "no return") and returns off the robot's own body
(closer than ``SELF_RETURN_RANGE``), and keeps the beam index of every point, so later steps
know where the scan had gaps.

``closest_point`` ignores isolated returns: a point only counts when at least
``min_support`` beams next to it (within ``support_window`` beams) lie within
``support_distance`` of it. A spurious short return (dust, a reflection) is a single beam;
a wall is many.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numba import njit, types

from pico_bt.core.io import FloatArray, LaserData

IntArray = npt.NDArray[np.int64]

# m: a return closer than this lies on the robot itself (the laser sits inside a 0.2 m
# footprint, so no wall can be nearer); a real laser sees its own body at the edges of its
# field of view, over several neighbouring beams. A single short return among longer ones
# is a spurious return instead, left to the steps that reject isolated returns (so the EMC
# profiles' scans give the very same points as before the body was modelled).
SELF_RETURN_RANGE = 0.15


@dataclass(frozen=True, eq=False)
class ScanPoints:
    """The valid beams of one scan in the robot frame (x forward, y left), in beam order."""

    xy: FloatArray  # (N, 2), m
    ranges: FloatArray  # (N,), m
    angles: FloatArray  # (N,), rad, robot frame
    index: IntArray  # (N,), beam index in the scan
    n_beams: int  # beams in the whole scan
    angle_min: float = -2.0
    angle_increment: float = 4.0 / 999.0
    timestamp: float = 0.0

    def __len__(self) -> int:
        return len(self.ranges)

    @staticmethod
    def empty(n_beams: int = 0) -> ScanPoints:
        z = np.zeros(0)
        return ScanPoints(np.zeros((0, 2)), z, z, np.zeros(0, dtype=np.int64), n_beams)


def self_returns(ranges: FloatArray, valid: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Beams that see the robot's own body: valid, closer than ``SELF_RETURN_RANGE``, with a
    neighbouring beam that is too."""
    short = valid & (np.asarray(ranges) < SELF_RETURN_RANGE)
    body = np.zeros_like(short)
    body[1:] |= short[1:] & short[:-1]
    body[:-1] |= short[:-1] & short[1:]
    return body


def scan_to_points(scan: LaserData) -> ScanPoints:
    """Cartesian points of the valid beams of ``scan``.

    ``scan_to_points_numpy`` in one compiled pass (``_valid_points``), the beams' angles and
    their cosines and sines looked up in tables of the scan's layout (``_beam_tables``: numpy's
    values for every beam, computed once a layout): the same bits."""
    r = np.asarray(scan.ranges, dtype=float)
    angles, cos, sin = _beam_tables(scan.angle_min, scan.angle_increment, len(r))
    xy, rr, ang, idx = _valid_points(
        r, float(scan.range_min), float(scan.range_max), SELF_RETURN_RANGE, angles, cos, sin
    )
    return ScanPoints(
        xy=xy,
        ranges=rr,
        angles=ang,
        index=idx,
        n_beams=len(r),
        angle_min=scan.angle_min,
        angle_increment=scan.angle_increment,
        timestamp=scan.timestamp,
    )


def scan_to_points_numpy(scan: LaserData) -> ScanPoints:
    """``scan_to_points`` in numpy (the form the compiled pass replaced; the tests compare)."""
    r = np.asarray(scan.ranges, dtype=float)
    valid = (r >= scan.range_min) & (r < scan.range_max)
    idx = np.flatnonzero(valid & ~self_returns(r, valid))
    ang = np.asarray(scan.angle_min + scan.angle_increment * idx, dtype=np.float64)
    rr = r[idx]
    xy = np.empty((len(rr), 2))  # (``column_stack`` of the two, without its wrappers)
    xy[:, 0] = rr * np.cos(ang)
    xy[:, 1] = rr * np.sin(ang)
    return ScanPoints(
        xy=xy,
        ranges=rr,
        angles=ang,
        index=idx.astype(np.int64),
        n_beams=len(r),
        angle_min=scan.angle_min,
        angle_increment=scan.angle_increment,
        timestamp=scan.timestamp,
    )


# a scan layout's beam angles, cosines and sines, by (angle_min, angle_increment, beams) with
# their types: a laser keeps one layout, a run a few (a recording's, a test's)
_TABLES: dict[tuple[object, ...], tuple[FloatArray, FloatArray, FloatArray]] = {}
_TABLES_KEPT = 8


def _beam_tables(
    angle_min: float, angle_increment: float, n: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Every beam's angle, as ``scan_to_points_numpy`` computes it for a beam index, and
    numpy's cosine and sine of it (read-only). An element of numpy's ``cos`` and ``sin`` does
    not depend on where in the array it lies, so a table's entry is what the numpy form got
    for that beam among the scan's valid ones (the tests check that too)."""
    key = (type(angle_min), angle_min, type(angle_increment), angle_increment, n)
    got = _TABLES.get(key)
    if got is None:
        ang = np.asarray(angle_min + angle_increment * np.arange(n), dtype=np.float64)
        got = (ang, np.cos(ang), np.sin(ang))
        for a in got:
            a.flags.writeable = False
        if len(_TABLES) >= _TABLES_KEPT:
            _TABLES.pop(next(iter(_TABLES)))
        _TABLES[key] = got
    return got


_FLOATS = types.Array(types.float64, 1, "A", readonly=True)


@njit(cache=True)
def _short(r: float, range_min: float, range_max: float, self_range: float) -> bool:
    """A valid range closer than ``self_range`` (``self_returns``' "short")."""
    return r >= range_min and r < range_max and r < self_range


@njit((_FLOATS, types.float64, types.float64, types.float64, _FLOATS, _FLOATS, _FLOATS),
      cache=True)  # fmt: skip
def _valid_points(
    r: FloatArray,
    range_min: float,
    range_max: float,
    self_range: float,
    angles: FloatArray,
    cos: FloatArray,
    sin: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
    """The valid beams of ranges ``r`` that are no self-return (``self_returns``): their
    points, ranges, angles and indices (``scan_to_points_numpy``'s arrays)."""
    n = len(r)
    xy = np.empty((n, 2))
    rr = np.empty(n)
    ang = np.empty(n)
    idx = np.empty(n, dtype=np.int64)
    m = 0
    for i in range(n):
        ri = r[i]
        if not (ri >= range_min and ri < range_max):
            continue
        if ri < self_range and (  # on the body: a neighbour valid and that short too
            (i > 0 and _short(r[i - 1], range_min, range_max, self_range))
            or (i + 1 < n and _short(r[i + 1], range_min, range_max, self_range))
        ):
            continue
        idx[m] = i
        rr[m] = ri
        ang[m] = angles[i]
        xy[m, 0] = ri * cos[i]
        xy[m, 1] = ri * sin[i]
        m += 1
    # (the first m rows: each array a prefix of its own, contiguous as numpy's were)
    return xy[:m], rr[:m], ang[:m], idx[:m]


@dataclass(frozen=True)
class ClosestPointParams:
    min_support: int = 2  # neighbouring beams that must agree; one beam alone is noise
    support_window: int = 3  # beams either side searched for support
    support_distance: float = 0.05  # m, how close a neighbour must be to support a point


@dataclass(frozen=True)
class ClosestPoint:
    xy: FloatArray  # (2,), robot frame, m
    distance: float  # m from the robot centre
    bearing: float  # rad, robot frame
    index: int  # position in ScanPoints


# Every safety layer of a tree and the velocity filter ask for the same scan's mask each tick:
# the last result is kept, keyed by the (immutable) scan object itself, and returned read-only.
_last_supported: tuple[ScanPoints, ClosestPointParams, npt.NDArray[np.bool_]] | None = None


def supported_mask(
    points: ScanPoints, params: ClosestPointParams = ClosestPointParams()
) -> npt.NDArray[np.bool_]:
    """Points backed by at least ``min_support`` nearby neighbours in beam order (read-only)."""
    global _last_supported
    last = _last_supported
    if last is not None and last[0] is points and last[1] == params:
        return last[2]
    mask = _supported_mask(points, params)
    mask.flags.writeable = False
    _last_supported = (points, params, mask)
    return mask


_XY = types.Array(types.float64, 2, "A", readonly=True)


@njit(cache=True)
def _near(xy: FloatArray, i: int, j: int, distance: float) -> bool:
    """Points ``i < j`` of the scan lie within ``distance`` (m): the pair's difference later
    minus earlier, its length by ``hypot``, as the numpy form computed it."""
    return math.hypot(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1]) <= distance


# (compiled for these argument types when this module is imported, from numba's cache after
# the first time, not at a first call inside a run; read-only inputs or not)
@njit((_XY, types.int64, types.float64, types.int64), cache=True)
def _supported_all(
    xy: FloatArray, window: int, distance: float, min_support: int
) -> npt.NDArray[np.bool_]:
    """Every point of ``xy`` (N, 2): at least ``min_support`` of the points up to ``window``
    beams either side lie within ``distance`` of it (each pair's distance computed once)."""
    n = xy.shape[0]
    support = np.zeros(n, dtype=np.int64)
    for k in range(1, min(window, n - 1) + 1):
        for i in range(n - k):
            if _near(xy, i, i + k, distance):
                support[i] += 1
                support[i + k] += 1
    return support >= min_support


@njit((_XY, types.Array(types.int64, 1, "A", readonly=True), types.int64, types.float64,
       types.int64), cache=True)  # fmt: skip
def _supported_some(
    xy: FloatArray, idx: IntArray, window: int, distance: float, min_support: int
) -> npt.NDArray[np.bool_]:
    """``_supported_all(xy, ...)[idx]``, computed for those points only."""
    n = xy.shape[0]
    out = np.empty(len(idx), dtype=np.bool_)
    for p in range(len(idx)):
        i = idx[p]
        support = 0
        for k in range(1, min(window, n - 1) + 1):
            if i + k < n and _near(xy, i, i + k, distance):
                support += 1
            if i - k >= 0 and _near(xy, i - k, i, distance):
                support += 1
        out[p] = support >= min_support
    return out


def _supported_mask(points: ScanPoints, params: ClosestPointParams) -> npt.NDArray[np.bool_]:
    return _supported_all(
        points.xy, params.support_window, float(params.support_distance), params.min_support
    )


def supported_at(
    points: ScanPoints, idx: IntArray, params: ClosestPointParams = ClosestPointParams()
) -> npt.NDArray[np.bool_]:
    """``supported_mask(points, params)[idx]``, computed for those points only (the same
    neighbour distances, counted the same way): cheaper when ``idx`` holds few of them."""
    return _supported_some(
        points.xy,
        np.asarray(idx, dtype=np.int64),
        params.support_window,
        float(params.support_distance),
        params.min_support,
    )


def closest_point(
    points: ScanPoints, params: ClosestPointParams = ClosestPointParams()
) -> ClosestPoint | None:
    """The nearest supported point of the scan, or None if the scan has none."""
    ok = supported_mask(points, params)
    if not ok.any():
        return None
    r = np.where(ok, points.ranges, np.inf)
    i = int(np.argmin(r))
    return ClosestPoint(
        xy=points.xy[i].copy(),
        distance=float(points.ranges[i]),
        bearing=float(points.angles[i]),
        index=i,
    )
