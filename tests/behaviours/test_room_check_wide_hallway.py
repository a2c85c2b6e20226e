"""The room check on a hallway wider than most (the EMC 2019 ``Hospital.png``: 1.96 m) and
on one PICO starts turned to (the bundled ``hospital_large``: 21 deg).

``SegmentRooms`` fails (rooms_unseen) where the hallway's floor is as wide as a room both
ways (``pico_bt.mapping.room_check``); a hallway measured 2 m wide is that wide itself, and
its own floor is no room left unseen (Hospital.png, seeds 0-4 at e80a6fe: 0 of 5, each run
"4.0 m^2 in the hallway, as wide as a room" after every room was seen).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.behaviours.frontiers import OccupancyMap
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid
from pico_bt.mapping.regions import MIN_ROOM_AREA, segment
from pico_bt.mapping.room_check import _rotated, _rotated_index, room_in_hallway
from tests.behaviours.test_hospital_grid import grid_of


def straight_hallway(width: float) -> object:
    """One region, the hallway: ``width`` m wide (y 0..width) and 8 m long, walls round it,
    no wall line handed over (no cut)."""
    walls = [(-0.5, 0.0, 7.5, 0.0), (-0.5, width, 7.5, width)]
    walls += [(-0.5, 0.0, -0.5, width), (7.5, 0.0, 7.5, width)]
    grid = grid_of([(-0.5, 0.0, 7.5, width)], walls)
    st = grid.states()
    return segment(st, grid.frame, known_window(st, margin=2), np.zeros((0, 4)), 0.0, np.zeros(2))


def test_a_hallway_measured_two_metres_wide_is_no_room_in_the_hallway() -> None:
    seg = straight_hallway(2.0)
    assert room_in_hallway(seg, 0.0)[0] >= MIN_ROOM_AREA  # the check alone: a room (fails before)
    assert room_in_hallway(seg, 0.0, hallway_width=1.96)[0] == 0.0


def test_measured_narrower_the_same_floor_is_a_room_merged_into_the_hallway() -> None:
    # what the check is for: a hallway measured 1.4 m wide whose floor runs 2 m across both
    # ways holds a room the cuts missed
    seg = straight_hallway(2.0)
    assert room_in_hallway(seg, 0.0, hallway_width=1.4)[0] >= MIN_ROOM_AREA
    assert room_in_hallway(straight_hallway(1.4), 0.0, hallway_width=1.4)[0] == 0.0


def turned_hallway(angle: float, width: float = 1.5, length: float = 8.0) -> object:
    """One region, the hallway: ``width`` m wide and ``length`` long from the origin along
    ``angle`` (rad), walls round it, segmented along its own axis."""
    params = OccupancyParams(x_range=(-3.0, 10.0), y_range=(-3.0, 10.0))
    frame, logodds = new_grid(params)
    res = frame.resolution
    gx, gy = np.meshgrid(
        frame.origin[0] + res * np.arange(frame.shape[1]),
        frame.origin[1] + res * np.arange(frame.shape[0]),
    )
    u = math.cos(angle) * gx + math.sin(angle) * gy
    v = -math.sin(angle) * gx + math.cos(angle) * gy
    inside = (u >= 0.0) & (u <= length) & (np.abs(v) <= width / 2)
    logodds[inside] = -2.0
    logodds[(u >= -0.1) & (u <= length + 0.1) & (np.abs(v) <= width / 2 + 0.1) & ~inside] = 2.0
    st = OccupancyMap(frame, logodds, params).states()
    return segment(st, frame, known_window(st, margin=2), np.zeros((0, 4)), angle, np.zeros(2))


@pytest.mark.parametrize("deg", [21.0, -21.0, 30.0])
def test_a_hallway_turned_to_the_grid_is_no_room_along_its_own_axis(deg: float) -> None:
    # hospital_large: PICO starts 21 deg off the hallway (1.5 m wide); the check turned the
    # grid the wrong way, the hallway then lay at 42 deg, 2 m across both ways (9.4 m^2
    # here before the fix)
    angle = math.radians(deg)
    assert room_in_hallway(turned_hallway(angle), angle)[0] == 0.0


@pytest.mark.parametrize("angle", [0.37, -0.37, 1.1])
def test_the_cell_a_turned_grid_names_is_the_cell_it_was_turned_from(angle: float) -> None:
    # the wide hallway's location is read back through _rotated_index: it must turn the way
    # _rotated turns (the two were written apart and one was turned the other way once)
    mask = np.random.default_rng(3).random((40, 60)) > 0.5
    turned = _rotated(mask, angle)
    index = _rotated_index(mask.shape, angle)
    inside = index > 0
    assert inside.sum() > 1000
    np.testing.assert_array_equal(turned[inside], mask.ravel()[index[inside] - 1])
