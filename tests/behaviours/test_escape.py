"""Escape-room behaviours on ray-cast scans: IsExitVisible, DriveToExit, FollowCorridor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.escape import (
    EXIT_KEY,
    DriveToExit,
    ExitEstimate,
    FollowCorridor,
    IsExitVisible,
    corridor_view,
    side_clearance,
)
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import ExitParams
from pico_bt.perception.lines import fit_lines
from tests.behaviours.helpers import Board, scan_at, segments, tick_n

ROOM_X = 4.0  # m, the room is [0, ROOM_X] x [0, ROOM_Y]; the exit is in its east wall
ROOM_Y = 3.0  # m
EXIT_LOW = 1.1  # m, y of the exit's right jamb (seen from inside, facing out)
CORRIDOR_END = 6.5  # m, x where the corridor walls end
WIDTH_TOLERANCE = ExitParams().width_tolerance  # m, the detector's slack on the width limits
START = (1.5, 1.2, 0.3)  # a pose inside the room, not at the odometry origin
CENTRE_TOLERANCE = 0.05  # m


def room_with_exit(width: float = 0.8) -> np.ndarray:
    """The room with a ``width`` m exit in its east wall and a corridor beyond it."""
    high = EXIT_LOW + width
    return segments(
        [
            (ROOM_X, EXIT_LOW),
            (ROOM_X, 0.0),
            (0.0, 0.0),
            (0.0, ROOM_Y),
            (ROOM_X, ROOM_Y),
            (ROOM_X, high),
        ],
        [(ROOM_X, EXIT_LOW), (CORRIDOR_END, EXIT_LOW)],
        [(ROOM_X, high), (CORRIDOR_END, high)],
    )


def closed_room() -> np.ndarray:
    return segments([(0.0, 0.0), (ROOM_X, 0.0), (ROOM_X, ROOM_Y), (0.0, ROOM_Y), (0.0, 0.0)])


def look(walls: np.ndarray, pose=START, **params: float) -> tuple[IsExitVisible, Board]:  # noqa: ANN001
    board = Board(time=7.0, odom_pose=pose, walls=walls)
    node = IsExitVisible("Exit in view?", IsExitVisible.Params(**params))
    tick_n(node, board, 1)
    return node, board


# --- IsExitVisible ---------------------------------------------------------------------------


@pytest.mark.parametrize("pose", [START, (1.0, 2.0, -0.4), (2.5, 1.0, 0.8)])
def test_exit_visible_in_the_odometry_frame(pose: tuple[float, float, float]) -> None:
    node, board = look(room_with_exit(0.8), pose)
    assert node.status == Status.SUCCESS
    assert node.feedback_message.startswith("exit 0.8")
    assert "m wide at" in node.feedback_message
    ex: ExitEstimate = board.get(EXIT_KEY)
    assert isinstance(ex, ExitEstimate)
    centre = (ROOM_X, EXIT_LOW + 0.4)
    assert float(np.hypot(*(ex.centre - centre))) < CENTRE_TOLERANCE
    assert ex.width == pytest.approx(0.8, abs=CENTRE_TOLERANCE)
    assert ex.normal == pytest.approx([1.0, 0.0], abs=0.02)  # out through the gap
    jambs = sorted([tuple(ex.first), tuple(ex.second)], key=lambda p: p[1])
    assert jambs[0] == pytest.approx((ROOM_X, EXIT_LOW), abs=CENTRE_TOLERANCE)
    assert jambs[1] == pytest.approx((ROOM_X, EXIT_LOW + 0.8), abs=CENTRE_TOLERANCE)
    assert ex.seen_at == 7.0


def test_no_exit_in_a_closed_room() -> None:
    node, board = look(closed_room())
    assert node.status == Status.FAILURE
    assert node.feedback_message == "no exit in view"
    assert board.get(EXIT_KEY) is None


def test_no_exit_without_scan_or_odometry() -> None:
    board = Board(odom_pose=None)
    node = IsExitVisible("Exit in view?")
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no scan or odometry yet"
    assert board.get(EXIT_KEY) is None


@pytest.mark.parametrize(
    ("width", "status"),
    [
        (0.5 - WIDTH_TOLERANCE - 0.03, Status.FAILURE),
        (0.5 - WIDTH_TOLERANCE + 0.03, Status.SUCCESS),
        (1.5 + WIDTH_TOLERANCE - 0.03, Status.SUCCESS),
        (1.5 + WIDTH_TOLERANCE + 0.03, Status.FAILURE),
    ],
)
def test_exit_width_limits_by_geometry(width: float, status: Status) -> None:
    """Default limits 0.5-1.5 m, with the detector's width tolerance either side."""
    node, board = look(room_with_exit(width))
    assert node.status == status
    if status == Status.SUCCESS:
        assert board.get(EXIT_KEY).width == pytest.approx(width, abs=0.01)
    else:
        assert board.get(EXIT_KEY) is None


@pytest.mark.parametrize(
    ("params", "status"),
    [
        ({"min_width_m": 0.8 + WIDTH_TOLERANCE - 0.02}, Status.SUCCESS),
        ({"min_width_m": 0.8 + WIDTH_TOLERANCE + 0.02}, Status.FAILURE),
        ({"max_width_m": 0.8 - WIDTH_TOLERANCE + 0.02}, Status.SUCCESS),
        ({"max_width_m": 0.8 - WIDTH_TOLERANCE - 0.02}, Status.FAILURE),
    ],
)
def test_exit_width_limits_by_parameters(params: dict[str, float], status: Status) -> None:
    node, _ = look(room_with_exit(0.8), **params)
    assert node.status == status


# --- DriveToExit ------------------------------------------------------------------------------


def test_drive_to_exit_reaches_the_mouth_facing_out() -> None:
    walls = room_with_exit(0.8)
    board = Board(odom_pose=START, walls=walls)
    tick_n(IsExitVisible("Exit in view?"), board, 1)
    assert board.get(EXIT_KEY) is not None

    node = DriveToExit("Drive to the exit mouth")
    ticks = tick_n(node, board, 400, move=True)
    last = ticks[-1]
    assert last.status == Status.SUCCESS
    assert last.feedback.startswith("in front of the exit (")
    assert all(t.status == Status.RUNNING for t in ticks[:-1])
    assert last.command.is_stop

    # the first command heads for the mouth point (robot frame bearing)
    goal = np.array([ROOM_X - 0.2, EXIT_LOW + 0.4])
    x0, y0, a0 = START
    bearing = wrap_angle(math.atan2(goal[1] - y0, goal[0] - x0) - a0)
    first = ticks[0].command
    assert first.vx > 0
    assert math.atan2(first.vy, first.vx) == pytest.approx(bearing, abs=0.02)

    ex: ExitEstimate = board.get(EXIT_KEY)
    assert ex.sightings > 1  # re-detected on the way
    assert board.odom_pose is not None
    x, y, a = board.odom_pose
    estimated_goal = ex.centre - 0.2 * ex.normal
    p = DriveToExit.Params()
    assert math.hypot(x - estimated_goal[0], y - estimated_goal[1]) <= p.reach_m
    assert abs(wrap_angle(a - math.atan2(ex.normal[1], ex.normal[0]))) <= p.reach_yaw_rad
    assert math.hypot(x - goal[0], y - goal[1]) <= p.reach_m + CENTRE_TOLERANCE
    assert abs(a) <= p.reach_yaw_rad + 0.02


def test_drive_to_exit_without_a_scan_reaches_the_given_estimate() -> None:
    """No re-detection possible: the robot goes exactly where the estimate says."""
    board = Board(odom_pose=(0.5, -0.5, 1.0))
    board.set_points(ScanPoints.empty(1000))
    centre, normal = np.array([2.0, 1.0]), np.array([0.0, 1.0])
    board.set(
        EXIT_KEY,
        ExitEstimate(centre - [0.4, 0.0], centre + [0.4, 0.0], centre, normal, 0.8, 0.0),
    )
    params = DriveToExit.Params(offset_m=0.3)
    ticks = tick_n(DriveToExit("Drive", params), board, 400, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose is not None
    x, y, a = board.odom_pose
    assert math.hypot(x - 2.0, y - 0.7) <= params.reach_m
    assert abs(wrap_angle(a - math.pi / 2)) <= params.reach_yaw_rad
    assert board.get(EXIT_KEY).sightings == 1


def test_drive_to_exit_fails_without_an_exit() -> None:
    board = Board(odom_pose=START)
    board.set(keys.COMMAND, Command(0.2))
    [tick] = tick_n(DriveToExit("Drive"), board, 5)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no exit estimate to drive to"
    assert board.get(keys.FAILURE) == keys.FailureReason.EXIT_LOST
    assert tick.command.is_stop


# --- corridor_view and side_clearance -------------------------------------------------------

HALF = 0.4  # m, half the corridor's width


def corridor(
    y_left: float = HALF, y_right: float = -HALF, x0: float = -3.0, x1: float = 6.0
) -> np.ndarray:
    """Two straight walls along x (world frame)."""
    return segments([(x0, y_left), (x1, y_left)], [(x0, y_right), (x1, y_right)])


def test_corridor_view_of_an_offset_rotated_corridor() -> None:
    pts = scan_at((0.0, -0.1, 0.2), corridor())
    view = corridor_view(fit_lines(pts))
    assert view.axis == pytest.approx(-0.2, abs=0.01)
    # distances to the wall lines from (0, -0.1): 0.5 to the left, 0.3 to the right
    assert view.left == pytest.approx(0.5, abs=0.01)
    assert view.right == pytest.approx(0.3, abs=0.01)


def test_corridor_view_without_walls() -> None:
    view = corridor_view(())
    assert (view.axis, view.left, view.right) == (0.0, None, None)


def test_side_clearance() -> None:
    left, right = side_clearance(scan_at((0.0, 0.0, 0.0), corridor(0.3, -0.5)))
    assert left == pytest.approx(0.3, abs=0.005)
    assert right == pytest.approx(0.5, abs=0.005)
    assert side_clearance(ScanPoints.empty()) == (math.inf, math.inf)


# --- FollowCorridor ---------------------------------------------------------------------------


def follow_once(pose: tuple[float, float, float], walls: np.ndarray) -> Command:
    board = Board(odom_pose=pose, walls=walls)
    [tick] = tick_n(FollowCorridor("Follow"), board, 1)
    assert tick.status == Status.RUNNING
    assert tick.feedback.startswith("following the corridor (L ")
    return tick.command


def test_follow_centred_corridor_drives_forward() -> None:
    cmd = follow_once((0.0, 0.0, 0.0), corridor())
    assert cmd.vx > 0.05
    assert abs(cmd.vy) < 0.05 * cmd.vx
    assert abs(cmd.va) < 0.01


@pytest.mark.parametrize("offset", [0.15, -0.15])
def test_follow_off_centre_moves_toward_the_centre(offset: float) -> None:
    cmd = follow_once((0.0, offset, 0.0), corridor())
    assert cmd.vx > 0.0
    assert cmd.vy * offset < 0.0  # toward y = 0
    assert abs(cmd.vy) > 0.2 * cmd.vx
    assert abs(cmd.va) < 0.01


@pytest.mark.parametrize("yaw", [0.2, -0.2])
def test_follow_rotated_corridor_turns_into_alignment(yaw: float) -> None:
    cmd = follow_once((0.0, 0.0, yaw), corridor())
    assert cmd.va * yaw < 0.0  # back toward yaw 0
    assert abs(cmd.va) > 0.1
    assert cmd.vx > 0.0


def tick_with(node: FollowCorridor, board: Board, walls: np.ndarray) -> Status:
    board.set_points(scan_at((0.0, 0.0, 0.0), walls))
    [tick] = tick_n(node, board, 1)
    return tick.status


def test_follow_does_not_succeed_in_open_space_at_the_start() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3))
    open_space = corridor(3.0, -3.0)
    statuses = [tick_with(node, board, open_space) for _ in range(10)]
    assert statuses == [Status.RUNNING] * 10


def test_follow_succeeds_after_out_ticks_outside_once_inside() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3))
    inside = corridor()
    outside = corridor(1.05, -1.05)  # just more than free_m on both sides
    assert tick_with(node, board, inside) == Status.RUNNING
    assert tick_with(node, board, outside) == Status.RUNNING
    assert tick_with(node, board, outside) == Status.RUNNING
    assert tick_with(node, board, outside) == Status.SUCCESS
    assert node.feedback_message.startswith("out of the corridor: 1.")
    assert board.command.is_stop


@pytest.mark.parametrize(("left", "right"), [(1.05, -0.95), (0.95, -1.05)])
def test_follow_needs_more_than_free_m_on_both_sides(left: float, right: float) -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3))
    assert tick_with(node, board, corridor()) == Status.RUNNING
    one_side_open = corridor(left, right)
    statuses = [tick_with(node, board, one_side_open) for _ in range(6)]
    assert statuses == [Status.RUNNING] * 6


def test_follow_out_count_restarts_when_the_walls_come_back() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3))
    inside, outside = corridor(), corridor(1.05, -1.05)
    sequence = [inside, outside, outside, inside, outside, outside]
    assert [tick_with(node, board, w) for w in sequence] == [Status.RUNNING] * 6
    assert tick_with(node, board, outside) == Status.SUCCESS


def test_follow_drives_out_of_a_corridor() -> None:
    """Kinematically along a corridor from an offset, crooked start until out of it."""
    end = 1.0  # m, where the corridor's walls stop
    board = Board(odom_pose=(-2.0, 0.12, 0.15), walls=corridor(x1=end))
    node = FollowCorridor("Follow")
    ticks = tick_n(node, board, 300, move=True)
    assert ticks[-1].status == Status.SUCCESS
    poses = [t.pose for t in ticks if t.pose is not None]
    assert all(t.status == Status.RUNNING for t in ticks if t.pose is not None and t.pose[0] < end)
    assert poses[-1][0] > end  # out of the corridor when it succeeds
    # centred and aligned once it has settled, and never near a wall
    settled = [p for p in poses if -1.0 < p[0] < end - 0.5]
    assert settled
    assert all(abs(p[1]) < 0.03 and abs(p[2]) < 0.05 for p in settled)
    assert all(abs(p[1]) < HALF - ROBOT_RADIUS for p in poses)
