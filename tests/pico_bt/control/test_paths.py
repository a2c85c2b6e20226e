"""The lower bounds' free space (``control.paths.free_grid``): a cell is free exactly when its
centre is farther than the robot radius from every wall and object, however the walls are cut
(a raster map's thousands of one-pixel segments measured in their own windows)."""

from __future__ import annotations

import numpy as np

from pico_bt.control.paths import free_grid
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.worlds.maps import Circle, MapObject, Pose, WorldMap


def _every_cell_against_everything(world: WorldMap, resolution: float) -> np.ndarray:
    """The definition, measured on the whole grid for every segment and circle."""
    xmin, ymin, xmax, ymax = world.bounds
    xs = np.arange(xmin - 1.0, xmax + 1.0 + resolution, resolution)
    ys = np.arange(ymin - 1.0, ymax + 1.0 + resolution, resolution)
    gx, gy = np.meshgrid(xs, ys)
    near = np.zeros(gx.shape, dtype=bool)
    for x1, y1, x2, y2 in world.walls:
        d = np.array([x2 - x1, y2 - y1])
        t = np.clip(((gx - x1) * d[0] + (gy - y1) * d[1]) / float(d @ d), 0.0, 1.0)
        near |= np.hypot(x1 + t * d[0] - gx, y1 + t * d[1] - gy) <= ROBOT_RADIUS
    for cx, cy, r in world.object_circles(include_after_parking=False):
        near |= np.hypot(gx - cx, gy - cy) - r <= ROBOT_RADIUS
    return ~near


def test_free_space_is_the_cells_farther_than_the_radius_from_all_walls() -> None:
    rng = np.random.default_rng(3)
    frame = [[0, 0, 6, 0], [6, 0, 6, 4], [6, 4, 0, 4], [0, 4, 0, 0]]
    pixels = rng.uniform([0.5, 0.5], [5.5, 3.5], size=(300, 2))  # one-pixel wall pieces
    stray = np.hstack([pixels, pixels + rng.uniform(-0.03, 0.03, size=(300, 2))])
    slanted = [[1.0, 1.0, 4.7, 2.9], [2.0, 3.5, 2.0, 3.5 + 1e-3]]
    walls = np.vstack([frame, stray, slanted]).astype(float)
    box = MapObject(name="bin", circle=Circle(center=(4.0, 1.0), radius=0.3))
    world = WorldMap("t", "", None, Pose(x=1.0, y=1.0), walls, objects=(box,))
    for resolution in (0.025, 0.05):
        grid = free_grid(world, resolution)
        expected = _every_cell_against_everything(world, resolution)
        assert grid.free.shape == expected.shape
        assert np.array_equal(grid.free, expected), int((grid.free != expected).sum())
        assert grid.free.any() and not grid.free.all()
