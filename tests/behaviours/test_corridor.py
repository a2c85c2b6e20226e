"""Following the exit corridor out (behaviours/corridor.py) on ray-cast scans: the corridor
view, side clearance and FollowCorridor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.corridor import FollowCorridor, corridor_view, side_clearance
from pico_bt.behaviours.motion import PASSAGE_CLEARANCE, PASSAGE_HOLD, STALL_TIME
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.lines import fit_lines
from tests.behaviours.helpers import BEAM_ANGLES, Board, scan_at, scan_of_ranges, segments, tick_n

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


def stray_returns_beside(far: float = 3.0, near: float = 0.45) -> ScanPoints:
    """Everything ``far`` away but one stray beam on each side ``near`` (a spurious return)."""
    ranges = np.full(len(BEAM_ANGLES), far)
    for side in (1.0, -1.0):
        ranges[int(np.argmin(np.abs(BEAM_ANGLES - side * math.pi / 2)))] = near
    return scan_of_ranges(ranges)


def test_side_clearance_ignores_a_stray_return() -> None:
    left, right = side_clearance(stray_returns_beside())
    assert left == pytest.approx(3.0, abs=0.02) and right == pytest.approx(3.0, abs=0.02)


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


# (the out-of-corridor logic on a board that does not move: min_length_m=0 lets it count)


def tick_with(node: FollowCorridor, board: Board, walls: np.ndarray) -> Status:
    board.set_points(scan_at((0.0, 0.0, 0.0), walls))
    [tick] = tick_n(node, board, 1)
    return tick.status


def test_follow_does_not_succeed_in_open_space_at_the_start() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor(
        "Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3, min_length_m=0.0)
    )
    open_space = corridor(3.0, -3.0)
    statuses = [tick_with(node, board, open_space) for _ in range(10)]
    assert statuses == [Status.RUNNING] * 10


def test_follow_succeeds_after_out_ticks_outside_once_inside() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor(
        "Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3, min_length_m=0.0)
    )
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
    node = FollowCorridor(
        "Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3, min_length_m=0.0)
    )
    assert tick_with(node, board, corridor()) == Status.RUNNING
    one_side_open = corridor(left, right)
    statuses = [tick_with(node, board, one_side_open) for _ in range(6)]
    assert statuses == [Status.RUNNING] * 6


def test_follow_out_count_restarts_when_the_walls_come_back() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor(
        "Follow", FollowCorridor.Params(free_m=1.0, out_ticks=3, min_length_m=0.0)
    )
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


# --- what FollowCorridor notices when the way is not one -------------------------------------


def test_follow_out_of_a_corridor_too_soon_is_a_dead_end() -> None:
    """The walls closed in and opened again before min_length_m of driving: a recess, not
    the exit corridor (those are more than 3 m long)."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(out_ticks=3, min_length_m=2.0))
    inside, outside = corridor(), corridor(1.05, -1.05)
    assert tick_with(node, board, inside) == Status.RUNNING
    statuses = [tick_with(node, board, outside) for _ in range(3)]
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.FAILURE]
    assert node.feedback_message == "the corridor ended after 0.0 m: not the way out"
    assert board.get(keys.FAILURE) == keys.FailureReason.DEAD_END


def test_follow_a_way_with_walls_on_both_sides_only_in_stretches_is_a_dead_end() -> None:
    """Walls on both sides for 0.5 m, one side open for 2 m (the space between a wall and
    a cabinet beside it, then past it), walls on both sides again for 0.5 m, then open: the
    longest stretch walled in on both sides all along is 0.5 m, short of ``min_length_m``,
    however far it drove since the walls first closed in."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(out_ticks=3, min_length_m=2.0))
    inside, one_side, outside = corridor(), corridor(1.5, -HALF), corridor(1.05, -1.05)
    x = 0.0
    stretches = [(inside, 5), (one_side, 20), (inside, 5)]
    for walls, ticks in stretches:
        for _ in range(ticks + 1):
            board.odom_pose = (x, 0.0, 0.0)
            assert tick_with(node, board, walls) == Status.RUNNING
            x += 0.1
        x -= 0.1  # the stretches meet: the last tick of one is the first of the next
    statuses = [tick_with(node, board, outside) for _ in range(3)]
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.FAILURE]
    assert node.feedback_message == "the corridor ended after 0.5 m: not the way out"
    assert board.get(keys.FAILURE) == keys.FailureReason.DEAD_END


def test_follow_stray_returns_at_the_start_are_no_corridor() -> None:
    """At the mouth point, still in the room, one scan with a stray return on each side
    (course seed 1115 under the realistic profile): no corridor was entered, so open space
    after it is no dead end."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(out_ticks=3, min_length_m=2.0))
    board.set_points(stray_returns_beside())
    assert tick_n(node, board, 1)[-1].status == Status.RUNNING
    assert [tick_with(node, board, corridor(3.0, -3.0)) for _ in range(5)] == [Status.RUNNING] * 5


def test_follow_a_wall_across_the_corridor_is_a_dead_end() -> None:
    end = segments([(0.5, -HALF), (0.5, HALF)])  # 0.5 m ahead, across the whole corridor
    walls = np.vstack([corridor(), end])
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=walls)
    params = FollowCorridor.Params(dead_end_m=0.35, dead_end_s=1.0)
    ticks = tick_n(FollowCorridor("Follow", params), board, 30)  # the board does not move
    assert [t.status for t in ticks[:-1]] == [Status.RUNNING] * (len(ticks) - 1)
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback.startswith("the way ahead is closed 0.30 m on")
    assert board.get(keys.FAILURE) == keys.FailureReason.DEAD_END
    assert params.dead_end_s - 1e-9 <= ticks[-1].time <= params.dead_end_s + 0.1 + 1e-9


def test_follow_a_jamb_met_off_centre_is_no_dead_end() -> None:
    """A stub of wall ahead on one side only (a jamb met off-centre) leaves the corridor's
    centre line free: no dead end, and the robot keeps moving."""
    stub = segments([(0.5, -HALF), (0.5, -0.15)])
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=np.vstack([corridor(), stub]))
    params = FollowCorridor.Params(dead_end_m=0.35, dead_end_s=1.0)
    ticks = tick_n(FollowCorridor("Follow", params), board, 15)
    assert all(t.status == Status.RUNNING for t in ticks)


def test_follow_stuck_fails_blocked_after_the_stall_time() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=corridor())  # the odometry never moves
    ticks = tick_n(FollowCorridor("Follow"), board, 100)
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback == "no way forward in the corridor"
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert STALL_TIME < ticks[-1].time <= STALL_TIME + 0.2


def test_follow_declares_the_passage_every_tick() -> None:
    board = Board(time=5.0, odom_pose=(0.0, 0.0, 0.0), walls=corridor())
    tick_n(FollowCorridor("Follow"), board, 1)
    passage = board.get(keys.PASSAGE)
    assert isinstance(passage, keys.Passage)
    assert passage.clearance_m == PASSAGE_CLEARANCE
    assert 5.0 < passage.until_s <= 5.0 + PASSAGE_HOLD


def drive_centred_then_beside(
    node: FollowCorridor, board: Board, beside: np.ndarray
) -> list[Status]:
    """1 m along a 1.47 m corridor on its centre line, then 1.5 m with ``beside``'s walls
    (pushed aside, or another space), all RUNNING; the statuses of 3 ticks out in the open."""
    x = 0.0
    for walls, ticks in [(corridor(0.735, -0.735), 10), (beside, 15)]:
        for _ in range(ticks + 1):
            board.odom_pose = (x, 0.0, 0.0)
            assert tick_with(node, board, walls) == Status.RUNNING
            x += 0.1
        x -= 0.1
    return [tick_with(node, board, corridor(3.0, -3.0)) for _ in range(3)]


def test_follow_pushed_off_the_centre_of_a_wide_corridor_stays_in_it() -> None:
    """A corridor 1.47 m wide (generated escape room 47 under moving_object): 1 m driven
    centred, then a box crossing it pushes the robot 0.5 m aside, one wall now beyond free_m,
    for 1.5 m more, then out. The walls beside it lie as far apart as when both were within
    free_m: it is the same corridor, 2.5 m long, the way out (before: it read as 1 m, a dead
    end, and the exit was given up)."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(out_ticks=3, min_length_m=2.0))
    statuses = drive_centred_then_beside(node, board, corridor(1.235, -0.235))
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.SUCCESS], node.feedback_message
    assert node.feedback_message.startswith("out of the corridor")


def test_follow_a_wider_space_beside_a_wall_after_a_corridor_is_no_corridor() -> None:
    """Off the centre line the robot stays in the corridor only while the walls beside it
    lie as far apart as when walled in: 0.3 m wider is another space."""
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    node = FollowCorridor("Follow", FollowCorridor.Params(out_ticks=3, min_length_m=2.0))
    statuses = drive_centred_then_beside(node, board, corridor(1.535, -0.235))
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.FAILURE]
    assert node.feedback_message == "the corridor ended after 1.0 m: not the way out"
