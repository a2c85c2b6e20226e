"""A gap whose "corridor" is a wall across the way (course room 2532: a gap between a small
block and the room's side wall, 1.2 m before the room's far wall): the far wall's points
fill the band where a corridor's wall would run, at one depth; a corridor's walls run along
it (``exit_corridor.corridor_wall_spans``, ``DriveToExit``'s NOT_AN_EXIT)."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.escape import EXIT_KEY, DriveToExit, ExitEstimate
from pico_bt.behaviours.exit_corridor import (
    CORRIDOR_FROM,
    CORRIDOR_PROBE,
    CORRIDOR_SLACK,
    CORRIDOR_SPAN,
    corridor_wall_spans,
)
from pico_bt.core import keys
from tests.behaviours.helpers import Board, scan_at, segments, tick_n

HALF = 0.4  # m, half the gap's width
GAP_X = 0.5  # m, the gap's line, the robot at its mouth point 0.5 m before it


def block_gap() -> np.ndarray:
    """The side wall on the left (y = HALF), a 0.1 m block on the right of the gap, the far
    wall across 1.2 m behind it."""
    b0, b1 = GAP_X - 0.05, GAP_X + 0.05
    return segments(
        [(-2.0, HALF), (GAP_X + 1.2, HALF), (GAP_X + 1.2, -3.0)],
        [(b0, -HALF), (b1, -HALF), (b1, -HALF - 0.1), (b0, -HALF - 0.1), (b0, -HALF)],
    )


def corridor() -> np.ndarray:
    return segments(
        [(-2.0, HALF), (GAP_X + 4.0, HALF)], [(GAP_X + 4.0, -HALF), (GAP_X, -HALF), (GAP_X, -3.0)]
    )


def spans(walls: np.ndarray) -> tuple[float, float]:
    points = scan_at((0.0, 0.0, 0.0), walls)
    args = (np.array([GAP_X, 0.0]), np.array([1.0, 0.0]), HALF, CORRIDOR_PROBE, CORRIDOR_SLACK)
    return corridor_wall_spans(points, *args, CORRIDOR_FROM)


def test_a_corridors_walls_run_along_it() -> None:
    left, right = spans(corridor())
    assert min(left, right) > 2 * CORRIDOR_SPAN


def test_a_wall_across_the_way_lies_at_one_depth() -> None:
    left, right = spans(block_gap())
    assert left > 2 * CORRIDOR_SPAN  # the side wall
    assert right < 0.1  # the far wall, across the band


def at_the_mouth(walls: np.ndarray) -> list[Status]:
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=walls)
    centre = np.array([GAP_X, 0.0])
    board.set(
        EXIT_KEY,
        ExitEstimate(
            np.array([GAP_X, -HALF]),
            np.array([GAP_X, HALF]),
            centre,
            np.array([1.0, 0.0]),
            2 * HALF,
            0.0,
        ),
    )
    node = DriveToExit("Drive", DriveToExit.Params(offset_m=0.5))
    ticks = tick_n(node, board, 5)
    return [t.status for t in ticks] + [board.get(keys.FAILURE)]


@pytest.mark.parametrize(("walls", "ok"), [(corridor(), True), (block_gap(), False)])
def test_at_the_mouth_a_wall_across_is_no_exit(walls: np.ndarray, ok: bool) -> None:
    *statuses, failure = at_the_mouth(walls)
    if ok:
        assert statuses[-1] == Status.SUCCESS
    else:
        assert statuses[-1] == Status.FAILURE
        assert failure == keys.FailureReason.NOT_AN_EXIT
