"""FollowCorridor gives way to a box that steps across the corridor in front of the robot and
waits there while the robot is in its way (generated escape rooms 11 and 59 under
moving_object: PICO took it for a dead end, gave the exit up and got lost outside)."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.corridor import GIVE_WAY_M, FollowCorridor
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, Command
from tests.behaviours.helpers import DT, Board, segments, tick_n
from tests.behaviours.test_corridor import corridor

END = 4.0  # m: the corridor's walls end here (open space beyond)
BOX_X = 3.3  # m: the box crosses the corridor here, ...
SIDE = 0.4  # m
SPEED = 0.3  # m/s, from the left (+y) to the right
# ... and waits while the robot's front is within this of its face (the fault's 0.5 m
# safety radius) and it is on the centre line, in the robot's way
WAITS_WITHIN = 0.5
STOP_AT = 0.15  # m: the velocity filter stops the base this near (the tree's safety distance)


def box(y: float) -> np.ndarray:
    h = SIDE / 2
    x0, x1 = BOX_X - h, BOX_X + h
    return segments([(x0, y - h), (x1, y - h), (x1, y + h), (x0, y + h), (x0, y - h)])


def run_with_box(node: FollowCorridor, steps: int) -> tuple[list[Status], list[float], float]:
    board = Board(odom_pose=(-2.0, 0.0, 0.0), walls=corridor(x1=END))
    y: float | None = None
    statuses, xs = [], []
    for _ in range(steps):
        assert board.odom_pose is not None
        x = board.odom_pose[0]
        xs.append(x)
        if y is None and x >= 1.5:
            y = 0.7  # steps out from the left
        if y is not None:
            waiting = abs(y) < 0.3 and BOX_X - SIDE / 2 - (x + ROBOT_RADIUS) < WAITS_WITHIN
            if not waiting:
                y -= SPEED * 0.1
            board.walls = np.vstack([corridor(x1=END), box(y)]) if y > -0.7 else corridor(x1=END)
        [tick] = tick_n(node, board, 1)
        cmd = tick.command
        in_front = y is not None and abs(y) < SIDE / 2 + ROBOT_RADIUS
        if in_front and cmd.vx > 0 and BOX_X - SIDE / 2 - (x + ROBOT_RADIUS) < STOP_AT:
            cmd = Command(0.0, cmd.vy, cmd.va)  # the velocity filter stops the base
        board.integrate(cmd, DT)
        statuses.append(tick.status)
        if tick.status != Status.RUNNING:
            break
    return statuses, xs, board.odom_pose[0]  # type: ignore[index]


def test_a_box_waiting_across_the_corridor_is_given_way_to_not_taken_for_a_dead_end() -> None:
    node = FollowCorridor("Follow")
    statuses, xs, x = run_with_box(node, 400)
    assert statuses[-1] == Status.SUCCESS and x > END  # out of the corridor
    assert node.give_ways == 1
    # it stopped before the box and backed off out of its way before following on
    backed = max(np.maximum.accumulate(xs) - np.asarray(xs))
    assert backed > GIVE_WAY_M - 0.05


def test_a_wall_across_the_corridor_seen_from_afar_is_still_a_dead_end() -> None:
    wall_x = 1.0
    walls = np.vstack([corridor(), segments([(wall_x, -0.4), (wall_x, 0.4)])])
    board = Board(odom_pose=(-2.0, 0.0, 0.0), walls=walls)
    node = FollowCorridor("Follow")
    for _ in range(300):
        assert board.odom_pose is not None
        [tick] = tick_n(node, board, 1)
        cmd = tick.command
        if cmd.vx > 0 and wall_x - (board.odom_pose[0] + ROBOT_RADIUS) < STOP_AT:
            cmd = Command(0.0, cmd.vy, cmd.va)
        board.integrate(cmd, DT)
        if tick.status != Status.RUNNING:
            break
    assert tick.status == Status.FAILURE and node.give_ways == 0
    assert board.get(keys.FAILURE) == keys.FailureReason.DEAD_END
