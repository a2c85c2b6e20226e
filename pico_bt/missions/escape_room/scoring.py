"""Scoring an escape-room run against the map's finish line (the robot never reads it)."""

from __future__ import annotations

import numpy as np

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.worlds.maps import WorldMap


def past_finish_line(world: WorldMap, x: float, y: float) -> bool:
    """True when the whole robot disc at (x, y) is beyond the finish line (escape room).

    "Beyond" is the side of the line away from the start pose; the disc must be at least
    its radius past the line.
    """
    line = world.annotations.finish_line
    if line is None:
        return False
    a = np.asarray(line[0], dtype=float)
    b = np.asarray(line[1], dtype=float)
    t = (b - a) / np.linalg.norm(b - a)
    n = np.array([-t[1], t[0]])
    start = np.array([world.start.x, world.start.y])
    if float(np.dot(start - a, n)) > 0:
        n = -n
    return float(np.dot(np.array([x, y]) - a, n)) >= ROBOT_RADIUS
