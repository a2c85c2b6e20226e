"""The corridor drive that stops once nothing is left to see (``stop_when_seen``): the wall
coverage it reads (``pico_bt.mapping.wall_coverage``) and the drive on ray-cast scans."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import ExploreCorridor, MeasureHallway, add_doors
from pico_bt.behaviours.world import NearestTo, PushRoomDoors
from pico_bt.core import keys
from pico_bt.mapping.rooms import AveragedDoor, Rectangle
from pico_bt.mapping.wall_coverage import WallCoverage
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import WorldModel, new_world_model
from tests.behaviours.helpers import segments, tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard, run, small_hospital

# --- WallCoverage -----------------------------------------------------------------------------


def _walls(gap: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """Points every 0.1 m on both side walls (v = +-0.7) of 0..8 m, but for ``gap`` on the left."""
    u = np.arange(0.0, 8.0, 0.1)
    left = u if gap is None else u[(u < gap[0]) | (u > gap[1])]
    end_v = np.arange(-0.7, 0.71, 0.1)
    along = np.concatenate([u, left, np.full(len(end_v), 8.0)])
    v = np.concatenate([np.full(len(u), -0.7), np.full(len(left), 0.7), end_v])
    return along, v


def test_solid_walls_leave_nothing_unseen() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    cov.add_points(*_walls(None), end=8.0)
    assert cov.unseen(0.5, 8.0) > 7.0  # one scan is not enough: a stray return is one scan's
    cov.add_points(*_walls(None), end=8.0)
    assert cov.unseen(0.5, 8.0) == 0.0


def test_a_gap_a_door_fits_in_stays_unseen_until_a_door_explains_it() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for _ in range(2):
        cov.add_points(*_walls((6.0, 6.6)), end=8.0)
    # the last point before the gap at 5.9, the first after it at 6.6: 0.7 m less 2 x 0.15
    assert cov.unseen(0.5, 8.0) == pytest.approx(0.4, abs=0.06)
    assert cov.unseen(6.8, 8.0) == 0.0  # already behind
    cov.add_door(np.array([6.05, 6.55]), np.array([0.7, 0.7]), end=8.0)
    assert cov.unseen(0.5, 8.0) == 0.0


def test_points_off_the_wall_line_and_an_unseen_end_wall_do_not_count() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    along, v = _walls(None)
    side = along < 7.9
    for _ in range(2):
        cov.add_points(along[side], v[side] + 0.3, end=8.0)  # 0.3 m off: a room behind a door
    assert cov.unseen(0.5, 8.0) > 7.0
    for _ in range(2):
        cov.add_points(along[side], v[side], end=None)  # the side walls, the end wall not yet
    assert cov.unseen(0.5, 8.0) == pytest.approx(1.2, abs=0.06)  # 1.4 m end wall less corners


# --- ExploreCorridor(stop_when_seen) on ray-cast scans ------------------------------------------


def _board(walls: np.ndarray) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=(0.6, 0.0, 0.0), walls=walls)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.6, y=0.0, yaw=0.0)))
    board.set(keys.DOOR_STACK, [])
    run(MeasureHallway("Measure"), board, 1, move=False)
    return board


def _door_centres(board: LocalisedBoard) -> list[tuple[float, float]]:
    model: WorldModel = board.get(keys.WORLD_MODEL)
    return sorted((round(float(d.center[0]), 1), round(float(d.center[1]), 1)) for d in model.doors)


def test_the_drive_stops_once_the_walls_to_the_end_are_seen_with_the_same_doors() -> None:
    fixed, seen = _board(small_hospital()), _board(small_hospital())
    run(ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=1.0)), fixed, 300)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=1.0, stop_when_seen=True))
    ticks = run(node, seen, 300)
    assert ticks[-1].status == Status.SUCCESS
    x_fixed, x_seen = fixed.odom_pose[0], seen.odom_pose[0]  # type: ignore[index]
    assert x_fixed == pytest.approx(7.0, abs=0.06)
    assert x_seen < 5.0  # the last door (B, 5.1..5.9) counted and the rest solid wall
    assert _door_centres(seen) == _door_centres(fixed) == [(2.5, 0.7), (5.5, -0.7)]
    hall = seen.get(keys.HALLWAY)
    assert hall.to_frame(np.array([8.0, 0.0]))[0] == pytest.approx(hall.half_u, abs=0.05)
    assert seen.get(keys.WORLD_MODEL).room(0).explored


def _hall_with_door_near_the_end() -> np.ndarray:
    """Hallway 0..8 x -0.7..0.7, one 0.6 m door at x 7.1..7.7 on the left into a room."""
    return segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(8.0, -0.7), (8.0, 0.7)],
        [(0.0, -0.7), (8.0, -0.7)],
        [(0.0, 0.7), (7.1, 0.7)],
        [(7.7, 0.7), (8.0, 0.7)],
        [(6.0, 0.7), (6.0, 3.0), (8.0, 3.0), (8.0, 0.7)],
    )


def test_a_door_next_to_the_end_wall_is_counted_before_stopping() -> None:
    board = _board(_hall_with_door_near_the_end())
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=1.0, stop_when_seen=True))
    ticks = run(node, board, 300)
    assert ticks[-1].status == Status.SUCCESS
    assert _door_centres(board) == [(7.4, 0.7)]
    assert board.odom_pose[0] < 6.9  # type: ignore[index]


def test_a_wall_hidden_behind_a_box_keeps_the_drive_going_to_stop_m() -> None:
    walls = np.vstack(
        [
            _hall_with_door_near_the_end()[:3],
            segments([(0.0, 0.7), (8.0, 0.7)]),  # no door
            segments([(3.0, 0.35), (3.3, 0.35), (3.3, 0.65), (3.0, 0.65), (3.0, 0.35)]),
        ]
    )
    board = _board(walls)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=2.0, stop_when_seen=True))
    run(node, board, 400)
    # the wall right behind the box (x 3.3..3.6 on the left) is seen only from beside it
    assert board.odom_pose[0] > 3.0  # type: ignore[index]


# --- the hallway's doors visited from the far end back ------------------------------------------


def test_the_hallways_doors_are_pushed_nearest_the_end_wall_on_top_wherever_pico_stopped() -> None:
    model = new_world_model(ModelPose(x=0.6, y=0.0))
    doors = [
        AveragedDoor(a, b, 5, 0.01)
        for a, b in [((2.1, 0.7), (2.9, 0.7)), ((3.6, -0.7), (4.4, -0.7)), ((6.5, 0.7), (7.3, 0.7))]
    ]
    model, _ = add_doors(model, doors)
    stacks = {}
    for nearest_to in NearestTo:
        board = LocalisedBoard(odom_pose=(3.2, 0.0, 0.0))  # stopped between doors 0 and 1
        board.set(keys.WORLD_MODEL, model)
        board.set(keys.DOOR_STACK, [])
        board.set(keys.HALLWAY, Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 8.0, -0.7, 0.7))
        tick_n(PushRoomDoors("Push", PushRoomDoors.Params(nearest_to=nearest_to)), board, 1)
        stacks[nearest_to] = board.get(keys.DOOR_STACK)
    assert stacks[NearestTo.POSE] == [2, 1, 0]  # nearest PICO on top: 0, then 1, then back to 2
    assert stacks[NearestTo.HALLWAY_END] == [0, 1, 2]  # the far door first, then back: 1, 0
