"""The candidate grid of ``nearest_walls`` answers bit for bit what comparing every segment
answers: on scans cast in the bundled maps, on points on cell borders and outside the grid,
and where two or more segments are equally near (the lowest-numbered one wins, as before)."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.core.io import PICO_ANGLE_MIN, PICO_BEAMS
from pico_bt.mapping.localisation import transform_points
from pico_bt.mapping.walls import (
    BRUTE_FORCE_PAIRS,
    WallIndex,
    _every_segment,
    build_wall_index,
    nearest_walls,
)
from pico_bt.sim.laser import cast_rays
from pico_bt.worlds.maps import load_map
from tests.paths import PROJECT

ANGLES = PICO_ANGLE_MIN + 4.0 / 999.0 * np.arange(PICO_BEAMS)


def without_grid(index: WallIndex) -> WallIndex:
    return WallIndex(index.walls, index.tree, index.sample_segment, None)


def assert_same(index: WallIndex, q: np.ndarray, reach: float = np.inf) -> None:
    """Grid and every-segment answers identical in every field and bit."""
    assert index.grid is not None
    a = nearest_walls(index, q, reach)
    b = nearest_walls(without_grid(index), q, reach)
    for field in ("segment", "closest", "normal", "distance"):
        x, y = getattr(a, field), getattr(b, field)
        assert x.dtype == y.dtype and x.shape == y.shape
        assert x.tobytes() == y.tobytes(), field


@pytest.mark.parametrize("name", ["hospital.yaml", "hospital_chain.yaml", "escape_room.yaml"])
def test_grid_agrees_bit_for_bit_on_cast_scans(name: str) -> None:
    walls = np.asarray(load_map(PROJECT / "maps" / name).walls, dtype=float).reshape(-1, 4)
    index = build_wall_index(walls)
    lo, hi = walls[:, 0:2].min(axis=0), walls[:, 0:2].max(axis=0)
    rng = np.random.default_rng(11)
    per_scan = BRUTE_FORCE_PAIRS // len(walls)  # the grid's branch (all pairs would be compared)
    for _ in range(40):
        pose = np.array([*rng.uniform(lo, hi), rng.uniform(-np.pi, np.pi)])
        r = cast_rays(pose[:2], ANGLES + pose[2], walls, max_range=10.0)
        ok = np.isfinite(r)
        r = r[ok] + rng.uniform(-0.01, 0.01, int(ok.sum()))
        a = ANGLES[ok]
        pts = np.column_stack([r * np.cos(a), r * np.sin(a)])[:per_scan]
        # a guess off the truth, as the matcher's iterations have
        guess = pose + rng.normal(0.0, [0.1, 0.1, 0.05])
        q = transform_points(guess, pts)
        for reach in (np.inf, 0.5, 0.1):
            assert_same(index, q, reach)


def test_ties_go_to_the_lowest_segment_as_before() -> None:
    # two parallel walls 1 m apart, the second twice, and a wall met end to end at a corner
    walls = np.array(
        [
            [0.0, 0.0, 4.0, 0.0],
            [0.0, 1.0, 4.0, 1.0],
            [0.0, 1.0, 4.0, 1.0],  # duplicate: equal distances to 1 and 2
            [4.0, 0.0, 4.0, 1.0],  # meets both at their ends
        ]
    )
    index = build_wall_index(walls)
    x = np.linspace(-0.5, 4.5, 41)
    q = np.vstack(
        [
            np.column_stack([x, np.full_like(x, 0.5)]),  # midway between the parallel walls
            np.column_stack([np.full(5, 4.5), np.linspace(-0.5, 1.5, 5)]),  # beyond the ends
            [[4.0, 0.0], [4.0, 1.0], [2.0, 1.0]],  # on end points and on a wall
        ]
    )
    assert_same(index, q)
    seg, _, d2 = _every_segment(q, walls)
    between = (x >= 0.0) & (x < 3.5)  # as near to walls 0, 1 and 2, farther from 3
    assert np.all(d2[:41][between] == 0.25)
    assert np.all(seg[:41][between] == 0)  # equally near: the first of them


def test_points_on_cell_borders_and_outside_the_grid() -> None:
    walls = np.array([[0.0, 0.0, 3.0, 0.0], [3.0, 0.0, 3.0, 2.0], [0.0, 2.0, 1.2, 2.0]])
    index = build_wall_index(walls)
    g = index.grid
    assert g is not None
    xs = g.x0 + g.cell * np.arange(-2, g.nx + 3)  # exactly on borders, some outside
    ys = g.y0 + g.cell * np.arange(-2, g.ny + 3)
    q = np.array([[x, y] for x in xs for y in ys])
    assert_same(index, q)
    rng = np.random.default_rng(5)
    far = rng.uniform(-30, 30, size=(300, 2))
    assert_same(index, far)
    assert_same(index, np.vstack([far, q[:50]]), 0.3)
