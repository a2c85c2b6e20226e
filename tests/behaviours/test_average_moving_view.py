"""Averaging standing still while something walks through the view: it starts over.

A box crossing the view while PICO averaged its scans was measured as a wall with doors
beside it (a generated hospital under moving_object, seed 2: rooms that are not there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import AverageFeatures
from pico_bt.core import keys
from pico_bt.core.io import LaserData
from pico_bt.mapping.rooms import AveragedFeatures
from pico_bt.perception.moving_view import MovingViewParams, moved_run, view_moving
from tests.behaviours.helpers import laser_at, laser_from_ranges, segments
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_hospital_exploration import WALLS, board_at

VIEW = (2.5, 0.0, math.pi / 2)  # in the hallway, looking into room A through its door
BOX_Y = 2.0  # m: the box's centre crosses room A here, its near face at 1.8
STEP = 0.03  # m a scan: 0.3 m/s


def box(x: float, y: float, side: float = 0.4) -> np.ndarray:
    h = side / 2
    return segments(
        [(x - h, y - h), (x + h, y - h), (x + h, y + h), (x - h, y + h), (x - h, y - h)]
    )


def ranges(values: list[float]) -> LaserData:
    return laser_from_ranges(np.array(values))


def test_a_run_of_changed_beams_is_something_moving_a_lone_beam_is_not() -> None:
    p = MovingViewParams()
    still = np.full(1000, 3.0)
    one = still.copy()
    one[[10, 200, 201, 600]] = 1.0  # lost or grazed beams, apart
    run_ = still.copy()
    run_[400 : 400 + p.min_run] = 1.0
    assert moved_run(ranges(list(still)), ranges(list(one)), p) == 2
    assert not view_moving(ranges(list(still)), ranges(list(one)), p)
    assert view_moving(ranges(list(still)), ranges(list(run_)), p)
    lost = run_.copy()
    lost[405] = 0.0  # a lost beam inside the run neither breaks it nor counts
    assert moved_run(ranges(list(still)), ranges(list(lost)), p) == p.min_run - 1


@pytest.mark.parametrize("crossing_scans", [30, 60])
def test_a_box_walking_through_the_view_is_not_averaged(crossing_scans: int) -> None:
    """The box crosses room A in view for ``crossing_scans`` scans and leaves; the scans it
    was in are dropped, the averaging ends on 10 scans without it (before: it ended after
    the first 10, the box's faces among the room's wall lines)."""
    board = board_at(VIEW)
    node = AverageFeatures("Average")
    for k in range(crossing_scans + 40):
        moving = k < crossing_scans
        x = 2.5 - 0.5 * crossing_scans * STEP + k * STEP
        board.walls = np.vstack([WALLS, box(x, BOX_Y)]) if moving else WALLS
        board.set(keys.LASER, laser_at(VIEW, board.walls, board.time))
        run(node, board, 1, move=False)
        if node.status == Status.SUCCESS:
            break
    assert node.status == Status.SUCCESS
    f: AveragedFeatures = board.get(keys.FEATURES)
    near_face = np.abs(f.lines[:, [1, 3]] - (BOX_Y - 0.2)).max(axis=1) < 0.05
    assert not near_face.any(), f.lines[near_face]
    assert k >= crossing_scans + 9  # ten scans after the box left


def test_a_still_view_averages_its_ten_scans_as_before() -> None:
    board = board_at(VIEW)
    node = AverageFeatures("Average")
    statuses = []
    for _ in range(10):
        board.walls = WALLS
        board.set(keys.LASER, laser_at(VIEW, board.walls, board.time))
        run(node, board, 1, move=False)
        statuses.append(node.status)
    assert statuses == [Status.RUNNING] * 9 + [Status.SUCCESS]
