"""Wall lines on synthetic scans (``pico_bt.perception.lines``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.io import (
    FloatArray,
)
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.perception.exits import detect_exits
from pico_bt.perception.furthest import furthest_point
from pico_bt.perception.lines import LineParams, fit_lines, reject_isolated_returns
from tests.pico_bt.perception.scenes import (
    closed_room,
    escape_room,
    laser_scan,
    points_of,
    polyline,
    to_robot,
)

# --- line fitting -------------------------------------------------------------------------


def _distance_to_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> float:
    d = b - a
    t = float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * d))))


def test_walls_of_a_closed_room_are_fitted_accurately() -> None:
    world = closed_room()
    pose = (2.5, 3.2, 0.1)
    pts = points_of(world, pose, seed=1)
    lines = fit_lines(pts)
    # from inside, facing +x with a 229 degree view: the south, east and north walls
    assert len(lines) == 3
    walls = [to_robot(world[i, :2], pose) for i in range(4)] + [to_robot(world[0, :2], pose)]
    for line in lines:
        assert line.rms < 0.008  # uniform +-0.01 noise has a standard deviation of 0.0058
        # both ends on one true wall within 2 cm, and the direction within 0.3 degrees
        best = min(
            range(4),
            key=lambda k: (
                _distance_to_segment(line.start, walls[k], walls[k + 1])
                + _distance_to_segment(line.end, walls[k], walls[k + 1])
            ),
        )
        a, b = walls[best], walls[best + 1]
        assert _distance_to_segment(line.start, a, b) < 0.02
        assert _distance_to_segment(line.end, a, b) < 0.02
        true_dir = (b - a) / np.hypot(*(b - a))
        assert abs(float(line.direction @ true_dir)) > math.cos(math.radians(0.3))
        assert line.length == pytest.approx(float(np.hypot(*(line.end - line.start))))
        assert float(line.normal @ line.direction) == pytest.approx(0.0, abs=1e-12)
        assert float(line.start @ line.normal) > 0  # the normal points away from the robot


def test_lines_are_in_beam_order_and_do_not_overlap() -> None:
    pts = points_of(escape_room(0.8), (2.0, 2.0, 0.4), seed=2, dropout=0.01, spurious=5)
    lines = fit_lines(pts)
    for a, b in zip(lines, lines[1:], strict=False):
        assert a.first <= a.last < b.first <= b.last


def test_noise_free_corner_is_where_the_lines_cross() -> None:
    world = closed_room()
    pose = (3.0, 3.0, math.radians(45))  # facing the north-east corner (6, 6)
    lines = fit_lines(points_of(world, pose, seed=None))
    assert len(lines) == 4  # the south, east, north and west walls, in beam order
    assert all(ln.rms < 1e-4 for ln in lines)
    a, b = lines[1], lines[2]  # east (to the right) and north
    cross = np.linalg.solve(np.vstack([a.normal, b.normal]), [a.offset, b.offset])
    np.testing.assert_allclose(cross, to_robot((6.0, 6.0), pose), atol=1e-3)
    # the ends stop within one beam spacing (4.2 m / cos 45 deg * 0.004 rad) of it
    assert float(np.hypot(*(a.end - cross))) < 0.025
    assert float(np.hypot(*(b.start - cross))) < 0.025


def test_spurious_returns_and_dropouts_do_not_split_a_wall() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))  # one long wall 2 m ahead
    pose = (0.0, 0.0, 0.0)
    for seed in range(20):
        pts = points_of(world, pose, seed=seed, dropout=0.01, spurious=8)
        lines = fit_lines(pts)
        assert len(lines) == 1, seed
        assert lines[0].n >= 0.95 * len(pts) - 8


def test_isolated_returns_are_rejected_but_walls_kept() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    pts = points_of(world, (0.0, 0.0, 0.0), seed=3, spurious=10)
    keep = reject_isolated_returns(pts)
    close = pts.ranges < 0.9 * 2.0 / np.abs(np.cos(pts.angles))
    assert close.sum() == 10
    assert not keep[close].any()
    assert keep[~close].all()


def test_two_stray_beams_in_a_row_are_rejected() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    scan = laser_scan(world, (0.0, 0.0, 0.0), seed=4)
    scan.ranges[500] = 0.8
    scan.ranges[501] = 1.2
    pts = scan_to_points(scan)
    keep = reject_isolated_returns(pts)
    stray = np.isin(pts.index, [500, 501])
    assert not keep[stray].any()
    assert keep[~stray].all()
    assert len(fit_lines(pts)) == 1


def test_beams_missing_over_a_large_angle_split_the_wall() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    pose = (0.0, 0.0, 0.0)
    # 12 invalid beams in a row: more than max_missing_angle (0.05 rad)
    assert len(fit_lines(points_of(world, pose, seed=5, blank=(500, 512)))) == 2
    # 8 in a row: bridged
    assert len(fit_lines(points_of(world, pose, seed=5, blank=(500, 508)))) == 1


def test_glimpses_shorter_than_min_points_are_not_lines() -> None:
    # a 3 cm wide post 1 m ahead covers ~7 beams, its face 5: not a wall line
    post = polyline((1.0, -0.015), (1.0, 0.015))
    wall = polyline((3.0, -6.0), (3.0, 6.0))
    pts = points_of(np.vstack([post, wall]), (0.0, 0.0, 0.0), seed=6)
    lines = fit_lines(pts)
    assert all(abs(float(ln.start[0]) - 1.0) > 0.1 for ln in lines)
    assert len(fit_lines(pts, LineParams(min_points=3, min_length=0.01))) > len(lines)


def test_empty_scan() -> None:
    pts = ScanPoints.empty(1000)
    assert fit_lines(pts) == ()
    assert detect_exits(pts) == ()
    assert furthest_point(pts) is None
