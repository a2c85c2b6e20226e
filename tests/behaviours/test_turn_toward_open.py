"""TurnBy with ``toward_open``: the search turn looks first where more of the room is unseen
(issue 13: the escape tree's 180 degree turn always went counter-clockwise; on the bundled
room the exit lay 7 deg clockwise of the view, and the robot turned 127 deg the other way
before it saw it)."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.motion import TurnBy, open_side
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.scan import ScanPoints
from tests.behaviours.helpers import Board, scan_at, segments, tick_n

ROOM = segments([(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0), (0.0, 0.0)])
# near the west wall facing north: the view's left edge meets the west wall within a metre,
# its right edge runs on 3.5 m across the room
POSE = (0.5, 1.5, math.pi / 2)


def test_open_side_is_where_the_edge_of_the_view_reaches_further() -> None:
    assert open_side(scan_at(POSE, ROOM)) == -1.0
    assert open_side(scan_at((3.5, 1.5, math.pi / 2), ROOM)) == 1.0
    assert open_side(ScanPoints.empty()) == 0.0


def turned_way(toward_open: bool, pose: tuple[float, float, float] = POSE) -> float:
    board = Board(odom_pose=pose, walls=ROOM)
    params = TurnBy.Params(angle_deg=180.0, toward_open=toward_open)
    ticks = tick_n(TurnBy("Turn", params), board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert board.odom_pose is not None
    assert abs(abs(wrap_angle(board.odom_pose[2] - pose[2])) - math.pi) < 0.06
    return float(np.sign(ticks[0].command.va))


def test_toward_open_turns_the_way_the_room_runs_on() -> None:
    assert turned_way(True) == -1.0  # clockwise, toward the room
    assert turned_way(True, (3.5, 1.5, math.pi / 2)) == 1.0
    assert turned_way(False) == 1.0  # the angle's sign, as before


def test_toward_open_without_a_scan_keeps_the_angle_sign() -> None:
    board = Board(odom_pose=POSE)
    board.set(keys.POINTS, ScanPoints.empty())
    ticks = tick_n(TurnBy("Turn", TurnBy.Params(angle_deg=90.0, toward_open=True)), board, 3)
    assert ticks[0].command.va > 0
