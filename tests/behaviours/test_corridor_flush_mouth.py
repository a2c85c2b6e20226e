"""FollowCorridor setting off at the mouth of a 0.5 m exit flush with a side wall, a few
centimetres off the axis toward the free jamb (course room 2205): the velocity filter refuses
the drive toward the setpoint (the jamb's corner lies in the disc's swept band) and the
straight steer alike, and the robot stood until it stalled, again and again."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.corridor import FollowCorridor
from pico_bt.behaviours.passable import (
    PASSABLE_SHARE,
    PASSABLE_TURN_MAX,
    passable_command,
    passable_turned,
)
from pico_bt.control.velocity_filter import filter_command
from pico_bt.core import keys
from pico_bt.core.io import Command
from tests.behaviours.helpers import DT, Board, scan_at, segments

ROOM_X, ROOM_Y, CORRIDOR_END = 4.0, 3.0, 7.5  # m
WIDTH = 0.5  # m, the exit from y 0 (the south wall runs on as the corridor's) to y WIDTH
AXIS_Y = WIDTH / 2


def flush_exit_room() -> np.ndarray:
    return segments(
        [(CORRIDOR_END, 0.0), (0.0, 0.0), (0.0, ROOM_Y), (ROOM_X, ROOM_Y), (ROOM_X, WIDTH)],
        [(ROOM_X, WIDTH), (CORRIDOR_END, WIDTH)],
    )


def drive_filtered(node: FollowCorridor, board: Board, n: int) -> list[tuple[Status, str]]:
    """Tick ``node`` up to ``n`` times, the command through the velocity filter (as the IO
    layer sends it) integrated into the pose."""
    out = []
    for _ in range(n):
        board.snapshot()
        node.tick_once()
        points = board.get(keys.POINTS)
        sent = filter_command(board.command, points)
        board.set_sent(sent)
        board.integrate(sent, DT)
        board.time += DT
        out.append((node.status, node.feedback_message))
        if node.status != Status.RUNNING:
            break
    return out


def test_off_the_axis_toward_the_jamb_it_still_enters_the_corridor() -> None:
    """0.22 m before the mouth, 0.08 m off the axis toward the free jamb (0.17 m from its
    line, 0.33 m from the flush wall): the corridor is entered and followed, no stall."""
    board = Board(odom_pose=(ROOM_X - 0.22, AXIS_Y + 0.08, 0.0), walls=flush_exit_room())
    node = FollowCorridor("Follow")
    ticks = drive_filtered(node, board, 80)  # 8 s: the stall window is 3 s
    assert ticks[-1][0] == Status.RUNNING, ticks[-1][1]
    assert board.odom_pose is not None
    x, y, _ = board.odom_pose
    assert x > ROOM_X + 0.5  # well inside the corridor
    assert abs(y - AXIS_Y) < 0.04


def test_a_command_the_filter_passes_is_not_turned() -> None:
    points = scan_at((1.0, 1.5, 0.0), flush_exit_room())
    cmd = Command(0.2, 0.05, 0.1)
    assert passable_command(cmd, points, (), turn_toward=1.0) is cmd


def test_a_refused_command_is_turned_toward_the_axis_keeping_speed_and_rotation() -> None:
    points = scan_at((ROOM_X - 0.22, AXIS_Y + 0.08, 0.0), flush_exit_room())
    cmd = Command(0.1, -0.02, 0.01)  # toward the axis, on the right
    assert passable_command(cmd, points, ()) is cmd  # refused, and nothing else to try
    got = passable_command(cmd, points, (), turn_toward=-1.0)
    assert got is not cmd
    assert math.hypot(got.vx, got.vy) == pytest.approx(math.hypot(cmd.vx, cmd.vy))
    assert got.va == cmd.va
    turn = math.atan2(got.vy, got.vx) - math.atan2(cmd.vy, cmd.vx)
    assert -PASSABLE_TURN_MAX - 1e-9 <= turn < 0.0  # turned to the right, toward the axis
    sent = filter_command(got, points)
    assert math.hypot(sent.vx, sent.vy) >= PASSABLE_SHARE * math.hypot(got.vx, got.vy)


def test_a_turned_command_is_cleared_by_the_moves_own_rule_first() -> None:
    """``passable_turned`` tests (and returns) each turn after the move's ``clear``: a rule
    that stops every turn leaves none; one that slows them returns the slowed turn."""
    points = scan_at((ROOM_X - 0.22, AXIS_Y + 0.08, 0.0), flush_exit_room())
    cmd = Command(0.1, -0.02, 0.01)
    assert passable_turned(cmd, points, -1.0, lambda c: Command(0.0, 0.0, c.va)) is None
    plain = passable_turned(cmd, points, -1.0)
    slowed = passable_turned(cmd, points, -1.0, lambda c: Command(0.6 * c.vx, 0.6 * c.vy, c.va))
    assert plain is not None and slowed is not None
    assert slowed.vx == pytest.approx(0.6 * plain.vx) and slowed.vy == pytest.approx(0.6 * plain.vy)
