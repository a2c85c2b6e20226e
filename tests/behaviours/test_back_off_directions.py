"""BackOffOnGrid when its step stands: the next clearest direction, then an honest failure.

The lead's course hospital 10548: wedged in a doorway, the back-off after the standing
watch stood "0.29 m to go" for 30 s while it and the safety layer took turns, never failing
and never trying another way out; the mission guard's referee ended the run."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.grid_moves import BackOffOnGrid
from pico_bt.core import keys
from pico_bt.core.io import Command
from tests.behaviours.helpers import Board, Tick, segments, tick_n

STALL_S = BackOffOnGrid.Params().stall_s
WALL_LEFT = segments([(-1.0, 0.3), (3.0, 0.3)])  # 0.3 m to the left: straight away is right


class BlockedRight(Board):
    """A base that does not move right (something low the laser does not see, a wheel
    against a jamb): a command heading more than 60 deg to the right leaves it where it is."""

    def integrate(self, cmd: Command, dt: float) -> None:
        if math.hypot(cmd.vx, cmd.vy) > 1e-3 and math.atan2(cmd.vy, cmd.vx) < math.radians(-60):
            return
        super().integrate(cmd, dt)


def test_a_blocked_step_tries_the_next_clearest_direction_and_backs_off() -> None:
    board = BlockedRight(time=5.0, odom_pose=(0.0, 0.0, 0.0), walls=WALL_LEFT)
    node = BackOffOnGrid("back off")
    ticks = tick_n(node, board, 200, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert len(node.tried) == 2
    assert math.degrees(node.tried[0]) < -80.0  # straight right, away from the wall: blocked
    assert abs(math.degrees(node.tried[1] - node.tried[0])) >= 45.0 - 1e-6
    x, y, _ = board.odom_pose  # type: ignore[misc]
    assert math.hypot(x, y) >= 0.24 and y <= 1e-9  # stepped out, not toward the wall
    blocked = [t for t in ticks if "direction 2 of 3" in t.feedback]
    assert blocked and blocked[0].time - 5.0 > STALL_S  # after the first one's own stall
    assert board.get(keys.FAILURE) is None


def test_a_back_off_that_cannot_move_fails_after_its_directions() -> None:
    board = Board(time=5.0, odom_pose=(0.0, 0.0, 0.0), walls=WALL_LEFT)
    node = BackOffOnGrid("back off", BackOffOnGrid.Params(budget_s=60.0))
    ticks = tick_n(node, board, 200, move=False)  # the base does not move at all
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert ticks[-1].feedback == "cannot back off: 3 direction(s) tried"
    headings = np.degrees(node.tried)
    assert len(headings) == 3
    assert min(abs(a - b) for i, a in enumerate(headings) for b in headings[i + 1 :]) >= 45 - 1e-6
    assert 3 * STALL_S < ticks[-1].time - 5.0 <= 3 * STALL_S + 0.4


def taking_turns(node: BackOffOnGrid, board: Board, cycles: int) -> list[Tick]:
    """Four ticks of the back-off, then 1 s of the safety layer's (the branch not ticked)."""
    out: list[Tick] = []
    for _ in range(cycles):
        ticks = tick_n(node, board, 4, move=False)
        out += ticks
        if ticks[-1].status != Status.RUNNING:
            break
        board.time += 1.0
    return out


def test_a_back_off_taking_turns_with_the_safety_layer_fails_within_its_budget() -> None:
    """It stands between the safety layer's turns: it fails (setpoint_blocked) once it has
    run ``budget_s``, pauses included, well before the mission guard's 30 s, having tried
    another direction on the way (its own stall fired between the pauses)."""
    board = Board(time=5.0, odom_pose=(0.0, 0.0, 0.0), walls=WALL_LEFT)
    node = BackOffOnGrid("back off")
    ticks = taking_turns(node, board, 40)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    budget = BackOffOnGrid.Params().budget_s
    assert ticks[-1].feedback.startswith("cannot back off: ")
    assert budget < ticks[-1].time - 5.0 <= budget + 1.1
    assert len(node.tried) >= 2
