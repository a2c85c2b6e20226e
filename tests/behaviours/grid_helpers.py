"""Occupancy grids drawn cell by cell for the grid tree's driving tests: a layout given in its
own frame, turned about the origin (``turned_cells``, ``paint_walls``, ``world``)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.occupancy import GridFrame

Segment = tuple[tuple[float, float], tuple[float, float]]


def turned_cells(frame: GridFrame, turn: float) -> tuple[np.ndarray, np.ndarray]:
    """The grid's cells (rows x cols) in the layout's frame, the layout turned ``turn`` rad."""
    res = frame.resolution
    rows, cols = frame.shape
    gx, gy = np.meshgrid(
        frame.origin[0] + res * np.arange(cols), frame.origin[1] + res * np.arange(rows)
    )
    c, s = math.cos(turn), math.sin(turn)
    return c * gx + s * gy, -s * gx + c * gy


def paint_walls(frame: GridFrame, logodds: np.ndarray, walls: list[Segment], turn: float) -> None:
    """Mark ``walls`` (layout frame) occupied, a point every quarter cell, turned ``turn``."""
    res = frame.resolution
    c, s = math.cos(turn), math.sin(turn)
    for (ax, ay), (bx, by) in walls:
        n = int(math.ceil(math.hypot(bx - ax, by - ay) / (res / 4))) + 1
        t = np.linspace(0.0, 1.0, n)
        px, py = ax + t * (bx - ax), ay + t * (by - ay)
        r, cc = frame.cells(np.column_stack([c * px - s * py, s * px + c * py]))
        logodds[r, cc] = 2.0


def world(turn: float, x: float, y: float) -> np.ndarray:
    """The layout's point (x, y) in the world, the layout turned ``turn`` rad."""
    c, s = math.cos(turn), math.sin(turn)
    return np.array([c * x - s * y, s * x + c * y])
