"""The furthest and closest points (``pico_bt.perception.furthest``, ``core.scan``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    FloatArray,
    LaserData,
)
from pico_bt.core.scan import ScanPoints, closest_point, scan_to_points
from pico_bt.core.scan import closest_point as scan_closest_point
from pico_bt.perception.furthest import FurthestPointParams, furthest_point, furthest_points
from tests.pico_bt.perception.scenes import (
    BEAM_ANGLES,
    INCREMENT,
    closed_room,
    escape_room,
    points_of,
)

# --- furthest and closest points ----------------------------------------------------------


def _ranges_scan(ranges: FloatArray) -> ScanPoints:
    return scan_to_points(
        LaserData(
            PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, INCREMENT, ranges, 0.0
        )
    )


def test_furthest_point_needs_five_consistent_beams() -> None:
    r = np.full(PICO_BEAMS, 2.0)
    r[300] = 9.0  # a single far beam: not a furthest point
    r[600:604] = 8.0  # four consistent beams: not enough
    r[700:705] = 6.0  # five: the furthest point
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None
    assert fp.distance == pytest.approx(6.0)
    assert fp.bearing == pytest.approx(BEAM_ANGLES[702])
    np.testing.assert_allclose(fp.xy, 6.0 * np.array([math.cos(fp.bearing), math.sin(fp.bearing)]))
    r[604] = 8.0  # now five at 8 m
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.distance == pytest.approx(8.0)


def test_furthest_point_consistency_tolerance() -> None:
    r = np.full(PICO_BEAMS, 2.0)
    r[500:505] = [7.0, 7.05, 7.09, 7.02, 7.0]  # within 0.1 m
    r[800:805] = [9.0, 9.2, 9.0, 9.1, 9.0]  # spread 0.2 m: inconsistent
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.window_min == pytest.approx(7.0)
    fp = furthest_point(_ranges_scan(r), FurthestPointParams(range_tolerance=0.25))
    assert fp is not None and fp.window_min == pytest.approx(9.0)


def test_furthest_point_needs_consecutive_valid_beams() -> None:
    r = np.zeros(PICO_BEAMS)
    r[100:104] = 3.0
    r[105:109] = 3.0  # an invalid beam at 104 breaks the run: 4 + 4 beams
    assert furthest_point(_ranges_scan(r)) is None
    r[104] = 3.0
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.distance == pytest.approx(3.0)


def test_furthest_point_in_a_room_is_a_far_corner_or_the_exit() -> None:
    world = escape_room(0.8)
    pose = (1.0, 3.0, 0.0)
    fp = furthest_point(points_of(world, pose, seed=1, dropout=0.01, spurious=5))
    assert fp is not None
    assert fp.distance > 5.0


def test_closest_point_is_the_scan_modules() -> None:
    assert closest_point is scan_closest_point
    pts = points_of(closed_room(), (1.0, 3.0, math.pi), seed=1, spurious=5)
    cp = closest_point(pts)
    assert cp is not None and cp.distance == pytest.approx(1.0, abs=0.02)
    assert cp.bearing == pytest.approx(0.0, abs=0.05)


def test_furthest_points_gives_each_sector_its_furthest_farthest_first() -> None:
    ranges = np.full(PICO_BEAMS, 2.0)
    for centre, far in ((60, 4.0), (560, 6.0), (940, 3.0)):  # inside sectors of 125 beams
        ranges[centre - 3 : centre + 4] = far
    pts = scan_to_points(
        LaserData(
            PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, 4.0 / 999.0, ranges, 0.0
        )
    )
    found = furthest_points(pts, sectors=8)
    assert [round(f.window_min, 1) for f in found[:3]] == [6.0, 4.0, 3.0]
    assert len(found) == 8  # every sector has a consistent window (the 2 m wall)
    best = furthest_point(pts)
    assert best is not None and found[0].index == best.index
    assert furthest_points(ScanPoints.empty(PICO_BEAMS)) == []


def _windows_by_reduction(
    points: ScanPoints, params: FurthestPointParams
) -> tuple[FloatArray, FloatArray]:
    """The windows' test as first written: each window of ``min_beams`` ranges reduced."""
    k, n, idx = params.min_beams, len(points), points.index
    consecutive = (idx[k - 1 :] - idx[: n - k + 1]) == k - 1
    win = np.lib.stride_tricks.sliding_window_view(points.ranges, k)
    lo = win.min(axis=1)
    return consecutive & ((win.max(axis=1) - lo) <= params.range_tolerance), lo


@pytest.mark.parametrize("seed", range(6))
def test_the_windows_are_the_very_numbers_each_windows_reduction_gives(seed: int) -> None:
    """``_windows`` runs the minimum and maximum over shifted slices (speed, issue 11): the
    same bits as reducing each window, on scans with lost beams, equal ranges, rounding."""
    from pico_bt.perception.furthest import _windows

    rng = np.random.default_rng(seed)
    ranges = np.round(rng.uniform(0.2, 9.0, PICO_BEAMS), 3 if seed % 2 else 12)
    ranges[rng.random(PICO_BEAMS) < 0.1] = 0.0  # invalid
    ranges[100:140] = ranges[100]  # a run of equal ranges
    for params in (FurthestPointParams(), FurthestPointParams(min_beams=3, range_tolerance=0.5)):
        points = _ranges_scan(ranges)
        got, want = _windows(points, params), _windows_by_reduction(points, params)
        for a, b in zip(got, want, strict=True):
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    assert furthest_point(_ranges_scan(ranges)) is not None
