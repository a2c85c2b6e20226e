"""The corridor drive that stops once nothing is left to see (``stop_when_seen``): the wall
coverage it reads (``pico_bt.mapping.wall_coverage``) and the drive on ray-cast scans."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureHallway, add_doors
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.behaviours.world import NearestTo, PushRoomDoors
from pico_bt.core import keys
from pico_bt.core.io import PICO_RANGE_MAX
from pico_bt.core.scan import scan_to_points
from pico_bt.mapping.rooms import AveragedDoor, Rectangle
from pico_bt.mapping.wall_coverage import WallCoverage
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import WorldModel, new_world_model
from pico_bt.sim.laser import cast_rays
from pico_bt.sim.laser_effects import apply_effects
from pico_bt.sim.profiles import get_profile
from tests.behaviours.helpers import BEAM_ANGLES, laser_from_ranges, segments, tick_n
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
    # the points beside the gap (5.9, 6.6) have a neighbour across it and do not count: the
    # last that does at 5.8, the first after it at 6.7: 0.9 m less 2 x 0.15
    assert cov.unseen(0.5, 8.0) == pytest.approx(0.6, abs=0.06)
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


def _grazing_door_scan(mixed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Beam-order points of a right wall (v = -0.7) with a door at 8.6..9.4 seen from 3 m at
    a grazing angle: every 0.1 m up to the jamb, then ``mixed`` (points a mixed return puts on
    the line in the opening), then the room's wall behind the far jamb, on the line at 10.0."""
    along = np.concatenate([np.arange(3.0, 8.61, 0.1), mixed, [10.0, 10.2]])
    return along, np.full(len(along), -0.7)


def test_mixed_returns_in_a_doorway_do_not_make_it_seen() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for mixed in ([8.75, 9.1], [9.0, 9.3], [8.8], [9.2, 9.35]):  # a few scans' mixed returns
        cov.add_points(*_grazing_door_scan(np.array(mixed)), end=None)
    door = slice(int((8.8 + 1.0) / 0.05), int((9.2 + 1.0) / 0.05))
    assert np.all(cov.sides[0, door] < 2)  # the opening is not seen: a door may be there
    assert np.all(cov.sides[0, int(4.0 / 0.05) : int(9.4 / 0.05)] >= 2)  # the wall before it is


def test_three_points_agreeing_across_a_stretch_make_it_seen() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for _ in range(2):  # real wall: every point's neighbours on the line within 0.15 m
        cov.add_points(*_grazing_door_scan(np.arange(8.7, 9.95, 0.1)), end=None)
    assert np.all(cov.sides[0, int(4.0 / 0.05) : int(11.0 / 0.05)] >= 2)  # seen to 10.0


def test_an_opening_where_the_drive_set_off_is_left_to_the_drive_back() -> None:
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for _ in range(2):
        cov.add_points(*_walls((0.0, 1.1)), end=8.0)  # a door from behind the start to 1.1
    assert cov.unseen(0.6, 8.0) == 0.0  # 0.6..1.1 and the half gap: driving back sees it
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for _ in range(2):
        cov.add_points(*_walls((0.0, 2.5)), end=8.0)  # wider than any door: not a door
    assert cov.unseen(0.6, 8.0) == pytest.approx(2.0, abs=0.06)
    cov = WallCoverage(-1.0, 30.0, 0.7)
    for _ in range(2):
        cov.add_points(*_walls((1.2, 2.0)), end=8.0)  # ahead of the start: this drive's
    assert cov.unseen(0.6, 8.0) == pytest.approx(0.9, abs=0.06)  # from 1.0 + 0.15 to 2.2 - 0.15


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


HOKUYO = get_profile("hokuyo")


@dataclass
class RealLaserBoard(LocalisedBoard):
    """Scans with the real laser's effects (the simulator's ``hokuyo`` profile: mixed returns
    at depth jumps, sparse returns at grazing incidence) drawn from ``rng``."""

    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))

    def snapshot(self) -> None:
        super().snapshot()
        if self.walls is not None and self.odom_pose is not None:
            x, y, yaw = self.odom_pose
            true = cast_rays(
                np.array([x, y]), yaw + BEAM_ANGLES, self.walls, max_range=PICO_RANGE_MAX
            )
            ranges = apply_effects(true, BEAM_ANGLES, HOKUYO, self.rng)
            self.set_points(scan_to_points(laser_from_ranges(ranges, self.time)))


@pytest.mark.parametrize("seed", range(3))
def test_a_far_door_seen_at_a_grazing_angle_through_mixed_returns_is_counted(seed: int) -> None:
    """The default map's room D: a 0.8 m door 8 m down an 11 m hallway, the room's wall behind
    its far jamb. Mixed returns beside the jamb fill the opening on the wall's line; the drive
    (the default tree's: 3 m from the end at the latest) must not stop before counting it."""
    walls = segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(11.0, -0.7), (11.0, 0.7)],
        [(0.0, 0.7), (11.0, 0.7)],
        [(0.0, -0.7), (8.6, -0.7)],
        [(9.4, -0.7), (11.0, -0.7)],
        [(6.0, -0.7), (6.0, -3.7), (10.0, -3.7), (10.0, -0.7)],
    )
    board = RealLaserBoard(odom_pose=(0.6, 0.0, 0.0), walls=walls, rng=np.random.default_rng(seed))
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.6, y=0.0, yaw=0.0)))
    board.set(keys.DOOR_STACK, [])
    run(MeasureHallway("Measure"), board, 1, move=False)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=3.0, stop_when_seen=True))
    ticks = run(node, board, 300)
    assert ticks[-1].status == Status.SUCCESS
    assert _door_centres(board) == [(9.0, -0.7)]


def test_a_door_beside_and_behind_the_start_does_not_keep_the_drive_going() -> None:
    walls = segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(8.0, -0.7), (8.0, 0.7)],
        [(0.0, 0.7), (8.0, 0.7)],
        [(0.0, -0.7), (0.2, -0.7)],  # a 0.8 m door at 0.2..1.0, PICO starting at 0.6
        [(1.0, -0.7), (8.0, -0.7)],
        [(0.2, -0.7), (0.2, -3.0), (3.0, -3.0), (3.0, -0.7)],
    )
    board = _board(walls)
    node = ExploreCorridor("Corridor", ExploreCorridor.Params(stop_m=1.0, stop_when_seen=True))
    ticks = run(node, board, 300)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose[0] < 5.0  # type: ignore[index]  # not to the fixed stop at 7.0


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
