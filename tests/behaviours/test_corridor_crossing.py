"""The corridor drive under something crossing ahead: a box walking across the hallway is not
its end (generated hospital seed 31 under moving_object: the drive took a box crossing 1.8 m
ahead for the end wall, stopped 3 m before it, and two rooms beyond it were never found)."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureHallway
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.perception.moving_view import SteadyDistance
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import run, small_hospital
from tests.behaviours.test_hospital_exploration import board_at

WALLS = small_hospital()
SIDE = 0.4  # m: the moving_object fault's box
SPEED = 0.3  # m/s, across the hallway


def box(cx: float, cy: float) -> np.ndarray:
    h = SIDE / 2
    return segments([(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)])


def test_a_box_crossing_ahead_is_not_the_end_of_the_corridor() -> None:
    board = board_at((0.6, 0.1, 0.0))
    run(MeasureHallway("Measure"), board, 1, move=False)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=3.0))
    started: float | None = None
    for _ in range(400):
        assert board.odom_pose is not None
        x = board.odom_pose[0]
        if started is None and x >= 2.0:
            started = board.time  # a box steps out 2.5 m ahead, from the south wall
        if started is not None:
            y = -0.7 + SIDE / 2 + SPEED * (board.time - started)
            board.walls = np.vstack([WALLS, box(4.5, y)]) if y < 0.7 - SIDE / 2 else WALLS
        [tick] = run(node, board, 1)
        if tick.status != Status.RUNNING:
            break
    assert node.status == Status.SUCCESS
    # the end wall is at x 8: the drive ends 3 m before it, not 3 m before the box
    assert board.odom_pose[0] == pytest.approx(5.0, abs=0.1)


def test_a_distance_comes_nearer_by_a_jump_only_once_the_nearer_reading_has_held() -> None:
    d = SteadyDistance(jump_m=0.5, hold_s=4.0)
    assert d.update(6.0, 0.0) == 6.0
    assert d.update(5.8, 0.1) == 5.8  # nearer by less than the jump: taken
    assert d.update(2.0, 0.2) == 5.8  # something stepped in
    assert d.update(2.0, 3.0) == 5.8
    assert d.update(5.8, 3.1) == 5.8  # ... and left
    assert d.update(2.0, 3.2) == 5.8
    assert d.update(2.0, 7.3) == 2.0  # ... or stayed: it is in the way
    assert d.update(6.0, 7.4) == 6.0  # farther: taken at once


def test_a_first_distance_near_after_none_is_held_far_or_at_once_is_taken() -> None:
    """Before any end is seen, a first reading 1.5 m ahead stepped in (a generated hospital,
    seed 59, under moving_object: a box 1.5 m ahead in a 14.5 m hallway, its end out of range,
    taken for the end); the end of a long hallway comes into range far off."""
    d = SteadyDistance(jump_m=0.5, hold_s=4.0)
    assert d.update(5.0, 0.0) == 5.0  # the drive's first scan: in view from the start
    late = SteadyDistance(jump_m=0.5, hold_s=4.0)  # scans before saw nothing ahead
    assert late.update(5.0, 1.0, ahead=1.5) is None
    assert late.update(5.0, 3.0, ahead=1.4) is None
    assert late.update(12.0, 3.1, ahead=8.0) == 12.0  # the end, far: taken at once
    stays = SteadyDistance(jump_m=0.5, hold_s=4.0)
    assert stays.update(5.0, 1.0, ahead=1.5) is None
    assert stays.update(5.0, 5.1, ahead=1.5) == 5.0  # it stayed: in the way
