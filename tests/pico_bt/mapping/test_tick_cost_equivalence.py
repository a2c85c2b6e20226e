"""The per-tick speed-ups answer as the code they replaced, bit for bit, on random cases.

Each helper below was rewritten to skip numpy's Python-level wrappers (``np.allclose``,
``np.clip``, ``np.einsum``, ``np.diag``): the old formula is written out here and the new one
must give the same bytes, including the edge cases (signed zeros, NaN, inf, ties).
"""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.mapping.localisation import (
    LocaliserState,
    _correspond,
    build_wall_index,
    nearest_walls,
)
from pico_bt.mapping.world_model import _allclose


def _edge_values(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(0.0, 3.0, n) * 10.0 ** rng.integers(-9, 3, n)
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 1e-8, -1e-8, 1e-300])
    pick = rng.random(n) < 0.2
    v[pick] = rng.choice(special, int(pick.sum()))
    return v


def test_allclose_of_two_poses_is_numpys() -> None:
    rng = np.random.default_rng(13)
    for _ in range(5000):
        a = _edge_values(rng, 2)
        # b near a (within and around the tolerance), or anything
        with np.errstate(all="ignore"):
            b = a + rng.choice([0.0, 1e-9, 1e-8, 2e-8, 1e-5, -1e-5], 2) * (1.0 + np.abs(a))
            if rng.random() < 0.3:
                b = _edge_values(rng, 2)
            want = bool(np.allclose(a, b))
        assert _allclose(a, b) is want, (a, b)


def test_pose_std_is_the_clipped_diagonal_root() -> None:
    rng = np.random.default_rng(5)
    for _ in range(2000):
        cov = rng.normal(0.0, 1.0, (3, 3))
        cov[np.diag_indices(3)] = _edge_values(rng, 3)
        with np.errstate(invalid="ignore"):
            want = np.sqrt(np.clip(np.diag(cov), 0.0, None))
            got = LocaliserState(pose=np.zeros(3), covariance=cov).std
        assert got.tobytes() == want.tobytes(), cov


@pytest.mark.parametrize("seed", range(5))
def test_correspondence_residuals_are_the_einsum_ones(seed: int) -> None:
    rng = np.random.default_rng(seed)
    walls = rng.uniform(-5.0, 5.0, (int(rng.integers(1, 40)), 4))
    walls[:3, 2:4] = walls[:3, 0:2]  # point segments too
    index = build_wall_index(walls)
    for _ in range(50):
        pts = rng.uniform(-6.0, 6.0, (int(rng.integers(1, 400)), 2))
        pts[: len(pts) // 4] = np.round(pts[: len(pts) // 4])  # exact zeros and ties
        pose = np.array([*rng.uniform(-1.0, 1.0, 2), rng.uniform(-np.pi, np.pi)])
        reach = float(rng.choice([0.1, 0.5, np.inf]))
        q, r, normal, ok = _correspond(index, pts, pose, reach)
        c = nearest_walls(index, q, reach)
        want = np.einsum("ij,ij->i", c.normal, q - c.closest)
        assert r.tobytes() == want.tobytes()
        assert normal.tobytes() == c.normal.tobytes() and (ok == (c.segment >= 0)).all()
