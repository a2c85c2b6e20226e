"""MeasureRoom while a sector of the view sees nothing, where what the view still shows
measures a room all the same: it waits for the view, it does not measure what is left (a
generated hospital, seed 5043, under blanked_sector: entering C, the sector hid C's far wall
beside the door into D, the 0.3 m of it on the other side was too short a wall, and C was
measured 6.1 m long, through the door to D's far wall: C never counted, 4 rooms of 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureRoom
from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from pico_bt.mapping.rooms import Rectangle
from pico_bt.perception.moving_view import view_covered
from tests.behaviours.helpers import BEAM_ANGLES, laser_at, laser_from_ranges, segments
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_hospital_exploration import board_at, entered_b

POSE = (5.5, -1.1, -math.pi / 2)  # just inside B (door x 5.1..5.9 from the hallway), looking in
# B: x 4..6.3, y -3.7..-0.7; in its far wall a door (x 5.1..6.0) into C (y -6.5..-3.7), and
# beside the door only 0.3 m of wall on the left (x 6.0..6.3), 1.1 m on the right
WALLS = segments(
    [(0.0, 0.7), (8.0, 0.7)],
    [(0.0, -0.7), (5.1, -0.7)],
    [(5.9, -0.7), (8.0, -0.7)],
    [(4.0, -0.7), (4.0, -6.5), (6.3, -6.5), (6.3, -0.7)],
    [(4.0, -3.7), (5.1, -3.7)],
    [(6.0, -3.7), (6.3, -3.7)],
)
# rad: the sector a hand covers, on PICO's right: B's far wall right of the door (bearings
# -0.52..-0.15 rad from the pose), 28 deg
SECTOR = (-0.6, -0.12)


def scan(board, covered: bool) -> None:  # type: ignore[no-untyped-def]
    laser = laser_at(POSE, WALLS, board.time)
    if covered:
        r = laser.ranges.copy()
        lo, hi = SECTOR
        r[np.abs(BEAM_ANGLES - 0.5 * (lo + hi)) <= 0.5 * (hi - lo)] = 0.0
        laser = laser_from_ranges(r, laser.timestamp)
        assert view_covered(laser)
    board.set(keys.LASER, laser)
    board.set_points(scan_to_points(laser))


def test_a_room_measured_from_a_covered_view_waits_for_the_view() -> None:
    board = board_at(POSE, walls=None, model=entered_b())
    node = MeasureRoom("Measure")
    statuses = []
    for k in range(30):
        scan(board, covered=k < 10)
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses == [Status.RUNNING] * 10 + [Status.SUCCESS], statuses
    rect: Rectangle = board.get(keys.ROOM_ESTIMATE)
    assert sorted(rect.size) == pytest.approx([2.3, 3.0], abs=0.05)  # B, not B and C
