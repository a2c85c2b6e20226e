"""Driving up to the object seen when clutter stands between: the path around it.

Course hospitals 9570, 9651 and 9657 (the default tree, on the grid after the hand-over):
the object was seen, the straight drive up to it ran into clutter between (an arc, a
screen), StandNextToObject failed blocked and the search went on to the other rooms and
never came back (object_not_found, or the time limit). ``PlanPathToObject`` plans on the
grid to where the straight drive up to the object is clear.
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.frontiers import OccupancyMap
from pico_bt.behaviours.search import PlanPathToObject
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.mapping.object_search import (
    APPROACH_LINE_CLEARANCE_M,
    ObjectEstimate,
    approach_cell,
)
from pico_bt.mapping.occupancy import OCCUPIED
from pico_bt.worlds.maps import point_segment_distance
from tests.behaviours.helpers import tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard
from tests.behaviours.test_hospital_grid import grid_of, hallway_and_room

OBJECT = (3.3, 3.05)  # the centre seen: the near face of a 0.3 m box in room A
BOX_CORNERS = [(3.2, 3.05), (3.5, 3.05), (3.5, 3.35), (3.2, 3.35), (3.2, 3.05)]
BOX = [(*a, *b) for a, b in zip(BOX_CORNERS[:-1], BOX_CORNERS[1:], strict=True)]
SCREEN = (2.4, 2.4, 3.9, 2.4)  # clutter across the room between PICO and the box, open west


def _board(walls: list[tuple[float, ...]]) -> LocalisedBoard:
    grid, room_walls = hallway_and_room()
    free = [(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 4.0, 3.7), (4.0, -3.1, 6.4, -0.7)]
    grid = grid_of(free, [tuple(w) for w in room_walls] + walls)
    board = LocalisedBoard(odom_pose=(3.3, 1.4, math.pi / 2))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.OBJECT, ObjectEstimate(OBJECT, (3.3, 3.05), 0.3, 3))
    return board


def _crosses(grid_states: np.ndarray, grid: OccupancyMap, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the segment a-b crosses an occupied cell more than 0.35 m from the object."""
    t = np.linspace(0.0, 1.0, 200)[:, None]
    pts = a + t * (b - a)
    pts = pts[np.hypot(*(pts - np.asarray(OBJECT)).T) > 0.35]
    r, c = grid.frame.cells(pts)
    return bool((grid_states[r, c] == OCCUPIED).any())


def test_the_path_up_to_the_object_goes_around_the_clutter_between() -> None:
    board = _board(BOX + [SCREEN])
    grid = board.get(keys.OCCUPANCY)
    st = grid.states()
    here = np.array([3.3, 1.4])
    assert _crosses(st, grid, here, np.asarray(OBJECT))  # the straight drive is blocked
    status, feedback = tick_once(PlanPathToObject("around"))
    assert status == Status.SUCCESS, feedback
    route: Route = board.get(keys.ROUTE)
    end = np.asarray(route.waypoints[-1])
    d = math.dist(end, OBJECT)
    assert ROBOT_RADIUS + 0.4 <= d <= ROBOT_RADIUS + 1.15, d
    assert not _crosses(st, grid, end, np.asarray(OBJECT))  # from there, straight up to it
    # ... keeping the wider margin clear of the screen (here there is room for it)
    t = np.linspace(0.0, 1.0, 50)[:, None]
    line = end + t * (np.asarray(OBJECT) - end)
    line = line[np.hypot(*(line - np.asarray(OBJECT)).T) > ROBOT_RADIUS + 0.45]
    gap = min(point_segment_distance(p, np.array([SCREEN])).min() for p in line)
    assert gap >= ROBOT_RADIUS + APPROACH_LINE_CLEARANCE_M - 0.04, gap
    assert end[1] > 2.4  # past the screen, on the object's side
    assert route.final_yaw is not None
    to_obj = math.atan2(OBJECT[1] - end[1], OBJECT[0] - end[0])
    assert abs(math.remainder(route.final_yaw - to_obj, math.tau)) < 1e-6  # facing it


def test_with_nothing_between_the_approach_is_the_nearest_clear_place() -> None:
    board = _board(BOX)
    assert tick_once(PlanPathToObject("around"))[0] == Status.SUCCESS
    end = np.asarray(board.get(keys.ROUTE).waypoints[-1])
    # the nearest by path from PICO (below the box, straight up to it)
    assert end[1] < OBJECT[1] and math.dist(end, OBJECT) <= ROBOT_RADIUS + 1.15
    assert abs(end[0] - 3.3) < 0.3


def test_no_route_when_no_clear_way_up_to_the_object_is_reached() -> None:
    shut = [(2.4, 2.4, 4.0, 2.4), (2.4, 2.4, 2.4, 3.7)]  # the object's corner closed off
    board = _board(BOX + shut)
    status, feedback = tick_once(PlanPathToObject("around"))
    assert status == Status.FAILURE and "no clear way" in feedback, feedback
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_ROUTE


def test_approach_cell_keeps_the_line_clear_of_all_but_the_object() -> None:
    # a 40 x 50 window, 0.05 m cells: the target at (20, 20); clutter along row 12 (0.4 m
    # from it) hides it from every cell below, and the cells above are not reached
    cost = np.full((40, 50), np.inf)
    cost[:12, :] = 12.0 - np.arange(12)[:, None]  # reached, cheaper nearer the clutter
    clearance = np.full((40, 50), 1.0)
    occupied = np.zeros((40, 50), dtype=bool)
    occupied[12, :] = True
    occupied[19:22, 19:22] = True  # the object itself
    args = (cost, clearance, occupied, (20.0, 20.0), 0.05)
    assert approach_cell(*args, min_clearance=0.2, radius=0.2) is None
    occupied[12, 26:] = False  # a gap east: cells below it see the object past the clutter
    cell = approach_cell(*args, min_clearance=0.2, radius=0.2)
    assert cell is not None and cell[1] > 26
    r, c = cell
    assert 0.65 <= math.hypot(r - 20, c - 20) * 0.05 <= 1.3
    cost[14:, :] = 0.0  # reached above the clutter, cheaper: taken
    cell2 = approach_cell(*args, min_clearance=0.2, radius=0.2)
    assert cell2 is not None and cell2[0] >= 14
    clearance[:] = 0.3  # the drive up 0.1 m clear beyond the disc at most
    assert approach_cell(*args, min_clearance=0.2, radius=0.2, line_clearance=0.12) is None
    assert approach_cell(*args, min_clearance=0.2, radius=0.2, line_clearance=0.03) is not None
    clearance[:] = 0.22  # too tight everywhere for the straight drive up
    assert approach_cell(*args, min_clearance=0.2, radius=0.2, line_clearance=0.03) is None
