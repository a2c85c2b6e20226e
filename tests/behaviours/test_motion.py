"""Generic motions: TurnBy, DriveTowardFurthestPoint and BackOff, driven on a kinematic fake base."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.motion import (
    PAUSE_GAP,
    RECENT_POINTS_KEY,
    SEARCH_TRAIL_KEY,
    STALL_TIME,
    STEP_CLEARANCE,
    BackOff,
    DriveTowardFurthestPoint,
    RecentPoints,
    TurnBy,
    clear_of,
)
from pico_bt.behaviours.passable import passable_command
from pico_bt.control.drive import POSITION_TOLERANCE, YAW_TOLERANCE
from pico_bt.control.velocity_filter import filter_command
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import PICO_BEAMS, ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints
from tests.behaviours.helpers import BEAM_ANGLES, Board, scan_at, scan_of_ranges, segments, tick_n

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
    ticks = tick_n(node, board, 30, dt=0.1)  # 10.0 .. 12.9 s: within the stall time
    assert all(t.status == Status.RUNNING for t in ticks)
    board.time = 13.01
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED


@pytest.mark.parametrize(
    ("gap", "status"), [(PAUSE_GAP - 0.05, Status.FAILURE), (PAUSE_GAP + 0.05, Status.RUNNING)]
)
def test_a_pause_is_left_out_of_the_stall_window(gap: float, status: Status) -> None:
    """The safety layer overruled the branch for longer than PAUSE_GAP: the time it was not
    ticked is no stall (it counts as one ordinary period); a shorter gap between ticks is an
    ordinary tick. (test_move_pauses: the time before the pause still counts.)"""
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))
    node = TurnBy("Turn", TurnBy.Params(angle_deg=90.0))
    tick_n(node, board, 29, dt=0.1)  # ticks 10.0 .. 12.8 s
    board.time = 12.8 + gap  # past the 3 s stall time either way
    [tick] = tick_n(node, board, 1)
    assert tick.status == status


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


@pytest.mark.parametrize(("fraction", "max_step_m", "step"), [(0.25, 2.0, 1.0), (0.5, 0.7, 0.7)])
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


def test_drive_toward_furthest_point_stops_short_of_what_is_in_its_way() -> None:
    """Half of FAR would take the robot to the round room's wall: the step ends the team's
    0.15 m before what lies in its swept band."""
    start = (1.0, 2.0, 0.5)
    board, ticks = drive_to_furthest(0.5, start)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose is not None
    went = math.hypot(board.odom_pose[0] - start[0], board.odom_pose[1] - start[1])
    wall = NEAR - ROBOT_RADIUS  # m, how far the disc's front could go
    assert wall - STEP_CLEARANCE - 0.1 < went <= wall - STEP_CLEARANCE + POSITION_TOLERANCE


def test_drive_toward_furthest_point_does_not_go_back() -> None:
    """Where the first step was taken from is on the search trail: from the far window's
    end the farthest point leads back there, so the next farthest direction is taken."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    ranges = np.full(PICO_BEAMS, NEAR)
    for bearing, far in ((0.0, FAR), (1.0, FAR - 0.5)):
        centre = int(np.argmin(np.abs(BEAM_ANGLES - bearing)))
        ranges[centre - 2 : centre + 3] = far
    board.set_points(scan_of_ranges(ranges))
    step = 0.25 * FAR
    board.set(SEARCH_TRAIL_KEY, ((step, 0.0),))  # the farthest window's step ends here
    node = DriveTowardFurthestPoint("Step", DriveTowardFurthestPoint.Params(fraction=0.25))
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.RUNNING
    assert math.atan2(tick.command.vy, tick.command.vx) == pytest.approx(1.0, abs=0.02)
    assert board.get(SEARCH_TRAIL_KEY) == ((step, 0.0), (0.0, 0.0))  # where this one began


def test_drive_toward_furthest_point_goes_back_when_nothing_else_is_in_reach() -> None:
    """Every other direction's step (a quarter of NEAR) is shorter than min_step_m."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    board.set_points(far_window_scan(bearing=0.0))
    board.set(SEARCH_TRAIL_KEY, ((0.25 * FAR, 0.0),))
    params = DriveTowardFurthestPoint.Params(fraction=0.25, min_step_m=0.25 * NEAR + 0.1)
    node = DriveTowardFurthestPoint("Step", params)
    ticks = tick_n(node, board, 300, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert "back where the search has been" in ticks[-1].feedback


# --- BackOff ------------------------------------------------------------------------------------


# a room 6 m square around the robots of the BackOff tests: every beam returns
ROOM = segments([(-2.0, -2.0), (4.0, -2.0), (4.0, 4.0), (-2.0, 4.0), (-2.0, -2.0)])


def looked_back(pose: tuple[float, float, float], walls=ROOM) -> Board:  # noqa: ANN001
    """A board at ``pose`` whose ``/recent_points`` hold a scan taken facing the other way
    (the way back seen, as after driving forward over it)."""
    x, y, a = pose
    board = Board(odom_pose=(x, y, a + math.pi), walls=walls)
    tick_n(TurnBy("Look", TurnBy.Params(angle_deg=0.0)), board, 1)
    board.odom_pose = pose
    return board


def test_back_off_reverses_straight_back_blind() -> None:
    board = looked_back((1.0, 1.0, 0.7))
    node = BackOff("Back", BackOff.Params(distance_m=0.3))
    ticks = tick_n(node, board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert ticks[-1].feedback.startswith("backed off 0.")
    moving = [t.command for t in ticks[:-1]]
    assert all(c.vx < 0 and c.blind_reverse for c in moving[1:])
    assert board.odom_pose is not None
    x, y, a = board.odom_pose
    back = (1.0 - 0.3 * math.cos(0.7), 1.0 - 0.3 * math.sin(0.7))
    assert math.hypot(x - back[0], y - back[1]) <= POSITION_TOLERANCE + 1e-3
    assert abs(wrap_angle(a - 0.7)) < 1e-6  # no turn


def test_back_off_fails_when_it_cannot_move() -> None:
    board = looked_back((0.0, 0.0, 0.0))  # the odometry never changes
    ticks = tick_n(BackOff("Back"), board, 100)
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback == "cannot back off"
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert STALL_TIME < ticks[-1].time - ticks[0].time <= STALL_TIME + 0.2


def test_back_off_without_odometry_fails() -> None:
    board = Board(odom_pose=None)
    [tick] = tick_n(BackOff("Back"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_SENSOR_DATA


# --- passable_command: what the velocity filter will let through ---------------------------------


def narrow_corridor_scan() -> ScanPoints:
    """A corridor 0.56 m wide around the robot: walls 0.28 m either side, within the filter's
    0.35 m, so it refuses motion toward them at more than a shallow angle."""
    return scan_at(
        (0.0, 0.0, 0.0), segments([(-1.0, 0.28), (3.0, 0.28)], [(-1.0, -0.28), (3.0, -0.28)])
    )


def test_passable_command_falls_back_to_what_the_filter_passes() -> None:
    points = narrow_corridor_scan()
    sideways = Command(0.3, 0.1, 0.0)  # 18 deg toward the left wall
    straight = Command(0.3, 0.0, 0.2)  # straight on, turning
    assert math.hypot(*(lambda f: (f.vx, f.vy))(filter_command(sideways, points))) < 0.15
    assert passable_command(sideways, points, (straight,)) is straight
    assert passable_command(straight, points, (sideways,)) is straight


def test_passable_command_keeps_the_command_when_nothing_passes() -> None:
    wall_ahead = scan_at((0.0, 0.0, 0.0), segments([(0.3, -1.0), (0.3, 1.0)]))
    forward, left = Command(0.3, 0.0, 0.0), Command(0.2, 0.1, 0.0)
    assert passable_command(forward, wall_ahead, (left,)) is forward
    turn = Command(0.0, 0.0, 0.5)  # no translation: nothing to refuse
    assert passable_command(turn, wall_ahead, (forward,)) is turn


def test_clear_of_removes_motion_toward_remembered_points() -> None:
    """A point behind-right, outside the laser's cone, that a backward-sideways move sweeps."""
    behind_right = np.array([[-0.15, -0.25]])
    cmd = Command(-0.05, -0.5, 0.1)
    safe = clear_of(cmd, behind_right)
    toward = np.array([safe.vx, safe.vy]) @ (behind_right[0] / np.hypot(*behind_right[0]))
    assert toward <= 1e-9 and safe.va == cmd.va
    assert clear_of(cmd, np.array([[2.0, 2.0]])) == cmd  # nothing near: unchanged


def test_back_off_never_reverses_into_what_was_seen_behind() -> None:
    """The wall 0.45 m behind was seen while the robot faced it (any remembering move keeps
    it in /recent_points): the way back is not free, so BackOff steps aside instead, in view,
    and never nears the wall."""
    wall_behind = segments([(-0.45, -1.0), (-0.45, 1.0)])
    board = looked_back((0.0, 0.0, 0.0), wall_behind)  # the wall is now behind, unseen
    ticks = tick_n(BackOff("Back", BackOff.Params(distance_m=0.4)), board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS and "stepped" in ticks[-1].feedback
    assert board.odom_pose is not None
    assert all(t.pose is not None and t.pose[0] > -0.45 + ROBOT_RADIUS for t in ticks)
    assert abs(board.odom_pose[1]) > 0.3  # aside
    assert not any(t.command.blind_reverse for t in ticks)
    assert isinstance(board.get(RECENT_POINTS_KEY), RecentPoints)


def test_back_off_declares_the_passage_when_asked() -> None:
    board = looked_back((0.0, 0.0, 0.0))
    tick_n(BackOff("Back", BackOff.Params(passage=True)), board, 1)
    assert isinstance(board.get(keys.PASSAGE), keys.Passage)
    board2 = Board(time=2.0, odom_pose=(0.0, 0.0, 0.0))
    board2.set(keys.PASSAGE, None)
    tick_n(BackOff("Back"), board2, 1)
    assert board2.get(keys.PASSAGE) is None
