"""Exploration behaviours on ray-cast scans of a small hospital: averaging, the hallway, the
corridor drive, measuring and adding a room, re-scanning a door."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import (
    AddRoomToWorldModel,
    AverageFeatures,
    MeasureHallway,
    MeasureRoom,
    RescanDoor,
)
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.core import keys
from pico_bt.core.io import Command
from pico_bt.mapping.rooms import AveragedFeatures, Rectangle
from pico_bt.mapping.world_model import HALLWAY_ID, Door, Room, WorldModel, move_to, new_world_model
from pico_bt.mapping.world_model import Pose2D as ModelPose
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model, run, small_hospital

WALLS = small_hospital()


def board_at(
    pose: tuple[float, float, float], walls: np.ndarray = WALLS, model: WorldModel | None = None
) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=pose, walls=walls)
    board.set(
        keys.WORLD_MODEL,
        model
        if model is not None
        else new_world_model(ModelPose(x=pose[0], y=pose[1], yaw=pose[2])),
    )
    board.set(keys.DOOR_STACK, [])
    return board


# --- AverageFeatures ----------------------------------------------------------------------


def test_average_features_keeps_the_doors_in_view_with_their_lines() -> None:
    board = board_at((2.5, 0.0, math.pi / 2))
    ticks = run(AverageFeatures("Average"), board, 30, move=False)
    assert ticks[-1].status == Status.SUCCESS and len(ticks) == 10  # one scan a tick
    f: AveragedFeatures = board.get(keys.FEATURES)
    assert f.scans == 10 and len(f.lines) >= 10
    [door] = [d for d in f.doors if d.count >= 5]
    assert np.allclose(door.centre, (2.5, 0.7), atol=0.03) and door.width == pytest.approx(
        0.8, abs=0.04
    )
    assert all(t.command.is_stop for t in ticks)


@pytest.mark.parametrize(("with_door", "kept"), [(5, True), (4, False)])
def test_a_door_is_kept_when_seen_in_half_of_the_scans(with_door: int, kept: bool) -> None:
    closed = np.vstack([WALLS, segments([(2.1, 0.7), (2.9, 0.7)])])
    board = board_at((2.5, 0.0, math.pi / 2))
    node = AverageFeatures("Average")
    for k in range(10):
        board.walls = WALLS if k < with_door else closed
        run(node, board, 1, move=False)
    f: AveragedFeatures = board.get(keys.FEATURES)
    assert node.status == Status.SUCCESS
    assert any(np.allclose(d.centre, (2.5, 0.7), atol=0.05) for d in f.doors) is kept


def test_average_features_waits_until_the_robot_stands_still() -> None:
    board = board_at((2.5, 0.0, math.pi / 2))
    board.set_sent(Command(0.3, 0.0, 0.0))
    node = AverageFeatures("Average")
    [tick] = run(node, board, 1, move=False)
    assert tick.status == Status.RUNNING and node.count == 0  # the scan taken moving is not used


def test_average_features_appends_after_the_turn() -> None:
    board = board_at((2.5, 2.2, math.pi / 2))
    run(AverageFeatures("Average"), board, 30, move=False)
    first: AveragedFeatures = board.get(keys.FEATURES)
    board.odom_pose = (2.5, 2.2, -math.pi / 2)
    run(AverageFeatures("Again", AverageFeatures.Params(append=True)), board, 30, move=False)
    both: AveragedFeatures = board.get(keys.FEATURES)
    assert len(both.lines) > len(first.lines) and len(both.doors) >= len(first.doors)


# --- MeasureHallway and ExploreCorridor -----------------------------------------------------


def test_measure_hallway_finds_its_axis_and_walls() -> None:
    board = board_at((0.6, 0.1, 0.15))  # turned 8.6 degrees off the axis
    [tick] = run(MeasureHallway("Measure"), board, 1, move=False)
    assert tick.status == Status.SUCCESS
    hall: Rectangle = board.get(keys.HALLWAY)
    assert abs(hall.angle) < 0.01 and hall.half_v == pytest.approx(0.7, abs=0.02)
    assert hall.cy == pytest.approx(0.0, abs=0.02)


def test_measure_hallway_fails_in_open_space() -> None:
    board = board_at((0.0, 0.0, 0.0), walls=segments([(5.0, -5.0), (5.0, 5.0)]))
    [tick] = run(MeasureHallway("Measure"), board, 1, move=False)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.HALLWAY_NOT_FOUND


def test_explore_corridor_counts_the_doors_to_the_end_and_fills_the_world_model() -> None:
    board = board_at((0.6, 0.1, 0.0))
    run(MeasureHallway("Measure"), board, 1, move=False)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=1.0))
    ticks = run(node, board, 300)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose[0] == pytest.approx(7.0, abs=0.06)  # type: ignore[index]
    model: WorldModel = board.get(keys.WORLD_MODEL)
    centres = sorted(
        (round(float(d.center[0]), 1), round(float(d.center[1]), 1)) for d in model.doors
    )
    assert centres == [(2.5, 0.7), (5.5, -0.7)]  # door C is in room B's wall: not the hallway's
    hall = model.room(HALLWAY_ID)
    assert hall.explored and len(hall.corners) == 4
    assert max(abs(t.pose[1]) for t in ticks if t.pose) < 0.12  # on the centre line


def test_explore_corridor_back_to_the_start_stops_before_the_parking_wall() -> None:
    board = board_at((6.0, 0.0, math.pi))
    board.set(keys.HALLWAY, Rectangle.from_limits(np.zeros(2), 0.0, -0.5, 8.0, -0.7, 0.7))
    ticks = run(
        ExploreCorridor("Back", ExploreCorridor.Params(toward="start", stop_m=0.5)), board, 300
    )
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose[0] == pytest.approx(0.5, abs=0.06)  # type: ignore[index]
    hall: Rectangle = board.get(keys.HALLWAY)
    assert hall.to_frame(np.array([0.0, 0.0]))[0] == pytest.approx(
        -hall.half_u, abs=0.03
    )  # the parking wall


def test_explore_corridor_needs_the_hallway_measured() -> None:
    board = board_at((0.6, 0.0, 0.0))
    [tick] = run(ExploreCorridor("Corridor"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.HALLWAY_NOT_FOUND


# --- MeasureRoom and AddRoomToWorldModel ----------------------------------------------------


def entered_b() -> WorldModel:
    """The hallway known with B's door; PICO just passed it into B (room 1)."""
    model = new_world_model(ModelPose(x=5.5, y=0.0))
    model = model.model_copy(
        update={
            "doors": (Door(id=0, p1=(5.1, -0.7), p2=(5.9, -0.7), rooms=(0,), normal=(0.0, 1.0)),),
            "rooms": (Room(id=0, name="hallway", kind="hallway", doors=(0,), explored=True),),
        }
    )
    return move_to(model, ModelPose(x=5.5, y=-1.1, yaw=-math.pi / 2))


def test_measure_room_measures_the_room_just_entered() -> None:
    board = board_at((5.5, -1.1, -math.pi / 2), model=entered_b())
    [tick] = run(MeasureRoom("Measure"), board, 1, move=False)
    assert tick.status == Status.SUCCESS
    rect: Rectangle = board.get(keys.ROOM_ESTIMATE)
    assert sorted(rect.size) == pytest.approx([3.0, 3.0], abs=0.05)
    assert rect.centre == pytest.approx((5.5, -2.2), abs=0.03)


def test_measure_room_fails_when_its_walls_are_not_in_view() -> None:
    board = board_at(
        (5.5, -1.1, -math.pi / 2), walls=segments([(0.0, -0.7), (8.0, -0.7)]), model=entered_b()
    )
    [tick] = run(MeasureRoom("Measure"), board, 1, move=False)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOM_NOT_MEASURED


def test_add_room_puts_its_corners_and_the_door_in_its_wall_in_the_world_model() -> None:
    board = board_at((5.5, -2.0, -math.pi / 2), model=entered_b())
    board.set(
        keys.ROOM_ESTIMATE,
        Rectangle.from_limits(np.array([5.5, -0.7]), -math.pi / 2, 0.0, 3.0, -1.5, 1.5),
    )
    run(AverageFeatures("Average"), board, 30, move=False)
    board.odom_pose = (5.5, -2.0, math.pi / 2)
    run(AverageFeatures("Again", AverageFeatures.Params(append=True)), board, 30, move=False)
    [tick] = run(AddRoomToWorldModel("Add"), board, 1, move=False)
    assert tick.status == Status.SUCCESS and "1 new door" in tick.feedback
    model: WorldModel = board.get(keys.WORLD_MODEL)
    room = model.room(model.current_room)
    assert room.explored and len(room.corners) == 4
    got = sorted((round(c.x, 1), round(c.y, 1)) for c in room.corners)
    assert got == [(4.0, -3.7), (4.0, -0.7), (7.0, -3.7), (7.0, -0.7)]
    new = [d for d in model.doors if d.id != 0]
    assert len(new) == 1 and np.allclose(new[0].center, (5.5, -3.7), atol=0.03)
    assert new[0].rooms == (room.id,)  # the room behind it is not known yet


# --- RescanDoor ---------------------------------------------------------------------------


def test_rescan_moves_the_missed_door_to_where_it_is_seen() -> None:
    model = hospital_model()
    off = model.door(0).model_copy(update={"p1": (2.35, 0.7), "p2": (3.15, 0.7)})
    model = model.model_copy(update={"doors": (off, *model.doors[1:])})
    board = board_at((2.6, 0.2, math.pi / 2), model=model)
    board.set(keys.DOOR_STACK, [0])
    ticks = run(RescanDoor("Rescan"), board, 40, move=False)
    assert ticks[-1].status == Status.SUCCESS
    assert np.allclose(board.get(keys.WORLD_MODEL).door(0).center, (2.5, 0.7), atol=0.03)


def test_rescan_fails_when_the_door_is_not_there() -> None:
    closed = np.vstack([WALLS, segments([(2.1, 0.7), (2.9, 0.7)])])
    board = board_at((2.5, 0.2, math.pi / 2), walls=closed, model=hospital_model())
    board.set(keys.DOOR_STACK, [0])
    ticks = run(RescanDoor("Rescan"), board, 40, move=False)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.DOOR_MISSED
