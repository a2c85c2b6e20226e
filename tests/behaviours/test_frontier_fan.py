"""A frontier no view of which is found is passed over, not taken for the building explored.

Course hospital 4243 (emc2018): the nearest frontier was a fan of rays the laser had cast
through a gap beside a slanted wall into an L hallway's arm; its middle lay far in the
unknown, more than ``2 * VIEW_DISTANCE`` from any cell PICO could reach, so no view of it
was found, ``plan_to_frontier`` returned None and ``IsExplored`` said "explored" with the
arm's mouth, reachable round the wall, still unseen ("hallway not seen whole").
"""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.frontiers import VIEW_DISTANCE, OccupancyMap, plan_to_frontier
from pico_bt.control.grid_paths import cost_field
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid

PARAMS = OccupancyParams(x_range=(-1.0, 12.0), y_range=(-4.0, 4.0))
START = np.array([3.0, 0.0])
DOOR = (1.0, 1.8)  # x (m) of a doorway in the room's north wall, to the unknown


def room_with_a_slit_and_a_fan() -> OccupancyMap:
    """A room (x 0..4, y -1..1) with a 0.1 m slit in its east wall, and beyond the slit a
    fan of rays 6 m long (free cells in the unknown); a doorway in its north wall."""
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    rows, cols = frame.shape
    gx, gy = np.meshgrid(
        frame.origin[0] + res * (np.arange(cols) + 0.5),
        frame.origin[1] + res * (np.arange(rows) + 0.5),
    )
    room = (gx >= 0.0) & (gx <= 4.0) & (gy >= -1.0) & (gy <= 1.0)
    logodds[room] = -2.0
    wall = room & ((gx <= res) | (gx >= 4.0 - res) | (gy <= -1.0 + res) | (gy >= 1.0 - res))
    logodds[wall] = 2.0
    slit = (gx >= 4.0 - res) & (gx <= 4.0) & (np.abs(gy) < res)
    logodds[slit] = -2.0
    for end_y in np.linspace(-2.5, 2.5, 7):  # the rays, one cell wide
        t = np.linspace(0.0, 1.0, 400)
        r, c = frame.cells(np.column_stack([4.0 + 6.0 * t, end_y * t]))
        logodds[r, c] = -2.0
    logodds[(gx >= DOOR[0]) & (gx <= DOOR[1]) & (gy >= 1.0 - res) & (gy <= 1.0)] = -2.0
    return OccupancyMap(frame, logodds, PARAMS)


def test_a_frontier_seen_through_a_slit_is_passed_over_for_one_pico_can_look_at() -> None:
    grid = room_with_a_slit_and_a_fan()
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), START)
    assert field is not None
    plan = plan_to_frontier(grid, st, field, [], 0.0, PARAMS.min_frontier_cells, 0.0)
    assert plan is not None, "the fan beyond the slit was taken for the building explored"
    gx, gy = plan.goal
    assert DOOR[0] <= gx <= DOOR[1] and gy > 0.8, f"looks at {plan.goal}, not the doorway"
    assert plan.frontiers >= 2
    # the fan is the nearest frontier, and its middle lies too far from the room to look at
    assert float(np.hypot(*(np.array([7.0, 0.0]) - [3.8, 0.0]))) > 2 * VIEW_DISTANCE
