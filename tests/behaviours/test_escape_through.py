"""DriveToExit with ``through``: the robot passes the mouth point at speed and the corridor
drive takes over moving (issue 13: braking to rest at the mouth point and speeding up again
in the corridor cost 0.6-0.8 s a run on the bundled rooms), with the same checks there."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from pico_bt.behaviours.escape import EXIT_KEY, DriveToExit, IsExitVisible
from pico_bt.core.geometry import wrap_angle
from tests.behaviours.helpers import Board, tick_n
from tests.behaviours.test_escape import EXIT_LOW, ROOM_X, START, room_with_exit

WIDTH = 0.8  # m
MOUTH = (ROOM_X - 0.5, EXIT_LOW + WIDTH / 2)  # the mouth point (offset 0.5 m), facing +x


def drive(through: bool) -> tuple[list, Board]:  # type: ignore[type-arg]
    board = Board(odom_pose=START, walls=room_with_exit(WIDTH))
    tick_n(IsExitVisible("Exit in view?"), board, 1)
    assert board.get(EXIT_KEY) is not None
    params = DriveToExit.Params(offset_m=0.5, lateral_m=0.08, through=through)
    return tick_n(DriveToExit("Drive", params), board, 400, move=True), board


def speed(tick) -> float:  # type: ignore[no-untyped-def]
    return math.hypot(tick.command.vx, tick.command.vy)


@pytest.mark.parametrize("through", [True, False])
def test_the_mouth_point_is_reached_on_the_axis_facing_out(through: bool) -> None:
    ticks, board = drive(through)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert ticks[-1].feedback.startswith("in front of the exit")
    x, y, a = ticks[-1].pose
    p = DriveToExit.Params()
    assert abs(x - MOUTH[0]) <= p.reach_m + 0.05
    assert abs(y - MOUTH[1]) <= 0.08 + 0.05
    assert abs(wrap_angle(a)) <= p.reach_yaw_rad + 0.02


def test_through_passes_the_mouth_point_at_speed() -> None:
    """The last command before the hand-over is near full speed, along the axis; without
    ``through`` the robot has braked nearly to rest there."""
    moving, _ = drive(True)
    resting, _ = drive(False)
    assert speed(moving[-2]) >= 0.4
    assert abs(moving[-2].command.vy) <= 0.1 * speed(moving[-2])
    assert speed(resting[-2]) <= 0.15
    assert len(moving) < len(resting)  # and it is there sooner


@pytest.mark.parametrize(
    ("remaining", "yaw", "along", "across", "through"),
    [
        (1.0, 0.0, -1.0, 0.05, True),  # lined up: pass the point at speed
        (0.4, 0.42, -0.4, 0.0, False),  # 24 deg to turn: about 1 s, 0.8 s of way left
        (1.0, 0.42, -1.0, 0.0, True),  # the same turn with 2 s of way left
        (0.45, 0.0, -0.4, 0.2, False),  # 0.2 m off the axis: 0.09 m off still at the point
        (0.3, 0.0, -0.1, 0.03, True),
    ],
)
def test_through_only_when_it_arrives_facing_out_on_the_axis(
    remaining: float, yaw: float, along: float, across: float, through: bool
) -> None:
    """Course room 2616 (an exit seen late): passing the point at speed left the robot 0.16 m
    off the axis beyond it, turning back toward it; there the last stretch brakes instead."""
    node = DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, lateral_m=0.08, through=True))
    assert node._through_in_time(remaining, yaw, along, across) is through
