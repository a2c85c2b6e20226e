"""Synthetic PICO scans for unit tests: 1000 beams from the robot at the origin, facing +x,
ray-cast with the simulator's caster against given wall segments (no hit reads 0, as the EMC
simulator reports it)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from pico_bt.core.io import PICO_BEAMS, LaserData
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.sim.laser import cast_rays

Segment = tuple[Sequence[float], Sequence[float]]
INCREMENT = 4.0 / 999.0  # rad, PICO's beam spacing
ANGLES = -2.0 + INCREMENT * np.arange(PICO_BEAMS)


def ranges_of_walls(walls: Iterable[Segment]) -> np.ndarray:
    segs = np.asarray([[p[0], p[1], q[0], q[1]] for p, q in walls], dtype=float).reshape(-1, 4)
    ranges = cast_rays(np.zeros(2), ANGLES, segs)
    return np.where(np.isfinite(ranges), ranges, 0.0)


def points_from_ranges(ranges: np.ndarray) -> ScanPoints:
    return scan_to_points(LaserData(0.01, 10.0, -2.0, 2.0, INCREMENT, ranges, 0.0))


def scan_of_walls(*walls: Segment) -> ScanPoints:
    return points_from_ranges(ranges_of_walls(walls))
