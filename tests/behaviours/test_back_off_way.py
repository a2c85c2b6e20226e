"""BackOff reverses only where a remembered scan saw the way free (course rooms 1524, 1541:
a jamb or a block the robot had turned its back on for longer than the memory's 5 s)."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.motion import (
    RECENT_SCANS,
    BackOff,
    RecentPoints,
    TurnBy,
    step_way,
)
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, OdometryData
from tests.behaviours.helpers import DT, Board, scan_at, segments, tick_n

# A room 4 m square; a jamb (a short wall piece) standing behind-left of the robot's place,
# 0.3 m back and 0.08 m to the side of its centre line: in the way straight back.
ROOM = segments([(-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0), (-2.0, -2.0)])
JAMB = segments([(-0.3, 0.08), (-0.6, 0.08), (-0.6, 0.6), (-0.3, 0.6), (-0.3, 0.08)])


def distance_to_jamb(pose: tuple[float, float, float] | None) -> float:
    """The centre's distance to the jamb's outline, m."""
    assert pose is not None
    p = np.array(pose[:2])
    best = math.inf
    for x0, y0, x1, y1 in JAMB:
        a, b = np.array([x0, y0]), np.array([x1, y1])
        t = float(np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0))
        best = min(best, float(np.hypot(*(p - a - t * (b - a)))))
    return best


def test_back_off_does_not_reverse_into_a_jamb_it_no_longer_remembers() -> None:
    """Seen while facing it, then the robot stood with its back to the jamb for longer than
    ``/recent_points`` keeps a scan: the old BackOff reversed blind along its heading into
    it. Now the way back is not known free: it steps aside in view, clear of it."""
    walls = np.vstack([ROOM, JAMB])
    board = Board(odom_pose=(0.0, 0.0, math.pi), walls=walls)
    look = TurnBy("Look", TurnBy.Params(angle_deg=0.0))
    tick_n(look, board, 1)  # facing the jamb: remembered
    board.odom_pose = (0.0, 0.0, 0.0)
    for _ in range(RECENT_SCANS + 5):  # standing with its back to it: forgotten
        tick_n(TurnBy("Stand", TurnBy.Params(angle_deg=0.0)), board, 1)
    node = BackOff("Back", BackOff.Params(distance_m=0.3))
    ticks = tick_n(node, board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert min(distance_to_jamb(t.pose) for t in ticks) > ROBOT_RADIUS
    assert distance_to_jamb(board.odom_pose) > ROBOT_RADIUS
    assert not any(t.command.blind_reverse for t in ticks)  # in view all the way


def test_back_off_fails_at_once_where_no_way_is_known_free() -> None:
    """In a dead end 0.5 m wide, its back to the unseen way in: nothing behind or aside is
    known free, so it fails at once (SETPOINT_BLOCKED) instead of reversing blind."""
    dead_end = segments([(-3.0, 0.25), (0.35, 0.25), (0.35, -0.25), (-3.0, -0.25)])
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=dead_end)
    ticks = tick_n(BackOff("Back", BackOff.Params(distance_m=0.3)), board, 10, move=True)
    assert len(ticks) == 1 and ticks[0].status == Status.FAILURE
    assert ticks[0].feedback == "no way back or aside known free"
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert ticks[0].command.is_stop


def test_back_off_reverses_down_a_dead_end_it_drove_into() -> None:
    """The same dead end driven into over the last 5 s: the way back was seen free, and it
    reverses straight back blind."""
    dead_end = segments([(-3.0, 0.25), (0.35, 0.25), (0.35, -0.25), (-3.0, -0.25)])
    board = Board(odom_pose=(-1.0, 0.0, 0.0), walls=dead_end)
    look = TurnBy("Look", TurnBy.Params(angle_deg=0.0))
    for k in range(10):  # driving in, 0.1 m a scan
        board.odom_pose = (-1.0 + 0.1 * k, 0.0, 0.0)
        tick_n(look, board, 1)
    ticks = tick_n(BackOff("Back", BackOff.Params(distance_m=0.3)), board, 100, move=True)
    assert ticks[-1].status == Status.SUCCESS and ticks[-1].feedback.startswith("backed off")
    assert all(t.command.blind_reverse for t in ticks[1:-1])
    assert board.odom_pose is not None and board.odom_pose[0] < -0.1 - 0.25


def test_seen_free_is_what_a_beam_passed() -> None:
    """Before a wall: free; beyond it, behind the robot (outside the cone) or never seen: not."""
    wall = segments([(1.0, -2.0), (1.0, 2.0)])
    memory = RecentPoints()
    odom = OdometryData(0.0, 0.0, 0.0, 0.0)
    memory.add(scan_at((0.0, 0.0, 0.0), wall, timestamp=0.0), odom)
    query = np.array([[0.5, 0.0], [0.98, 0.0], [1.5, 0.0], [-0.5, 0.0], [0.3, 0.3]])
    assert memory.seen_free(odom, query).tolist() == [True, False, False, False, True]
    # seen from a pose turned round, the same places in its frame
    turned = OdometryData(0.0, 0.0, math.pi, DT)
    assert memory.seen_free(turned, -query).tolist() == [True, False, False, False, True]
    assert not RecentPoints().seen_free(odom, query).any()


def test_step_way_is_the_swept_band_beyond_the_disc() -> None:
    way = step_way(np.array([-1.0, 0.0]), 0.3)
    assert len(way) > 0
    assert (np.hypot(way[:, 0], way[:, 1]) > ROBOT_RADIUS).all()
    assert way[:, 0].min() >= -0.3 - ROBOT_RADIUS - 1e-9 and way[:, 0].max() <= ROBOT_RADIUS
    assert np.abs(way[:, 1]).max() < ROBOT_RADIUS
