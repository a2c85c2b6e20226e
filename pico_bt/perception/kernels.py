"""Compiled passes over a scan for the moving view (``moving_view``): what a run of small numpy
calls computed, in one loop.

``numba``'s ``njit`` without ``fastmath``: the same IEEE operations in the same order, nothing
fused or reassociated, so every bit is the same. What a kernel could not reproduce stays in
numpy and comes in as an argument: the frame transforms (matrix products, whose summation the
linear algebra library may fuse) and the arc tangent (numpy's is vectorised and may differ from
the C library's in the last bits). The numpy forms stay beside their callers; the tests compare
the two on recorded and random inputs, bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from pico_bt.core.io import FloatArray

_ROWS = types.Array(types.float64, 2, "A", readonly=True)
_FLOATS = types.Array(types.float64, 1, "A", readonly=True)
_INTS = types.Array(types.int64, 1, "A", readonly=True)
_F = types.float64
_I = types.int64


@njit(cache=True)
def _beam_ranges(ranges: FloatArray, index: np.ndarray, n_beams: int) -> FloatArray:
    """The range of every beam of a scan (NaN: no return), from its valid points."""
    r = np.full(n_beams, np.nan)
    for p in range(len(index)):
        r[index[p]] = ranges[p]
    return r


# (compiled for these argument types when this module is imported, from numba's cache after
# the first time, not at a first call inside a run; read-only inputs or not)
@njit((_ROWS, _FLOATS, _FLOATS, _INTS, _I, _FLOATS, _INTS, _I, _F, _F, _I, _F, _F, _F, _I),
      cache=True)  # fmt: skip
def moved_in_pass(
    q: FloatArray,
    bearing: FloatArray,
    after_ranges: FloatArray,
    after_index: np.ndarray,
    after_beams: int,
    before_ranges: FloatArray,
    before_index: np.ndarray,
    before_beams: int,
    angle_min: float,
    angle_increment: float,
    edge_beams: int,
    range_m: float,
    in_m: float,
    grazing_m: float,
    min_beams: int,
) -> np.ndarray:
    """``moving_view.moved_in`` after its transforms: ``q`` (N, 2) the later scan's points in
    the earlier scan's frame and ``bearing`` their arc tangents (numpy's), the rest of both
    scans as ``ScanPoints`` holds them; the earlier scan has ``2 * edge_beams + 1`` beams or
    more. Which points lie in space the earlier scan saw through."""
    n = q.shape[0]
    k = edge_beams
    r = _beam_ranges(before_ranges, before_index, before_beams)
    beam_of = np.empty(n, dtype=np.int64)
    seen = np.zeros(n, dtype=np.bool_)
    count = 0
    for p in range(n):
        beam_of[p] = k
        if not after_ranges[p] < range_m:  # (the conditions' order is free: no side effects)
            continue
        beam = np.rint((bearing[p] - angle_min) / angle_increment)
        if not (beam >= k and beam <= before_beams - 1 - k):
            continue
        d = np.hypot(q[p, 0], q[p, 1])
        if not d < range_m:
            continue
        b = int(beam)
        beam_of[p] = b
        # the beam and those beside it all ended beyond (the window's minimum: NaN, a beam
        # that saw nothing, is never beyond)
        limit = d + in_m
        through = True
        for j in range(b - k, b + k + 1):
            if not r[j] > limit:
                through = False
                break
        if through:
            seen[p] = True
            count += 1
    out = np.zeros(n, dtype=np.bool_)
    if count < min_beams:
        return out
    ra = _beam_ranges(after_ranges, after_index, after_beams)
    for p in range(n):
        if not seen[p]:
            continue
        i = min(max(after_index[p], 1), after_beams - 2)
        # off a surface neither scan grazed (NaN, a lost neighbour: not judged)
        if not 0.5 * np.abs(ra[i + 1] - ra[i - 1]) < grazing_m:
            seen[p] = False
            continue
        b = beam_of[p]
        if not 0.5 * np.abs(r[b + 1] - r[b - 1]) < grazing_m:
            seen[p] = False
    # runs of adjacent points, none with more than two beams lost between neighbours
    s = 0
    while s < n:
        if not seen[s]:
            s += 1
            continue
        e = s
        while e < n and seen[e]:
            e += 1
        if e - s >= min_beams:
            whole = True
            for j in range(s, e - 1):
                if after_index[j + 1] - after_index[j] > 2:
                    whole = False
                    break
            if whole:
                out[s:e] = True
        s = e
    return out
