"""A move's stall window counts only its own ticks (``TimedMove.tick``): a pause (the safety
layer overruling the branch for more than ``PAUSE_GAP``) is left out, the time without
progress before it still counts. A move taking turns with the safety layer, never getting
closer, so fails ``setpoint_blocked`` after ``STALL_TIME`` s of its own ticks; it used to
restart its window after every pause and never fail (the lead's no_progress runs 9529-9678,
10548)."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from pico_bt.behaviours.motion import DEFAULT_PERIOD, PAUSE_GAP, STALL_TIME, TurnBy
from pico_bt.behaviours.navigation import FollowRoute
from pico_bt.control.planning import Route
from pico_bt.core import keys
from tests.behaviours.helpers import Board, Tick, tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard, small_hospital

RUN_TICKS = 4  # the move's ticks between two pauses (0.4 s, as in the to and fro)
PAUSE_S = 1.0  # s the safety layer holds the base between them


def taking_turns(node: object, board: Board, cycles: int, *, move: bool = False) -> list[Tick]:
    """Tick ``node`` ``RUN_TICKS`` times, then leave it out for ``PAUSE_S`` (the safety layer
    has the base), ``cycles`` times or until it ends."""
    out: list[Tick] = []
    for _ in range(cycles):
        ticks = tick_n(node, board, RUN_TICKS, move=move)  # type: ignore[arg-type]
        out += ticks
        if ticks[-1].status != Status.RUNNING:
            break
        board.time += PAUSE_S
    return out


def own_time(ticks: list[Tick]) -> float:
    """The move's own time from its first tick to its last: the gaps between its ticks, each
    pause counted as one ordinary period."""
    gaps = [b.time - a.time for a, b in zip(ticks, ticks[1:], strict=False)]
    return sum(DEFAULT_PERIOD if g > PAUSE_GAP else g for g in gaps)


def test_a_turn_taking_turns_with_the_safety_layer_fails_after_its_own_stall_time() -> None:
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))  # the odometry never changes
    node = TurnBy("Turn", TurnBy.Params(angle_deg=90.0))
    ticks = taking_turns(node, board, 20)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert STALL_TIME < own_time(ticks) <= STALL_TIME + DEFAULT_PERIOD + 1e-9
    assert ticks[-1].time - 10.0 > 2 * STALL_TIME  # the pauses did not count


def test_a_route_taking_turns_with_the_safety_layer_fails_setpoint_blocked() -> None:
    """The same for a move on the global pose (``GlobalMove``): PICO stands 1 m before the
    end of its route while its ticks and the safety layer's alternate."""
    board = LocalisedBoard(odom_pose=(1.0, 0.0, 0.0), walls=small_hospital())
    board.set(keys.ROUTE, Route(((1.0, 0.0), (2.0, 0.0)), None, "test"))
    node = FollowRoute("Follow")
    ticks = taking_turns(node, board, 20, move=False)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert ticks[-1].feedback.startswith("blocked 1.00 m before the end of the route")
    assert STALL_TIME < own_time(ticks) <= STALL_TIME + DEFAULT_PERIOD + 1e-9


@pytest.mark.parametrize("pause", [PAUSE_GAP + 0.05, 5.0, 60.0])
def test_a_pause_keeps_the_time_without_progress_before_it(pause: float) -> None:
    """2.5 s without progress, a pause of any length, then 0.5 s more of the move's own ticks:
    the move fails then, not 3 s after the pause."""
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))
    node = TurnBy("Turn", TurnBy.Params(angle_deg=90.0))
    before = tick_n(node, board, 26)  # 10.0 .. 12.5 s
    assert before[-1].status == Status.RUNNING
    board.time = 12.5 + pause
    after = tick_n(node, board, 40)
    assert after[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.SETPOINT_BLOCKED
    assert own_time(before + after[:-1]) <= STALL_TIME + 1e-9 < own_time(before + after)
    assert after[-1].time - after[0].time < 0.5 + 1e-9


def test_a_move_that_progresses_between_pauses_does_not_stall() -> None:
    """Each stretch between pauses gains ground: the turn goes on to its end."""
    board = Board(time=10.0, odom_pose=(0.0, 0.0, 0.0))
    node = TurnBy("Turn", TurnBy.Params(angle_deg=180.0))
    ticks = taking_turns(node, board, 40, move=True)
    assert ticks[-1].status == Status.SUCCESS
    assert board.get(keys.FAILURE) is None
