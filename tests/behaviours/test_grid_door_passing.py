"""Into a 0.8 m door from a hallway on the occupancy grid, clear of its jambs.

The grid tree passed the default map's 0.8 m doors 0.13 m from a jamb (seed 0, realistic
and emc2018; the e2e tests want 0.15 m, the safety distance): the path's ridge led into the
door at a slant from the hallway, and FollowRoute, passing a waypoint 0.15 m off, aimed at
the next one from wherever it was and cut the corner. A door's middle leaves 0.2 m to each
jamb, so PICO must keep within 5 cm of the middle line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.frontiers import FollowPath, OccupancyMap
from pico_bt.control.grid_paths import DOOR_STEP, TIGHT_APPROACH, cost_field, waypoints
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid
from tests.behaviours.grid_helpers import paint_walls, turned_cells, world
from tests.behaviours.hospital_helpers import LocalisedBoard, run

PARAMS = OccupancyParams(x_range=(-1.0, 12.0), y_range=(-5.0, 5.0))
DOOR = (8.6, 9.4)  # x of the jambs in the hallway's south wall (y = -0.7), as the default map
SAFETY = 0.15  # m: the tree's safety distance, what the e2e tests want kept


def hallway_and_room(turn: float) -> OccupancyMap:
    """A hallway (x 0..11, y -0.7..0.7) and a room south of it (x 6..10, y -3.7..-0.7)
    through a 0.8 m door at ``DOOR``, drawn cell by cell, turned ``turn`` rad about the
    origin."""
    frame, logodds = new_grid(PARAMS)
    lx, ly = turned_cells(frame, turn)  # the cells in the layout's frame
    hall = (lx >= 0.0) & (lx <= 11.0) & (ly >= -0.7) & (ly <= 0.7)
    room = (lx >= 6.0) & (lx <= 10.0) & (ly >= -3.7) & (ly <= -0.7)
    logodds[hall | room] = -2.0
    walls = [((0.0, 0.7), (11.0, 0.7)), ((0.0, -0.7), (0.0, 0.7)), ((11.0, -0.7), (11.0, 0.7))]
    walls += [((0.0, -0.7), (DOOR[0], -0.7)), ((DOOR[1], -0.7), (11.0, -0.7))]
    walls += [((6.0, -0.7), (6.0, -3.7)), ((6.0, -3.7), (10.0, -3.7)), ((10.0, -3.7), (10.0, -0.7))]
    paint_walls(frame, logodds, walls, turn)
    return OccupancyMap(frame, logodds, PARAMS)


def local(turn: float, xy: np.ndarray) -> np.ndarray:
    c, s = math.cos(turn), math.sin(turn)
    return np.column_stack([c * xy[:, 0] + s * xy[:, 1], -s * xy[:, 0] + c * xy[:, 1]])


def route_into_the_room(turn: float, start: tuple[float, float]) -> tuple[OccupancyMap, Route]:
    grid = hallway_and_room(turn)
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), world(turn, *start))
    assert field is not None
    goal = field.cell_of(world(turn, 7.5, -2.5))
    assert goal is not None
    wps = waypoints(field, goal)
    assert len(wps)
    return grid, Route(tuple((float(x), float(y)) for x, y in wps), None, "into the room")


@pytest.mark.parametrize("turn_deg", [0.0, 17.2])
def test_the_route_into_a_door_runs_along_its_middle_line(turn_deg: float) -> None:
    """Within TIGHT_APPROACH of the door's plane the route keeps to the middle line, its
    points DOOR_STEP apart (before: one point before the door, then a slant across)."""
    turn = math.radians(turn_deg)
    _, route = route_into_the_room(turn, (7.2, -0.1))
    xy = local(turn, np.asarray(route.waypoints))
    middle = 0.5 * (DOOR[0] + DOOR[1])
    near = np.abs(xy[:, 1] + 0.7) <= TIGHT_APPROACH + 1e-6
    assert near.sum() >= 2 * int(TIGHT_APPROACH / DOOR_STEP), xy
    assert np.abs(xy[near, 0] - middle).max() <= 0.03, xy[near]


@pytest.mark.parametrize(
    ("turn_deg", "start"), [(0.0, (7.2, -0.1)), (17.2, (7.2, -0.1)), (0.0, (10.5, 0.3))]
)
def test_pico_passes_a_door_from_the_hallway_beyond_the_safety_distance(
    turn_deg: float, start: tuple[float, float]
) -> None:
    turn = math.radians(turn_deg)
    grid, route = route_into_the_room(turn, start)
    x, y = world(turn, *start)
    board = LocalisedBoard(odom_pose=(float(x), float(y), turn))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.FRONTIER_PLAN, None)
    board.set(keys.PASSAGE, None)
    board.set(keys.ROUTE, route)
    ticks = run(FollowPath("into the room"), board, 300)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    poses = local(turn, np.array([t.pose[:2] for t in ticks] + [board.odom_pose[:2]]))
    jambs = np.array([[DOOR[0], -0.7], [DOOR[1], -0.7]])
    gap = np.hypot(*(poses[:, None, :] - jambs[None, :, :]).transpose(2, 0, 1)).min()
    assert gap - ROBOT_RADIUS >= SAFETY, f"passed {gap - ROBOT_RADIUS:.3f} m from a jamb"


@pytest.mark.parametrize("turn_deg", [0.0, 17.2])
def test_out_of_a_door_the_route_keeps_to_the_hallway_not_along_its_wall(turn_deg: float) -> None:
    """Out of the room and west down the hallway: the simplified route leaves the door's
    line for the hallway's middle, as the path does (held to the least clearance of the
    whole stretch, a straight line from the door's mouth ran along the wall beside the door
    0.3 m from it: the default map, seed 0, 0.13 m from the jamb on the way to park)."""
    turn = math.radians(turn_deg)
    grid = hallway_and_room(turn)
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), world(turn, 7.5, -2.5))
    assert field is not None
    goal = field.cell_of(world(turn, 3.0, 0.0))
    assert goal is not None
    line = np.vstack([world(turn, 7.5, -2.5), waypoints(field, goal)])
    t = np.linspace(0.0, 1.0, 20)[:, None]
    samples = local(
        turn, np.vstack([a + t * (b - a) for a, b in zip(line[:-1], line[1:], strict=True)])
    )
    west = samples[(samples[:, 0] <= DOOR[0] - 0.1) & (samples[:, 1] >= -0.7)]  # the hallway
    assert len(west)
    wall = float((west[:, 1] + 0.7).min()) - ROBOT_RADIUS
    assert wall >= SAFETY + 0.1, f"the route runs {wall:.2f} m (disc to wall) along the wall"


def test_from_beside_a_wall_the_route_leaves_it_as_the_path_does() -> None:
    """Planned from 0.25 m beside the hallway's wall, the route does not run on along the
    wall at that clearance: the path goes to the hallway's middle, and the shortcut is held
    to the path's clearance where it runs (held to the least of the whole stretch, the
    start's, it ran 5 m along the wall 0.05 m inside the safety distance)."""
    grid = hallway_and_room(0.0)
    st = grid.states()
    start = np.array([7.0, -0.7 + ROBOT_RADIUS + 0.05])
    field = cost_field(st, grid.frame, known_window(st, margin=4), start)
    assert field is not None
    goal = field.cell_of(np.array([1.5, 0.0]))
    assert goal is not None
    line = np.vstack([start, waypoints(field, goal)])
    t = np.linspace(0.0, 1.0, 20)[:, None]
    samples = np.vstack([a + t * (b - a) for a, b in zip(line[:-1], line[1:], strict=True)])
    beyond = samples[samples[:, 0] <= 6.0]  # a metre on
    wall = float((beyond[:, 1] + 0.7).min()) - ROBOT_RADIUS
    assert wall >= SAFETY + 0.1, f"the route runs {wall:.2f} m (disc to wall) along the wall"
