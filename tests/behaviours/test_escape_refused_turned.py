"""A refused gap does not claim a gap beside it that faces another way (course seed 10947,
realistic: a 0.92 m exit in the north wall, a small block 0.9 m before its east jamb; the
0.85 m gap between the block and the jamb, which faces east, was driven to first and refused
at once, no corridor behind it; 8 s out of view later its grown reach (0.64 m) took in the
exit, seen deep and face on, which was passed over as that refused gap to the time limit)."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.escape import EXIT_KEY, EXIT_MEMORY_KEY, GiveUpExit, IsExitVisible
from pico_bt.behaviours.exit_memory import (
    GIVEN_UP_TURN,
    GIVEN_UP_TURN_DRIFT,
    ExitEstimate,
    ExitMemory,
)
from pico_bt.core import keys
from tests.behaviours.helpers import Board, segments, tick_n

# The run's room (map frame = odometry frame here, m): the exit between x = -HALF and HALF
# in the north wall, its corridor running north; the block before the east jamb.
WEST, EAST, SOUTH, NORTH = -2.49, 2.49, -3.94, -0.556
HALF = 0.46
CORRIDOR_END = 4.0
BLOCK = (0.48, -1.52, 0.62, -1.40)  # x0, y0, x1, y1
EXIT_CENTRE = np.array([0.0, NORTH])
# the gap between the block and the east jamb: its line runs north-south, it faces east
PHANTOM_FIRST, PHANTOM_SECOND = np.array([HALF, -1.40]), np.array([HALF, NORTH])
REFUSED_AT = 7.0  # s
# where the run saw the exit face on (tick 295), no other gap in view
SEEN_FROM = (0.22, -2.68, math.radians(21.0))


def room() -> np.ndarray:
    x0, y0, x1, y1 = BLOCK
    return segments(
        [(-HALF, CORRIDOR_END), (-HALF, NORTH), (WEST, NORTH), (WEST, SOUTH), (EAST, SOUTH)],
        [(EAST, SOUTH), (EAST, NORTH), (HALF, NORTH), (HALF, CORRIDOR_END)],
        [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
    )


def phantom() -> ExitEstimate:
    centre = (PHANTOM_FIRST + PHANTOM_SECOND) / 2
    width = float(np.hypot(*(PHANTOM_SECOND - PHANTOM_FIRST)))
    return ExitEstimate(
        PHANTOM_FIRST, PHANTOM_SECOND, centre, np.array([-1.0, 0.0]), width, REFUSED_AT
    )


def refuse_the_phantom(board: Board) -> None:
    board.time = REFUSED_AT
    board.set(EXIT_KEY, phantom())
    board.set(keys.FAILURE, keys.FailureReason.NOT_AN_EXIT)
    [tick] = tick_n(GiveUpExit("Give up"), board, 1)
    assert tick.feedback.startswith("gave the exit up")


def test_the_refused_gap_keeps_its_line() -> None:
    board = Board(odom_pose=SEEN_FROM, walls=room())
    refuse_the_phantom(board)
    [rec] = board.get(EXIT_MEMORY_KEY).records
    assert rec.normal == (-1.0, 0.0)


def test_the_exit_beside_a_refused_gap_facing_another_way_is_seen() -> None:
    """Before: "no exit in view (passed over: given up)" from 8 s after the refusal on."""
    board = Board(odom_pose=SEEN_FROM, walls=room())
    refuse_the_phantom(board)
    board.set(EXIT_KEY, None)
    [rec] = board.get(EXIT_MEMORY_KEY).records
    assert math.dist(rec.centre, EXIT_CENTRE) < 0.65
    for later in (15.5, 29.5):
        board.time = later
        assert rec.reach(later) > math.dist(rec.centre, EXIT_CENTRE)  # near enough to claim it
        [tick] = tick_n(IsExitVisible("Exit in view?"), board, 1)
        assert tick.status == Status.SUCCESS, tick.feedback
        ex: ExitEstimate = board.get(EXIT_KEY)
        assert float(np.hypot(*(ex.centre - EXIT_CENTRE))) < 0.05


def test_a_turned_line_is_allowed_for_the_heading_drift_out_of_view() -> None:
    memory, rec = ExitMemory().with_failure(
        np.zeros(2), keys.FailureReason.NOT_AN_EXIT, True, 0.8, 0.0, np.array([1.0, 0.0])
    )
    at = math.radians(40.0)  # turned by 40 deg: beyond the measurement's, within the drift's
    turned = np.array([math.cos(at), math.sin(at)])
    assert not rec.faces_as(turned, 0.0) and not rec.faces_as(-turned, 0.0)
    allowed = (at - GIVEN_UP_TURN) / GIVEN_UP_TURN_DRIFT  # s out of view
    assert rec.faces_as(turned, allowed + 0.5)
    assert rec.faces_as(np.array([0.0, 1.0]), 70.0)  # the heading since lost beyond telling
    # a record whose line is not known (older memories) is matched as before
    unknown, old = ExitMemory().with_failure(
        np.zeros(2), keys.FailureReason.NOT_AN_EXIT, True, 0.8, 0.0
    )
    assert old.normal is None and old.faces_as(np.array([0.0, 1.0]), 0.0)
    assert memory.records == (rec,) and unknown.records == (old,)
