"""DriveToExit at the mouth point while a sector of the laser returns nothing (``blanked_sector``,
escape 5738: a hand on the laser over the corridor's left wall as the robot reached the mouth of
a 1.43 m exit; the gap was judged "no corridor behind the gap (0 / 94 wall points)", given up at
once as no exit, and the robot searched the room until the time limit)."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.escape import EXIT_KEY, DriveToExit, ExitEstimate
from pico_bt.behaviours.mouth_view import band_beams, unseen_side
from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from tests.behaviours.helpers import (
    BEAM_ANGLES,
    Board,
    laser_at,
    laser_from_ranges,
    segments,
    tick_n,
)

ROOM_X, ROOM_Y, CORRIDOR_END = 4.0, 3.0, 6.5  # m
LOW, HIGH = 1.1, 1.9  # m, the exit's jambs (a 0.8 m exit in the east wall)
MOUTH = (ROOM_X - 0.5, (LOW + HIGH) / 2, 0.0)  # the mouth point, facing out
# the blanked sector over the corridor's left wall seen from the mouth point: 40 deg, as the
# fault's default width, from 5 deg left of ahead
BLANK = (math.radians(5.0), math.radians(45.0))


def room(left_wall: bool = True) -> np.ndarray:
    walls = [
        [(ROOM_X, LOW), (ROOM_X, 0.0), (0.0, 0.0), (0.0, ROOM_Y), (ROOM_X, ROOM_Y), (ROOM_X, HIGH)],
        [(ROOM_X, LOW), (CORRIDOR_END, LOW)],
    ]
    if left_wall:
        walls.append([(ROOM_X, HIGH), (CORRIDOR_END, HIGH)])
    return segments(*walls)


class BlankedBoard(Board):
    """A board whose scan returns nothing within ``BLANK`` while ``blanked``."""

    blanked: bool = True

    def snapshot(self) -> None:
        super().snapshot()
        if self.walls is not None and self.odom_pose is not None and self.blanked:
            ranges = laser_at(self.odom_pose, self.walls, self.time).ranges.copy()
            ranges[(BLANK[0] <= BEAM_ANGLES) & (BLANK[1] >= BEAM_ANGLES)] = np.inf
            self.client.set(keys.POINTS, scan_to_points(laser_from_ranges(ranges, self.time)))


def exit_estimate() -> ExitEstimate:
    c = np.array([ROOM_X, (LOW + HIGH) / 2])
    return ExitEstimate(
        np.array([ROOM_X, LOW]), np.array([ROOM_X, HIGH]), c, np.array([1.0, 0.0]), HIGH - LOW, 0.0
    )


def at_the_mouth(board: Board) -> DriveToExit:
    board.set(EXIT_KEY, exit_estimate())
    return DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, lateral_m=0.08))


def test_a_blanked_corridor_wall_is_not_judged_no_corridor() -> None:
    """The left wall's beams return nothing: the robot stands and looks again instead of
    giving the exit up as no exit; when the sector clears it goes on into the corridor."""
    board = BlankedBoard(odom_pose=MOUTH, walls=room())
    node = at_the_mouth(board)
    ticks = tick_n(node, board, 10)
    assert all(t.status == Status.RUNNING for t in ticks), ticks[-1].feedback
    assert "left wall unseen" in ticks[-1].feedback
    assert ticks[-1].command.is_stop
    board.blanked = False
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.SUCCESS, tick.feedback
    assert tick.feedback.startswith("in front of the exit")


def test_a_wall_unseen_for_the_whole_stall_window_is_a_block_not_no_exit() -> None:
    """Unseen for longer than the stall window: SETPOINT_BLOCKED (counted against the exit,
    given up only after GiveUpExit's max_failures), never NOT_AN_EXIT."""
    board = BlankedBoard(odom_pose=MOUTH, walls=room())
    ticks = tick_n(at_the_mouth(board), board, 100)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert "unseen" in ticks[-1].feedback


def test_a_missing_corridor_wall_seen_through_is_still_no_exit() -> None:
    """No left wall at all, its beams returning from the hall beyond: decided, no exit."""
    hall = segments([(-1.0, -1.0), (8.0, -1.0), (8.0, 5.0), (-1.0, 5.0), (-1.0, -1.0)])
    walls = np.vstack([room(left_wall=False), hall])
    board = Board(odom_pose=MOUTH, walls=walls)
    [tick] = tick_n(at_the_mouth(board), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NOT_AN_EXIT
    assert "no corridor behind the gap" in tick.feedback


def test_band_beams_count_the_returns_toward_each_side() -> None:
    board = BlankedBoard(odom_pose=MOUTH, walls=room())
    points = board.get(keys.POINTS)
    band = (np.array([0.5, 0.0]), np.array([1.0, 0.0]), 0.4, 1.5, 0.3, 0.3)
    beams, returned = band_beams(points, *band, 1.0)
    assert beams > 20 and returned < beams / 2
    assert unseen_side(points, *band, 1.0)
    beams, returned = band_beams(points, *band, -1.0)
    assert beams > 20 and returned > 0.8 * beams  # the open end of the corridor: none
    assert not unseen_side(points, *band, -1.0)
