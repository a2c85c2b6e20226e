"""FollowCorridor's giving way takes the one reverse step BackOff takes (``motion.BackStep``):
straight back blind only where a remembered scan saw the way free (the review of issue 9:
the give-way reversed blind along its heading whatever it had seen)."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.corridor import FollowCorridor
from pico_bt.behaviours.motion import RECENT_POINTS_KEY, RecentPoints
from pico_bt.core.io import ROBOT_RADIUS, Command
from tests.behaviours.helpers import DT, Board, tick_n
from tests.behaviours.test_corridor import corridor
from tests.behaviours.test_corridor_give_way import (
    BOX_X,
    END,
    SIDE,
    SPEED,
    STOP_AT,
    WAITS_WITHIN,
    box,
)


def give_way_with(forget: bool, steps: int = 120) -> tuple[FollowCorridor, list[Command]]:
    """The box steps across in front of the robot and waits; with ``forget``, from when the
    box steps out the robot remembers only the scan of the tick (a fresh ``/recent_points``
    each tick: as after more than the memory's 5 s facing ahead, the way behind unseen).
    The node and the commands of its giving way."""
    board = Board(odom_pose=(-2.0, 0.0, 0.0), walls=corridor(x1=END))
    node = FollowCorridor("Follow")
    y: float | None = None
    sent: list[Command] = []
    for _ in range(steps):
        assert board.odom_pose is not None
        x = board.odom_pose[0]
        if y is None and x >= 1.5:
            y = 0.7
        if forget and y is not None:
            board.set(RECENT_POINTS_KEY, RecentPoints())
        if y is not None:
            waiting = abs(y) < 0.3 and BOX_X - SIDE / 2 - (x + ROBOT_RADIUS) < WAITS_WITHIN
            if not waiting:
                y -= SPEED * 0.1
            board.walls = np.vstack([corridor(x1=END), box(y)])
        [tick] = tick_n(node, board, 1)
        cmd = tick.command
        in_front = y is not None and abs(y) < SIDE / 2 + ROBOT_RADIUS
        if in_front and cmd.vx > 0 and BOX_X - SIDE / 2 - (x + ROBOT_RADIUS) < STOP_AT:
            cmd = Command(0.0, cmd.vy, cmd.va)  # the velocity filter stops the base
        if node.giving_way == "back" or tick.feedback.startswith("giving way"):
            sent.append(cmd)
        board.integrate(cmd, DT)
        if tick.status != Status.RUNNING:
            break
    return node, sent


def test_the_give_way_reverses_blind_where_the_way_back_was_seen_free() -> None:
    node, sent = give_way_with(forget=False)
    assert node.give_ways >= 1
    assert any(c.blind_reverse and c.vx < 0 for c in sent)


def test_the_give_way_never_reverses_blind_where_the_way_back_is_not_known_free() -> None:
    node, sent = give_way_with(forget=True)
    assert node.give_ways >= 1 and sent
    assert not any(c.blind_reverse for c in sent)
