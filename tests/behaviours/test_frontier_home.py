"""Of two frontiers, the one nearer where the tour ends is left for the way back.

Nearest first drives to the frontier nearer PICO even when it lies toward the end of the
tour (the parking approach at the start) and the other lies away from it: the tour then
turns back, goes out again and comes back past the first. ``nearest_group``'s ``home``
counts a share (``HOME_WEIGHT``) of each frontier's cost from the end against it.
"""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.frontiers import OccupancyMap, plan_to_frontier
from pico_bt.control.grid_paths import cost_field
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid
from tests.behaviours.grid_helpers import turned_cells

PARAMS = OccupancyParams(x_range=(-1.0, 9.0), y_range=(-4.0, 4.0))
HERE = np.array([3.5, 0.0])
HOME = np.array([0.6, 0.0])
NEAR_HOME = (2.0, 2.6)  # x (m) of a doorway in the south wall, 1.2 m behind PICO
AWAY = (5.1, 5.7)  # ... and one 1.9 m ahead, away from home


def hallway() -> OccupancyMap:
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    gx, gy = turned_cells(frame, 0.0)
    inside = (gx >= 0.0) & (gx <= 8.0) & (gy >= -1.0) & (gy <= 1.0)
    logodds[inside] = -2.0
    walls = inside & ((np.abs(gy) > 1.0 - 2.5 * res) | (gx < 2.5 * res) | (gx > 8.0 - 2.5 * res))
    logodds[walls] = 2.0
    for lo, hi in (NEAR_HOME, AWAY):
        logodds[walls & (gy < 0) & (gx >= lo) & (gx <= hi)] = -2.0
    return OccupancyMap(frame, logodds, PARAMS)


def test_the_frontier_away_from_home_goes_first_and_nearest_first_without_home() -> None:
    grid = hallway()
    st = grid.states()
    window = known_window(st, margin=4)
    field = cost_field(st, grid.frame, window, HERE)
    home = cost_field(st, grid.frame, window, HOME)
    assert field is not None and home is not None
    nearest = plan_to_frontier(grid, st, field, [], 0.0, PARAMS.min_frontier_cells, 0.0)
    assert nearest is not None and NEAR_HOME[0] - 0.1 <= nearest.goal[0] <= NEAR_HOME[1] + 0.1
    plan = plan_to_frontier(grid, st, field, [], 0.0, PARAMS.min_frontier_cells, 0.0, home)
    assert plan is not None and AWAY[0] - 0.1 <= plan.goal[0] <= AWAY[1] + 0.1, plan.goal
