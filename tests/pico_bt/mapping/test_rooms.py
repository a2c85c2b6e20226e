"""Rooms as rectangles: the dominant axis, the rectangle fit, doors over many scans, the
scan point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.mapping.rooms import (
    AveragedDoor,
    DoorTracker,
    Rectangle,
    dominant_axis,
    doors_on_rectangle,
    fit_rectangle,
    scan_headings,
    scan_point,
)


def rect_walls(x0: float, x1: float, y0: float, y1: float, angle: float = 0.0) -> np.ndarray:
    c = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    c = c @ rot.T
    return np.hstack([c, np.roll(c, -1, axis=0)])


def test_rectangle_frames_corners_and_inside() -> None:
    r = Rectangle.from_limits(np.array([1.0, 1.0]), math.pi / 2, 0.0, 4.0, -1.0, 1.0)
    assert r.centre == pytest.approx((1.0, 3.0)) and r.size == pytest.approx((4.0, 2.0))
    assert r.contains(np.array([1.5, 2.0])) and not r.contains(np.array([2.5, 2.0]))
    assert r.contains(np.array([1.5, 2.0]), margin=0.4) and not r.contains(
        np.array([1.5, 2.0]), margin=0.6
    )
    np.testing.assert_allclose(r.from_frame(r.to_frame(np.array([[0.3, 2.2]]))), [[0.3, 2.2]])
    again = Rectangle.from_corners(r.corners())
    assert again.centre == pytest.approx(r.centre) and sorted(again.size) == pytest.approx(
        [2.0, 4.0]
    )


@pytest.mark.parametrize("angle", [0.0, 0.3, -0.6, 1.4])
def test_dominant_axis_is_the_walls_direction_modulo_90_degrees(angle: float) -> None:
    walls = rect_walls(0, 4, 0, 3, angle)
    a = dominant_axis(walls, angle + 0.2)
    assert (a - angle + math.pi / 4) % (math.pi / 2) - math.pi / 4 == pytest.approx(0.0, abs=1e-9)
    assert abs(a - angle - 0.2) < math.pi / 4  # the one nearest the guess


def test_dominant_axis_without_long_walls_is_the_guess() -> None:
    assert dominant_axis(np.array([[0.0, 0.0, 0.1, 0.1]]), 0.7) == pytest.approx(0.7)


def test_fit_rectangle_takes_the_nearest_walls_not_those_seen_through_a_door() -> None:
    room = rect_walls(0, 4, 0, 3)
    beyond = np.array([[4.5, -1.0, 4.5, 4.0], [-2.0, 5.0, 6.0, 5.0]])  # walls of rooms behind doors
    fit = fit_rectangle(np.vstack([room, beyond]), np.array([1.0, 1.0]), 0.0)
    assert fit.complete
    assert (fit.u_min, fit.u_max, fit.v_min, fit.v_max) == pytest.approx((-1.0, 3.0, -1.0, 2.0))
    assert fit.rectangle().centre == pytest.approx((2.0, 1.5))


def test_fit_rectangle_reports_the_walls_it_does_not_see() -> None:
    fit = fit_rectangle(np.array([[0.0, 1.0, 5.0, 1.0], [0.0, -1.0, 5.0, -1.0]]), np.zeros(2), 0.0)
    assert fit.v_min == pytest.approx(-1.0) and fit.v_max == pytest.approx(1.0)
    assert fit.u_min is None and fit.u_max is None and not fit.complete
    with pytest.raises(ValueError):
        fit.rectangle()


def test_door_tracker_clusters_sightings_and_counts_scans() -> None:
    t = DoorTracker()
    rng = np.random.default_rng(0)
    for k in range(6):
        n = rng.normal(0.0, 0.02, 4)
        a, b = np.array([2.0, 0.7]) + n[:2], np.array([2.8, 0.7]) + n[2:]
        t.add(a, b, k) if k % 2 else t.add(b, a, k)  # either jamb order
    t.add(np.array([6.0, -0.7]), np.array([6.8, -0.7]), 2)
    doors = t.doors(3)
    assert len(doors) == 1 and doors[0].count == 6
    assert doors[0].centre == pytest.approx((2.4, 0.7), abs=0.03) and doors[0].spread < 0.05
    assert len(t.doors(1)) == 2


def test_doors_on_rectangle_keeps_the_doors_in_its_walls() -> None:
    r = Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 4.0, 0.0, 3.0)
    on_wall = AveragedDoor((1.0, 3.0), (1.8, 3.0), 5, 0.0)
    on_end = AveragedDoor((4.05, 1.0), (4.05, 1.8), 5, 0.0)
    beyond = AveragedDoor((1.0, 4.0), (1.8, 4.0), 5, 0.0)  # seen through a door
    across = AveragedDoor((1.0, 2.6), (1.0, 3.4), 5, 0.0)  # not along the wall
    assert doors_on_rectangle([on_wall, on_end, beyond, across], r) == [on_wall, on_end]


@pytest.mark.parametrize(
    ("width", "depth", "door_v"),
    [(3.0, 3.0, 0.0), (4.5, 4.0, 1.5), (3.5, 4.5, -1.0), (2.5, 2.5, 0.5), (3.9, 2.6, 1.35)],
)
def test_the_scan_point_sees_every_door_position_and_is_nearer_than_the_centre(
    width: float, depth: float, door_v: float
) -> None:
    r = Rectangle.from_limits(np.zeros(2), 0.0, 0.0, depth, -width / 2, width / 2)
    entry = np.array([0.4, door_v])
    p, first = scan_point(r, entry)
    assert np.hypot(*(p - entry)) <= np.hypot(*(r.centre - entry)) + 1e-9
    assert r.contains(p, margin=0.44)
    assert abs(abs(first) - math.pi / 4) < 1e-9  # along a diagonal, into the room
    # every wall position a door could be centred at is seen within 65 degrees of its normal
    for u in np.arange(0.6, depth - 0.6 + 1e-9, 0.1):
        for v in (-width / 2, width / 2):
            d = p - np.array([u, v])
            assert abs(d[1]) >= np.hypot(*d) * math.cos(math.radians(65.0)) - 1e-9
    # and every wall, corner to corner, is in the view of one of the two scans
    corners = r.corners()
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        pts = a + np.linspace(0.0, 1.0, 50)[:, None] * (b - a)
        bearings = np.arctan2(pts[:, 1] - p[1], pts[:, 0] - p[0])
        in_view = [
            bool((np.abs((bearings - h + math.pi) % (2 * math.pi) - math.pi) <= 2.0).all())
            for h in (first, first + math.pi)
        ]
        assert any(in_view), f"wall {k} not in view of either scan"


def test_scan_headings_face_a_diagonal_then_turn_about() -> None:
    r = Rectangle.from_limits(np.zeros(2), 0.3, 0.0, 3.0, -1.5, 1.5)
    a, b = scan_headings(r)
    assert a == pytest.approx(0.3 + math.pi / 4) and b == pytest.approx(0.3 + math.pi / 4 - math.pi)
