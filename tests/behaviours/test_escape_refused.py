"""A refused gap stays refused where the odometry's drift has moved it (course seed 1742: two
gaps that are no exits, refused and then driven to in turn again and again), and never hides
another gap beside it."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.escape import EXIT_KEY, EXIT_MEMORY_KEY, GiveUpExit, IsExitVisible
from pico_bt.behaviours.exit_memory import GIVEN_UP_DRIFT, SAME_EXIT_M, ExitMemory
from pico_bt.core import keys
from tests.behaviours.helpers import Board, segments, tick_n
from tests.behaviours.test_escape import (
    CORRIDOR_END,
    EXIT_CENTRE,
    ROOM_X,
    ROOM_Y,
    START,
    estimate_at,
    room_with_exit,
)

DRIFTED = 0.7  # m: how far off the odometry has put the refused gap since it was refused
REFUSED_AT = 10.0  # s


def refuse_beside(board: Board, centre: tuple[float, float]) -> None:
    """Refuse (NOT_AN_EXIT) a 0.8 m gap whose centre was estimated at ``centre``."""
    board.time = REFUSED_AT
    board.set(EXIT_KEY, estimate_at(centre))
    board.set(keys.FAILURE, keys.FailureReason.NOT_AN_EXIT)
    [tick] = tick_n(GiveUpExit("Give up"), board, 1)
    assert tick.feedback.startswith("gave the exit up")


def look_at(board: Board, time: float) -> tuple[Status, str]:
    board.time = time
    [tick] = tick_n(IsExitVisible("Exit in view?"), board, 1)
    return tick.status, tick.feedback


def drifted_centre() -> tuple[float, float]:
    return (EXIT_CENTRE[0], EXIT_CENTRE[1] + DRIFTED)


def test_a_refused_gap_seen_again_where_the_drift_has_moved_it_is_passed_over() -> None:
    board = Board(odom_pose=START, walls=room_with_exit(0.8))
    refuse_beside(board, drifted_centre())
    later = REFUSED_AT + (DRIFTED - SAME_EXIT_M) / GIVEN_UP_DRIFT + 1.0
    status, feedback = look_at(board, later)
    assert (status, feedback) == (Status.FAILURE, "no exit in view (passed over: given up)")
    # the record now follows the sighting: it is where the gap is seen
    memory: ExitMemory = board.get(EXIT_MEMORY_KEY)
    [rec] = memory.records
    assert np.hypot(rec.centre[0] - EXIT_CENTRE[0], rec.centre[1] - EXIT_CENTRE[1]) < 0.1
    assert rec.seen_at == later


def test_a_gap_further_off_a_refusal_than_the_drift_since_is_another_gap() -> None:
    board = Board(odom_pose=START, walls=room_with_exit(0.8))
    refuse_beside(board, drifted_centre())
    status, _ = look_at(board, REFUSED_AT + 1.0)
    assert status == Status.SUCCESS


def test_a_refused_gap_of_another_width_is_another_gap() -> None:
    board = Board(odom_pose=START, walls=room_with_exit(0.5))
    refuse_beside(board, drifted_centre())  # 0.8 m wide
    status, _ = look_at(board, REFUSED_AT + 60.0)
    assert status == Status.SUCCESS


def two_gaps() -> np.ndarray:
    """The room with two 0.8 m exits in its east wall, 0.4 m apart, corridors behind both."""
    lows = (0.6, 1.8)  # m, y of each gap's right jamb
    width = 0.8
    east = [(ROOM_X, 0.0)]
    for low in lows:
        east += [(ROOM_X, low), (ROOM_X, low + width)]
    east.append((ROOM_X, ROOM_Y))
    walls = [
        [(ROOM_X, ROOM_Y), (0.0, ROOM_Y), (0.0, 0.0), (ROOM_X, 0.0)],
        *[[east[k], east[k + 1]] for k in range(0, len(east), 2)],
    ]
    corridors = [[(ROOM_X, y), (CORRIDOR_END, y)] for low in lows for y in (low, low + width)]
    return segments(*walls, *corridors)


def test_a_refused_gap_in_view_claims_only_itself_not_the_gap_beside_it() -> None:
    board = Board(odom_pose=(1.5, 1.4, 0.0), walls=two_gaps())
    status, _ = look_at(board, 1.0)
    assert status == Status.SUCCESS
    first = board.get(EXIT_KEY)
    refuse_beside(board, (float(first.centre[0]), float(first.centre[1])))
    board.set(EXIT_KEY, None)
    later = REFUSED_AT + 30.0
    assert ExitMemory(board.get(EXIT_MEMORY_KEY).records).records[0].reach(later) > 1.2
    status, feedback = look_at(board, later)  # the reach has grown past both gaps
    assert status == Status.SUCCESS, feedback
    other = board.get(EXIT_KEY)
    assert abs(float(other.centre[1]) - float(first.centre[1])) > 0.8
