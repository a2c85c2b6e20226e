"""The door stack handing the exploration over to the occupancy grid (``behaviours/handover``).

The leaves on scripted blackboards, then the default tree (``trees/hospital.yaml``) with
every move scripted: the door stack failing ``walls_unseen`` (course hospitals' open bays
and clutter), or ending with walls mapped beyond its rooms (course 4305's false success),
hands over to the grid's frontier exploration, return and search; a door stack that holds
what the laser saw goes on its own way and never makes a grid.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.behaviours import behaviour_classes
from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.frontiers import OccupancyMap
from pico_bt.behaviours.handover import (
    HandOverToGrid,
    IsEverySeenWallInARoom,
    IsHandedOverToGrid,
    MapOccupancyOnceHandedOver,
    WatchDoorStack,
)
from pico_bt.core import keys
from pico_bt.core.io import Command
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import WorldModel
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import tick_n, tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model, small_hospital
from tests.behaviours.test_hospital_world import _stub as world_stub
from tests.pico_bt.mapping.test_model_fit import measured_twice, without_room_c

PROJECT = Path(__file__).resolve().parents[2]
HALL = Rectangle(4.0, 0.0, 0.0, 4.0, 0.7)


def board_with(model: WorldModel | None, walls: Any = None) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=(1.0, 0.0, 0.0), walls=small_hospital())
    board.set(keys.WORLD_MODEL, model)
    board.set(keys.MAP_WALLS, small_hospital() if walls is None else walls)
    board.set(keys.HALLWAY, HALL)
    board.set(keys.DOOR_STACK, [])
    board.set(keys.GRID_HANDOVER, None)
    board.set(keys.OCCUPANCY, None)
    return board


# --- the leaves ------------------------------------------------------------------------------


def test_every_seen_wall_in_a_room_holds_on_the_explored_hospital() -> None:
    board_with(hospital_model())
    status, msg = tick_once(IsEverySeenWallInARoom("walls"))
    assert status == Status.SUCCESS, msg


def test_a_room_never_entered_fails_rooms_unseen() -> None:
    board = board_with(without_room_c(hospital_model()))
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    status, msg = tick_once(IsEverySeenWallInARoom("walls"))
    assert status == Status.FAILURE and "beyond every room" in msg
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN


def test_no_world_model_fails_saying_so() -> None:
    board = board_with(None)
    status, _ = tick_once(IsEverySeenWallInARoom("walls"))
    assert status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_WORLD_MODEL


def test_the_watch_only_watches_a_door_stack_whose_picture_holds() -> None:
    board = board_with(hospital_model())
    board.set(keys.FAILURE, keys.FailureReason.NONE)
    ticks = tick_n(WatchDoorStack("watch"), board, 50)
    assert all(t.status == Status.RUNNING for t in ticks)
    assert board.get(keys.FAILURE) is keys.FailureReason.NONE


def test_a_room_measured_twice_fails_the_watch_at_once() -> None:
    # course 4402: the door stack came into rooms C and E again through a loop's door and
    # measured them as a new room I; it explored on for 200 s more
    board = board_with(hospital_model())
    watch = WatchDoorStack("watch")
    assert tick_n(watch, board, 3)[-1].status == Status.RUNNING
    board.set(keys.WORLD_MODEL, measured_twice(hospital_model()))
    status, msg = tick_once(watch)
    assert status == Status.FAILURE and "measured twice" in msg, msg
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN


def moving(watch: WatchDoorStack, board: LocalisedBoard, n: int) -> list[Any]:
    """Tick ``watch`` ``n`` times, 0.1 s apart, PICO driving 0.3 m to and fro (not standing)."""
    out = []
    for _ in range(n):
        board.odom_pose = (1.0 + 0.3 * math.sin(board.time), 0.0, 0.0)
        out.extend(tick_n(watch, board, 1, dt=0.1))
        if out[-1].status != Status.RUNNING:
            break
    return out


def test_a_door_stack_stuck_for_a_minute_fails_the_watch() -> None:
    # course 6328: 96 s passing one door, no room measured, the stack unchanged (PICO moving:
    # standing is the other rule, test_standing_watch)
    board = board_with(hospital_model())
    board.set(keys.DOOR_STACK, [3, 4])
    watch = WatchDoorStack("watch", WatchDoorStack.Params(stuck_s=60.0))
    ticks = moving(watch, board, 700)
    assert ticks[-1].status == Status.FAILURE and "stuck" in ticks[-1].feedback
    assert 60.0 < ticks[-1].time <= 60.2
    # a door taken off the stack is progress: the minute starts again
    board = board_with(hospital_model())
    board.set(keys.DOOR_STACK, [3, 4])
    watch = WatchDoorStack("watch", WatchDoorStack.Params(stuck_s=60.0))
    assert moving(watch, board, 500)[-1].status == Status.RUNNING
    board.set(keys.DOOR_STACK, [3])
    assert all(t.status == Status.RUNNING for t in moving(watch, board, 550))


def test_the_grid_is_not_mapped_before_the_hand_over() -> None:
    board = board_with(hospital_model())
    ticks = tick_n(MapOccupancyOnceHandedOver("map"), board, 5)
    assert all(t.status == Status.RUNNING for t in ticks)
    assert board.get(keys.OCCUPANCY) is None


def test_hand_over_starts_the_grid_forgets_the_rooms_and_waits_for_a_scan() -> None:
    board = board_with(hospital_model(pose=(1.0, 0.0, 0.0)))
    board.set(keys.FAILURE, keys.FailureReason.WALLS_UNSEEN)
    board.set(keys.DOOR_STACK, [1, 2])
    board.set_sent(Command(0.3, 0.0, 0.0))
    grid_map = MapOccupancyOnceHandedOver("map")
    hand = HandOverToGrid("hand over")
    assert tick_once(IsHandedOverToGrid("handed?"))[0] == Status.FAILURE
    # the hand-over's first tick: the reason kept, only the hallway left, standing still
    board.snapshot()
    status, msg = tick_once(hand)
    assert status == Status.RUNNING and "walls_unseen" in msg
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.WALLS_UNSEEN
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert [r.kind for r in model.rooms] == ["hallway"] and model.pose.x == 1.0
    assert board.get(keys.DOOR_STACK) == []
    assert board.command == Command()
    assert board.get(keys.MAP_WALLS) is not None and board.get(keys.HALLWAY) == HALL
    # not yet a grid: it waits; the grid maps the next scan; then it succeeds
    assert tick_once(hand)[0] == Status.RUNNING
    board.snapshot()
    assert tick_once(grid_map)[0] == Status.RUNNING
    grid: OccupancyMap = board.get(keys.OCCUPANCY)
    assert grid is not None and grid.version == 1
    status, msg = tick_once(hand)
    assert status == Status.SUCCESS, msg
    status, msg = tick_once(IsHandedOverToGrid("handed?"))
    assert status == Status.SUCCESS and "walls_unseen" in msg


# --- in the default tree -----------------------------------------------------------------------

log: list[str] = []
# the real leaves this test is about, and the mission's frame
REAL = {
    "MissionGuard",
    "SetPhase",
    "HasFailedBecause",
    "IsEverySeenWallInARoom",
    "WatchDoorStack",
    "HandOverToGrid",
    "IsHandedOverToGrid",
    "MapOccupancyOnceHandedOver",
    "WallRepulsion",
}
WRITES = (
    keys.WORLD_MODEL,
    keys.DOOR_STACK,
    keys.FAILURE,
    keys.HALLWAY,
    keys.MAP_WALLS,
    keys.OCCUPANCY,
)


def registry(
    corridor: keys.FailureReason | None,
    model: WorldModel,
    beside_start_seen: bool = True,
    counted_back: WorldModel | None = None,
) -> Registry:
    """The real registry, every move and question scripted (they log their class's name
    and succeed): the corridor drive fails ``corridor`` (None: it succeeds), the world
    model started is ``model``; the localiser and the room tracker run forever; the walls
    beside the start were seen by the drive toward the end unless ``beside_start_seen`` is
    False (then ``IsBesideStartSeen`` fails until a drive back ran); a drive back to the
    start puts ``counted_back`` (when given: the rooms behind the doors it counted)."""
    drove_back: list[bool] = []

    def action(name: str) -> Any:
        def act(self: PicoBehaviour) -> Status | None:
            if name in ("Localise", "TrackRoom"):
                return Status.RUNNING
            log.append(name)
            if name == "StartWorldModel":
                self.bb.set(keys.WORLD_MODEL, model)
            if name == "ExploreCorridor" and self.params.toward.value == "start":
                log.append("drive back")
                drove_back.append(True)
                if counted_back is not None:
                    self.bb.set(keys.WORLD_MODEL, counted_back)
            if name == "ExploreCorridor" and corridor is not None:
                self.bb.set(keys.FAILURE, corridor)
                return Status.FAILURE
            if name == "IsBesideStartSeen" and not (beside_start_seen or drove_back):
                return Status.FAILURE
            return None

        return act

    return stub_registry(REAL, action, WRITES)


def stub_registry(real: set[str], action: Any, writes: tuple[str, ...]) -> Registry:
    """Every behaviour but those named in ``real`` a world stub acting by ``action(name)``."""
    reg = Registry.with_builtins()
    for cls in behaviour_classes():
        if cls.__name__ in real:
            reg.register(cls)
        else:
            params = getattr(cls, "Params", None)
            reg.register(
                world_stub(cls.__name__, action(cls.__name__), params=params, writes=writes)
            )
    reg.safety_decorator = "WallRepulsion"
    return reg


def mission(
    corridor: keys.FailureReason | None, model: WorldModel, **script: Any
) -> tuple[Status, LocalisedBoard]:
    log.clear()
    board = board_with(None)
    board.set(keys.TIME_LIMIT, 600.0)
    loaded = load_tree(PROJECT / "trees" / "hospital.yaml", registry(corridor, model, **script))
    ticks = tick_n(loaded.root, board, 200)
    return ticks[-1].status, board


def test_walls_unseen_hands_over_to_the_grid_exploration_return_and_search() -> None:
    status, board = mission(keys.FailureReason.WALLS_UNSEEN, hospital_model())
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.WALLS_UNSEEN
    after = log[log.index("ExploreCorridor") + 1 :]
    # the door stack stopped at its corridor drive; the grid explored, segmented, returned
    # on its paths and searched on its own way; the door stack's return and search never ran
    assert "PushRoomDoors" not in after and "IsDoorStackEmpty" not in after
    assert "IsExplored" in after and "SegmentRooms" in after
    assert "PlanPathTo" in after and "ApproachWall" in after and "PlanObjectSearch" in after
    assert "PlanRoute" not in after and "PlanDoorStackToRoom" not in after
    grid: OccupancyMap = board.get(keys.OCCUPANCY)
    assert grid is not None and grid.version >= 1


def test_a_door_stack_end_beyond_its_rooms_hands_over_too() -> None:
    # course 4305: the door stack ran out of doors with walls mapped beyond its rooms
    status, board = mission(None, without_room_c(hospital_model()))
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    assert "IsDoorStackEmpty" in log and "SegmentRooms" in log and "PlanObjectSearch" in log
    assert "PlanRoute" not in log[log.index("SegmentRooms") :]


def test_a_door_stack_that_holds_what_was_seen_goes_its_own_way_without_a_grid() -> None:
    status, board = mission(None, hospital_model())
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is None and board.get(keys.OCCUPANCY) is None
    assert "PlanToFrontier" not in log and "IsExplored" not in log
    assert "SegmentRooms" not in log and "PlanPathTo" not in log and "BackOffOnGrid" not in log
    assert "PlanDoorStackToRoom" in log and "ApproachWall" in log and "FindObject" in log


def test_doors_left_beside_the_start_are_counted_on_the_drive_back_before_any_hand_over() -> None:
    # generated 8503, 8508, 8512: the drive toward the end leaves the walls beside the start
    # to the drive back; the door stack ends with a room behind them unseen. It drives back
    # counting them (and explores the rooms behind) before its end check decides: the door
    # stack goes on its own way, as before the hand-over existed
    status, board = mission(
        None,
        without_room_c(hospital_model()),
        beside_start_seen=False,
        counted_back=hospital_model(),
    )
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is None and board.get(keys.OCCUPANCY) is None
    assert "HandOverToGrid" not in log and "SegmentRooms" not in log
    # the drive back before the end check, and the return's (already at the start)
    assert log.count("drive back") == 2
    assert "PlanDoorStackToRoom" in log and "FindObject" in log


def test_walls_still_beyond_the_rooms_after_the_drive_back_hand_over_from_there() -> None:
    status, board = mission(None, without_room_c(hospital_model()), beside_start_seen=False)
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    # drove back (which saw the walls beside the start), then handed over: the grid's way on
    assert log.index("drive back") < log.index("SegmentRooms")
    assert "PlanRoute" not in log[log.index("SegmentRooms") :]


def test_walls_beside_the_start_seen_already_hand_over_without_a_drive_back() -> None:
    # nothing was left to the drive back: the door stack's end beyond its rooms hands over at
    # once (course 4305), the drive back only after the grid's exploration (its return)
    status, board = mission(None, without_room_c(hospital_model()))
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    assert "drive back" not in log[: log.index("SegmentRooms")]


def test_a_door_stack_whose_picture_goes_wrong_hands_over_before_its_end() -> None:
    # the door stack's model holds room B twice (scripted): the watch beside the door stack
    # fails (the model holds every wall seen: the end check alone would pass it), the grid
    # explores from there, returns and searches its own way
    status, board = mission(None, measured_twice(hospital_model()))
    assert status == Status.SUCCESS, log
    assert board.get(keys.GRID_HANDOVER) is keys.FailureReason.ROOMS_UNSEEN
    assert "SegmentRooms" in log and "PlanRoute" not in log[log.index("SegmentRooms") :]
