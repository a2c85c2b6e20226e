"""The grid search watched for standing (issue 9): no stall in the search is left to the guard.

Course hospital 9570 (the default tree, on the grid after the hand-over): PICO stood 23.9 s in
the search ("Turn about 180 deg", "Look for the object"), nothing beside the search watched
it. In ``trees/hospital/search_grid.yaml`` a ``WatchStanding`` (``behaviours/handover.py``)
stands beside each room's search: once PICO has stood 20 s it fails (``standing``), PICO
backs off from the nearest thing and the search goes on to the next candidate, well before
the mission guard's 30 s. The tree with every move scripted (they log their class's name and
succeed; the first turn stands RUNNING for ever, PICO not moving).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.core import keys
from pico_bt.mapping.object_search import ObjectEstimate
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import Board, tick_n
from tests.behaviours.hospital_helpers import hospital_model
from tests.behaviours.test_handover import board_with, stub_registry

PROJECT = Path(__file__).resolve().parents[2]
DT = 0.1
REAL = {"WatchStanding", "HasFailedBecause", "WallRepulsion"}
WRITES = (keys.WORLD_MODEL, keys.FAILURE, keys.OBJECT, keys.SEARCH_ROOMS)

log: list[str] = []


def registry(board: Board, turns_stand: int) -> Registry:
    """Every move and look scripted: the first look in a room fails, the turn after it stands
    RUNNING for ever in its first ``turns_stand`` runs, the look after a turn (or in the next
    room) finds the object; the back-off moves PICO 0.3 m."""
    runs: dict[str, int] = {}

    def action(name: str) -> Any:
        def act(self: PicoBehaviour) -> Status | None:
            first = self.status != Status.RUNNING
            if first:
                runs[name] = runs.get(name, 0) + 1
                log.append(name)
            if name == "TurnInPlace" and runs[name] <= turns_stand:
                return Status.RUNNING
            if name == "FindObject":
                if runs[name] == 1:
                    self.bb.set(keys.FAILURE, keys.FailureReason.OBJECT_NOT_FOUND)
                    return Status.FAILURE
                self.bb.set(keys.OBJECT, ObjectEstimate((5.5, -5.0), (5.5, -4.9), 0.3, 3))
            if name == "BackOffOnGrid" and first:
                assert board.odom_pose is not None
                x, y, a = board.odom_pose
                board.odom_pose = (x - 0.3, y, a)
            return None

        return act

    return stub_registry(REAL, action, WRITES)


def search(turns_stand: int, seconds: float = 60.0) -> tuple[list[Any], Board]:
    log.clear()
    board = board_with(hospital_model())
    board.set(keys.STILL_SINCE, None)  # no guard above: the watch's own clock
    loaded = load_tree(
        PROJECT / "trees" / "hospital" / "search_grid.yaml", registry(board, turns_stand)
    )
    ticks = tick_n(loaded.root, board, round(seconds / DT), dt=DT)
    return ticks, board


def test_a_search_standing_backs_off_and_searches_the_next_room_before_the_guard() -> None:
    ticks, board = search(turns_stand=1)
    assert ticks[-1].status == Status.SUCCESS, log
    assert 20.0 <= ticks[-1].time < 21.0  # the watch's 20 s, then the next room at once
    turn = log.index("TurnInPlace")
    after = log[turn:]
    # the turn that never ended was given up: back off, then the next room's drive and look
    assert after.index("BackOffOnGrid") < after.index("PlanPathTo") < after.index("FindObject")
    assert log.count("PlanPathTo") == 2
    # then the end check: every room one room (search_grid.yaml's last step)
    assert log[-3:] == ["Say", "SaveWorldModel", "IsEveryRoomOneRoom"]


def test_a_search_that_moves_on_is_never_cut_short() -> None:
    ticks, _ = search(turns_stand=0)
    assert ticks[-1].status == Status.SUCCESS, log
    assert ticks[-1].time < 2.0 and "BackOffOnGrid" not in log
