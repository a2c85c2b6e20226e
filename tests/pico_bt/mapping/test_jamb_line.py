"""The line through the jambs of a side made of openings (``pico_bt.mapping.jamb_line``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.mapping.jamb_line import JambLine, jamb_line, wall_axis


def _run(x0: float, x1: float, y: float, step: float = 0.02) -> np.ndarray:
    xs = np.arange(x0, x1 + 1e-9, step)
    return np.column_stack([xs, np.full(len(xs), y)])


def _column(x: float, y0: float, y1: float, step: float = 0.02) -> np.ndarray:
    ys = np.arange(y0, y1 + 1e-9, step)
    return np.column_stack([np.full(len(ys), x), ys])


def _bays() -> np.ndarray:
    """A left side of openings: three bays' dividers ending on y = 0.7 (with a 0.1 m stub
    each), their back wall at y = 3.2, the wall ahead at x = 8."""
    parts = [_run(-1.0, 8.0, 3.2), _column(8.0, -0.7, 3.2)]
    for x in (1.0, 3.5, 6.0):
        parts += [_column(x, 0.7, 3.2), _run(x - 0.05, x + 0.05, 0.7)]
    return np.vstack(parts)


def test_the_line_through_the_jambs_is_the_side_wall() -> None:
    line = jamb_line(_bays(), np.array([0.0, 0.1]), 0.0, 1.0)
    assert isinstance(line, JambLine)
    assert line.offset == pytest.approx(0.6, abs=0.01)  # 0.7 - the viewpoint's 0.1
    assert line.pieces == 3 and line.u_first < 1.1 and line.u_last > 5.9


def test_the_line_holds_rotated() -> None:
    a = math.radians(20.0)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    pts = _bays() @ rot.T + np.array([2.0, -1.0])
    view = rot @ np.array([0.0, 0.1]) + np.array([2.0, -1.0])
    line = jamb_line(pts, view, a, 1.0)
    assert line is not None and line.offset == pytest.approx(0.6, abs=0.01)
    seg = line.segment(view, a)[0]
    assert math.atan2(seg[3] - seg[1], seg[2] - seg[0]) == pytest.approx(a, abs=1e-9)


def test_nothing_past_the_wall_ahead_counts() -> None:
    """Stubs beyond what crosses the robot's track (the wall ahead) lie in another space."""
    pts = np.vstack(
        [_column(2.0, -0.7, 0.7), *(_run(x - 0.05, x + 0.05, 0.7) for x in (3.0, 4.5, 6.0))]
    )
    assert jamb_line(pts, np.zeros(2), 0.0, 1.0) is None


@pytest.mark.parametrize("xs", [(1.0, 1.3), (1.0, 1.5, 2.3)])
def test_clutter_spans_too_little_for_a_wall(xs: tuple[float, ...]) -> None:
    """Near ends at one offset over less than 1.5 m: a cabinet, a box and a wall end."""
    pts = np.vstack([_run(x - 0.05, x + 0.05, 0.6) for x in xs])
    assert jamb_line(pts, np.zeros(2), 0.0, 1.0) is None


def test_two_stubs_far_enough_apart_are_a_wall_nearer_clutter_aside() -> None:
    """Two stubs 2.5 m apart make the line; a box 0.3 m nearer between them does not."""
    pts = np.vstack([_run(0.95, 1.05, 0.7), _run(3.45, 3.55, 0.7), _run(2.0, 2.4, 0.4)])
    line = jamb_line(pts, np.zeros(2), 0.0, 1.0)
    assert line is not None and line.pieces == 2
    assert line.offset == pytest.approx(0.7, abs=1e-6)


def test_the_nearest_line_is_taken_and_the_far_side_is_apart() -> None:
    pts = np.vstack([_bays(), _run(-1.0, 7.9, -0.7)])
    left = jamb_line(pts, np.zeros(2), 0.0, 1.0)
    right = jamb_line(pts, np.zeros(2), 0.0, -1.0)
    assert left is not None and left.offset == pytest.approx(0.7, abs=0.01)
    assert right is not None and right.offset == pytest.approx(-0.7, abs=0.01)


def test_wall_axis_is_the_one_wall_not_the_mean_of_all() -> None:
    tilt = math.radians(1.5)
    wall = [0.0, -0.7, 5.0 * math.cos(tilt), -0.7 + 5.0 * math.sin(tilt)]
    odd = [2.0, 1.0, 2.5, 1.6]  # a line at 50 degrees: skews a mean of every line
    segs = np.array([wall, odd])
    assert wall_axis(segs, np.zeros(2), 0.0, -0.7) == pytest.approx(tilt, abs=1e-6)
    assert wall_axis(segs, np.zeros(2), 0.0, 0.7) == 0.0  # no wall there: the guess
