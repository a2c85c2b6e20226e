"""supported_at(points, idx) is supported_mask(points)[idx], computed for those points only."""

from __future__ import annotations

import numpy as np

from pico_bt.core.scan import ClosestPointParams, ScanPoints, supported_at, supported_mask


def _scan(rng: np.random.Generator, n: int) -> ScanPoints:
    # walls (neighbours a few mm to cm apart), isolated returns, gaps near the 0.05 m limit
    angles = np.linspace(-2.0, 2.0, n)
    ranges = 0.3 + np.cumsum(rng.choice([0.0, 0.004, 0.03, 0.0499, 0.05, 0.0501, 0.8], n))
    ranges = np.where(rng.random(n) < 0.1, rng.uniform(0.1, 4.0, n), ranges % 5.0)
    xy = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    return ScanPoints(xy, ranges, angles, np.arange(n, dtype=np.int64), n)


def test_the_whole_scans_mask_at_those_points() -> None:
    rng = np.random.default_rng(5)
    both = 0
    for n in (0, 1, 2, 3, 4, 7, 50, 400):
        for params in (ClosestPointParams(), ClosestPointParams(min_support=1, support_window=1)):
            for _ in range(20):
                points = _scan(rng, n)
                mask = np.array(supported_mask(points, params))
                idx = np.flatnonzero(rng.random(n) < 0.3)
                assert np.array_equal(supported_at(points, idx, params), mask[idx])
                both += int(mask[idx].sum()) + int((~mask[idx]).sum())
                assert np.array_equal(supported_at(points, np.arange(n), params), mask)
    assert both > 1000
