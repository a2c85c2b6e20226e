"""Escape-room behaviours on ray-cast scans: IsExitVisible, IsExitKnown, DriveToExit and
the GiveUpExit recovery."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.escape import (
    EXIT_KEY,
    EXIT_MEMORY_KEY,
    MOUTH_CLEARANCE,
    MOUTH_MIN_OFFSET,
    DriveToExit,
    ExitEstimate,
    ExitMemory,
    GiveUpExit,
    IsExitKnown,
    IsExitVisible,
    mouth_offset,
)
from pico_bt.behaviours.exit_memory import ExitRecord
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import ExitParams
from pico_bt.perception.openings import DepthVerdict
from tests.behaviours.helpers import Board, segments, tick_n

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


# --- candidates: depth, memory, knowing -------------------------------------------------------

RECESS = (2.6, 3.4, 0.4)  # x from, x to, depth (m): a recess in the north wall, as beside a cabinet


def room_with_recess(exit_width: float = 0.8) -> np.ndarray:
    """The room with its exit, and a 0.8 m recess 0.4 m deep in its north wall."""
    a, b, d = RECESS
    high = EXIT_LOW + exit_width
    return segments(
        [
            (ROOM_X, EXIT_LOW),
            (ROOM_X, 0.0),
            (0.0, 0.0),
            (0.0, ROOM_Y),
            (a, ROOM_Y),
            (a, ROOM_Y + d),
            (b, ROOM_Y + d),
            (b, ROOM_Y),
            (ROOM_X, ROOM_Y),
            (ROOM_X, high),
        ],
        [(ROOM_X, EXIT_LOW), (CORRIDOR_END, EXIT_LOW)],
        [(ROOM_X, high), (CORRIDOR_END, high)],
    )


def recess_only() -> np.ndarray:
    """A closed room with the recess: a gap in the wall lines that leads nowhere."""
    a, b, d = RECESS
    return segments(
        [(0.0, 0.0), (ROOM_X, 0.0), (ROOM_X, ROOM_Y), (b, ROOM_Y), (b, ROOM_Y + d),
         (a, ROOM_Y + d), (a, ROOM_Y), (0.0, ROOM_Y), (0.0, 0.0)]
    )  # fmt: skip


FACING_RECESS = (3.0, 1.6, math.pi / 2)  # in front of the recess, square to it
EXIT_CENTRE = (ROOM_X, EXIT_LOW + 0.4)


def test_a_deep_exit_comes_before_a_nearer_gap_that_cannot_be_told_yet() -> None:
    node, board = look(room_with_recess(), (1.2, 2.2, 0.5))
    assert node.status == Status.SUCCESS
    ex: ExitEstimate = board.get(EXIT_KEY)
    assert float(np.hypot(*(ex.centre - EXIT_CENTRE))) < CENTRE_TOLERANCE
    assert ex.verdict is DepthVerdict.DEEP and ex.depth > 2.0
    assert node.feedback_message.endswith("m beyond)") and "deep" in node.feedback_message


def test_a_recess_seen_face_on_is_passed_over() -> None:
    node, board = look(recess_only(), FACING_RECESS)
    assert node.status == Status.FAILURE
    assert node.feedback_message == "no exit in view (passed over: a recess)"
    assert board.get(EXIT_KEY) is None


def test_a_given_up_exit_is_passed_over() -> None:
    board = Board(time=7.0, odom_pose=START, walls=room_with_exit(0.8))
    memory = ExitMemory((ExitRecord(EXIT_CENTRE, 3, True, keys.FailureReason.SETPOINT_BLOCKED),))
    board.set(EXIT_MEMORY_KEY, memory)
    node = IsExitVisible("Exit in view?")
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.FAILURE
    assert tick.feedback == "no exit in view (passed over: given up)"


def test_an_exit_that_failed_but_was_not_given_up_is_still_seen() -> None:
    board = Board(time=7.0, odom_pose=START, walls=room_with_exit(0.8))
    memory = ExitMemory((ExitRecord(EXIT_CENTRE, 2, False, keys.FailureReason.SETPOINT_BLOCKED),))
    board.set(EXIT_MEMORY_KEY, memory)
    [tick] = tick_n(IsExitVisible("Exit in view?"), board, 1)
    assert tick.status == Status.SUCCESS


def estimate_at(
    centre: tuple[float, float], verdict: DepthVerdict = DepthVerdict.UNKNOWN
) -> ExitEstimate:
    c = np.asarray(centre, dtype=float)
    return ExitEstimate(
        c - [0.0, 0.4], c + [0.0, 0.4], c, np.array([1.0, 0.0]), 0.8, 0.0, verdict=verdict
    )


def test_is_exit_known() -> None:
    board = Board()
    node = IsExitKnown("Exit known?")
    [tick] = tick_n(node, board, 1)
    assert (tick.status, tick.feedback) == (Status.FAILURE, "no exit known")
    board.set(EXIT_KEY, estimate_at(EXIT_CENTRE))
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.SUCCESS
    assert tick.feedback == "exit known (unknown, 1 sightings)"
    board.set(
        EXIT_MEMORY_KEY,
        ExitMemory((ExitRecord(EXIT_CENTRE, 1, True, keys.FailureReason.DEAD_END),)),
    )
    [tick] = tick_n(node, board, 1)
    assert (tick.status, tick.feedback) == (Status.FAILURE, "the known exit was given up")


# --- DriveToExit: a gap that leads nowhere, the way around a block, the passage ---------------


def test_drive_to_a_recess_fails_not_an_exit_once_in_front_of_it() -> None:
    """Seen from in front, the recess's back wall 0.4 m behind its jambs closes its centre
    line: not an exit, whatever the oblique sightings said."""
    walls = recess_only()
    board = Board(odom_pose=(1.2, 1.0, 0.8), walls=walls)
    a, b, _ = RECESS
    centre = np.array([(a + b) / 2, ROOM_Y])
    board.set(
        EXIT_KEY,
        ExitEstimate(
            centre - [0.4, 0.0], centre + [0.4, 0.0], centre, np.array([0.0, 1.0]), 0.8, 0.0
        ),
    )
    ticks = tick_n(DriveToExit("Drive", DriveToExit.Params(offset_m=0.5)), board, 400, move=True)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NOT_AN_EXIT
    assert ticks[-1].feedback.startswith("not an exit")
    assert board.odom_pose is not None and board.odom_pose[1] < ROOM_Y - 0.4  # never went in


def test_drive_to_exit_goes_around_a_block_in_the_straight_way() -> None:
    block_centre = np.array([2.7, 1.45])  # on the line from START to the mouth point
    h = 0.1
    block = segments(
        [tuple(block_centre + [-h, -h]), tuple(block_centre + [h, -h]), tuple(block_centre + [h, h]),
         tuple(block_centre + [-h, h]), tuple(block_centre + [-h, -h])]
    )  # fmt: skip
    board = Board(odom_pose=START, walls=room_with_exit(0.8))
    tick_n(IsExitVisible("Exit in view?"), board, 1)  # the exit, seen before the block stood
    board.walls = np.vstack([room_with_exit(0.8), block])
    ticks = tick_n(DriveToExit("Drive", DriveToExit.Params(offset_m=0.5)), board, 600, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert any("around an obstacle" in t.feedback for t in ticks)

    def gap(p: tuple[float, float, float]) -> float:  # from the disc's edge to the block
        d = np.maximum(np.abs(np.array(p[:2]) - block_centre) - h, 0.0)
        return float(np.hypot(*d)) - ROBOT_RADIUS

    assert min(gap(t.pose) for t in ticks if t.pose) > 0.1


def test_drive_to_exit_declares_the_passage_near_the_mouth() -> None:
    board = Board(time=3.0, odom_pose=START, walls=room_with_exit(0.8))
    tick_n(IsExitVisible("Exit in view?"), board, 1)
    ticks = tick_n(DriveToExit("Drive", DriveToExit.Params(offset_m=0.5)), board, 400, move=True)
    assert ticks[-1].status == Status.SUCCESS
    passage = board.get(keys.PASSAGE)
    assert isinstance(passage, keys.Passage)
    assert passage.until_s > ticks[-1].time  # still held when the corridor drive takes over


def test_drive_to_exit_stuck_fails_blocked() -> None:
    board = Board(odom_pose=START, walls=room_with_exit(0.8))
    tick_n(IsExitVisible("Exit in view?"), board, 1)
    ticks = tick_n(DriveToExit("Drive"), board, 100)  # the board does not move
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback == "blocked on the way to the exit"
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED


# --- GiveUpExit ------------------------------------------------------------------------------


def give_up(board: Board, reason: keys.FailureReason, **params: Any) -> tuple[Status, str]:
    board.set(keys.FAILURE, reason)
    [tick] = tick_n(GiveUpExit("Give up", GiveUpExit.Params(**params)), board, 1)
    return tick.status, tick.feedback


def test_give_up_counts_blocks_and_gives_up_after_max_failures() -> None:
    board = Board()
    board.set(EXIT_KEY, estimate_at(EXIT_CENTRE))
    for k in (1, 2):
        status, feedback = give_up(board, keys.FailureReason.SETPOINT_BLOCKED, max_failures=3)
        assert status == Status.SUCCESS
        assert feedback == f"exit failed {k} of 3 times (setpoint_blocked)"
        assert board.get(EXIT_KEY) is not None
    status, feedback = give_up(board, keys.FailureReason.SETPOINT_BLOCKED, max_failures=3)
    assert feedback == "gave the exit up (setpoint_blocked, after 3 failed tries)"
    assert board.get(EXIT_KEY) is None
    memory: ExitMemory = board.get(EXIT_MEMORY_KEY)
    assert len(memory.records) == 1 and memory.given_up(np.asarray(EXIT_CENTRE))


def test_give_up_a_gap_that_is_no_exit_at_once() -> None:
    board = Board()
    board.set(EXIT_KEY, estimate_at(EXIT_CENTRE))
    _, feedback = give_up(board, keys.FailureReason.NOT_AN_EXIT)
    assert feedback == "gave the exit up (not_an_exit, after 1 failed tries)"
    assert board.get(EXIT_KEY) is None


@pytest.mark.parametrize(
    ("verdict", "given_up"), [(DepthVerdict.DEEP, False), (DepthVerdict.UNKNOWN, True)]
)
def test_a_dead_end_gives_up_a_deep_exit_only_after_max_failures(
    verdict: DepthVerdict, given_up: bool
) -> None:
    """Its beams were seen to reach far beyond it: a dead end met there may be a jamb met
    off-centre, so it is counted; a gap never seen deep is given up at once."""
    board = Board()
    board.set(EXIT_KEY, estimate_at(EXIT_CENTRE, verdict))
    give_up(board, keys.FailureReason.DEAD_END)
    assert (board.get(EXIT_KEY) is None) == given_up


def test_give_up_nearby_sightings_are_the_same_exit() -> None:
    board = Board()
    board.set(EXIT_KEY, estimate_at(EXIT_CENTRE))
    give_up(board, keys.FailureReason.SETPOINT_BLOCKED)
    board.set(EXIT_KEY, estimate_at((EXIT_CENTRE[0] + 0.2, EXIT_CENTRE[1] + 0.1)))  # drifted a bit
    _, feedback = give_up(board, keys.FailureReason.SETPOINT_BLOCKED)
    assert feedback.startswith("exit failed 2 of 3 times")
    board.set(EXIT_KEY, estimate_at((EXIT_CENTRE[0], EXIT_CENTRE[1] + 1.0)))  # another gap
    _, feedback = give_up(board, keys.FailureReason.SETPOINT_BLOCKED)
    assert feedback.startswith("exit failed 1 of 3 times")


def test_give_up_without_an_exit_fails() -> None:
    board = Board()
    assert give_up(board, keys.FailureReason.SETPOINT_BLOCKED) == (
        Status.FAILURE,
        "no exit to give up",
    )


def test_drive_to_a_gap_beside_a_free_standing_wall_fails_no_corridor() -> None:
    """A 1 m piece of wall standing free in a 4 x 5 m room: the 0.8 m between its end and
    an imagined jamb leads 3 m on, but into the open room, not into a corridor."""
    room = segments([(0.0, 0.0), (4.0, 0.0), (4.0, 5.0), (0.0, 5.0), (0.0, 0.0)])
    piece = segments([(1.0, 2.0), (2.0, 2.0)])
    board = Board(odom_pose=(2.4, 0.8, math.pi / 2), walls=np.vstack([room, piece]))
    centre = np.array([2.4, 2.0])
    board.set(
        EXIT_KEY,
        ExitEstimate(
            centre - [0.4, 0.0], centre + [0.4, 0.0], centre, np.array([0.0, 1.0]), 0.8, 0.0
        ),
    )
    ticks = tick_n(
        DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, detour=False)), board, 300, move=True
    )
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback.startswith("not an exit: no corridor behind the gap")
    assert board.get(keys.FAILURE) == keys.FailureReason.NOT_AN_EXIT


def test_drive_to_a_gap_between_a_small_block_and_a_wall_fails_no_corridor() -> None:
    """A 0.14 m block 1 m from the east wall of a 4 x 5 m room (course seed 1115 drew one so):
    the gap between them leads 3 m on along the wall, the wall runs on beside it, and the
    block's side passes for the start of a wall on the other; no corridor is there."""
    room = segments([(0.0, 0.0), (4.0, 0.0), (4.0, 5.0), (0.0, 5.0), (0.0, 0.0)])
    block = segments([(2.86, 2.0), (3.0, 2.0), (3.0, 2.14), (2.86, 2.14), (2.86, 2.0)])
    board = Board(odom_pose=(3.5, 0.8, math.pi / 2), walls=np.vstack([room, block]))
    centre = np.array([3.5, 2.0])
    board.set(
        EXIT_KEY,
        ExitEstimate(
            centre - [0.5, 0.0], centre + [0.5, 0.0], centre, np.array([0.0, 1.0]), 1.0, 0.0
        ),
    )
    ticks = tick_n(
        DriveToExit("Drive", DriveToExit.Params(offset_m=0.5, detour=False)), board, 300, move=True
    )
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback.startswith("not an exit: no corridor behind the gap (0 / ")
    assert board.get(keys.FAILURE) == keys.FailureReason.NOT_AN_EXIT


# --- DriveToExit: the mouth point slides toward the mouth when clutter crowds it -------------

FLUSH_WIDTH = 0.86  # m: an exit flush with the south wall, its corridor going on east


def room_with_a_cabinet_before_a_flush_exit() -> tuple[np.ndarray, tuple[float, float]]:
    """The exit in the east wall from y 0 to FLUSH_WIDTH, flush with the south wall, and a
    0.5 x 0.56 m cabinet on the south wall 0.68 m before the mouth (as course seed 1003
    drew it): 0.5 m before the exit's centre the disc would overlap the cabinet."""
    w = FLUSH_WIDTH
    cab_x = (ROOM_X - 0.68 - 0.5, ROOM_X - 0.68)
    walls = segments(
        [(CORRIDOR_END, 0.0), (0.0, 0.0), (0.0, ROOM_Y), (ROOM_X, ROOM_Y), (ROOM_X, w)],
        [(ROOM_X, w), (CORRIDOR_END, w)],
        [(cab_x[0], 0.0), (cab_x[0], 0.56), (cab_x[1], 0.56), (cab_x[1], 0.0)],
    )
    return walls, cab_x


def test_mouth_offset_slides_toward_the_mouth_until_the_disc_fits() -> None:
    centre, normal = np.array([1.0, 0.0]), np.array([1.0, 0.0])
    cabinet_face = np.array([[0.35, y] for y in np.linspace(-0.2, 0.2, 9)])  # 0.65 m before
    offset = mouth_offset(cabinet_face, centre, normal, 0.86, 0.5)
    assert offset == pytest.approx(0.35)  # 0.30 m from the face: the disc keeps 0.1 m
    clearance = 0.65 - offset - ROBOT_RADIUS
    assert clearance >= MOUTH_CLEARANCE
    assert mouth_offset(cabinet_face + [-0.5, 0.0], centre, normal, 0.86, 0.5) == 0.5  # room
    assert mouth_offset(np.zeros((0, 2)), centre, normal, 0.86, 0.5) == 0.5
    # the side walls of a 0.5 m exit flush with a wall are 0.25 m off the axis: they fit
    side = np.array([[x, y] for x in np.linspace(0.0, 1.5, 31) for y in (-0.25, 0.25)])
    assert mouth_offset(side, centre, normal, 0.5, 0.5) == 0.5
    # nowhere on the way fits: unchanged
    blocked = np.array([[x, 0.0] for x in np.linspace(0.0, 0.8, 17)])
    assert mouth_offset(blocked, centre, normal, 0.86, 0.5) == 0.5
    assert MOUTH_MIN_OFFSET < 0.5


def test_drive_to_exit_stops_short_of_a_cabinet_crowding_the_mouth_point() -> None:
    walls, (cab_lo, cab_hi) = room_with_a_cabinet_before_a_flush_exit()
    board = Board(odom_pose=(2.6, 1.6, -0.5), walls=walls)
    [seen] = tick_n(IsExitVisible("Exit in view?"), board, 1)
    assert seen.status == Status.SUCCESS
    ticks = tick_n(DriveToExit("Drive", DriveToExit.Params(offset_m=0.5)), board, 600, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback

    def gap(p: tuple[float, float, float]) -> float:  # from the disc's edge to the cabinet
        dx = max(cab_lo - p[0], 0.0, p[0] - cab_hi)
        dy = max(p[1] - 0.56, 0.0)
        return float(np.hypot(dx, dy)) - ROBOT_RADIUS

    assert min(gap(t.pose) for t in ticks if t.pose) > 0.05
    end = ticks[-1].pose
    assert end is not None and ROOM_X - 0.5 < end[0] < ROOM_X - MOUTH_MIN_OFFSET + 0.07


def test_a_gap_of_another_width_beside_the_exit_does_not_vote_on_it() -> None:
    """An exit 0.5 m wide is known where the scan shows a 0.8 m gap (the recess) face on and
    shallow: a gap that much wider is another one beside the exit (course seed 3049: the exit
    and the stub to the room's corner seen as one), so it does not make the exit a recess;
    the same gap as wide as the estimate does."""
    a, b, _ = RECESS
    centre = np.array([(a + b) / 2, ROOM_Y])

    def drive(width: float) -> list[Any]:
        board = Board(odom_pose=FACING_RECESS, walls=recess_only())
        half = np.array([width / 2, 0.0])
        est = ExitEstimate(centre - half, centre + half, centre, np.array([0.0, 1.0]), width, 0.0)
        board.set(EXIT_KEY, est)
        return tick_n(DriveToExit("Drive", DriveToExit.Params(offset_m=0.5)), board, 4)

    assert all(t.status == Status.RUNNING for t in drive(0.5))
    ticks = drive(0.8)
    assert ticks[-1].status == Status.FAILURE
    assert ticks[-1].feedback.startswith("not an exit: seen face on")


def test_a_gap_seen_open_face_on_more_often_than_shallow_is_not_refused_yet() -> None:
    """Three face-on sightings saw the corridor behind the gap (``open``); shallow views as
    many as those (a stub on the corridor's wall cutting the view short, course seed 3049)
    do not refuse it; one more than those does."""
    a, b, _ = RECESS
    centre = np.array([(a + b) / 2, ROOM_Y])
    board = Board(odom_pose=FACING_RECESS, walls=recess_only())
    half = np.array([0.4, 0.0])
    board.set(
        EXIT_KEY,
        ExitEstimate(
            centre - half, centre + half, centre, np.array([0.0, 1.0]), 0.8, 0.0, 4, open=3
        ),
    )
    node = DriveToExit("Drive", DriveToExit.Params(offset_m=0.5))
    ticks = tick_n(node, board, 4)
    assert [t.status for t in ticks] == [Status.RUNNING] * 3 + [Status.FAILURE]
    assert ticks[-1].feedback.startswith("not an exit: seen face on")
    est: ExitEstimate = board.get(EXIT_KEY)
    assert (est.shallow, est.open) == (4, 3)


def _sighting_at(x: float, y: float, width: float = 0.7) -> tuple[Any, Any]:
    """An exit seen with its centre at (x, y) in the robot frame (facing +x at the origin),
    normal +x: the sighting and its estimate in the odometry frame (odometry at the origin)."""
    from pico_bt.behaviours.escape import Sighting, exit_in_odom
    from pico_bt.core.io import OdometryData
    from pico_bt.perception.exits import Exit, ScanDirection

    c = np.array([x, y])
    half = np.array([0.0, width / 2])
    ex = Exit(
        c + half, c - half, c, width, np.array([1.0, 0.0]), 0.0,
        ScanDirection.RIGHT_TO_LEFT, (0, 1), 0.0, 0.0, 20, 20, 0,
    )  # fmt: skip
    s = Sighting(ex, 5.0, DepthVerdict.DEEP)
    return s, exit_in_odom(ex, OdometryData(0.0, 0.0, 0.0, 0.0), 0.0)


def test_near_sightings_outweigh_many_far_ones() -> None:
    """Course seed 1392: 49 sightings from 4-6 m held the estimate 0.25 m beside the exit the
    near ones saw; with every sighting counting the same, 5 near ones moved it 2.5 cm and the
    gap was judged no exit from in front of its jamb. Weighted by range, they move it most of
    the way; the order of equally far sightings does not matter."""
    from pico_bt.behaviours.escape import merge_sighting

    far, est = _sighting_at(6.0, 0.25)
    for k in range(48):
        s, seen = _sighting_at(6.0 - k * 0.04, 0.25)
        est = merge_sighting(est, seen, s, 0.1 * k)
    assert est.sightings == 49 and abs(est.centre[1] - 0.25) < 1e-9
    for k in range(5):
        s, seen = _sighting_at(0.6, 0.0)
        est = merge_sighting(est, seen, s, 5.0 + 0.1 * k)
    assert est.sightings == 54 and est.verdict is DepthVerdict.DEEP
    assert abs(est.centre[1]) < 0.05  # within 5 cm of the near sightings (equal weights: 0.23 m)
    a, b = _sighting_at(2.0, 0.1), _sighting_at(2.0, -0.1)
    one = merge_sighting(merge_sighting(est, a[1], a[0], 6.0), b[1], b[0], 6.1)
    two = merge_sighting(merge_sighting(est, b[1], b[0], 6.0), a[1], a[0], 6.1)
    assert np.allclose(one.centre, two.centre) and one.weight == pytest.approx(two.weight)
