"""Driving on the occupancy grid through the narrowest doors the rules allow (0.5 m).

A 0.5 m door measures less than the planner's comfortable clearance at its middle on a 5 cm
grid (bundled ``hospital_small``, grid turned 17 deg to its walls: 0.22 m), so the room
behind it was unreachable and never explored. Grids are drawn cell by cell, turned to the
walls as a start pose off the hallway's axis turns them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.frontiers import (
    PASSAGE_HALF_WIDTH,
    PASSAGE_NEAR,
    FollowPath,
    FrontierPlan,
    OccupancyMap,
    plan_to_frontier,
)
from pico_bt.behaviours.motion import PASSAGE_CLEARANCE
from pico_bt.control.grid_paths import (
    TIGHT_APPROACH,
    GridPlannerParams,
    cost_field,
    door_line,
    narrow_points,
    path_to,
    turn_penalty,
    waypoints,
)
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid
from tests.behaviours.grid_helpers import paint_walls, turned_cells, world
from tests.behaviours.helpers import tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard

PARAMS = OccupancyParams(x_range=(-3.0, 8.0), y_range=(-3.0, 7.0))
PLANNER = GridPlannerParams()


def two_rooms(turn: float, doors: list[tuple[float, float]]) -> OccupancyMap:
    """Two 3 x 3 m rooms (x 0..3 and 3..6, y -1.5..1.5) side by side, the wall between them
    at x = 3 open at each door (y0, y1), all turned by ``turn`` rad about the origin."""
    frame, logodds = new_grid(PARAMS)
    lx, ly = turned_cells(frame, turn)  # the cells in the layout's frame
    logodds[(lx >= 0.0) & (lx <= 6.0) & (ly >= -1.5) & (ly <= 1.5)] = -2.0
    walls = [((0.0, -1.5), (6.0, -1.5)), ((6.0, -1.5), (6.0, 1.5))]
    walls += [((6.0, 1.5), (0.0, 1.5)), ((0.0, 1.5), (0.0, -1.5))]
    edges = [-1.5] + [y for d in sorted(doors) for y in d] + [1.5]
    walls += [((3.0, a), (3.0, b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)]
    paint_walls(frame, logodds, walls, turn)
    return OccupancyMap(frame, logodds, PARAMS)


def plan(grid: OccupancyMap, start: np.ndarray, goal: np.ndarray) -> tuple[float, np.ndarray]:
    """The path cost and waypoints from ``start`` to ``goal`` (inf and none: unreachable)."""
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), start)
    assert field is not None
    cell = field.cell_of(goal)
    assert cell is not None
    return float(field.cost[cell]), waypoints(field, cell)


@pytest.mark.parametrize("turn_deg", [0.0, 17.2, 30.0, 45.0])
def test_a_half_metre_door_is_passable_at_any_turn_of_the_grid(turn_deg: float) -> None:
    turn = math.radians(turn_deg)
    grid = two_rooms(turn, [(-0.25, 0.25)])
    cost, wps = plan(grid, world(turn, 1.5, 0.0), world(turn, 4.5, 0.0))
    assert math.isfinite(cost), f"the room behind the 0.5 m door is unreachable at {turn_deg}"
    assert len(wps) >= 1


def test_a_passage_narrower_than_the_disc_stays_closed() -> None:
    grid = two_rooms(0.3, [(-0.17, 0.17)])  # 0.34 m: PICO (0.4 m) does not fit
    cost, _ = plan(grid, world(0.3, 1.5, 0.0), world(0.3, 4.5, 0.0))
    assert not math.isfinite(cost)


def test_a_tight_door_is_taken_only_when_no_comfortable_way_is_near() -> None:
    turn = 0.3
    # a 0.5 m door in the middle and a 1 m door 1 m off the straight line: the wide one
    grid = two_rooms(turn, [(-0.25, 0.25), (0.4, 1.4)])
    start, goal = world(turn, 1.5, 0.0), world(turn, 4.5, 0.0)
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), start)
    assert field is not None
    cell = field.cell_of(goal)
    assert cell is not None
    cells = np.asarray(path_to(field, cell))
    at_wall = cells[
        np.argmin(np.abs(field.world(cells[:, 0], cells[:, 1]) @ world(turn, 1, 0) - 3))
    ]
    door_y = float(
        field.world(np.array([at_wall[0]]), np.array([at_wall[1]]))[0] @ world(turn, 0, 1)
    )
    assert 0.4 < door_y < 1.4, f"crossed the wall at y {door_y:.2f}, not in the wide door"
    assert min(field.clearance[r, c] for r, c in cells) >= PLANNER.min_clearance


def test_narrow_points_are_where_a_route_passes_a_narrow_door_not_along_a_wall() -> None:
    turn = 0.3
    grid = two_rooms(turn, [(-0.25, 0.25)])
    st = grid.states()
    route = np.array([world(turn, 1.5, 0.0), world(turn, 4.5, 0.0)])
    narrow = narrow_points(st, grid.frame, route, PASSAGE_HALF_WIDTH)
    assert len(narrow) > 0
    along = narrow @ world(turn, 1.0, 0.0)
    assert along.min() > 3.0 - 0.3 and along.max() < 3.0 + 0.3  # at the door only
    # along a wall 0.25 m away (one side only): not narrow
    beside = np.array([world(turn, 0.5, 1.25), world(turn, 2.5, 1.25)])
    assert len(narrow_points(st, grid.frame, beside, PASSAGE_HALF_WIDTH)) == 0
    # a 1 m door: not narrow
    wide = two_rooms(turn, [(-0.5, 0.5)])
    assert len(narrow_points(wide.states(), wide.frame, route, PASSAGE_HALF_WIDTH)) == 0


def follow_board(turn: float, at: tuple[float, float]) -> tuple[LocalisedBoard, FollowPath]:
    grid = two_rooms(turn, [(-0.25, 0.25)])
    x, y = world(turn, *at)
    board = LocalisedBoard(odom_pose=(float(x), float(y), turn))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.FRONTIER_PLAN, None)
    board.set(keys.PASSAGE, None)
    goal = world(turn, 4.5, 0.0)
    board.set(keys.ROUTE, Route(((float(goal[0]), float(goal[1])),), None, "through the door"))
    return board, FollowPath("follow")


def test_follow_path_declares_a_passage_near_a_tight_door() -> None:
    turn = 0.3
    board, follow = follow_board(turn, (3.0 - PASSAGE_NEAR - 0.3, 0.0))
    tick_n(follow, board, 1, move=False)
    assert board.get(keys.PASSAGE) is None  # far from the door yet
    board, follow = follow_board(turn, (3.0 - ROBOT_RADIUS - 0.1, 0.0))
    ticks = tick_n(follow, board, 1, move=False)
    assert ticks[-1].status == Status.RUNNING
    passage = board.get(keys.PASSAGE)
    assert isinstance(passage, keys.Passage)
    assert passage.clearance_m == PASSAGE_CLEARANCE and passage.until_s > board.time


def test_follow_path_into_a_tight_door_is_not_blocked_by_its_own_jambs() -> None:
    """PICO 12 cm off the door's middle: its line into the 0.5 m door runs 0.16 m from a jamb,
    nearer than BLOCK_CLEARANCE (0.18 m); the route was planned so, nothing new stands on it."""
    turn = 0.0
    board, follow = follow_board(turn, (2.5, 0.12))
    ticks = tick_n(follow, board, 12, move=False)  # past a grid check (every 0.5 s)
    assert ticks[-1].status == Status.RUNNING, ticks[-1].feedback
    # clutter seen since on the route still blocks it
    grid = board.get(keys.OCCUPANCY)
    r, c = grid.frame.cells(np.array([[4.0, 0.05]]))
    grid.logodds[r[0], c[0]] = 2.0
    grid.version += 1
    ticks = tick_n(follow, board, 12, move=False)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.PATH_BLOCKED


@pytest.mark.parametrize("turn_deg", [0.0, 17.2, 30.0])
def test_a_path_through_a_half_metre_door_goes_straight_through_its_middle(turn_deg: float) -> None:
    """From a corner of one room to the far corner of the other: the waypoints do not cut
    the 0.5 m door at a slant (the velocity filter would stop PICO at a jamb)."""
    turn = math.radians(turn_deg)
    grid = two_rooms(turn, [(-0.25, 0.25)])
    _, wps = plan(grid, world(turn, 1.0, -1.0), world(turn, 5.0, 1.0))
    u, v = world(turn, 1.0, 0.0), world(turn, 0.0, 1.0)  # along the rooms, along the wall
    line = np.vstack([world(turn, 1.0, -1.0), wps])
    x, y = line @ u, line @ v
    assert np.all(np.diff(x) > -1e-9)  # on, room to room
    y0, y1 = np.interp([3.0 - 0.25, 3.0 + 0.25], x, y)  # where it meets and leaves the door
    slant = math.degrees(math.atan2(abs(y1 - y0), 0.5))
    assert slant < 10.0, f"crosses the door at {slant:.0f} deg to its normal"
    assert abs(float(np.interp(3.0, x, y))) <= 0.05  # through its middle


def test_the_line_through_a_tight_door_is_its_middle_and_normal() -> None:
    """At 30 deg the grid's door is tight (under min_clearance): the path then runs through
    its middle along its normal, 0.3 m before to 0.3 m behind (cell by cell, it met the door
    at a slant, and the velocity filter stopped PICO at a jamb)."""
    turn = math.radians(30.0)
    grid = two_rooms(turn, [(-0.25, 0.25)])
    st = grid.states()
    start = world(turn, 1.0, -1.0)
    field = cost_field(st, grid.frame, known_window(st, margin=4), start)
    assert field is not None
    cell = field.cell_of(world(turn, 3.0, 0.0))
    assert cell is not None
    door = door_line(field, cell, world(turn, 1.0, 0.0))
    assert door is not None
    middle, normal = door
    assert float(np.hypot(*(middle - world(turn, 3.0, 0.0)))) <= 0.03
    assert float(normal @ world(turn, 1.0, 0.0)) >= math.cos(math.radians(5.0))
    goal = field.cell_of(world(turn, 5.0, 1.0))
    assert goal is not None
    wps = waypoints(field, goal)
    for p in (middle - TIGHT_APPROACH * normal, middle, middle + TIGHT_APPROACH * normal):
        assert np.hypot(*(wps - p).T).min() < 1e-9
    # an opening wider than any door (1.4 m: a bay) is none
    wide = two_rooms(turn, [(-0.7, 0.7)])
    wst = wide.states()
    wfield = cost_field(wst, wide.frame, known_window(wst, margin=4), start)
    assert wfield is not None
    wcell = wfield.cell_of(world(turn, 3.0, 0.0))
    assert wcell is not None
    assert door_line(wfield, wcell, world(turn, 1.0, 0.0)) is None


def test_route_ahead_leaves_out_the_stretch_just_ahead() -> None:
    from pico_bt.behaviours.frontiers import route_ahead

    out = route_ahead(np.zeros(2), np.array([[0.1, 0.0], [1.0, 0.0]]), 0.3)
    assert out[0] == pytest.approx([0.3, 0.0]) and out[-1] == pytest.approx([1.0, 0.0])
    assert route_ahead(np.zeros(2), np.array([[0.2, 0.0]]), 0.3).tolist() == [[0.2, 0.0]]


def test_planned_again_from_inside_a_tight_door_it_does_not_turn_back() -> None:
    """Re-planned with PICO already in the door, the way on leaves out the points of the
    door's line behind it (it turned back to the point before the door, again and again)."""
    turn = math.radians(30.0)
    grid = two_rooms(turn, [(-0.25, 0.25)])
    st = grid.states()
    start = world(turn, 2.95, 0.02)
    field = cost_field(st, grid.frame, known_window(st, margin=4), start)
    assert field is not None
    goal = field.cell_of(world(turn, 5.0, 1.0))
    assert goal is not None
    wps = waypoints(field, goal)
    along = (wps - start) @ world(turn, 1.0, 0.0)
    assert along.min() > -0.05, along  # nothing back toward the room it leaves


def test_follow_path_drives_on_when_its_frontier_is_seen() -> None:
    """Seeing the frontier it drives to, FollowPath succeeds with the route's command, not a
    stop: the next frontier's route then starts from PICO's speed (stopping at each frontier
    and accelerating again cost ~0.35 s a frontier, one every 1-2 s of exploring)."""
    board, _ = follow_board(0.0, (0.8, 0.0))
    far = world(0.0, 5.0, 0.0)
    board.set(keys.ROUTE, Route(((float(far[0]), float(far[1])),), None, "to the frontier"))
    grid = board.get(keys.OCCUPANCY)
    r, c = grid.frame.cells(np.array([[1.5, 0.5], [1.5, 0.55]]))  # free all round: seen
    plan = FrontierPlan(0.0, ((5.0, 0.0),), (1.5, 0.5), np.column_stack([r, c]), 1, 4.2, None)
    board.set(keys.FRONTIER_PLAN, plan)
    follow = FollowPath("follow", FollowPath.Params(until_seen=True, stop=False))
    ticks = tick_n(follow, board, 30, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert ticks[-1].feedback == "the frontier has been seen"
    assert ticks[-2].command.vx > 0.1
    assert ticks[-1].command.vx >= ticks[-2].command.vx - 1e-9  # no brake, no stop


def hallway_open_at_both_ends() -> OccupancyMap:
    """A 1.5 m wide hallway seen from x 0 to 6 m (walls at y = +-0.75), unknown beyond both
    ends: a frontier across each end."""
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    rows, cols = frame.shape
    gx, gy = np.meshgrid(
        frame.origin[0] + res * np.arange(cols), frame.origin[1] + res * np.arange(rows)
    )
    logodds[(gx >= 0.0) & (gx <= 6.0) & (np.abs(gy) <= 0.75)] = -2.0
    logodds[(gx >= 0.0) & (gx <= 6.0) & (np.abs(np.abs(gy) - 0.8) <= 0.05)] = 2.0
    return OccupancyMap(frame, logodds, PARAMS)


@pytest.mark.parametrize(("heading", "end_x"), [(None, 0.0), (0.0, 6.0), (math.pi, 0.0)])
def test_the_next_frontier_is_the_soonest_reached_turns_in_place_included(
    heading: float | None, end_x: float
) -> None:
    # PICO 2.8 m from the hallway's west end, 3.2 m from its east end: by path length alone
    # the west end is nearer; facing east, the route there turns in place first (~1.2 s at
    # 1.2 rad/s), and the east end is reached sooner
    grid = hallway_open_at_both_ends()
    st = grid.states()
    here = np.array([2.8, 0.0])
    field = cost_field(st, grid.frame, known_window(st, margin=4), here)
    assert field is not None
    plan = plan_to_frontier(grid, st, field, [], 0.0, 3, heading)
    assert plan is not None and plan.frontiers == 2
    assert abs(plan.goal[0] - end_x) < 0.2, plan.goal


def test_a_route_setting_off_behind_pico_costs_its_turn_one_ahead_nothing() -> None:
    grid = hallway_open_at_both_ends()
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), np.array([2.8, 0.0]))
    assert field is not None
    west, east = field.cell_of(np.array([1.0, 0.0])), field.cell_of(np.array([5.0, 0.0]))
    assert west is not None and east is not None
    assert turn_penalty(field, east, 0.0) == 0.0
    assert turn_penalty(field, west, math.pi / 2) == 0.0  # sideways: the base drives there
    behind = turn_penalty(field, west, 0.0)
    assert 0.6 < behind < 1.0  # m at 0.5 m/s: 0.5 s + (pi - 1.65 rad) / 1.2 rad/s
