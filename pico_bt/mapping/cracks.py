"""Frontiers seen through a crack: unknown that PICO could never enter from where it is.

A frontier is the edge of what the laser has seen. The laser also sees through gaps PICO
cannot pass: a pixel or two missing from a raster wall, the slit between a cabinet and its
wall. The free wedge beyond such a crack ends in a frontier that no view point clears (the
laser grazes through the crack) and no path reaches; a room beyond a wall has a doorway,
0.5 m or more, and its frontier lies beyond that. So a frontier group counts only when its
cells lie within ``NEAR_CELLS`` of the free floor PICO's reachable cells join through
passages at least ``2 * PASSAGE_CLEARANCE`` wide (each cell ``PASSAGE_CLEARANCE`` or more
from every occupied cell; unknown is no obstacle here, the room beyond a door not seen).

Pure numpy / scipy; one grid window.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pico_bt.mapping.occupancy import FREE, OCCUPIED

# m: a passage PICO may come through is 0.3 m wide or more (the narrowest door 0.5 m, less
# a raster's notches); a crack in a wall is a cell or two (0.05-0.1 m)
PASSAGE_CLEARANCE = 0.15
# cells: a frontier cell this near the floor PICO can reach counts (one hugging a wall lies
# within a cell or two of it; the far side of a wall is a wall's thickness and more away)
NEAR_CELLS = 2


def behind_cracks(
    state: np.ndarray, frontiers: np.ndarray, reach: np.ndarray, resolution: float
) -> list[int]:
    """The labels of the frontier groups (``frontiers``: labels per cell, 0: none) that the
    free floor joined to ``reach`` (bool, the cells PICO can drive to) does not come near:
    seen only through a gap PICO cannot pass (module docstring). All arrays one window."""
    groups = np.unique(frontiers[frontiers > 0])
    if len(groups) == 0:
        return []
    clear = ndimage.distance_transform_edt(state != OCCUPIED) * resolution
    passable = (state == FREE) & (clear >= PASSAGE_CLEARANCE)
    comp, n = ndimage.label(passable)
    if n == 0:
        return []
    home_ids = np.unique(comp[reach & passable])
    home = np.isin(comp, home_ids[home_ids > 0]) | reach
    near = ndimage.binary_dilation(home, iterations=NEAR_CELLS)
    seen_from_home = np.unique(frontiers[near & (frontiers > 0)])
    return [int(g) for g in groups if g not in set(seen_from_home.tolist())]
