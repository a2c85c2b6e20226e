"""MeasureRoom with a box standing in the room: its face is not a wall (generated hospitals
under moving_object: seed 49, a room measured 1.7 m wide instead of 4.3 m and a false door
between the box and the wall; seed 57, 2.6 m instead of 3.25 m, the object then lying
outside the room). Room B of the small hospital is 3 x 3 m (x 4..7, y -3.7..-0.7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import AddRoomToWorldModel, MeasureRoom
from pico_bt.behaviours.standing import outside_lines
from pico_bt.core import keys
from pico_bt.mapping.rooms import AveragedFeatures, Rectangle
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_find_object_moving import box_at
from tests.behaviours.test_hospital_exploration import WALLS, board_at, entered_b

POSE = (5.5, -1.1, -math.pi / 2)  # just inside B, looking in
TRUE_B = Rectangle.from_limits(np.array([5.5, -0.7]), -math.pi / 2, 0.0, 3.0, -1.5, 1.5)


@pytest.mark.parametrize(
    "box",
    [
        (4.9, -1.5),  # beside PICO, 0.7 m before the west wall: the side wall
        (5.5, -2.2),  # ahead, 1.5 m before the south wall (its door to C behind it): the end
        (6.2, -1.6),  # beside PICO on the other side
    ],
)
def test_a_box_standing_in_the_room_is_not_its_wall(box: tuple[float, float]) -> None:
    walls = np.vstack([WALLS, box_at(*box, side=0.4)])
    board = board_at(POSE, walls=walls, model=entered_b())
    [tick] = run(MeasureRoom("Measure"), board, 1, move=False)
    assert tick.status == Status.SUCCESS, tick.feedback
    rect: Rectangle = board.get(keys.ROOM_ESTIMATE)
    assert sorted(rect.size) == pytest.approx([3.0, 3.0], abs=0.05), rect.size
    assert rect.centre == pytest.approx((5.5, -2.2), abs=0.03)


def test_lines_inside_a_measured_room_are_not_its_walls() -> None:
    box = box_at(5.5, -2.2, side=0.4)
    wall = np.array([[4.0, -3.7, 5.1, -3.7]])
    assert outside_lines(np.vstack([box, wall]), TRUE_B).tolist() == wall.tolist()


def test_the_room_is_fitted_again_without_the_lines_inside_it() -> None:
    """AddRoomToWorldModel refits the room from every scan's lines: the box's are left out."""
    board = board_at(POSE, model=entered_b())
    run(MeasureRoom("Measure"), board, 1, move=False)
    rect: Rectangle = board.get(keys.ROOM_ESTIMATE)
    lines = np.vstack([rect.sides(), box_at(4.9, -1.5, side=0.4)])
    board.set(keys.FEATURES, AveragedFeatures((), lines, 10, POSE))
    [tick] = run(AddRoomToWorldModel("Add"), board, 1, move=False)
    assert tick.status == Status.SUCCESS
    assert sorted(board.get(keys.ROOM_ESTIMATE).size) == pytest.approx([3.0, 3.0], abs=0.05)


def seen_faces(box: np.ndarray) -> np.ndarray:
    """The faces of a box (counter-clockwise segments) that face PICO at ``POSE``."""
    d = box[:, 2:4] - box[:, 0:2]
    outward = np.stack([d[:, 1], -d[:, 0]], axis=1)
    return box[np.einsum("ij,ij->i", np.array(POSE[:2]) - box[:, 0:2], outward) > 0]


@pytest.mark.parametrize(
    "box",
    [
        (4.4, -2.1),  # 0.2 m from the west wall, 1.2 m in from the door (generated 43)
        (6.6, -2.6),  # 0.2 m from the east wall, 0.9 m before the south wall
        (5.5, -3.3),  # 0.2 m before the south wall, the end
    ],
)
def test_a_box_beside_a_wall_is_not_a_wall_when_refitted(box: tuple[float, float]) -> None:
    """A box 0.2 m from a wall does not lie wholly 0.3 m inside the room, yet its short
    faces, well inside it across, are no walls: the room refitted from every scan's lines
    (the box's faces among them, as the box walked past) keeps its size (generated hospital
    seed 43 under moving_object: a 3.35 x 3.45 m room measured at the entrance, refitted
    1.11 m deep on a box 0.2 m from its side wall, the door in its far side wall lost)."""
    board = board_at(POSE, model=entered_b())
    run(MeasureRoom("Measure"), board, 1, move=False)
    rect: Rectangle = board.get(keys.ROOM_ESTIMATE)
    shifted = [seen_faces(box_at(box[0] + dx, box[1], side=0.4)) for dx in (-0.03, 0.0, 0.03)]
    lines = np.vstack([rect.sides(), *shifted])
    board.set(keys.FEATURES, AveragedFeatures((), lines, 10, POSE))
    [tick] = run(AddRoomToWorldModel("Add"), board, 1, move=False)
    assert tick.status == Status.SUCCESS
    assert sorted(board.get(keys.ROOM_ESTIMATE).size) == pytest.approx([3.0, 3.0], abs=0.05)


def test_a_short_wall_piece_on_the_measured_wall_is_kept() -> None:
    """A short line on (or just inside) a measured wall is that wall, not a face."""
    piece = np.array([[4.05, -2.0, 4.05, -2.4]])  # 0.05 m inside the west wall, 0.4 m long
    assert outside_lines(piece, TRUE_B).tolist() == piece.tolist()
