"""A room of the world model parted by a wall it holds: two rooms counted as one.

On the runs' own world models (saved at the end, grid and walls with them) of the held-out
course runs whose tree claimed success with a room never told apart: generated course
12597 (realistic: "7 of 8 rooms found", rooms D and F through their 1.3 m doorway one room
G, the wall between them in the line map only, the grid carved it free) and 12713
(``--profiles emc2018``: "5 of 6", rooms A and C through their 1.0 m doorway one room F, the
wall between them on the grid); and on rooms drawn wall by wall: the wall between two rooms
counts, clutter and cabinets do not.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.world import IsEveryRoomOneRoom
from pico_bt.core import keys
from pico_bt.mapping.partitions import parted_model_rooms, parted_rooms, wall_points
from pico_bt.mapping.persistence import load_world_model
from tests.behaviours.helpers import Board, tick_n

DATA = Path(__file__).parent / "data"


def _model(name: str):  # type: ignore[no-untyped-def]
    return load_world_model(DATA / name)


@pytest.mark.parametrize(
    ("name", "room", "xy", "along"),
    [
        # D and F of the map as the model's G: the wall at map y 5.05 (model 4.4)
        ("world_model_course_12597.json", "G", (8.4, 4.4), True),
        # A and C of the map as the model's F: the wall at map x -6.525 (model 2.7)
        ("world_model_course_12713_emc2018.json", "F", (2.7, 1.7), False),
    ],
)
def test_the_runs_own_model_has_a_room_parted_in_two(
    name: str, room: str, xy: tuple[float, float], along: bool
) -> None:
    model = _model(name)
    [p] = parted_model_rooms(model)
    names = {r.id: r.name for r in model.rooms}
    assert names[p.room] == room
    assert p.along is along
    assert math.dist((p.x, p.y), xy) < 0.5
    assert 0.4 <= p.covered < 0.7 and 0.8 <= p.gap <= 1.4


@pytest.mark.parametrize(
    "name", ["world_model_course_12597.json", "world_model_course_12713_emc2018.json"]
)
def test_the_tree_does_not_claim_success_with_a_room_parted(name: str) -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, _model(name))
    [tick] = tick_n(IsEveryRoomOneRoom("One room each?"), board, 1)
    assert tick.status == Status.FAILURE
    assert "two rooms as one" in tick.feedback
    assert board.get(keys.FAILURE) == keys.FailureReason.ROOMS_UNSEEN


def test_the_runs_other_rooms_are_one_room_each() -> None:
    """Every other room of both runs, cabinets, clutter and all, is one room."""
    for name in ("world_model_course_12597.json", "world_model_course_12713_emc2018.json"):
        model = _model(name)
        [p] = parted_model_rooms(model)
        rest = model.model_copy(update={"rooms": tuple(r for r in model.rooms if r.id != p.room)})
        assert parted_model_rooms(rest) == []
        board = Board()
        board.set(keys.WORLD_MODEL, rest)
        [tick] = tick_n(IsEveryRoomOneRoom("One room each?"), board, 1)
        assert tick.status == Status.SUCCESS


# --- rooms drawn wall by wall (axis 0; a box 0..4 x 0..3 m) ---------------------------------

BOX = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]])
SIDES = np.array([[0, 0, 4, 0], [4, 0, 4, 3], [4, 3, 0, 3], [0, 3, 0, 0]], dtype=float)


def _parted(walls: list[list[float]], axis: float = 0.0, grid: bool = False) -> list:  # type: ignore[type-arg]
    c, s = math.cos(axis), math.sin(axis)
    turn = np.array([[c, -s], [s, c]])
    w = np.vstack([SIDES, np.asarray(walls, dtype=float).reshape(-1, 4)])
    w = np.hstack([w[:, :2] @ turn.T, w[:, 2:] @ turn.T])
    box = BOX @ turn.T
    if grid:  # the same walls as the grid's occupied cells, not as lines
        return parted_rooms([(1, box)], axis, wall_points(w), np.zeros((0, 4)))
    return parted_rooms([(1, box)], axis, np.zeros((0, 2)), w)


@pytest.mark.parametrize("axis", [0.0, 0.05, -0.4])
@pytest.mark.parametrize("grid", [False, True])
def test_a_wall_with_a_doorway_across_the_box_parts_it(axis: float, grid: bool) -> None:
    # across the 4 m: x = 2.0 from y 0 to 1.0 and 2.2 to 3 (a 1.2 m doorway)
    [p] = _parted([[2.0, 0.0, 2.0, 1.0], [2.0, 2.2, 2.0, 3.0]], axis, grid)
    assert p.along is False and abs(p.gap - 1.2) < 0.15
    # along: y = 1.5 from x 0 to 1 and 2.3 to 4
    [p] = _parted([[0.0, 1.5, 1.0, 1.5], [2.3, 1.5, 4.0, 1.5]], axis, grid)
    assert p.along is True


@pytest.mark.parametrize(
    "walls",
    [
        [],  # an empty room
        [[0.0, 1.5, 1.2, 1.5]],  # clutter along the axis from one wall
        [[1.0, 1.4, 2.2, 1.5]],  # free-standing clutter
        [[0.5, 0.5, 1.5, 2.5]],  # a diagonal piece
        # cabinets at both side walls, at different depths
        [[0.0, 1.2, 0.5, 1.2], [0.5, 1.2, 0.5, 2.0], [0.5, 2.0, 0.0, 2.0]],
        [[4.0, 1.6, 3.5, 1.6], [3.5, 1.6, 3.5, 2.4], [3.5, 2.4, 4.0, 2.4]],
        # the parting wall too near a side: a cabinet row, no room beyond it
        [[0.0, 0.6, 1.0, 0.6], [2.3, 0.6, 4.0, 0.6]],
        # a doorway wider than a door: two stubs at the side walls
        [[0.0, 1.5, 0.5, 1.5], [3.6, 1.5, 4.0, 1.5]],
    ],
)
def test_clutter_cabinets_and_stubs_part_no_room(walls: list[list[float]]) -> None:
    assert _parted(walls) == []
    assert _parted(walls, grid=True) == []
