"""Mission behaviours: SetPhase, Say, Stop and the MissionGuard referee."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from pico_bt.behaviours.mission import STOPPED_SPEED, MissionGuard, Say, SetPhase, Stop
from pico_bt.core import keys
from pico_bt.core.io import Command
from tests.behaviours.helpers import Board, Scripted, tick_n

# --- SetPhase and Say ----------------------------------------------------------------------


def test_set_phase_writes_the_phase() -> None:
    board = Board()
    node = SetPhase("Phase", SetPhase.Params(phase="find exit"))
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.SUCCESS
    assert board.get(keys.PHASE) == "find exit"
    assert tick.feedback == "phase: find exit"


def test_say_appends_to_the_queued_speech() -> None:
    board = Board()
    board.set(keys.SPEECH, ["first"])
    node = Say("Announce", Say.Params(text="I escaped!"))
    node.tick_once()
    assert node.status == Status.SUCCESS
    assert board.get(keys.SPEECH) == ["first", "I escaped!"]
    assert node.feedback_message == 'said "I escaped!"'


def test_say_queues_in_order_over_ticks() -> None:
    board = Board()  # the IO layer's empty queue
    first = Say("First", Say.Params(text="hello"))
    second = Say("Second", Say.Params(text="world"))
    first.tick_once()
    second.tick_once()
    assert (first.status, second.status) == (Status.SUCCESS, Status.SUCCESS)
    assert board.get(keys.SPEECH) == ["hello", "world"]


# --- Stop ----------------------------------------------------------------------------------


def test_stop_runs_until_the_sent_command_is_a_stop() -> None:
    board = Board()
    board.set_sent(Command(0.3, 0.1, 0.5))
    node = Stop("Stop")
    board.set(keys.COMMAND, Command(0.2))  # left over: Stop must overwrite it
    node.tick_once()
    assert node.status == Status.RUNNING
    assert node.feedback_message == "stopping"
    assert board.command.is_stop

    board.set_sent(Command())
    node.tick_once()
    assert node.status == Status.SUCCESS
    assert node.feedback_message == "stopped"
    assert board.command.is_stop


@pytest.mark.parametrize(
    ("speed", "status"),
    [(0.5 * STOPPED_SPEED, Status.SUCCESS), (2.0 * STOPPED_SPEED, Status.RUNNING)],
)
@pytest.mark.parametrize("axis", ["vx", "vy", "va"])
def test_stop_threshold_on_each_axis(axis: str, speed: float, status: Status) -> None:
    board = Board()
    board.set_sent(Command(**{axis: -speed}))
    node = Stop("Stop")
    node.tick_once()
    assert node.status == status
    assert board.command.is_stop


def test_stop_through_tick_n_succeeds_on_the_second_tick() -> None:
    board = Board()
    board.set_sent(Command(0.4))
    ticks = tick_n(Stop("Stop"), board, 5)
    assert [t.status for t in ticks] == [Status.RUNNING, Status.SUCCESS]


# --- MissionGuard ---------------------------------------------------------------------------

EPS = 0.01  # s, how far on either side of a threshold the guard is ticked


def guard(
    child: Scripted | None = None,
    time_limit_s: float = 10.0,
    no_progress_s: float = 100.0,
    min_progress_m: float = 0.1,
) -> MissionGuard:
    return MissionGuard(
        "Guard",
        child if child is not None else Scripted(Status.RUNNING),
        MissionGuard.Params(
            time_limit_s=time_limit_s, no_progress_s=no_progress_s, min_progress_m=min_progress_m
        ),
    )


def tick_at(node: MissionGuard, board: Board, time: float) -> Status:
    board.time = time
    board.snapshot()
    node.tick_once()
    return node.status


def warm_up(node: MissionGuard, board: Board, time: float) -> None:
    """Two ticks at the same time, so the tests of the progress rule do not depend on which
    of the first two ticks starts the guard's clocks (see the first-tick tests below)."""
    assert tick_at(node, board, time) == Status.RUNNING
    assert tick_at(node, board, time) == Status.RUNNING


# The guard's clocks start at its first tick: the time limit and the no-progress window are
# measured from there, so a guard ticked at 10 Hz from t = 0 with a 9.95 s limit is RUNNING
# at 9.9 s and FAILS at 10.0 s.


def test_guard_time_limit_from_both_sides() -> None:
    board = Board(time=100.0)
    node = guard(time_limit_s=10.0)
    assert tick_at(node, board, 100.0) == Status.RUNNING
    board.odom_pose = (1.0, 0.0, 0.0)  # keep moving: only the time limit may end it
    assert tick_at(node, board, 110.0 - EPS) == Status.RUNNING
    assert board.get(keys.FAILURE) is None
    board.odom_pose = (2.0, 0.0, 0.0)
    assert tick_at(node, board, 110.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.TIME_LIMIT
    assert "time limit 10 s reached" in node.feedback_message
    assert node.decorated.status == Status.INVALID  # the child was stopped


def test_guard_time_limit_at_10_hz() -> None:
    board = Board(time=0.0)
    node = guard(time_limit_s=9.95)
    statuses = []
    for k in range(101):
        board.odom_pose = (0.2 * k, 0.0, 0.0)  # moving all along
        statuses.append(tick_at(node, board, k / 10))
    assert statuses[:100] == [Status.RUNNING] * 100  # up to 9.9 s
    assert statuses[100] == Status.FAILURE  # at 10.0 s
    assert board.get(keys.FAILURE) == keys.FailureReason.TIME_LIMIT


def test_guard_fails_without_progress_counted_from_the_first_tick() -> None:
    board = Board(time=0.0)
    node = guard(no_progress_s=5.0, min_progress_m=0.1)
    assert tick_at(node, board, 0.0) == Status.RUNNING
    assert tick_at(node, board, 5.0 - EPS) == Status.RUNNING
    assert tick_at(node, board, 5.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_PROGRESS
    assert "no progress for 5 s" in node.feedback_message
    assert "0.1 m" in node.feedback_message


def test_guard_fails_without_progress() -> None:
    board = Board(time=0.0)
    node = guard(no_progress_s=5.0, min_progress_m=0.1)
    warm_up(node, board, 0.0)
    assert tick_at(node, board, 5.0 - EPS) == Status.RUNNING
    assert board.get(keys.FAILURE) is None
    assert tick_at(node, board, 5.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_PROGRESS
    assert node.feedback_message == "no progress for 5 s (moved less than 0.1 m)"


def test_guard_progress_slightly_more_than_min_progress_resets_the_window() -> None:
    board = Board(time=0.0)
    node = guard(no_progress_s=5.0, min_progress_m=0.1)
    warm_up(node, board, 0.0)
    board.odom_pose = (0.06, 0.06, 0.0)  # 0.085 m: not yet progress
    assert tick_at(node, board, 2.0) == Status.RUNNING
    board.odom_pose = (0.08, 0.07, 0.0)  # 0.106 m from the reference: progress at t = 3
    assert tick_at(node, board, 3.0) == Status.RUNNING
    assert tick_at(node, board, 5.0 + EPS) == Status.RUNNING
    assert tick_at(node, board, 8.0 - EPS) == Status.RUNNING
    assert tick_at(node, board, 8.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_PROGRESS


def test_guard_progress_slightly_less_than_min_progress_does_not_count() -> None:
    board = Board(time=0.0)
    node = guard(no_progress_s=5.0, min_progress_m=0.1)
    warm_up(node, board, 0.0)
    board.odom_pose = (0.099, 0.0, 0.0)
    assert tick_at(node, board, 3.0) == Status.RUNNING
    assert tick_at(node, board, 5.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_PROGRESS


def test_guard_turning_in_place_is_not_progress() -> None:
    board = Board(time=0.0)
    node = guard(no_progress_s=5.0)
    warm_up(node, board, 0.0)
    board.odom_pose = (0.0, 0.0, 3.0)
    assert tick_at(node, board, 5.0 + EPS) == Status.FAILURE
    assert board.get(keys.FAILURE) == keys.FailureReason.NO_PROGRESS


@pytest.mark.parametrize("status", [Status.SUCCESS, Status.FAILURE, Status.RUNNING])
def test_guard_passes_the_child_status_through(status: Status) -> None:
    board = Board(time=0.0)
    child = Scripted(status, name="child")
    node = guard(child)
    assert tick_at(node, board, 0.0) == status
    assert node.feedback_message == child.feedback_message == f"scripted tick 1: {status.value}"
    assert board.get(keys.FAILURE) is None  # the guard itself wrote no failure


def test_guard_restarts_its_clocks_when_ticked_again_after_finishing() -> None:
    board = Board(time=0.0)
    node = guard(Scripted(Status.SUCCESS), time_limit_s=10.0)
    assert tick_at(node, board, 0.0) == Status.SUCCESS
    # a fresh run of the guard starts its time limit again
    assert tick_at(node, board, 50.0) == Status.SUCCESS
