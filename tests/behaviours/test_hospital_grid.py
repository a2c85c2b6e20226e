"""Exploring on the occupancy grid: the grid, frontiers, rooms from it, and each recovery.

Grids are drawn cell by cell (free, occupied, unknown) on a scripted blackboard; the
recoveries (give a frontier up, re-plan when clutter blocks the path, re-plan to the same
room, back off when wedged, give the given-up frontiers another chance, never claim the
building explored with a frontier given up) are ticked on it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.frontiers import (
    GIVE_UP_AFTER,
    FollowPath,
    IsExplored,
    OccupancyMap,
    PlanToFrontier,
    guard_rear,
    remembered_cells,
)
from pico_bt.behaviours.grid_moves import BackOffOnGrid, ForgiveFrontiers, PlanPathTo
from pico_bt.behaviours.rooms_from_grid import SegmentRooms
from pico_bt.control.drive import Pose2D
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, Command
from pico_bt.mapping.occupancy import (
    FREE,
    OCCUPIED,
    OccupancyParams,
    frontier_cells,
    integrate_scan,
    known_window,
    new_grid,
    states,
)
from pico_bt.mapping.regions import segment
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.views import in_sight
from pico_bt.mapping.world_model import Corner, Room, WorldModel, new_world_model
from tests.behaviours.helpers import Board, scan_at, segments, tick_n, tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard

PARAMS = OccupancyParams(x_range=(-2.0, 10.0), y_range=(-5.0, 5.0))


def grid_of(
    free: list[tuple[float, float, float, float]], walls: list[tuple[float, ...]]
) -> OccupancyMap:
    """A grid with free boxes (x0, y0, x1, y1) and wall segments drawn occupied."""
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    rows, cols = frame.shape
    xs = frame.origin[0] + res * np.arange(cols)
    ys = frame.origin[1] + res * np.arange(rows)
    gx, gy = np.meshgrid(xs, ys)
    for x0, y0, x1, y1 in free:
        logodds[(gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)] = -2.0
    for w in walls:
        a, b = np.asarray(w[0:2]), np.asarray(w[2:4])
        n = int(math.ceil(float(np.hypot(*(b - a))) / (res / 4))) + 1
        pts = a + np.linspace(0, 1, n)[:, None] * (b - a)
        r, c = frame.cells(pts)
        logodds[r, c] = 2.0
    return OccupancyMap(frame, logodds, PARAMS)


def hallway_and_room() -> tuple[OccupancyMap, np.ndarray]:
    """A 1.4 m hallway (x -0.5..8, the start at the origin) with a 3 x 3 m room north of it through a 0.8 m door, and
    a 2 x 2.4 m bay open to it on the south (its whole 2 m side)."""
    walls = [
        (-0.5, -0.7, 8.0, -0.7), (-0.5, 0.7, 2.0, 0.7), (2.8, 0.7, 8.0, 0.7),
        (-0.5, -0.7, -0.5, 0.7), (8.0, -0.7, 8.0, 0.7),
        (1.0, 0.7, 1.0, 3.7), (1.0, 3.7, 4.0, 3.7), (4.0, 3.7, 4.0, 0.7),
    ]  # fmt: skip
    bay_walls = [(4.0, -0.7, 4.0, -3.1), (4.0, -3.1, 6.4, -3.1), (6.4, -3.1, 6.4, -0.7)]
    walls = [w for w in walls if w != (-0.5, -0.7, 8.0, -0.7)]
    walls += [(-0.5, -0.7, 4.0, -0.7), (6.4, -0.7, 8.0, -0.7)] + bay_walls
    grid = grid_of([(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 4.0, 3.7), (4.0, -3.1, 6.4, -0.7)], walls)
    return grid, np.asarray(walls, dtype=float)


# --- the grid and its frontiers ---------------------------------------------------------------


def test_a_scan_frees_what_it_crosses_and_marks_what_it_hits() -> None:
    frame, logodds = new_grid(PARAMS)
    room = segments([(-1.0, -2.0), (3.0, -2.0), (3.0, 2.0), (-1.0, 2.0), (-1.0, -2.0)])
    integrate_scan(logodds, frame, (0.0, 0.0, 0.0), scan_at((0.0, 0.0, 0.0), room).xy, PARAMS)
    st = states(logodds, PARAMS)
    r, c = frame.cells(np.array([[1.5, 0.0], [2.99, 0.0], [0.0, 0.0], [-0.15, 0.0], [5.0, 0.0]]))
    assert st[r[0], c[0]] == FREE and st[r[1], c[1]] == OCCUPIED
    assert st[r[2], c[2]] == FREE and st[r[3], c[3]] == FREE  # the robot's own disc
    assert st[r[4], c[4]] == 0  # beyond the wall: unknown
    # behind PICO the laser does not see: a frontier there
    labels, n = frontier_cells(st, PARAMS.min_frontier_cells)
    assert n >= 1


def test_an_enclosed_pocket_of_unknown_is_no_frontier() -> None:
    grid, _ = hallway_and_room()
    st = grid.states().copy()
    r, c = grid.frame.cells(np.array([[5.0, 0.0]]))
    st[r[0] - 3 : r[0] + 4, c[0] - 3 : c[0] + 4] = OCCUPIED  # a box ...
    st[r[0] - 2 : r[0] + 3, c[0] - 2 : c[0] + 3] = 0  # ... whose inside was never seen
    w = known_window(st)
    _, n = frontier_cells(st[w.rows, w.cols], PARAMS.min_frontier_cells)
    assert n == 0


# --- rooms, bays and doorways from the grid ---------------------------------------------------


def test_rooms_and_bays_are_cut_off_the_hallway_at_their_openings() -> None:
    grid, walls = hallway_and_room()
    st = grid.states()
    seg = segment(st, grid.frame, known_window(st, 2), walls, 0.0, np.zeros(2))
    kinds = sorted((r.kind, r.depth) for r in seg.regions)
    assert kinds == [("hallway", 0), ("room", 1), ("room", 1)], seg.regions
    widths = sorted(round(math.dist(d.p1, d.p2), 1) for d in seg.doorways)
    assert widths == [0.8, 2.4]  # the door and the bay's open side


def test_a_room_with_two_doors_counts_once() -> None:
    grid, walls = hallway_and_room()
    # a second door from the hallway into the room: x 3.0..3.6 (the wall there goes)
    walls = np.vstack([walls[~np.all(walls == [2.8, 0.7, 8.0, 0.7], axis=1)],
                       [[2.8, 0.7, 3.0, 0.7], [3.6, 0.7, 8.0, 0.7]]])  # fmt: skip
    free = [(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 4.0, 3.7), (4.0, -3.1, 6.4, -0.7)]
    grid = grid_of(free, [tuple(w) for w in walls])
    st = grid.states()
    seg = segment(st, grid.frame, known_window(st, 2), walls, 0.0, np.zeros(2))
    rooms = [r for r in seg.regions if r.kind == "room"]
    assert len(rooms) == 2
    room = next(r for r in rooms if r.corners[0][1] > 0)
    assert sum(1 for d in seg.doorways if room.id in d.rooms) == 1  # one edge per neighbour


def segment_on(grid: object, walls: np.ndarray) -> tuple[Status, str, LocalisedBoard]:
    """``SegmentRooms`` ticked once on ``grid`` with ``walls``, the hallway along x from 0."""
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.MAP_WALLS, walls)
    board.set(keys.HALLWAY, Rectangle(4.0, 0.0, 0.0, 4.0, 0.7))
    board.set(keys.WORLD_MODEL, new_world_model())
    status, msg = tick_once(SegmentRooms("segment"))
    return status, msg, board


def test_segment_rooms_fills_the_world_model() -> None:
    status, msg, board = segment_on(*hallway_and_room())
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert status == Status.SUCCESS, msg
    assert [r.kind for r in model.rooms].count("room") == 2
    assert all(r.explored for r in model.rooms)
    assert model.occupancy is not None and model.current_room == 0


# --- the recoveries ---------------------------------------------------------------------------


def frontier_board() -> tuple[LocalisedBoard, OccupancyMap]:
    """The hallway and room, the room's far half never seen: a frontier inside the room."""
    grid, _ = hallway_and_room()
    frame = grid.frame
    res = frame.resolution
    rows, cols = frame.shape
    xs = frame.origin[0] + res * np.arange(cols)
    ys = frame.origin[1] + res * np.arange(rows)
    gx, gy = np.meshgrid(xs, ys)
    grid.logodds[(gx > 1.05) & (gx < 3.95) & (gy > 2.2) & (gy < 3.65)] = 0.0
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.GIVEN_UP, [])
    return board, grid


def test_a_frontier_never_seen_is_given_up_after_its_visits() -> None:
    board, _ = frontier_board()
    plan = PlanToFrontier("plan")
    for _ in range(GIVE_UP_AFTER):
        board.time += 0.1
        board.snapshot()
        assert tick_once(plan)[0] == Status.SUCCESS
    assert board.get(keys.GIVEN_UP) == []
    board.time += 0.1
    board.snapshot()
    status, msg = tick_once(plan)
    assert (
        status == Status.FAILURE
        and board.get(keys.FAILURE) is keys.FailureReason.FRONTIER_UNREACHABLE
    )
    assert len(board.get(keys.GIVEN_UP)) == 1, msg
    # explored, but not strictly: a frontier was given up
    assert tick_once(IsExplored("explored?"))[0] == Status.SUCCESS
    strict = IsExplored("strict?", IsExplored.Params(strict=True))
    assert tick_once(strict)[0] == Status.FAILURE


def test_forgive_frontiers_gives_them_another_chance() -> None:
    board = Board()
    board.set(keys.GIVEN_UP, [(1.0, 2.0)])
    assert tick_once(ForgiveFrontiers("forgive"))[0] == Status.SUCCESS
    assert board.get(keys.GIVEN_UP) == []


def test_follow_path_fails_when_clutter_appears_on_the_path() -> None:
    board, grid = frontier_board()
    board.set(keys.ROUTE, Route(((3.0, 0.0), (6.0, 0.0)), None, "along the hallway"))
    board.set(keys.FRONTIER_PLAN, None)
    follow = FollowPath("follow")
    ticks = tick_n(follow, board, 3)
    assert ticks[-1].status == Status.RUNNING
    r, c = grid.frame.cells(np.array([[4.5, 0.0]]))
    grid.logodds[r[0], c[0]] = 2.0  # a box on the way
    grid.version += 1
    ticks = tick_n(follow, board, 10)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.PATH_BLOCKED


def test_follow_path_gives_up_a_goal_the_robot_is_kept_from() -> None:
    board, _ = frontier_board()
    board.set(keys.ROUTE, Route(((3.0, 0.0),), None, "to a place it cannot reach"))
    board.set(keys.FRONTIER_PLAN, None)
    follow = FollowPath("follow")
    ticks = tick_n(follow, board, 80, move=False)  # the base does not move: wedged
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.SETPOINT_BLOCKED


def test_replanning_goes_to_the_same_room_and_the_next_takes_the_next() -> None:
    grid, _ = hallway_and_room()
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    rooms = (
        Room(id=0, name="hallway", kind="hallway"),
        Room(id=1, name="A", parent=0, depth=1, view=(2.5, 2.2)),
        Room(id=2, name="B", parent=0, depth=1, view=(5.2, -1.9)),
    )
    board.set(keys.WORLD_MODEL, WorldModel(rooms=rooms))
    board.set(keys.SEARCH_ROOMS, [1, 2])
    nxt = PlanPathTo("next", PlanPathTo.Params(to="next_search_room"))
    again = PlanPathTo("again", PlanPathTo.Params(to="search_room"))
    assert tick_once(nxt)[0] == Status.SUCCESS and board.get(keys.SEARCH_ROOM) == 1
    assert tick_once(again)[0] == Status.SUCCESS and board.get(keys.SEARCH_ROOM) == 1
    assert board.get(keys.SEARCH_ROOMS) == [2]
    route: Route = board.get(keys.ROUTE)
    assert math.dist(route.waypoints[-1], (2.5, 2.2)) < 0.1
    assert tick_once(nxt)[0] == Status.SUCCESS and board.get(keys.SEARCH_ROOM) == 2


@pytest.mark.parametrize(("wall_y", "side"), [(0.3, -1.0), (-0.3, 1.0)])
def test_back_off_steps_away_from_the_nearest_thing(wall_y: float, side: float) -> None:
    walls = segments([(-1.0, wall_y), (3.0, wall_y)])
    board = Board(odom_pose=(0.0, 0.0, 0.0), walls=walls)
    ticks = tick_n(BackOffOnGrid("back off"), board, 60, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    x, y, _ = board.odom_pose  # type: ignore[misc]
    assert side * y >= 0.24 and abs(x) < 0.1


def _to_segment(p: tuple[float, float], seg: tuple[float, float, float, float]) -> float:
    a, b, q = np.asarray(seg[:2]), np.asarray(seg[2:]), np.asarray(p)
    t = float(np.clip((q - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0))
    return float(np.hypot(*(q - a - t * (b - a))))


def test_back_off_keeps_clear_of_what_the_grid_remembers_behind() -> None:
    # a wall 0.14 m clear on the left, another 0.4 m ahead: straight away is sideways right,
    # where a cabinet stands behind PICO's right, out of the laser's sight (course hospital
    # 1005: BackOff side-drove into a wall at -157 deg). The grid remembers it.
    seen = segments(((-2.0, 0.34), (2.0, 0.34)), ((0.6, -2.0), (0.6, 2.0)))
    cabinet = (-0.6, -0.3, -0.15, -0.3)
    grid = grid_of([(-1.5, -1.5, 0.55, 0.3)], [cabinet])
    without = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0), walls=seen)
    assert tick_n(BackOffOnGrid("back off"), without, 60, move=True)[-1].status == Status.SUCCESS
    wx, wy, _ = without.odom_pose  # type: ignore[misc]
    assert wy < -0.2 and _to_segment((wx, wy), cabinet) < ROBOT_RADIUS  # the scan alone: into it
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0), walls=seen)
    board.set(keys.OCCUPANCY, grid)
    ticks = tick_n(BackOffOnGrid("back off"), board, 60, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    x, y, _ = board.odom_pose  # type: ignore[misc]
    assert y < -0.1 and math.hypot(x, y) > 0.24  # stepped out, away from the left wall ...
    assert _to_segment((x, y), cabinet) > ROBOT_RADIUS + 0.05  # ... clear of the cabinet


def _room_a_with_a_screen(screen: bool) -> tuple[LocalisedBoard, OccupancyMap]:
    """Room A of ``hallway_and_room`` (x 1..4, y 0.7..3.7) searched from (2.0, 1.5); with
    ``screen`` a wall of clutter from (2.6, 2.3) to (3.6, 2.3) hides its north-east corner."""
    grid, walls = hallway_and_room()
    if screen:
        grid = grid_of(
            [(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 4.0, 3.7), (4.0, -3.1, 6.4, -0.7)],
            [tuple(w) for w in walls] + [(2.6, 2.3, 3.6, 2.3)],
        )
    board = LocalisedBoard(odom_pose=(2.0, 1.5, 0.0))
    board.set(keys.OCCUPANCY, grid)
    corners = tuple(Corner(x=x, y=y) for x, y in ((1.0, 0.7), (4.0, 0.7), (4.0, 3.7), (1.0, 3.7)))
    rooms = (
        Room(id=0, name="hallway", kind="hallway"),
        Room(id=1, name="A", parent=0, depth=1, view=(2.0, 1.5), corners=corners),
    )
    board.set(keys.WORLD_MODEL, WorldModel(rooms=rooms))
    board.set(keys.SEARCH_ROOM, 1)
    return board, grid


def test_another_view_looks_behind_the_clutter_that_hid_part_of_the_room() -> None:
    board, grid = _room_a_with_a_screen(screen=True)
    other = PlanPathTo("other", PlanPathTo.Params(to="another_view"))
    status, feedback = tick_once(other)
    assert status == Status.SUCCESS, feedback
    route: Route = board.get(keys.ROUTE)
    x, y = route.waypoints[-1]
    assert 1.0 + 0.3 < x < 4.0 - 0.3 and 0.7 + 0.3 < y < 3.7 - 0.3  # inside the room
    behind = np.array([[3.5, 2.8], [3.6, 3.3]])  # hidden from the first view, not from this
    cells = np.column_stack(grid.frame.cells(behind))
    first = np.column_stack(grid.frame.cells(np.array([[2.0, 1.5]])))
    goal = np.column_stack(grid.frame.cells(np.array([[x, y]])))
    assert not in_sight(grid.states(), first, cells).any()
    assert in_sight(grid.states(), goal, cells).all()


def test_another_view_fails_when_nothing_of_the_room_is_hidden() -> None:
    board, _ = _room_a_with_a_screen(screen=False)
    other = PlanPathTo("other", PlanPathTo.Params(to="another_view"))
    status, feedback = tick_once(other)
    assert status == Status.FAILURE and "nothing of A is hidden" in feedback
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_in_sight_stops_at_occupied_cells() -> None:
    state = np.full((5, 9), FREE, dtype=np.int8)
    state[:, 4] = OCCUPIED  # a wall down the middle
    state[2, 4] = FREE  # with a hole
    sight = in_sight(state, np.array([[2, 0], [0, 0]]), np.array([[2, 8], [0, 8], [0, 3]]))
    assert sight.tolist() == [[True, False, True], [False, False, True]]


def test_guard_rear_drops_the_motion_toward_what_stands_unseen_just_behind() -> None:
    behind_right = np.array([[-0.2, -0.15]])  # 0.25 m away at -143 deg: out of the laser's sight
    cmd = guard_rear(Command(0.0, -0.3, 0.4), behind_right)  # side-driving right, turning
    u = behind_right[0] / np.hypot(*behind_right[0])
    assert float(np.array([cmd.vx, cmd.vy]) @ u) <= 1e-12  # nothing toward it ...
    assert cmd.vy < 0.0 and cmd.va == 0.4  # ... the rest kept
    assert guard_rear(Command(0.0, 0.3, 0.0), behind_right) == Command(0.0, 0.3, 0.0)  # away
    ahead = np.array([[0.25, -0.1]])  # seen: the velocity filter's business
    assert guard_rear(Command(0.3, -0.3, 0.0), ahead) == Command(0.3, -0.3, 0.0)
    far = np.array([[-0.5, -0.3]])
    assert guard_rear(Command(0.0, -0.3, 0.0), far) == Command(0.0, -0.3, 0.0)


def test_remembered_cells_are_the_occupied_cells_near_pico_in_its_frame() -> None:
    grid = grid_of([(-1.0, -1.0, 1.0, 1.0)], [(-0.25, -1.0, -0.25, 1.0)])  # a wall 0.25 m west
    near = remembered_cells(grid, Pose2D(0.0, 0.0, math.pi / 2), 0.3)  # facing north
    assert len(near) and np.all(np.hypot(near[:, 0], near[:, 1]) <= 0.3)
    assert np.allclose(near[:, 1], 0.25, atol=0.03)  # west is PICO's left
