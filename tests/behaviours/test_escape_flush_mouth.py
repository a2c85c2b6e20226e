"""DriveToExit at the mouth of a narrow exit flush with a side wall (course room 1430: a
0.51 m exit, the room's wall 0.23 m off its axis): the velocity filter holds the robot off
the axis, and the detour grid closes the mouth point."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

import pico_bt.behaviours.escape as escape
from pico_bt.behaviours.escape import EXIT_KEY, DriveToExit, ExitEstimate
from pico_bt.control.detour import Detour
from tests.behaviours.helpers import Board, segments, tick_n

ROOM_X, ROOM_Y, CORRIDOR_END = 4.0, 3.0, 6.5  # m
WIDTH = 0.51  # m, the exit from y 0 (the south wall runs on as the corridor's) to y WIDTH
AXIS_Y = WIDTH / 2


def flush_exit_room() -> np.ndarray:
    return segments(
        [(CORRIDOR_END, 0.0), (0.0, 0.0), (0.0, ROOM_Y), (ROOM_X, ROOM_Y), (ROOM_X, WIDTH)],
        [(ROOM_X, WIDTH), (CORRIDOR_END, WIDTH)],
    )


def flush_exit() -> ExitEstimate:
    c = np.array([ROOM_X, AXIS_Y])
    return ExitEstimate(
        np.array([ROOM_X, 0.0]), np.array([ROOM_X, WIDTH]), c, np.array([1.0, 0.0]), WIDTH, 0.0
    )


def at_the_mouth(y: float) -> tuple[DriveToExit, Board]:
    """On the mouth point's cross line (0.5 m before the exit), facing out, at ``y``."""
    board = Board(odom_pose=(ROOM_X - 0.5, y, 0.0), walls=flush_exit_room())
    board.set(EXIT_KEY, flush_exit())
    node = DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, lateral_m=0.08))
    return node, board


def test_held_off_the_axis_by_the_flush_wall_is_in_front_of_the_exit() -> None:
    """0.34 m from the flush wall (0.085 m off the axis): the velocity filter refuses the
    step toward the axis, so DriveToExit hands over (before: it stood there until it stalled,
    SETPOINT_BLOCKED, backed off and tried again until the time limit)."""
    node, board = at_the_mouth(0.34)
    ticks = tick_n(node, board, 60)  # the filter would hold it: the board does not move
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert ticks[-1].feedback.startswith("in front of the exit")


def test_off_the_axis_with_room_to_move_is_not_in_front_yet() -> None:
    """0.12 m off the axis, 0.375 m from the flush wall: the step toward the axis is not
    refused (the wall lies beyond the filter's 0.35 m), so it keeps driving."""
    node, board = at_the_mouth(AXIS_Y + 0.12)
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.RUNNING


def test_a_detour_that_goes_nowhere_is_not_driven(monkeypatch: pytest.MonkeyPatch) -> None:
    """The grid's nearest open cell to a mouth point it has closed is the robot's own: the
    way around ends where the robot stands. The straight way is driven instead (before: a
    carrot within the position tolerance, no command, a stall)."""

    def nowhere(obstacles: np.ndarray, goal: np.ndarray, params: object = None) -> Detour:
        here = np.array([0.03, 0.0])
        return Detour(here, np.vstack([np.zeros(2), here]), 0.03)

    monkeypatch.setattr(escape, "plan_detour", nowhere)
    board = Board(odom_pose=(ROOM_X - 1.5, 1.2, 0.0), walls=flush_exit_room())
    board.set(EXIT_KEY, flush_exit())
    node = DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, lateral_m=0.08))
    ticks = tick_n(node, board, 5)
    assert all(t.status == Status.RUNNING for t in ticks)
    assert "around an obstacle" not in ticks[-1].feedback
    last = ticks[-1].command
    assert last.vx > 0.05 and last.vy < 0.0  # toward the mouth point, ahead and to the right
