"""Shortest collision-free paths on a map, for lower bounds on mission time.

The free space of the robot's centre is the map minus the walls grown by the robot radius
(configuration space of a disc). It is sampled on a grid of ``resolution`` metres, and the
shortest path is Dijkstra's algorithm over the 16-connected grid (the eight neighbours plus
the eight knight moves), whose path length exceeds the true Euclidean shortest path by at
most 2.7 % (1 - cos(atan(1/2) / 2) over the worst heading) plus one cell: the bound is
reported as that path length, which is at most a few percent above the true lower bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import dijkstra

from pico_bt.core.geometry import segment_distances
from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.worlds.maps import WorldMap

GRID_RESOLUTION = 0.025  # m: a cell is small against the 0.05 m margins of the mission
_MOVES = [
    (dr, dc)
    for dr in (-2, -1, 0, 1, 2)
    for dc in (-2, -1, 0, 1, 2)
    if (dr, dc) != (0, 0) and math.gcd(abs(dr), abs(dc)) == 1
]  # 16 moves


@dataclass(frozen=True, eq=False)
class FreeGrid:
    """Cells whose centre a robot disc may occupy without touching a wall."""

    origin: FloatArray  # (2,) world position of cell (0, 0), m
    resolution: float  # m
    free: np.ndarray  # (rows, cols) bool; row = y index, col = x index

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return (
            int(round((y - self.origin[1]) / self.resolution)),
            int(round((x - self.origin[0]) / self.resolution)),
        )

    def centres(self) -> tuple[FloatArray, FloatArray]:
        rows, cols = self.free.shape
        xs = self.origin[0] + self.resolution * np.arange(cols)
        ys = self.origin[1] + self.resolution * np.arange(rows)
        return np.meshgrid(xs, ys)


def free_grid(
    world: WorldMap,
    resolution: float = GRID_RESOLUTION,
    radius: float = ROBOT_RADIUS,
    margin: float = 1.0,
) -> FreeGrid:
    """The robot-centre free space of ``world`` (objects that are always there included).

    A cell is blocked when its centre lies within ``radius`` of a wall segment or an object;
    each segment and circle is measured only on the cells of its bounding box grown by
    ``radius`` (no cell outside can be that near), so a raster map's thousands of one-pixel
    segments cost their own small windows, not the whole grid each."""
    xmin, ymin, xmax, ymax = world.bounds
    xmin, ymin, xmax, ymax = xmin - margin, ymin - margin, xmax + margin, ymax + margin
    xs = np.arange(xmin, xmax + resolution, resolution)
    ys = np.arange(ymin, ymax + resolution, resolution)
    blocked = np.zeros((len(ys), len(xs)), dtype=bool)
    reach = radius + resolution  # a window one cell wider than needed: never too small

    def window(lo_x: float, hi_x: float, lo_y: float, hi_y: float) -> tuple[slice, slice]:
        c0, c1 = np.searchsorted(xs, [lo_x - reach, hi_x + reach])
        r0, r1 = np.searchsorted(ys, [lo_y - reach, hi_y + reach])
        return slice(int(r0), int(r1)), slice(int(c0), int(c1))

    segs = np.vstack([world.walls, world.object_segments(include_after_parking=False)])
    for seg in segs:
        rs, cs = window(
            min(seg[0], seg[2]), max(seg[0], seg[2]), min(seg[1], seg[3]), max(seg[1], seg[3])
        )
        if rs.start >= rs.stop or cs.start >= cs.stop:
            continue
        gx, gy = np.meshgrid(xs[cs], ys[rs])
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        near = segment_distances(pts, seg)[:, 0] <= radius
        blocked[rs, cs] |= near.reshape(gx.shape)
    for cx, cy, r in world.object_circles(include_after_parking=False):
        rs, cs = window(cx - r, cx + r, cy - r, cy + r)
        if rs.start >= rs.stop or cs.start >= cs.stop:
            continue
        gx, gy = np.meshgrid(xs[cs], ys[rs])
        blocked[rs, cs] |= np.hypot(gx - cx, gy - cy) - r <= radius
    return FreeGrid(np.array([xmin, ymin]), resolution, ~blocked)


def _graph(grid: FreeGrid) -> sparse.csr_matrix:
    rows, cols = grid.free.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in _MOVES:
        r0, r1 = max(0, -dr), min(rows, rows - dr)
        c0, c1 = max(0, -dc), min(cols, cols - dc)
        a = grid.free[r0:r1, c0:c1]
        b = grid.free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        ok = a & b
        if dr and dc and (abs(dr) == 2 or abs(dc) == 2):
            # a knight move must not cut a corner: its two straddled cells must be free too
            mr, mc = (dr // 2 if abs(dr) == 2 else dr), (dc // 2 if abs(dc) == 2 else dc)
            m1 = grid.free[r0 + mr : r1 + mr, c0 + mc : c1 + mc]
            ok &= m1
        elif dr and dc:
            ok &= grid.free[r0 + dr : r1 + dr, c0:c1] & grid.free[r0:r1, c0 + dc : c1 + dc]
        src.append(idx[r0:r1, c0:c1][ok])
        dst.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        w.append(np.full(int(ok.sum()), grid.resolution * math.hypot(dr, dc)))
    n = rows * cols
    return sparse.csr_matrix(
        (np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )


def distances_from(grid: FreeGrid, x: float, y: float) -> FloatArray:
    """Shortest free-path distance (m) from (x, y) to every cell, ``(rows, cols)``; inf if unreachable."""
    r, c = grid.cell(x, y)
    if not grid.free[r, c]:
        raise ValueError(f"({x:.2f}, {y:.2f}) is not in free space")
    start = r * grid.free.shape[1] + c
    d = dijkstra(_graph(grid), indices=start)
    return np.asarray(d).reshape(grid.free.shape)
