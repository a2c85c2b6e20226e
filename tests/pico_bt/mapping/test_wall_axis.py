"""The building's axis as the mapped wall lines run (``wall_axis``): drawn lines."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.wall_axis import wall_axis


def _line(x: float, y: float, length: float, angle: float) -> list[float]:
    return [x, y, x + length * math.cos(angle), y + length * math.sin(angle)]


def test_the_long_lines_along_both_axes_turn_it() -> None:
    off = math.radians(2.0)
    walls = [
        _line(0.0, 0.0, 6.0, off),
        _line(0.0, 1.5, 4.0, off + math.pi),  # drawn the other way
        _line(3.0, -3.0, 3.0, off + math.pi / 2),  # across the axis
        _line(5.0, -3.0, 2.5, off - math.pi / 2),
    ]
    axis = wall_axis(np.asarray(walls), math.radians(-1.0))
    assert abs(axis - off) < math.radians(0.01), math.degrees(axis)


def test_slanted_and_short_lines_do_not_count() -> None:
    off = math.radians(-1.5)
    walls = [
        _line(0.0, 0.0, 5.0, off),
        _line(0.0, 1.5, 5.0, off),
        _line(2.0, -3.0, 3.0, off + math.pi / 2),
        _line(1.0, 0.5, 1.2, math.radians(30.0)),  # clutter, slanted
        _line(1.0, 0.5, 2.0, math.radians(8.0)),  # past the tolerance
        _line(4.0, 0.3, 1.0, math.radians(4.0)),  # a jamb, too short to tell
    ]
    axis = wall_axis(np.asarray(walls), 0.0)
    assert abs(axis - off) < math.radians(0.01), math.degrees(axis)


def test_a_long_line_outweighs_short_ones() -> None:
    walls = [
        _line(0.0, 0.0, 8.0, math.radians(1.0)),
        _line(0.0, 2.0, 1.6, math.radians(-3.0)),
        _line(0.0, 4.0, 1.6, math.radians(-3.0)),
    ]
    axis = wall_axis(np.asarray(walls), 0.0)
    assert abs(axis - math.radians(1.0)) < math.radians(0.01), math.degrees(axis)


def test_too_few_long_lines_leave_the_axis_as_given() -> None:
    walls = [_line(0.0, 0.0, 5.0, math.radians(3.0)), _line(0.0, 1.5, 1.0, math.radians(3.0))]
    assert wall_axis(np.asarray(walls), 0.25) == 0.25
    assert wall_axis(np.zeros((0, 4)), -0.1) == -0.1
