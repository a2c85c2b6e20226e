"""``RecentPoints.within`` by columns (issue 13's escape tick) hands back, bit for bit and in
the same order, what the distance test over the stacked ``(N, 2)`` points did before it."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.behaviours.motion import RECENT_SCANS, WITHIN_SLACK, RecentPoints, _to_robot
from pico_bt.core.io import OdometryData
from pico_bt.core.scan import ScanPoints


def within_over_the_stack(
    memory: RecentPoints, odom: OdometryData, centre: np.ndarray, radius: float
) -> np.ndarray:
    """``within`` as it was written before (the test over the stacked points)."""
    kept = memory._kept()
    d = kept - np.asarray(centre, dtype=float)
    r = radius + WITHIN_SLACK
    near = kept[d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] < r * r]
    return _to_robot(odom, near)


def scan(rng: np.random.Generator, stamp: float, n: int = 300) -> ScanPoints:
    angles = np.sort(rng.uniform(-2.0, 2.0, n))
    ranges = rng.uniform(0.1, 4.0, n)
    xy = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    return ScanPoints(xy, ranges, angles, np.arange(n), n, timestamp=stamp)


def filled(seed: int, scans: int) -> tuple[RecentPoints, OdometryData]:
    rng = np.random.default_rng(seed)
    memory = RecentPoints()
    pose = rng.uniform(-5.0, 5.0, 3)
    for k in range(scans):
        pose = pose + rng.normal(0.0, 0.05, 3)
        memory.add(scan(rng, 0.1 * k, int(rng.integers(1, 400))), OdometryData(*pose, 0.1 * k))
    return memory, OdometryData(*(pose + rng.normal(0.0, 0.05, 3)), 99.0)


@pytest.mark.parametrize("seed", range(40))
def test_within_is_the_stacked_test_bit_for_bit(seed: int) -> None:
    memory, odom = filled(seed, scans=1 + seed % (RECENT_SCANS + 10))
    rng = np.random.default_rng(1000 + seed)
    for _ in range(8):
        centre = np.array([odom.x, odom.y]) + rng.normal(0.0, 2.0, 2)
        radius = float(rng.choice([0.0, 1e-9, rng.uniform(0.05, 1.0), rng.uniform(1.0, 9.0)]))
        got = memory.within(odom, centre, radius)
        want = within_over_the_stack(memory, odom, centre, radius)
        assert got.shape == want.shape and got.dtype == want.dtype
        assert np.array_equal(got, want)
        assert got.flags.c_contiguous
    assert len(memory) == len(memory._kept())


def test_within_after_the_oldest_scans_drop_and_new_ones_come() -> None:
    """The columns follow the stack as scans come and go (none left stale)."""
    memory, odom = filled(7, scans=RECENT_SCANS)
    rng = np.random.default_rng(8)
    centre = np.array([odom.x, odom.y])
    for k in range(RECENT_SCANS + 3):
        memory.within(odom, centre, 2.0)  # the columns made before the next scan comes
        memory.add(scan(rng, 100.0 + k), odom)
        after = memory.within(odom, centre, 2.0)
        assert np.array_equal(after, within_over_the_stack(memory, odom, centre, 2.0))
        assert len(memory) == len(memory._kept())
    # the same scan again (a tick without a new one) changes nothing
    again = scan(rng, 100.0 + RECENT_SCANS + 2)
    n = len(memory)
    memory.add(again, odom)
    assert len(memory) == n


def test_within_edge_cases() -> None:
    odom = OdometryData(1.0, -2.0, 0.3, 0.0)
    empty = RecentPoints()
    assert empty.within(odom, np.array([1.0, -2.0]), 1.0).shape == (0, 2)
    assert len(empty) == 0
    # a wall 1 m ahead: its nearest point on a radius of 1 m, the others just beyond
    memory = RecentPoints()
    y = np.linspace(-0.5, 0.5, 101)
    xy = np.column_stack([np.ones_like(y), y])
    ranges = np.hypot(xy[:, 0], xy[:, 1])
    pts = ScanPoints(xy, ranges, np.arctan2(y, 1.0), np.arange(101), 101, timestamp=1.0)
    at = OdometryData(0.0, 0.0, 0.0, 1.0)
    memory.add(pts, at)
    assert len(memory) > 10
    for radius in (0.0, 0.5, 1.0, 1.0 - 1e-7, 1.0 + 1e-4, 1.02, 2.0):
        got = memory.within(odom, np.zeros(2), radius)
        assert np.array_equal(got, within_over_the_stack(memory, odom, np.zeros(2), radius))
    assert len(memory.within(at, np.zeros(2), 1.02)) > 0
    assert len(memory.within(at, np.zeros(2), 0.999)) == 0  # nothing nearer than the wall
