"""``AddHallwayDoors``: the doors of the averaged scans lying in the hallway's walls go into
the world model; with ``AverageFeatures`` it is go_to_start.yaml's look along the hallway from
beside the start (generated hospitals 72 and 8002: a door from just behind to just beside the
start was never counted)."""

from __future__ import annotations

import math

import numpy as np
import py_trees
from py_trees.common import Status

from pico_bt.behaviours.exploration import AverageFeatures
from pico_bt.behaviours.hallway_doors import AddHallwayDoors
from pico_bt.core import keys
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import WorldModel, new_world_model
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run

# Hallway x 0..8, y -0.6..0.6 (the parking wall at x 0); room A south (x 0.35..3.55,
# y -3.2..-0.6) with a 1.1 m door at x 0.75..1.85, as on generated hospital 72 (the start
# was at x 0.9, beside it).
WALLS = segments(
    [(0.0, -0.6), (0.0, 0.6), (8.0, 0.6), (8.0, -0.6), (1.85, -0.6)],
    [(0.75, -0.6), (0.0, -0.6)],
    [(0.75, -0.6), (0.35, -0.6), (0.35, -3.2), (3.55, -3.2), (3.55, -0.6), (1.85, -0.6)],
)
HALL = Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 8.0, -0.6, 0.6)


def _look(yaw: float) -> tuple[Status, LocalisedBoard]:
    """Stand 0.5 m before the parking wall facing ``yaw``, average 10 scans, add the doors."""
    board = LocalisedBoard(odom_pose=(0.5, 0.0, yaw), walls=WALLS)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.5, y=0.0, yaw=yaw)))
    board.set(keys.HALLWAY, HALL)
    look = py_trees.composites.Sequence("Look", memory=True)
    look.add_children([AverageFeatures("Average"), AddHallwayDoors("Add")])
    ticks = run(look, board, 40, move=False)
    return ticks[-1].status, board


def _door_centres(board: LocalisedBoard) -> list[tuple[float, float]]:
    model: WorldModel = board.get(keys.WORLD_MODEL)
    return [(round(float(d.center[0]), 1), round(float(d.center[1]), 1)) for d in model.doors]


def test_facing_along_the_hallway_beside_the_start_the_door_there_is_added() -> None:
    status, board = _look(0.0)
    assert status == Status.SUCCESS
    assert _door_centres(board) == [(1.3, -0.6)]
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert model.doors[0].rooms[0] == model.current_room  # a door of the hallway


def test_facing_the_parking_wall_its_far_jamb_is_in_the_unseen_rear() -> None:
    # where the drive back ends: why go_to_start.yaml turns around before looking
    status, board = _look(math.pi)
    assert status == Status.SUCCESS
    assert _door_centres(board) == []


def test_only_doors_in_the_hallways_walls_and_only_in_the_hallway() -> None:
    board = LocalisedBoard(odom_pose=(0.5, 0.0, 0.0), walls=WALLS)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.5, y=0.0, yaw=0.0)))
    board.set(keys.HALLWAY, Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 8.0, 1.0, 2.2))
    look = py_trees.composites.Sequence("Look", memory=True)
    look.add_children([AverageFeatures("Average"), AddHallwayDoors("Add")])
    assert run(look, board, 40, move=False)[-1].status == Status.SUCCESS
    assert _door_centres(board) == []  # the door is not in this "hallway"'s walls
    model: WorldModel = board.get(keys.WORLD_MODEL)
    board.set(keys.WORLD_MODEL, model.model_copy(update={"current_room": 5}))
    add = AddHallwayDoors("Add")
    assert run(add, board, 1, move=False)[-1].status == Status.FAILURE
    assert run(AddHallwayDoors("Add"), LocalisedBoard(), 1)[-1].status == Status.FAILURE
