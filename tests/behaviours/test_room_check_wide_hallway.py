"""The room check on a hallway wider than most (the EMC 2019 ``Hospital.png``: 1.96 m).

``SegmentRooms`` fails (rooms_unseen) where the hallway's floor is as wide as a room both
ways (``pico_bt.mapping.room_check``); a hallway measured 2 m wide is that wide itself, and
its own floor is no room left unseen (Hospital.png, seeds 0-4 at e80a6fe: 0 of 5, each run
"4.0 m^2 in the hallway, as wide as a room" after every room was seen).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import MIN_ROOM_AREA, segment
from pico_bt.mapping.room_check import room_in_hallway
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
    assert room_in_hallway(seg, 0.0) >= MIN_ROOM_AREA  # the check alone: a room (fails before)
    assert room_in_hallway(seg, 0.0, hallway_width=1.96) == 0.0


def test_measured_narrower_the_same_floor_is_a_room_merged_into_the_hallway() -> None:
    # what the check is for: a hallway measured 1.4 m wide whose floor runs 2 m across both
    # ways holds a room the cuts missed
    seg = straight_hallway(2.0)
    assert room_in_hallway(seg, 0.0, hallway_width=1.4) >= MIN_ROOM_AREA
    assert room_in_hallway(straight_hallway(1.4), 0.0, hallway_width=1.4) == 0.0
