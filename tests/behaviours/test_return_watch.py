"""The return to the start watched (return.yaml, return_grid.yaml; issue 9): a drive of the
return that stands (PICO moving less than the mission guard's 0.1 m, whatever the move
reports: a move and the safety layer taking turns) is caught by ``WatchStanding`` at 15 s,
PICO backs off and drives on, before the guard's 30 s would end the run. The default tree,
every move scripted by test_standing_watch's registry, the node titled ``stands`` standing on
its first run."""

from __future__ import annotations

from py_trees.common import Status

from pico_bt.core import keys
from tests.behaviours.hospital_helpers import hospital_model
from tests.behaviours.test_standing_watch import log, mission
from tests.pico_bt.mapping.test_model_fit import without_room_c


def test_the_door_stack_drive_back_standing_backs_off_and_drives_to_the_start_again() -> None:
    stands = "Drive back to the start counting doors"
    ticks, board = mission(hospital_model(), {stands: 1})
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0  # the watch at 15 s, not the guard at 30 s
    assert board.get(keys.GRID_HANDOVER) is None  # the door stack's way all along
    after = log[log.index(f"ExploreCorridor: {stands}") :]
    assert after.index("BackOffOnGrid") < after.index("ApproachWall")  # backed off, then parked
    assert after.count(f"ExploreCorridor: {stands}") >= 2  # the drive back again, afresh
    assert "PlanDoorStackToRoom" in after or "PlanObjectSearch" in after  # and searched


def test_the_grid_drive_back_standing_backs_off_and_re_plans() -> None:
    stands = "Drive to the parking approach"
    ticks, board = mission(without_room_c(hospital_model()), {stands: 1})
    assert ticks[-1].status == Status.SUCCESS, log[-20:]
    assert 15.0 <= ticks[-1].time < 16.0
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    after = log[log.index(f"FollowPath: {stands}") :]
    assert after.index("BackOffOnGrid") < after.index("PlanPathTo") < after.index("ApproachWall")
    assert "PlanObjectSearch" in after
