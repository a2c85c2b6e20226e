"""World-model behaviours and the door stack's depth-first order.

The depth-first test runs the real ``trees/hospital/explore.yaml`` with scripted
stand-ins for the moves (they move PICO in the world model and add the doors a scripted
hospital has), so it checks the tree's logic: nested rooms before siblings, never a room
twice, backing out through the entrance.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from py_trees.common import Access, Status
from pydantic import ConfigDict, create_model

from pico_bt.behaviours import behaviour_classes
from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.exploration import add_doors
from pico_bt.behaviours.world import (
    DropNextDoor,
    IsDoorStackEmpty,
    IsInHallway,
    IsInRoomOfNextDoor,
    LoadWorldModel,
    PushRoomDoors,
    SaveWorldModel,
    StartWorldModel,
    room_at,
)
from pico_bt.control.planning import passage_points
from pico_bt.core import keys
from pico_bt.mapping.persistence import load_world_model
from pico_bt.mapping.rooms import AveragedDoor
from pico_bt.mapping.world_model import (
    HALLWAY_ID,
    WorldModel,
    mark_explored,
    move_to,
    new_world_model,
)
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.trees.loader import load_tree
from pico_bt.trees.registry import Registry
from tests.behaviours.helpers import Board, tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model

PROJECT = Path(__file__).resolve().parents[2]


# --- start, save, load ------------------------------------------------------------------------


def test_start_world_model_holds_only_the_hallway() -> None:
    board = Board()
    [tick] = tick_n(StartWorldModel("Start"), board, 1)
    assert tick.status == Status.SUCCESS
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert [r.kind for r in model.rooms] == ["hallway"] and model.doors == ()
    assert board.get(keys.DOOR_STACK) == [] and board.get(keys.MAPPING) is True
    assert board.get(keys.MAP_WALLS).shape == (0, 4)


def test_save_writes_the_model_with_the_mapped_walls(tmp_path: Path) -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model())
    board.set(keys.MAP_WALLS, np.array([[0.0, 0.7, 2.1, 0.7], [2.9, 0.7, 8.0, 0.70001]]))
    board.set(keys.WORLD_MODEL_OUT, str(tmp_path / "wm.json"))
    node = SaveWorldModel("Save")
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.SUCCESS and "saved 3 rooms, 3 doors" in tick.feedback
    loaded = load_world_model(tmp_path / "wm.json")
    assert loaded.walls == ((0.0, 0.7, 2.1, 0.7), (2.9, 0.7, 8.0, 0.7))
    assert loaded.rooms == hospital_model().rooms


def test_save_without_a_file_succeeds_and_says_so() -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model())
    [tick] = tick_n(SaveWorldModel("Save"), board, 1)
    assert tick.status == Status.SUCCESS and "not saved" in tick.feedback


def test_save_fails_with_a_reason_without_a_model() -> None:
    board = Board()
    [tick] = tick_n(SaveWorldModel("Save"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_WORLD_MODEL


def test_load_gives_the_localiser_the_walls_and_stops_the_mapping(tmp_path: Path) -> None:
    model = hospital_model(current_room=3, pose=(5.5, -5.0, 1.0)).model_copy(
        update={"walls": ((0.0, 0.7, 2.1, 0.7),)}
    )
    path = tmp_path / "wm.json"
    path.write_text(
        json.dumps(
            {
                "schema": "pico-bt/world-model",
                "version": 1,
                "world_model": model.model_dump(mode="json"),
            }
        )
    )
    board = LocalisedBoard(odom_pose=(0.1, 0.0, 0.0))
    board.set(keys.WORLD_MODEL_FILE, str(path))
    [tick] = tick_n(LoadWorldModel("Load"), board, 1)
    assert tick.status == Status.SUCCESS
    loaded: WorldModel = board.get(keys.WORLD_MODEL)
    assert loaded.current_room == HALLWAY_ID  # PICO is at the start, not where it saved
    assert board.get(keys.MAPPING) is False
    np.testing.assert_allclose(board.get(keys.MAP_WALLS), [[0.0, 0.7, 2.1, 0.7]])
    assert board.get(keys.POSE_RESET) == [(0.1, 0.0, 0.0), (5.5, -5.0, 1.0), (0.0, 0.0, 0.0)]


@pytest.mark.parametrize("text", [None, "{not json"])
def test_load_fails_with_a_reason_without_a_good_file(tmp_path: Path, text: str | None) -> None:
    board = Board()
    if text is not None:
        (tmp_path / "wm.json").write_text(text)
        board.set(keys.WORLD_MODEL_FILE, str(tmp_path / "wm.json"))
    [tick] = tick_n(LoadWorldModel("Load"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_WORLD_MODEL


@pytest.mark.parametrize(
    ("xy", "room"),
    [((0.5, 0.0), 0), ((2.5, 2.0), 1), ((5.5, -2.0), 2), ((5.5, -5.0), 3), ((20.0, 0.0), 0)],
)
def test_room_at_finds_the_room_by_its_corners(xy: tuple[float, float], room: int) -> None:
    assert room_at(hospital_model(), np.array(xy)) == room


# --- questions --------------------------------------------------------------------------------


@pytest.mark.parametrize(("room", "expected"), [(0, Status.SUCCESS), (2, Status.FAILURE)])
def test_is_in_hallway(room: int, expected: Status) -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model(current_room=room))
    [tick] = tick_n(IsInHallway("In hallway?"), board, 1)
    assert tick.status == expected


@pytest.mark.parametrize(("stack", "expected"), [([], Status.SUCCESS), ([1], Status.FAILURE)])
def test_is_door_stack_empty(stack: list[int], expected: Status) -> None:
    board = Board()
    board.set(keys.DOOR_STACK, stack)
    [tick] = tick_n(IsDoorStackEmpty("Empty?"), board, 1)
    assert tick.status == expected


@pytest.mark.parametrize(
    ("room", "top", "expected"),
    [
        (0, 1, Status.SUCCESS),
        (2, 1, Status.SUCCESS),
        (2, 2, Status.SUCCESS),
        (0, 2, Status.FAILURE),
        (1, 2, Status.FAILURE),
    ],
)
def test_is_in_room_of_next_door(room: int, top: int, expected: Status) -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model(current_room=room))
    board.set(keys.DOOR_STACK, [0, top])
    [tick] = tick_n(IsInRoomOfNextDoor("Here?"), board, 1)
    assert tick.status == expected


def test_push_room_doors_pushes_unknown_doors_nearest_on_top_and_no_door_twice() -> None:
    model = new_world_model(ModelPose(x=7.5, y=0.0))
    doors = [
        AveragedDoor(a, b, 5, 0.01)
        for a, b in [((2.1, 0.7), (2.9, 0.7)), ((5.1, -0.7), (5.9, -0.7)), ((6.5, 0.7), (7.3, 0.7))]
    ]
    model, added = add_doors(model, doors)
    assert added == 3
    board = LocalisedBoard(odom_pose=(7.5, 0.0, 0.0))
    board.set(keys.WORLD_MODEL, model)
    board.set(keys.DOOR_STACK, [])
    board.set(keys.UNREACHABLE_DOORS, [])
    node = PushRoomDoors("Push")
    tick_n(node, board, 1)
    assert board.get(keys.DOOR_STACK) == [0, 1, 2]  # door 2 (x 6.9) is nearest: on top
    tick_n(node, board, 1)
    assert board.get(keys.DOOR_STACK) == [0, 1, 2]  # already on the stack: not again
    board.set(keys.DOOR_STACK, [])
    board.set(keys.UNREACHABLE_DOORS, [1])
    tick_n(node, board, 1)
    assert board.get(keys.DOOR_STACK) == [0, 2]  # unreachable: not again


def test_push_room_doors_skips_doors_into_known_rooms() -> None:
    board = LocalisedBoard()
    board.set(keys.WORLD_MODEL, hospital_model(current_room=2))
    board.set(keys.DOOR_STACK, [])
    [tick] = tick_n(PushRoomDoors("Push"), board, 1)
    assert tick.status == Status.SUCCESS and board.get(keys.DOOR_STACK) == []


def test_drop_next_door_pops_and_remembers_it() -> None:
    board = Board()
    board.set(keys.DOOR_STACK, [3, 4])
    [tick] = tick_n(DropNextDoor("Drop"), board, 1)
    assert tick.status == Status.SUCCESS
    assert board.get(keys.DOOR_STACK) == [3] and board.get(keys.UNREACHABLE_DOORS) == [4]
    board.set(keys.DOOR_STACK, [])
    [tick] = tick_n(DropNextDoor("Drop"), board, 1)
    assert tick.status == Status.FAILURE


# --- the depth-first order through the real tree ---------------------------------------------

# A scripted hospital: hallway doors (x ranges on y = +-0.7) and, per room (keyed by the door
# it is entered by), the other doors it has. P2 -> P4 -> P5 is a chain, P3 -> P6 a nest.
D1 = ((2.0, 0.7), (2.8, 0.7))  # P1, north
D2 = ((6.0, -0.7), (6.8, -0.7))  # P2, south
D3 = ((9.0, 0.7), (9.8, 0.7))  # P3, north
D4 = ((6.0, -3.7), (6.8, -3.7))  # P4 behind P2
D5 = ((6.0, -6.7), (6.8, -6.7))  # P5 behind P4
D6 = ((11.0, 1.5), (11.0, 2.3))  # P6 behind P3, in its east wall
BEHIND = {"P1": [], "P2": [D4], "P3": [D6], "P4": [D5], "P5": [], "P6": []}
ENTERED_BY = {D1: "P1", D2: "P2", D3: "P3", D4: "P4", D5: "P5", D6: "P6"}
log: list[str] = []


def _key(door: Any) -> tuple[tuple[float, float], tuple[float, float]]:
    for d in ENTERED_BY:
        if np.allclose(np.mean(d, axis=0), door.center, atol=1e-6):
            return d
    raise KeyError(door)


def _stub(
    name: str,
    action: Any = None,
    fields: tuple[str, ...] = (),
    params: Any = None,
    writes: tuple[str, ...] = (keys.WORLD_MODEL, keys.DOOR_STACK, keys.FAILURE),
) -> type:
    """A behaviour class called ``name`` that runs ``action(self)`` and succeeds (or returns
    what ``action`` returns); it accepts the parameters ``fields`` of the real one (or takes
    ``params``, a Params class) and may write the keys ``writes``."""
    if params is None:
        params = create_model(
            f"{name}Params",
            __config__=ConfigDict(extra="forbid"),
            **{f: (Any, None) for f in fields},
        )

    def init(self: PicoBehaviour, name: str, params: Any = None) -> None:
        PicoBehaviour.__init__(self, name, params)
        for key in writes:
            self.bb.register_key(key, access=Access.WRITE)

    kind = name

    def update(self: PicoBehaviour) -> Status:
        status = action(self) if action is not None else None
        self.feedback_message = f"{kind} (scripted)"
        return status if isinstance(status, Status) else Status.SUCCESS

    return type(name, (PicoBehaviour,), {"Params": params, "update": update, "__init__": init})


def _pass_door(self: PicoBehaviour) -> None:
    model: WorldModel = self._read(keys.WORLD_MODEL)
    stack = list(self._read(keys.DOOR_STACK) or [])
    here = model.current_room
    if self.params.door == "entrance":
        door = model.door(model.room(here).entrance)
        log.append(f"out of {ENTERED_BY[_key(door)]}")
    else:
        door = model.door(stack.pop())
    front, behind = passage_points(door, here)
    model = move_to(model, ModelPose(x=float(front[0]), y=float(front[1])))
    model = move_to(model, ModelPose(x=float(behind[0]), y=float(behind[1])))
    if self.params.door != "entrance":
        log.append(f"into {ENTERED_BY[_key(door)]}")
    self.bb.set(keys.WORLD_MODEL, model)
    self.bb.set(keys.DOOR_STACK, stack)


def _explore(self: PicoBehaviour) -> None:
    model: WorldModel = self._read(keys.WORLD_MODEL)
    room = model.room(model.current_room)
    name = ENTERED_BY[_key(model.door(room.entrance))]
    doors = [AveragedDoor(a, b, 10, 0.0) for a, b in BEHIND[name]]
    model, _ = add_doors(model, doors)
    self.bb.set(keys.WORLD_MODEL, mark_explored(model, room.id))


def _corridor(self: PicoBehaviour) -> None:
    """The corridor driven to its end: PICO at x 10.5 has seen the hallway's three doors."""
    model: WorldModel = self._read(keys.WORLD_MODEL)
    model = move_to(model, ModelPose(x=10.5, y=0.0))
    model, _ = add_doors(model, [AveragedDoor(a, b, 10, 0.0) for a, b in (D1, D2, D3)])
    self.bb.set(keys.WORLD_MODEL, mark_explored(model, HALLWAY_ID))


def scripted_registry(**overrides: type) -> Registry:
    """The real registry with the moves replaced by scripted stand-ins (and ``overrides``)."""
    stubs: dict[str, type] = {
        "PlanRoute": _stub(
            "PlanRoute", fields=("to", "before_m", "parking_approach_m", "max_speed")
        ),
        "FollowRoute": _stub("FollowRoute", fields=("stop", "reach_m", "reach_yaw_rad")),
        "PassThroughDoor": _stub(
            "PassThroughDoor", _pass_door, ("door", "stop", "after_m", "max_speed", "backward")
        ),
        "TurnToView": _stub("TurnToView", fields=("min_sightings",)),
        "MeasureRoom": _stub("MeasureRoom"),
        "AverageFeatures": _stub("AverageFeatures", fields=("scans", "append")),
        "TurnInPlace": _stub("TurnInPlace", fields=("angle_deg",)),
        "AddRoomToWorldModel": _stub("AddRoomToWorldModel", _explore),
        "MeasureHallway": _stub("MeasureHallway"),
        "ExploreCorridor": _stub(
            "ExploreCorridor",
            _corridor,
            (
                "toward",
                "stop_m",
                "stop_when_seen",
                "watch_beside_start",
                "walls_as_seen",
                "drive_on_m",
            ),
        ),
        **overrides,
    }
    reg = Registry.with_builtins()
    for cls in behaviour_classes():
        reg.register(stubs.get(cls.__name__, cls))
    reg.safety_decorator = "WallRepulsion"
    return reg


def run_visits(registry: Registry) -> tuple[LocalisedBoard, list[Any]]:
    """Run explore.yaml: the corridor (scripted) leaves PICO at its end, then the doors."""
    log.clear()
    board = LocalisedBoard(odom_pose=(10.5, 0.0, 0.0))
    loaded = load_tree(PROJECT / "trees" / "hospital" / "explore.yaml", registry)
    return board, tick_n(loaded.root, board, 400, move=False)


def test_the_door_stack_explores_depth_first_never_a_room_twice() -> None:
    board, ticks = run_visits(scripted_registry())
    assert ticks[-1].status == Status.SUCCESS
    assert log == [
        "into P3", "into P6", "out of P6", "out of P3",  # nearest door first, its nest before backing out
        "into P2", "into P4", "into P5", "out of P5", "out of P4", "out of P2",  # a chain, room by room
        "into P1",
        "out of P1",  # back to the hallway at the end
    ]  # fmt: skip
    final: WorldModel = board.get(keys.WORLD_MODEL)
    assert all(r.explored for r in final.rooms) and len(final.rooms) == 7
    assert sorted(r.depth for r in final.rooms) == [0, 1, 1, 1, 2, 2, 3]
    assert board.get(keys.DOOR_STACK) == []


def _blocked_at_p3(self: PicoBehaviour) -> Status:
    model: WorldModel = self._read(keys.WORLD_MODEL)
    stack = self._read(keys.DOOR_STACK) or []
    if stack and model.door(stack[-1]).center[0] > 9.0 and model.current_room == HALLWAY_ID:
        self.bb.set(keys.FAILURE, keys.FailureReason.SETPOINT_BLOCKED)
        return Status.FAILURE
    return Status.SUCCESS


def test_a_door_that_cannot_be_reached_is_given_up_and_the_rest_explored() -> None:
    follow = _stub("FollowRoute", _blocked_at_p3, ("stop", "reach_m", "reach_yaw_rad"))
    board, ticks = run_visits(scripted_registry(FollowRoute=follow))
    assert ticks[-1].status == Status.SUCCESS
    assert log[0] == "into P2" and log[-2:] == ["into P1", "out of P1"] and "into P3" not in log
    model: WorldModel = board.get(keys.WORLD_MODEL)
    [p3_door] = [d.id for d in model.doors if d.center[0] > 9.0]
    assert board.get(keys.UNREACHABLE_DOORS) == [p3_door]
