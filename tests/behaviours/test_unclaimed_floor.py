"""A recovery, not an end: floor the grid shows that no room holds is looked at again.

``SegmentRooms`` writes where the floor no room holds is (``/unclaimed_floor``),
``PlanPathTo`` plans there, and ``trees/hospital/explore_grid.yaml`` drives there, looks all
around, explores what appeared and segments again, at most three times, before the phase
fails with ``rooms_unseen``. Grids drawn in the test (``test_hospital_grid``'s hallway with
a room north through a 0.8 m door and a bay south); the tree runs with its moves scripted.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours import behaviour_classes
from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.grid_moves import PathGoal, PlanPathTo
from pico_bt.behaviours.rooms_from_grid import SegmentRooms
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import WorldModel, new_world_model
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import tick_n, tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard
from tests.behaviours.test_hospital_grid import OccupancyMap, hallway_and_room, segment_on
from tests.behaviours.test_hospital_world import _stub as world_stub
from tests.behaviours.test_rooms_from_grid import bay_merged_into_hallway

PROJECT = Path(__file__).resolve().parents[2]
DOOR = (2.0, 2.8)  # the room's door along y 0.7, x from .. to (m)


def _cells(grid: OccupancyMap) -> tuple[np.ndarray, np.ndarray]:
    frame = grid.frame
    res = frame.resolution
    return np.meshgrid(
        frame.origin[0] + res * np.arange(frame.shape[1]),
        frame.origin[1] + res * np.arange(frame.shape[0]),
    )


def door_drawn_shut() -> tuple[OccupancyMap, np.ndarray]:
    """The hallway and room, the room's door drawn occupied on the grid but for a 0.1 m
    crack in its middle (as a doorway passed at speed, seen edge-on, can be drawn): the room
    is seen through the crack, and no doorway joins it to the hallway."""
    grid, walls = hallway_and_room()
    gx, gy = _cells(grid)
    door = (np.abs(gy - 0.7) <= 0.06) & (gx >= DOOR[0]) & (gx <= DOOR[1])
    crack = np.abs(gx - sum(DOOR) / 2) <= 0.05
    grid.logodds[door & ~crack] = 2.0
    return grid, walls


def look_at_the_door(grid: OccupancyMap) -> None:
    """What looking at the door from near draws: its cells free."""
    gx, gy = _cells(grid)
    door = (np.abs(gy - 0.7) <= 0.06) & (gx > DOOR[0] + 0.03) & (gx < DOOR[1] - 0.03)
    grid.logodds[door] = -2.0
    grid.version += 1


# --- the behaviours ---------------------------------------------------------------------------


def test_segment_rooms_says_where_the_floor_in_no_room_is() -> None:
    # the room behind the door drawn shut: its floor is in no room, and the point written is
    # inside the room (where PICO goes to look again)
    status, msg, board = segment_on(*door_drawn_shut())
    assert status == Status.FAILURE and board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN
    x, y = board.get(keys.UNCLAIMED_FLOOR)
    assert 1.0 < x < 4.0 and 0.7 < y < 3.7, (x, y, msg)


def test_a_hallway_as_wide_as_a_room_says_where() -> None:
    # test_rooms_from_grid's bay 1.9 x 2 m (x 2..3.9, y 0.7..2.7) merged into a 1.2 m hallway:
    # the point written lies where the hallway is as wide as a room (it was nowhere)
    status, msg, board = segment_on(*bay_merged_into_hallway())
    assert status == Status.FAILURE and "as wide as a room" in msg
    x, y = board.get(keys.UNCLAIMED_FLOOR)
    assert 2.0 < x < 3.9 and -0.5 < y < 2.7, (x, y, msg)


def test_plan_path_to_the_floor_no_room_holds() -> None:
    grid, walls = door_drawn_shut()
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.UNCLAIMED_FLOOR, (6.0, 0.0))
    status, msg = tick_once(PlanPathTo("plan", PlanPathTo.Params(to=PathGoal.UNCLAIMED_FLOOR)))
    assert status == Status.SUCCESS, msg
    route: Route = board.get(keys.ROUTE)
    assert np.hypot(route.waypoints[-1][0] - 6.0, route.waypoints[-1][1]) < 0.3
    # beyond the hallway's north wall, 2 m from where PICO can stand (a room whose doorway
    # is not drawn yet, seen from the hallway): it plans as near as it can (course seed
    # 3137: room E's floor 1.4 m from the arm's comfortable cells was "out of reach")
    board.set(keys.UNCLAIMED_FLOOR, (6.0, 2.4))
    status, msg = tick_once(PlanPathTo("plan", PlanPathTo.Params(to=PathGoal.UNCLAIMED_FLOOR)))
    assert status == Status.SUCCESS, msg
    route = board.get(keys.ROUTE)
    assert abs(route.waypoints[-1][0] - 6.0) < 0.3 and route.waypoints[-1][1] < 0.7
    board.set(keys.UNCLAIMED_FLOOR, None)
    status, msg = tick_once(PlanPathTo("plan", PlanPathTo.Params(to=PathGoal.UNCLAIMED_FLOOR)))
    assert status == Status.FAILURE and board.get(keys.FAILURE) is keys.FailureReason.NO_ROUTE


# --- the recovery in the tree -----------------------------------------------------------------

log: list[str] = []


def _stub(name: str, action: Any = None) -> type:
    """A scripted stand-in for ``name`` (``test_hospital_world._stub``) that takes the real
    one's parameters and writes what the grid tree's moves write."""
    return world_stub(
        name,
        action,
        params=next(c for c in behaviour_classes() if c.__name__ == name).Params,
        writes=(keys.WORLD_MODEL, keys.HALLWAY, keys.ROUTE, keys.OCCUPANCY, keys.FAILURE),
    )


def _start(self: PicoBehaviour) -> None:
    self.bb.set(keys.WORLD_MODEL, new_world_model())


def _hallway(self: PicoBehaviour) -> None:
    self.bb.set(keys.HALLWAY, Rectangle(4.0, 0.0, 0.0, 4.0, 0.7))


def _drive(self: PicoBehaviour) -> None:
    route: Route = self._read(keys.ROUTE)
    x, y = route.waypoints[-1]
    log.append(f"drive to ({x:.1f}, {y:.1f})")


def _drive_blocked(self: PicoBehaviour) -> Status:
    _drive(self)
    self.bb.set(keys.FAILURE, keys.FailureReason.SETPOINT_BLOCKED)
    return Status.FAILURE


def registry(looking_helps: bool, blocked: bool = False) -> Registry:
    """The real registry, the moves and the exploration scripted: the building is explored
    at once; a look all around draws the door free when ``looking_helps``; the drive is
    blocked short of its end when ``blocked``."""

    def look(self: PicoBehaviour) -> None:
        log.append("look")
        if looking_helps:
            look_at_the_door(self._read(keys.OCCUPANCY))

    stubs = {
        "StartWorldModel": _stub("StartWorldModel", _start),
        "MeasureHallway": _stub("MeasureHallway", _hallway),
        "IsExplored": _stub("IsExplored"),
        "FollowPath": _stub("FollowPath", _drive_blocked if blocked else _drive),
        "TurnInPlace": _stub("TurnInPlace", look),
        "SaveWorldModel": _stub("SaveWorldModel"),
    }
    reg = Registry.with_builtins()
    for cls in behaviour_classes():
        reg.register(stubs.get(cls.__name__, cls))
    reg.safety_decorator = "WallRepulsion"
    return reg


def explore(looking_helps: bool, blocked: bool = False) -> tuple[LocalisedBoard, Status]:
    log.clear()
    grid, walls = door_drawn_shut()
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.MAP_WALLS, walls)
    loaded = load_tree(
        PROJECT / "trees" / "hospital" / "explore_grid.yaml", registry(looking_helps)
    )
    ticks = tick_n(loaded.root, board, 100)
    return board, ticks[-1].status


def test_floor_in_no_room_is_driven_to_and_looked_at_then_segmented_again() -> None:
    # the door drawn shut: the tree drives as near the room seen through the crack as the
    # grid lets it (the hallway beside the door), looks all around (the door is drawn free),
    # segments again and succeeds (it failed at once)
    board, status = explore(looking_helps=True)
    assert status == Status.SUCCESS, log
    assert len(log) == 2 and log[0].startswith("drive to") and log[1] == "look"
    x, y = (float(v) for v in log[0][len("drive to (") : -1].split(", "))
    assert 1.0 < x < 3.0 and 0.0 < y < 0.7  # below the room, in the hallway
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert [r.kind for r in model.rooms].count("room") == 2


def test_a_look_that_changed_nothing_is_not_repeated_and_the_phase_fails_claiming_nothing() -> None:
    # course seed 3137: three looks at the same floor from the same place, 30 s without
    # moving, and the no-progress referee ended the run: the second look is skipped and the
    # phase fails (rooms_unseen) at once
    board, status = explore(looking_helps=False)
    assert status == Status.FAILURE
    assert log.count("look") == 1
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert [r.kind for r in model.rooms] == ["hallway"]  # the new model's, nothing claimed


def test_floor_looked_at_is_not_sent_again_but_other_floor_is() -> None:
    grid, walls = door_drawn_shut()
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.MAP_WALLS, walls)
    board.set(keys.HALLWAY, Rectangle(4.0, 0.0, 0.0, 4.0, 0.7))
    board.set(keys.WORLD_MODEL, new_world_model())
    node = SegmentRooms("segment")
    tick_once(node)
    first = board.get(keys.UNCLAIMED_FLOOR)
    status, msg = tick_once(node)
    assert first is not None and board.get(keys.UNCLAIMED_FLOOR) is None
    assert status == Status.FAILURE and "looked at already" in msg
    node.looked = [(first[0] + 1.0, first[1])]  # looked at elsewhere: this floor is new
    tick_once(node)
    assert board.get(keys.UNCLAIMED_FLOOR) == first


def test_blocked_short_of_the_floor_it_looks_from_as_near_as_it_got() -> None:
    # course seed 3137: the drive to room E's floor ended blocked 0.07 m before its end, and
    # the look was skipped three times: the phase failed without having looked
    board, status = explore(looking_helps=True, blocked=True)
    assert status == Status.SUCCESS, log
    assert log[1] == "look"
