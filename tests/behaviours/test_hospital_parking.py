"""Parking backwards: ApproachWall and ReverseUntilContact."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from pico_bt.behaviours.parking import VIEW_WAIT_S, ApproachWall, ReverseUntilContact
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, ControlEffort
from tests.behaviours.helpers import Board, segments, tick_n

PARKING_WALL = segments(
    [(0.0, -0.7), (0.0, 0.7)], [(0.0, 0.7), (6.0, 0.7)], [(0.0, -0.7), (6.0, -0.7)]
)


def test_approach_wall_stops_at_the_clearance_square_to_the_wall() -> None:
    board = Board(odom_pose=(1.2, 0.05, math.pi + 0.1), walls=PARKING_WALL)
    ticks = tick_n(
        ApproachWall("Approach", ApproachWall.Params(clearance_m=0.3)), board, 100, move=True
    )
    assert ticks[-1].status == Status.SUCCESS
    x, _, a = board.odom_pose  # type: ignore[misc]
    assert x - ROBOT_RADIUS == pytest.approx(0.3, abs=0.03)
    assert abs(abs(a) - math.pi) < 0.05  # squared up to the wall


def test_approach_wall_fails_when_the_wall_ahead_is_too_far() -> None:
    board = Board(odom_pose=(1.0, 0.0, math.pi), walls=segments([(-4.0, -1.0), (-4.0, 1.0)]))
    [tick] = tick_n(ApproachWall("Approach"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALL_NOT_FOUND


def test_approach_wall_with_nothing_seen_ahead_waits_standing_then_fails() -> None:
    board = Board(odom_pose=(1.0, 0.0, math.pi), walls=segments([(5.0, 3.0), (6.0, 3.0)]))
    ticks = tick_n(ApproachWall("Approach"), board, 200)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALL_NOT_FOUND
    assert ticks[-1].time - ticks[0].time == pytest.approx(VIEW_WAIT_S, abs=0.11)
    assert all(t.command.is_stop for t in ticks)


def test_approach_wall_goes_on_once_a_blanked_view_ahead_comes_back() -> None:
    # someone's hand on the laser for 5 s (the blanked_sector fault): it failed at once, and
    # the parking with it
    board = Board(odom_pose=(1.2, 0.0, math.pi), walls=segments([(5.0, 3.0), (6.0, 3.0)]))
    node = ApproachWall("Approach", ApproachWall.Params(clearance_m=0.3))
    blind = tick_n(node, board, 50, move=True)
    assert blind[-1].status == Status.RUNNING and all(t.command.is_stop for t in blind)
    board.walls = PARKING_WALL
    ticks = tick_n(node, board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS
    x, _, _ = board.odom_pose  # type: ignore[misc]
    assert x - ROBOT_RADIUS == pytest.approx(0.3, abs=0.03)


def effort(x: float) -> ControlEffort:
    return ControlEffort(x, 0.0, 0.0, 0.0)


def test_reverse_until_the_effort_rises_without_movement() -> None:
    board = Board(odom_pose=(0.5, 0.0, 0.0))
    board.set(keys.EFFORT, effort(-0.02))
    node = ReverseUntilContact("Reverse")
    ticks = tick_n(
        node, board, 100, move=True, until=lambda t: t.pose is not None and t.pose[0] <= 0.2
    )
    assert all(t.command.vx < 0 and t.command.blind_reverse for t in ticks)  # blind, backwards
    p = ReverseUntilContact.Params()
    assert ticks[0].command.vx == pytest.approx(-p.fast_speed)  # fast at first ...
    assert ticks[-1].command.vx == pytest.approx(-p.speed)  # ... slow near the wall
    board.set(keys.EFFORT, effort(-0.6))  # the back touches the wall: pushing, not moving
    touch = tick_n(node, board, 20, move=False)
    assert touch[-1].status == Status.SUCCESS and touch[-1].command.is_stop
    assert 0.2 <= touch[-1].time - touch[0].time <= 0.4  # held for settle_s


def test_reverse_goes_on_while_the_effort_stays_below_the_threshold() -> None:
    board = Board(odom_pose=(0.5, 0.0, 0.0))
    board.set(keys.EFFORT, effort(-0.25))
    ticks = tick_n(ReverseUntilContact("Reverse"), board, 20, move=False)
    assert all(t.status == Status.RUNNING for t in ticks)


def test_reverse_gives_up_after_its_distance_without_a_wall() -> None:
    board = Board(odom_pose=(3.0, 0.0, 0.0))
    board.set(keys.EFFORT, effort(-0.02))
    ticks = tick_n(
        ReverseUntilContact("Reverse", ReverseUntilContact.Params(max_distance_m=0.5)),
        board,
        100,
        move=True,
    )
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.PARKING_FAILED
    assert 3.0 - board.odom_pose[0] == pytest.approx(0.5, abs=0.03)  # type: ignore[index]


def test_reverse_fails_when_held_back_without_a_push() -> None:
    board = Board(odom_pose=(0.5, 0.0, 0.0))
    board.set(keys.EFFORT, effort(-0.02))  # commanded back, not moving, not pushing
    ticks = tick_n(ReverseUntilContact("Reverse"), board, 100, move=False)
    assert ticks[-1].status == Status.FAILURE and 3.0 < ticks[-1].time <= 3.5
    assert board.get(keys.FAILURE) is keys.FailureReason.PARKING_FAILED
