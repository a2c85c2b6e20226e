"""MeasureRoom while a sector of the view sees nothing: it stands and measures again from
the next scans (a generated hospital, seed 30, under blanked_sector: a room given up after 5
scans, 0.5 s, of a 5 s outage)."""

from __future__ import annotations

import math

from py_trees.common import Status

from pico_bt.behaviours.exploration import COVERED_WAIT_S, MeasureRoom
from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.moving_view import covered_run, view_covered
from tests.behaviours.helpers import covered_ahead, laser_at, laser_from_ranges
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_hospital_exploration import WALLS, board_at, entered_b

POSE = (5.5, -1.1, -math.pi / 2)  # just inside B, looking in


def scan(board, covered: bool) -> None:  # type: ignore[no-untyped-def]
    laser = laser_at(POSE, WALLS, board.time)
    if covered:  # a hand in front of the laser: no return within 0.8 rad of ahead
        laser = covered_ahead(laser)
    board.set(keys.LASER, laser)
    board.set_points(scan_to_points(laser))


def test_a_covered_sector_is_a_covered_view_lost_beams_are_not() -> None:
    laser = laser_at(POSE, WALLS)
    assert covered_run(laser) == 0 and not view_covered(laser)
    r = laser.ranges.copy()
    r[::40] = 0.0  # lost beams, one at a time
    assert not view_covered(laser_from_ranges(r))
    r[300:360] = 0.0
    assert view_covered(laser_from_ranges(r))


def test_measure_room_waits_while_the_view_is_covered_then_measures() -> None:
    board = board_at(POSE, walls=None, model=entered_b())
    node = MeasureRoom("Measure")
    statuses = []
    for k in range(30):
        scan(board, covered=k < 20)
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses == [Status.RUNNING] * 20 + [Status.SUCCESS], statuses


def test_measure_room_gives_up_on_a_view_covered_for_good() -> None:
    board = board_at(POSE, walls=None, model=entered_b())
    node = MeasureRoom("Measure")
    statuses = []
    for _ in range(int(COVERED_WAIT_S * 10) + 20):
        scan(board, covered=True)
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses[-1] == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOM_NOT_MEASURED
    assert COVERED_WAIT_S * 10 <= len(statuses) <= COVERED_WAIT_S * 10 + 3
