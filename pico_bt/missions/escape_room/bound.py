"""The escape room's lower bound: the shortest collision-free way out past the finish line."""

from __future__ import annotations

import numpy as np

from pico_bt.control.paths import GRID_RESOLUTION, distances_from, free_grid
from pico_bt.core.io import MAX_TRANSLATION
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.worlds.maps import WorldMap


def escape_lower_bound(world: WorldMap, resolution: float = GRID_RESOLUTION) -> tuple[float, float]:
    """(path length m, time s at 0.5 m/s) of the shortest collision-free way from the start to
    beyond the finish line (the whole disc past it)."""
    grid = free_grid(world, resolution)
    dist = distances_from(grid, world.start.x, world.start.y)
    gx, gy = grid.centres()
    beyond = np.vectorize(lambda x, y: past_finish_line(world, float(x), float(y)))(gx, gy)
    reach = np.where(beyond & grid.free, dist, np.inf)
    length = float(reach.min())
    return length, length / MAX_TRANSLATION
