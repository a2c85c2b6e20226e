"""Generic motions: TurnBy and DriveTowardFurthestPoint, driven on a kinematic fake base."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.motion import STALL_TIME, DriveTowardFurthestPoint, TurnBy
from pico_bt.control.drive import POSITION_TOLERANCE, YAW_TOLERANCE
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import PICO_BEAMS, Command
from pico_bt.core.scan import ScanPoints
from tests.behaviours.helpers import BEAM_ANGLES, Board, scan_of_ranges, tick_n

# --- TurnBy ---------------------------------------------------------------------------------


@pytest.mark.parametrize("angle_deg", [180.0, -180.0])
def test_turn_by_half_turn_across_the_wrap(angle_deg: float) -> None:
    """From 2.5 rad a half turn either way crosses +-pi; the turn never reverses."""
    start = 2.5 if angle_deg > 0 else -2.5
    board = Board(odom_pose=(1.0, -2.0, start))
    node = TurnBy("Turn", TurnBy.Params(angle_deg=angle_deg))
    ticks = tick_n(node, board, 200, move=True)

    assert ticks[-1].status == Status.SUCCESS
    assert ticks[-1].feedback.startswith("turned ")
    turned = float(ticks[-1].feedback.split()[1])
    assert abs(turned - angle_deg) <= math.degrees(YAW_TOLERANCE) + 1.0  # rounded to 1 deg
    assert all(t.status == Status.RUNNING for t in ticks[:-1])
    rates = [t.command.va for t in ticks[:-1]]
    sign = math.copysign(1.0, angle_deg)
    assert all(sign * va >= 0.0 for va in rates), "the turn reversed direction"
    assert max(abs(va) for va in rates) > 1.0  # it really turned at speed
    assert all(t.command.vx == t.command.vy == 0.0 for t in ticks)  # in place
    assert ticks[-1].command.is_stop
    assert board.odom_pose is not None
    x, y, a = board.odom_pose
    assert (x, y) == (1.0, -2.0)
    assert abs(wrap_angle(a - (start + math.radians(angle_deg)))) < 0.05
    # the pose did cross the wrap
    headings = [t.pose[2] for t in ticks if t.pose is not None]
    assert min(headings) < -math.pi / 2 and max(headings) > math.pi / 2
    assert board.get(keys.FAILURE) is None


def test_turn_by_small_angle_succeeds_quickly() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    ticks = tick_n(TurnBy("Turn", TurnBy.Params(angle_deg=30.0)), board, 50, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose is not None
    assert abs(board.odom_pose[2] - math.radians(30.0)) < 0.05


def test_turn_by_fails_without_odometry() -> None:
    board = Board(odom_pose=None)
    board.set(keys.COMMAND, Command(0.3))
    [tick] = tick_n(TurnBy("Turn", TurnBy.Params(angle_deg=90.0)), board, 5)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no odometry"
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_SENSOR_DATA
    assert tick.command.is_stop


def test_turn_by_stalled_fails_after_the_stall_time() -> None:
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))  # odometry never changes
    node = TurnBy("Turn", TurnBy.Params(angle_deg=90.0))
    ticks = tick_n(node, board, 100, dt=0.1, move=False)
    last = ticks[-1]
    assert last.status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert last.feedback == "turn not progressing"
    assert last.command.is_stop
    # RUNNING (and commanding a turn) up to the stall time, FAILURE just after it
    running = ticks[:-1]
    assert all(t.status == Status.RUNNING and t.command.va > 0 for t in running)
    assert running[-1].time - 10.0 <= STALL_TIME + 1e-9
    assert last.time - 10.0 > STALL_TIME
    assert last.time - 10.0 < STALL_TIME + 0.1 + 1e-9


def test_turn_by_stall_threshold_from_both_sides() -> None:
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))
    node = TurnBy("Turn", TurnBy.Params(angle_deg=90.0))
    for t, status in [(10.0, Status.RUNNING), (12.0, Status.RUNNING), (12.99, Status.RUNNING)]:
        board.time = t
        [tick] = tick_n(node, board, 1)
        assert tick.status == status
    board.time = 13.01
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED


# --- DriveTowardFurthestPoint ----------------------------------------------------------------

NEAR = 2.0  # m, range of every beam but the far window
FAR = 4.0  # m, range of the far window
FAR_BEARING = 0.6  # rad, robot frame


def far_window_scan(bearing: float = FAR_BEARING, beams: int = 5) -> ScanPoints:
    """A round room of radius NEAR with one far patch of ``beams`` beams centred at
    ``bearing``: five beams, the team's minimum, so its centre beam is the furthest point."""
    ranges = np.full(PICO_BEAMS, NEAR)
    centre = int(np.argmin(np.abs(BEAM_ANGLES - bearing)))
    ranges[centre - beams // 2 : centre + beams // 2 + 1] = FAR
    return scan_of_ranges(ranges)


def drive_to_furthest(fraction: float, start=(1.0, 2.0, 0.5), **params: float):  # noqa: ANN201
    board = Board(odom_pose=start)
    board.set_points(far_window_scan())
    node = DriveTowardFurthestPoint(
        "Step", DriveTowardFurthestPoint.Params(fraction=fraction, **params)
    )
    ticks = tick_n(node, board, 300, move=True)
    return board, ticks


@pytest.mark.parametrize(
    ("fraction", "max_step_m", "step"), [(0.25, 2.0, 1.0), (0.5, 2.0, 2.0), (0.5, 0.7, 0.7)]
)
def test_drive_toward_furthest_point_goes_the_fraction(
    fraction: float, max_step_m: float, step: float
) -> None:
    start = (1.0, 2.0, 0.5)
    board, ticks = drive_to_furthest(fraction, start, max_step_m=max_step_m)
    assert ticks[-1].status == Status.SUCCESS
    assert ticks[-1].feedback == "reached the step toward the furthest point"
    assert all(t.status == Status.RUNNING for t in ticks[:-1])

    first = ticks[0].command
    assert first.vx > 0.0
    assert math.atan2(first.vy, first.vx) == pytest.approx(FAR_BEARING, abs=0.01)

    bearing = float(BEAM_ANGLES[np.argmin(np.abs(BEAM_ANGLES - FAR_BEARING))])
    heading = start[2] + bearing
    goal = (start[0] + step * math.cos(heading), start[1] + step * math.sin(heading))
    assert board.odom_pose is not None
    x, y, a = board.odom_pose
    assert math.hypot(x - goal[0], y - goal[1]) <= POSITION_TOLERANCE + 1e-3
    assert math.hypot(x - start[0], y - start[1]) == pytest.approx(step, abs=POSITION_TOLERANCE)
    assert abs(wrap_angle(a - heading)) <= YAW_TOLERANCE + 1e-3  # facing the furthest point
    assert ticks[-1].command.is_stop


def test_drive_toward_furthest_point_fails_without_a_furthest_point() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    board.set_points(ScanPoints.empty(PICO_BEAMS))
    [tick] = tick_n(DriveTowardFurthestPoint("Step"), board, 5)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no furthest point in the scan"
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert tick.command.is_stop


def test_drive_toward_furthest_point_needs_five_consecutive_beams() -> None:
    """Four valid beams make no furthest point; five do (the team's rule)."""
    for valid, status in [(4, Status.FAILURE), (5, Status.RUNNING)]:
        ranges = np.zeros(PICO_BEAMS)
        ranges[500 : 500 + valid] = 3.0
        board = Board(odom_pose=(0.0, 0.0, 0.0))
        board.set_points(scan_of_ranges(ranges))
        [tick] = tick_n(DriveTowardFurthestPoint("Step"), board, 1)
        assert tick.status == status


def test_drive_toward_furthest_point_fails_without_odometry() -> None:
    board = Board(odom_pose=None)
    board.set_points(far_window_scan())
    [tick] = tick_n(DriveTowardFurthestPoint("Step"), board, 5)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no odometry"
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_SENSOR_DATA
