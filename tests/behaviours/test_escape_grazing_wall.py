"""A corridor's wall seen from the mouth at a grazing angle counts as a wall (course seed
1764: a 0.58 m exit flush with a side wall beside a cabinet, refused as "no corridor behind
the gap (1 / 76 wall points)" again and again): ``corridor_walls``."""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.escape import (
    CORRIDOR_FROM,
    CORRIDOR_POINTS,
    CORRIDOR_PROBE,
    CORRIDOR_SLACK,
)
from pico_bt.behaviours.mouth_view import GRAZING_RUN, corridor_walls
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.openings import walls_beside

HALF = 0.29  # m, half the 0.58 m exit
GAP = np.array([0.5, 0.0])  # the gap's centre, robot frame (the robot 0.5 m before it)
AHEAD = np.array([1.0, 0.0])  # out through the gap
SPARSE_STEP = 0.11  # m between the grazing wall's consecutive beams (the log: 0.1-0.2 m)


def points_of(rows: list[tuple[np.ndarray, np.ndarray]]) -> ScanPoints:
    """Scan points from (xy, beam index) rows, in beam order."""
    xy = np.vstack([r[0] for r in rows])
    index = np.concatenate([r[1] for r in rows]).astype(np.int64)
    order = np.argsort(index)
    xy, index = xy[order], index[order]
    return ScanPoints(xy, np.hypot(*xy.T), np.arctan2(xy[:, 1], xy[:, 0]), index, 1000)


def dense_right_wall() -> tuple[np.ndarray, np.ndarray]:
    x = np.arange(0.8, 2.0, 0.02)
    return np.column_stack([x, np.full_like(x, -HALF)]), 300 + np.arange(len(x))


def sparse_left_wall(beams: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The left wall where only ``beams`` (consecutive numbers: a row) hit it, SPARSE_STEP apart."""
    x = 0.9 + SPARSE_STEP * np.arange(len(beams))
    y = HALF + 0.04 + 0.01 * (np.arange(len(beams)) % 2)  # the range noise, a cm
    return np.column_stack([x, y]), beams


def walls(points: ScanPoints) -> tuple[tuple[int, int], tuple[int, int]]:
    args = (GAP, AHEAD, HALF, CORRIDOR_PROBE, CORRIDOR_SLACK, CORRIDOR_FROM)
    return walls_beside(points, *args), corridor_walls(points, *args)


def test_a_wall_sampled_sparser_than_support_in_a_row_of_beams_counts() -> None:
    points = points_of([dense_right_wall(), sparse_left_wall(600 + np.arange(11))])
    (left_supported, _), (left, right) = walls(points)
    assert left_supported < CORRIDOR_POINTS  # the old rule: no corridor behind the gap
    assert left >= CORRIDOR_POINTS and right >= CORRIDOR_POINTS


def test_stray_returns_in_the_band_are_no_wall() -> None:
    """Single beams apart (stray pixels, a block's corner) are no row: not counted."""
    beams = 600 + (GRAZING_RUN + 1) * np.arange(11)
    points = points_of([dense_right_wall(), sparse_left_wall(beams)])
    (left_supported, _), (left, _) = walls(points)
    assert left == left_supported < CORRIDOR_POINTS
