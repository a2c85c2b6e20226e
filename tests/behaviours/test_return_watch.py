"""The return to the start watched (return.yaml, return_grid.yaml; issue 9): a drive of the
return that stands (PICO moving less than the mission guard's 0.1 m, whatever the move
reports: a move and the safety layer taking turns) is caught by ``WatchStanding`` at 15 s,
PICO backs off and drives on, before the guard's 30 s would end the run. The default tree,
every move scripted (as test_standing_watch's), the one named standing on its first run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.frontiers import FrontierPlan
from pico_bt.core import keys
from pico_bt.mapping.world_model import WorldModel
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import Board, tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model
from tests.behaviours.test_handover import board_with, stub_registry
from tests.behaviours.test_standing_watch import REAL, WRITES
from tests.pico_bt.mapping.test_model_fit import without_room_c

PROJECT = Path(__file__).resolve().parents[2]
DT = 0.1
log: list[str] = []


def registry(model: WorldModel, stands: str, board: Board) -> Registry:
    """The real registry, every move and question scripted (they log their class's name and
    succeed; only the back-off moves PICO, 0.3 m), except that the node named ``stands``
    stands RUNNING for ever on its first run (PICO does not move); the grid's first look
    finds a frontier, which ``PlanToFrontier`` plans to."""
    runs: dict[str, int] = {}
    followed: list[bool] = []

    def action(name: str) -> Any:
        def act(self: PicoBehaviour) -> Status | None:
            if name in ("Localise", "TrackRoom"):
                return Status.RUNNING
            if self.name == stands and self.status != Status.RUNNING:
                runs[stands] = runs.get(stands, 0) + 1
            log.append(name if self.name != stands else f"{name}: {stands}")
            if name == "StartWorldModel":
                self.bb.set(keys.WORLD_MODEL, model)
            if self.name == stands and runs[stands] <= 1:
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
    model: WorldModel, stands: str, seconds: float = 60.0
) -> tuple[list[Any], LocalisedBoard]:
    log.clear()
    board = board_with(None)
    board.set(keys.TIME_LIMIT, 600.0)
    board.set(keys.GIVEN_UP, [])
    board.set(keys.STILL_SINCE, None)
    loaded = load_tree(PROJECT / "trees" / "hospital.yaml", registry(model, stands, board))
    ticks = tick_n(loaded.root, board, round(seconds / DT), dt=DT)
    return ticks, board


def test_the_door_stack_drive_back_standing_backs_off_and_drives_to_the_start_again() -> None:
    stands = "Drive back to the start counting doors"
    ticks, board = mission(hospital_model(), stands)
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0  # the watch at 15 s, not the guard at 30 s
    assert board.get(keys.GRID_HANDOVER) is None  # the door stack's way all along
    after = log[log.index(f"ExploreCorridor: {stands}") :]
    assert after.index("BackOffOnGrid") < after.index("ApproachWall")  # backed off, then parked
    assert after.count(f"ExploreCorridor: {stands}") >= 2  # the drive back again, afresh
    assert "PlanDoorStackToRoom" in after or "PlanObjectSearch" in after  # and searched


def test_the_grid_drive_back_standing_backs_off_and_re_plans() -> None:
    stands = "Drive to the parking approach"
    ticks, board = mission(without_room_c(hospital_model()), stands)
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    after = log[log.index(f"FollowPath: {stands}") :]
    assert after.index("BackOffOnGrid") < after.index("PlanPathTo") < after.index("ApproachWall")
    assert "PlanObjectSearch" in after
