"""Standing watched at the tree's level (issue 9): no stall is left to the mission guard.

Course 9529, 9584, 9592, 9611, 9619, 9631, 9678 (the default tree, realistic): a move and the
safety layer took turns (the move drove toward a wall, the safety layer pushed PICO back)
for 30 s, PICO shuffling less than 0.1 m; every pause of the move restarted its own stall
window, so it never failed, and the mission guard ended the run (``no_progress``). The rule
of ``behaviours/mission.py`` (``StandingClock``, ``StandingRule``: the guard's own measure,
published as ``/still_since``) and the watches of ``behaviours/handover.py`` that act on it:
``WatchDoorStack`` hands over to the grid, ``WatchStanding`` gives the grid's frontier up and
backs off; first on scripted blackboards, then in the default tree with every move scripted.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.frontiers import FrontierPlan
from pico_bt.behaviours.handover import GiveUpFrontier, WatchDoorStack, WatchStanding
from pico_bt.behaviours.mission import MissionGuard, StandingClock, StandingRule
from pico_bt.core import keys
from pico_bt.core.io import OdometryData
from pico_bt.mapping.world_model import WorldModel
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import Board, Scripted, tick_n, tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model
from tests.behaviours.test_handover import REAL as HANDOVER_REAL
from tests.behaviours.test_handover import WRITES as HANDOVER_WRITES
from tests.behaviours.test_handover import board_with, stub_registry
from tests.pico_bt.mapping.test_model_fit import without_room_c

PROJECT = Path(__file__).resolve().parents[2]
DT = 0.1


def odom(x: float, t: float = 0.0) -> OdometryData:
    return OdometryData(x, 0.0, 0.0, t)


def shuffle(t: float, amplitude: float) -> float:
    """x of a base shuffling back and forth (m), a period of 1.5 s."""
    return 1.0 + amplitude * math.sin(2.0 * math.pi * t / 1.5)


def tick_shuffling(node: Any, board: Board, seconds: float, amplitude: float) -> list[Any]:
    """Tick ``node`` every ``DT`` while the odometry shuffles ``amplitude`` m either way."""
    out = []
    for _ in range(round(seconds / DT)):
        board.odom_pose = (shuffle(board.time, amplitude), 0.0, 0.0)
        out.extend(tick_n(node, board, 1, dt=DT))
        if out[-1].status != Status.RUNNING:
            break
    return out


# --- the rule ------------------------------------------------------------------------------


def test_the_standing_clock_counts_what_the_guard_counts() -> None:
    clock = StandingClock(0.1)
    clock.reset(0.0)
    assert clock.observe(0.0, None) == 0.0 and clock.ref is None
    assert clock.observe(1.0, odom(0.0, 1.0)) == 0.0  # the first reference
    # shuffling 0.09 m either way (course 9678) and turning are standing
    assert clock.observe(5.0, odom(0.09, 5.0)) == 4.0
    assert clock.observe(9.0, odom(-0.09, 9.0)) == 8.0
    # more than 0.1 m from the reference is a move: the clock starts again there
    assert clock.observe(10.0, odom(0.11, 10.0)) == 0.0 and clock.ref == (0.11, 0.0)


def test_the_rule_fires_at_its_window_then_again_every_rearm_while_standing() -> None:
    rule = StandingRule(standing_s=15.0, rearm_s=5.0)
    fired = [t / 10 for t in range(0, 300) if rule.fires(t / 10, 0.0, None) is not None]
    assert fired == [15.0, 20.0, 25.0]
    # a move (a later /still_since) ends the standing; the window starts again from it
    assert rule.fires(30.0, 29.0, None) is None
    assert rule.fires(43.9, 29.0, None) is None and rule.fires(44.0, 29.0, None) == 15.0


def test_without_a_guard_the_rule_keeps_its_own_clock_over_the_odometry() -> None:
    rule = StandingRule(standing_s=15.0, rearm_s=5.0)
    assert rule.fires(2.0, None, odom(0.0)) is None
    assert rule.fires(16.9, None, odom(0.05)) is None
    assert rule.fires(17.0, None, odom(-0.05)) == 15.0


def test_the_guard_publishes_when_the_base_last_moved_and_still_fails_at_30_s() -> None:
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.TIME_LIMIT, 600.0)
    board.set(keys.STILL_SINCE, None)
    guard = MissionGuard("guard", Scripted(Status.RUNNING))
    # 2 s driving at 0.5 m/s, then standing (shuffling 0.04 m)
    for _ in range(20):
        board.odom_pose = (0.5 * board.time, 0.0, 0.0)
        tick_n(guard, board, 1, dt=DT)
    assert 1.7 <= board.get(keys.STILL_SINCE) <= 1.9
    ticks = tick_shuffling(guard, board, 40.0, 0.04)
    moved_at = board.get(keys.STILL_SINCE)
    assert 1.7 <= moved_at <= 2.1, moved_at  # the shuffle's first step, round x = 1.0
    assert ticks[-1].status == Status.FAILURE and "no progress" in ticks[-1].feedback
    assert abs(ticks[-1].time - (moved_at + 30.0)) < 0.15
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_PROGRESS


# --- the watches ---------------------------------------------------------------------------


def test_the_door_stack_watch_fails_standing_well_before_the_guard() -> None:
    # course 9678: the door stack unchanged, PICO shuffling 0.09 m at a door's front; the
    # watch's minute without progress came after the guard's 30 s
    board = board_with(hospital_model())
    board.set(keys.DOOR_STACK, [0, 1])
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    ticks = tick_shuffling(WatchDoorStack("watch"), board, 40.0, 0.045)
    assert ticks[-1].status == Status.FAILURE and "stood" in ticks[-1].feedback
    assert 15.0 <= ticks[-1].time <= 15.2
    assert board.get(keys.FAILURE) is keys.FailureReason.STANDING


def test_the_door_stack_watch_reads_the_guards_clock() -> None:
    # the guard saw PICO last move at 0 s; a watch entered at 10 s counts from there
    board = board_with(hospital_model())
    board.set(keys.STILL_SINCE, 0.0)
    board.time = 10.0
    watch = WatchDoorStack("watch")
    ticks = tick_n(watch, board, 100, dt=DT)
    assert ticks[-1].status == Status.FAILURE and 15.0 <= ticks[-1].time <= 15.1


def test_the_door_stack_watch_leaves_a_base_that_moves_alone() -> None:
    board = board_with(hospital_model())
    board.set(keys.DOOR_STACK, [0, 1])
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    ticks = tick_shuffling(WatchDoorStack("watch"), board, 50.0, 0.3)
    assert all(t.status == Status.RUNNING for t in ticks) and len(ticks) == 500
    assert board.get(keys.FAILURE) is keys.FailureReason.NONE


def test_the_grid_watch_fails_again_while_still_standing_across_recoveries() -> None:
    board = LocalisedBoard(odom_pose=(1.0, 0.0, 0.0))
    board.set(keys.STILL_SINCE, None)
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    watch = WatchStanding("watch")
    ends = []
    for _ in range(30):  # the Parallel entered again after each recovery
        ticks = tick_shuffling(watch, board, 30.0 - board.time, 0.04)
        if not ticks:
            break
        if ticks[-1].status == Status.FAILURE:
            ends.append(round(ticks[-1].time, 1))
            watch.stop(Status.FAILURE)
    assert len(ends) == 3, ends
    # re-entered a tick after each firing, it waits rearm_s from there (the fresh branch's chance)
    assert all(abs(t - want) <= 0.15 for t, want in zip(ends, (15.0, 20.1, 25.2), strict=True)), (
        ends
    )
    assert board.get(keys.FAILURE) is keys.FailureReason.STANDING


def test_giving_the_frontier_up_adds_its_goal_to_the_given_up() -> None:
    board = LocalisedBoard(odom_pose=(1.0, 0.0, 0.0))
    board.set(keys.FRONTIER_PLAN, None)
    board.set(keys.GIVEN_UP, [(5.0, 5.0)])
    give_up = GiveUpFrontier("give up")
    assert tick_once(give_up)[0] == Status.SUCCESS
    assert board.get(keys.GIVEN_UP) == [(5.0, 5.0)]
    plan = FrontierPlan(0.0, ((1.0, 0.0), (3.0, 2.0)), (3.0, 2.0), None, 2, 3.0, None)  # type: ignore[arg-type]
    board.set(keys.FRONTIER_PLAN, plan)
    status, msg = tick_once(give_up)
    assert status == Status.SUCCESS and "(3.0, 2.0)" in msg
    assert board.get(keys.GIVEN_UP) == [(5.0, 5.0), (3.0, 2.0)]


# --- in the default tree -----------------------------------------------------------------------

log: list[str] = []
# test_handover's real nodes and written keys, and the watch's own
REAL = HANDOVER_REAL | {"WatchStanding", "GiveUpFrontier"}
WRITES = (*HANDOVER_WRITES, keys.FRONTIER_PLAN)


def registry(model: WorldModel, stands: dict[str, int], board: Board) -> Registry:
    """The real registry, every move and question scripted (they log their class's name and
    succeed; no move moves PICO but the back-off, 0.3 m), except that the first
    ``stands[name]`` runs of a move named there (by its class, or by its title: then it logs
    "Class: title") stand RUNNING for ever (PICO does not move:
    course 9678's drive and safety layer taking turns); the grid's first look finds a
    frontier (``IsExplored`` fails until a path to one was driven), which ``PlanToFrontier``
    plans to."""
    runs: dict[str, int] = {}
    followed: list[bool] = []

    def action(name: str) -> Any:
        def act(self: PicoBehaviour) -> Status | None:
            if name in ("Localise", "TrackRoom"):
                return Status.RUNNING
            key = self.name if self.name in stands else name  # a node's title, or its class
            if key in stands and self.status != Status.RUNNING:
                runs[key] = runs.get(key, 0) + 1
            log.append(name if key == name else f"{name}: {key}")
            if name == "StartWorldModel":
                self.bb.set(keys.WORLD_MODEL, model)
            if key in stands and runs[key] <= stands[key]:
                return Status.RUNNING
            if name == "FollowPath":
                followed.append(True)
            if name == "BackOffOnGrid":
                assert board.odom_pose is not None
                x, y, a = board.odom_pose
                board.odom_pose = (x - 0.3, y, a)
            if name == "IsExplored" and not followed:
                return Status.FAILURE
            if name == "PlanToFrontier":
                goal = (6.0, 2.0)
                self.bb.set(
                    keys.FRONTIER_PLAN,
                    FrontierPlan(self.now, (goal,), goal, None, 1, 5.0, None),  # type: ignore[arg-type]
                )
            return None

        return act

    return stub_registry(REAL, action, WRITES)


def mission(
    model: WorldModel, stands: dict[str, int], seconds: float = 60.0
) -> tuple[list[Any], LocalisedBoard]:
    log.clear()
    board = board_with(None)
    board.set(keys.TIME_LIMIT, 600.0)
    board.set(keys.GIVEN_UP, [])
    board.set(keys.STILL_SINCE, None)
    loaded = load_tree(PROJECT / "trees" / "hospital.yaml", registry(model, stands, board))
    ticks = tick_n(loaded.root, board, round(seconds / DT), dt=DT)
    return ticks, board


def test_a_door_stack_move_standing_hands_over_and_backs_off_before_the_guard() -> None:
    # the corridor drive stands for ever (PICO moves less than 0.1 m): at 15 s the watch
    # hands over (standing), the grid backs off from there first, then explores, returns
    # and searches; the guard never ends the run
    ticks, board = mission(hospital_model(), {"ExploreCorridor": 1})
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.STANDING
    after = log[log.index("ExploreCorridor") :]
    assert after.index("BackOffOnGrid") < after.index("PlanToFrontier")
    assert "SegmentRooms" in after and "PlanObjectSearch" in after


def test_a_grid_move_standing_gives_its_frontier_up_and_backs_off_before_the_guard() -> None:
    # handed over (walls beyond the rooms at the door stack's end: a door stack that never
    # entered room C), the grid's first drive to a frontier stands for ever: at 15 s the
    # watch beside the grid's exploration fails, the frontier is given up, PICO backs off,
    # and the exploration re-plans and goes on
    ticks, board = mission(without_room_c(hospital_model()), {"FollowPath": 1})
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    after = log[log.index("FollowPath") :]
    assert "BackOffOnGrid" in after and after.index("BackOffOnGrid") < after.index("PlanToFrontier")
    assert after.count("PlanToFrontier") >= 1 and "SegmentRooms" in after
    assert board.get(keys.GIVEN_UP) == [(6.0, 2.0)]


def test_a_grid_move_standing_for_good_fails_the_phase_before_the_guard() -> None:
    # the grid's drives stand every time, the back-off moving PICO each time: five
    # recoveries, then the exploration fails standing, before the guard's 30 s of standing
    ticks, board = mission(without_room_c(hospital_model()), {"FollowPath": 10**6}, 200.0)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.STANDING
    assert log.count("BackOffOnGrid") == 5


def test_the_grid_watch_entered_while_standing_gives_the_branch_its_rearm_time() -> None:
    # PICO has stood 20 s (a recovery that could not move it) when the watch is entered
    # afresh: it does not fail in its first tick, but rearm_s later if PICO still stands
    board = LocalisedBoard(odom_pose=(1.0, 0.0, 0.0), time=40.0)
    board.set(keys.STILL_SINCE, 20.0)
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    watch = WatchStanding("watch")
    ticks = tick_n(watch, board, 100)
    assert ticks[-1].status == Status.FAILURE
    rearm = WatchStanding.Params().rearm_s
    assert abs(ticks[-1].time - (40.0 + rearm)) <= DT + 1e-9
    assert board.get(keys.FAILURE) is keys.FailureReason.STANDING
