"""Compiled forms of the IO layer's rear memory and the safety layer's closest point.

Each kernel computes what a run of small numpy calls computed (``numba``, ``njit`` without
``fastmath``: the same IEEE operations in the same order, nothing fused or reassociated, so
every bit is the same; ``np.hypot`` is the C library's in both). The one exception is the
arc tangent: numpy's (SIMD, ``arctan2``) and the C library's (``atan2``, what a kernel calls)
may differ in the last bits. So a kernel only ever compares an arc tangent with a limit, and
where its value lies within ``BEARING_DOUBT`` of that limit (many orders of magnitude more than
the two can differ by) it answers ``None`` and the caller computes that case in numpy, as
before: the outcome is numpy's in every case. (Ahead of the robot, x > 0, a bearing is within
a right angle: below a limit past ``PAST_RIGHT_ANGLE`` with no arc tangent computed.) The numpy forms stay beside their callers; the
tests compare the two on recorded and random inputs, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from pico_bt.core.io import FloatArray

BEARING_DOUBT = 1e-9  # rad: |atan2| this close to a limit is left to numpy's arctan2

_ROWS = types.Array(types.float64, 2, "A", readonly=True)
_F = types.float64


# rad: past a right angle by far more than any arc tangent's error; ahead of the robot (x > 0)
# every bearing lies within a right angle, so below a limit this wide without computing it
PAST_RIGHT_ANGLE = 1.6


@njit(cache=True)
def _beyond(y: float, x: float, limit: float) -> int:
    """1: ``|atan2(y, x)| > limit``, 0: not, -1: too close to tell from numpy's arctan2."""
    if x > 0.0 and y == y and limit >= PAST_RIGHT_ANGLE:  # (a NaN: numpy's to judge)
        return 0
    b = abs(math.atan2(y, x))
    if b != b or abs(b - limit) < BEARING_DOUBT:  # (a NaN is numpy's to judge too)
        return -1
    return 1 if b > limit else 0


# The rear memory's edge (``SensorBridge._remember``): a remembered point still within the
# laser's field but within ``REAR_EDGE_BAND`` of its edge is kept for ``REAR_EDGE_KEEP_S``
# after it was seen, beside the new scan's points. There the scan is no proof of what lies
# beside the robot: a thin obstacle slanting away at the field's edge is seen edge-on, by a
# beam or two or none, and the memory, refreshed from such a scan, lost the points it had
# seen a tick before, just as a side-drive carried them into the rear (a generated course map,
# seed 12600: PICO's flank hit it at -124 deg). The band is the bearing a point 0.3 m away
# crosses in about 1.5 ticks of a 0.5 m/s side-drive; the time bounds the copies a point
# standing in the band leaves (one a scan).
REAR_EDGE_BAND = 0.25  # rad
REAR_EDGE_KEEP_S = 1.0  # s


@njit((_ROWS, _F, _F, _F, _F, _F, _F, _F, _F, _ROWS, _F, _F), cache=True)
def _remember(
    old: FloatArray,
    px: float,
    py: float,
    c: float,
    s: float,
    now: float,
    keep_m: float,
    keep_s: float,
    fov: float,
    xy: FloatArray,
    edge: float,
    edge_s: float,
) -> tuple[FloatArray, bool]:
    """``SensorBridge._remember``'s new memory (x, y, time rows) and whether it is sure."""
    n_old, n_new = old.shape[0], xy.shape[0]
    out = np.empty((n_old + n_new, 3))
    m = 0
    for k in range(n_old):
        dx = old[k, 0] - px
        dy = old[k, 1] - py
        lx = c * dx + s * dy
        ly = -s * dx + c * dy
        if not (np.hypot(lx, ly) < keep_m and now - old[k, 2] < keep_s):
            continue
        unseen = _beyond(ly, lx, fov)
        if unseen < 0:
            return out[:0], False
        if not unseen and now - old[k, 2] < edge_s:
            unseen = _beyond(ly, lx, fov - edge)  # at the field's edge, seen lately
            if unseen < 0:
                return out[:0], False
        if unseen:
            out[m, 0] = old[k, 0]
            out[m, 1] = old[k, 1]
            out[m, 2] = old[k, 2]
            m += 1
    for k in range(n_new):
        x = xy[k, 0]
        y = xy[k, 1]
        if np.hypot(x, y) < keep_m:
            out[m, 0] = px + c * x - s * y
            out[m, 1] = py + s * x + c * y
            out[m, 2] = now
            m += 1
    return out[:m].copy(), True


def remember(
    old: FloatArray,
    pose: tuple[float, float, float],
    c: float,
    s: float,
    now: float,
    keep_m: float,
    keep_s: float,
    fov: float,
    xy: FloatArray,
    edge: float = REAR_EDGE_BAND,
    edge_s: float = REAR_EDGE_KEEP_S,
) -> FloatArray | None:
    """The rear memory after a scan seen from ``pose`` (``c``, ``s``: numpy's cosine and sine of
    its heading), or None when a bearing lay too close to ``fov`` (or to ``fov - edge``, for a
    point seen within ``edge_s``) to decide here."""
    rear, sure = _remember(
        old,
        float(pose[0]),
        float(pose[1]),
        float(c),
        float(s),
        now,
        keep_m,
        keep_s,
        fov,
        xy,
        float(edge),
        float(edge_s),
    )
    return rear if sure else None


@njit((_ROWS, _F, _F, _F, _F, _F, _F), cache=True)
def _rear_local(
    rear: FloatArray, px: float, py: float, c: float, s: float, reach: float, fov: float
) -> tuple[FloatArray, bool]:
    n = rear.shape[0]
    out = np.empty((n, 2))
    m = 0
    for k in range(n):
        dx = rear[k, 0] - px
        dy = rear[k, 1] - py
        lx = c * dx + s * dy
        ly = -s * dx + c * dy
        if not np.hypot(lx, ly) < reach:
            continue
        unseen = _beyond(ly, lx, fov)
        if unseen < 0:
            return out[:0], False
        if unseen:
            out[m, 0] = lx
            out[m, 1] = ly
            m += 1
    return out[:m].copy(), True


def rear_local(
    rear: FloatArray,
    pose: tuple[float, float, float],
    c: float,
    s: float,
    reach: float,
    fov: float,
) -> FloatArray | None:
    """``SensorBridge.rear_points``: the remembered points within ``reach`` of ``pose`` and
    beyond ``fov`` of its heading, in its frame; None when a bearing is too close to tell."""
    local, sure = _rear_local(rear, float(pose[0]), float(pose[1]), float(c), float(s), reach, fov)
    return local if sure else None


@njit((_ROWS, types.Array(types.bool_, 1, "A", readonly=True), _F), cache=True)
def _closest(
    xy: FloatArray, supported: np.ndarray, guard: float
) -> tuple[FloatArray, FloatArray, int, int, bool]:
    """The supported points of ``xy``, their ranges' argmin, the argmin among those within
    ``guard`` of dead ahead (-1: none), and whether every bearing was sure."""
    n = xy.shape[0]
    kept = np.empty((n, 2))
    m = 0
    for k in range(n):
        if supported[k]:
            kept[m, 0] = xy[k, 0]
            kept[m, 1] = xy[k, 1]
            m += 1
    ranges = np.empty(m)
    nearest = -1
    ahead = -1
    for k in range(m):
        r = np.hypot(kept[k, 0], kept[k, 1])
        ranges[k] = r
        # np.argmin: the first of the smallest, a NaN the smallest of all
        if nearest < 0 or r < ranges[nearest] or (r != r and ranges[nearest] == ranges[nearest]):
            nearest = k
        # (the bearing only of a point that would come first among those inside: one that
        # would not cannot change the argmin, inside or not)
        if ahead < 0 or r < ranges[ahead] or (r != r and ranges[ahead] == ranges[ahead]):
            inside = _beyond(kept[k, 1], kept[k, 0], guard)
            if inside < 0:
                return kept[:0], ranges[:0], -1, -1, False
            if inside == 0:
                ahead = k
    return kept[:m], ranges, nearest, ahead, True


def closest_supported(
    xy: FloatArray, supported: np.ndarray, guard: float
) -> tuple[FloatArray, FloatArray, int, int] | None:
    """``(xy[supported], their ranges, argmin of the ranges, argmin among the points whose
    |bearing| <= guard or -1)``, as ``safety.assess_walls`` computes them in numpy; None when
    a bearing lies too close to ``guard`` to decide here (or there are no points)."""
    kept, ranges, nearest, ahead, sure = _closest(xy, supported, guard)
    if not sure or len(ranges) == 0:
        return None
    return kept, ranges, nearest, ahead
