"""The compiled support count answers as its numpy form (``scan.py`` at 9d83169), exactly."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from pico_bt.core.scan import ClosestPointParams, ScanPoints, supported_at, supported_mask


def numpy_supported_mask(points: ScanPoints, params: ClosestPointParams) -> npt.NDArray[np.bool_]:
    """``scan._supported_mask`` as it was before its loop was compiled (vectorised numpy)."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=bool)
    xy = points.xy
    support = np.zeros(n, dtype=np.int64)
    for k in range(1, params.support_window + 1):
        if k >= n:
            break
        d = np.hypot(*(xy[k:] - xy[:-k]).T) <= params.support_distance
        support[k:] += d
        support[:-k] += d
    return support >= params.min_support


def _scan(rng: np.random.Generator, n: int) -> ScanPoints:
    # walls (neighbours a few mm to cm apart), isolated returns, gaps at the 0.05 m limit
    angles = np.linspace(-2.0, 2.0, n)
    ranges = 0.3 + np.cumsum(rng.choice([0.0, 0.004, 0.03, 0.0499, 0.05, 0.0501, 0.8], n))
    ranges = np.where(rng.random(n) < 0.1, rng.uniform(0.1, 4.0, n), ranges % 5.0)
    xy = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    if n and rng.random() < 0.3:  # points exactly 0.05 m apart along x
        xy[: n // 2] = np.column_stack([0.05 * np.arange(n // 2), np.zeros(n // 2)])
    return ScanPoints(xy, ranges, angles, np.arange(n, dtype=np.int64), n)


def test_compiled_support_is_the_numpy_one() -> None:
    rng = np.random.default_rng(11)
    variants = (
        ClosestPointParams(),
        ClosestPointParams(min_support=1, support_window=1),
        ClosestPointParams(min_support=3, support_window=5, support_distance=0.03),
        ClosestPointParams(min_support=0, support_window=0),
    )
    counted = 0
    for n in (0, 1, 2, 3, 4, 7, 50, 400, 1000):
        for params in variants:
            for _ in range(10):
                points = _scan(rng, n)
                want = numpy_supported_mask(points, params)
                got = supported_mask(points, params)
                assert got.dtype == want.dtype and np.array_equal(got, want)
                idx = np.flatnonzero(rng.random(n) < 0.3)
                assert np.array_equal(supported_at(points, idx, params), want[idx])
                counted += int(want.sum())
    assert counted > 1000
