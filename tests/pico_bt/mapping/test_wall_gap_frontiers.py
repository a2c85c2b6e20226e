"""A frontier along a wall's outer row opens onto no floor and is not driven to.

Course hospitals 8400 and 8403: the laser grazing a hallway's wall carved cells of the
wall's outer row free; the unknown beside them is the wall's far side, so they made a
frontier no view from the hallway clears. Being near the hallway it was left for last
(nearest first passes it by only when something nearer is left) and driven to at the end:
35 s and the way back.
"""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.frontiers import OccupancyMap, plan_to_frontier
from pico_bt.control.grid_paths import cost_field
from pico_bt.mapping.occupancy import (
    OccupancyParams,
    frontier_cells,
    known_window,
    new_grid,
    wall_gap_groups,
)
from tests.behaviours.grid_helpers import turned_cells

PARAMS = OccupancyParams(x_range=(-1.0, 9.0), y_range=(-4.0, 4.0))
START = np.array([1.0, 0.0])
GRAZED = (1.5, 3.0)  # x (m) of the north wall's outer row the laser carved free
DOOR = (6.0, 6.6)  # x (m) of a doorway in the south wall, to the unknown


def hallway() -> OccupancyMap:
    """A hallway x 0..8, y -1..1 with walls two cells thick, free inside; the north wall's
    outer row free over ``GRAZED``; a doorway over ``DOOR`` in the south wall."""
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    gx, gy = turned_cells(frame, 0.0)
    inside = (gx >= 0.0) & (gx <= 8.0) & (gy >= -1.0) & (gy <= 1.0)
    logodds[inside] = -2.0
    north = inside & (gy > 1.0 - 2.5 * res)
    south = inside & (gy < -1.0 + 2.5 * res)
    ends = inside & ((gx < 2.5 * res) | (gx > 8.0 - 2.5 * res))
    logodds[north | south | ends] = 2.0
    outer = north & (gy > 1.0 - 0.5 * res) & (gx >= GRAZED[0]) & (gx <= GRAZED[1])
    logodds[outer] = -2.0
    logodds[south & (gx >= DOOR[0]) & (gx <= DOOR[1])] = -2.0
    return OccupancyMap(frame, logodds, PARAMS)


def test_the_grazed_wall_is_a_frontier_opening_onto_no_floor_and_the_doorway_is_not() -> None:
    grid = hallway()
    st = grid.states()
    labels, n = frontier_cells(st, PARAMS.min_frontier_cells)
    assert n == 2, "the grazed row and the doorway are the two frontiers"
    dropped = set(wall_gap_groups(st, labels, grid.frame.resolution).tolist())
    r, c = grid.frame.cells(np.array([[2.0, 1.0], [6.3, -1.0]]))
    assert dropped == {int(labels[r[0], c[0]])}


def test_the_doorway_is_looked_at_though_the_grazed_wall_is_nearer() -> None:
    grid = hallway()
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), START)
    assert field is not None
    plan = plan_to_frontier(grid, st, field, [], 0.0, PARAMS.min_frontier_cells, 0.0)
    assert plan is not None
    gx, gy = plan.goal
    assert DOOR[0] - 0.1 <= gx <= DOOR[1] + 0.1 and gy < -0.8, f"looks at {plan.goal}"
    assert plan.frontiers == 1
