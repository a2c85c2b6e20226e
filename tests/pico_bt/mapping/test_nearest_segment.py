"""The compiled nearest-segment loops answer as the numpy form they replaced, bit for bit.

``numpy_nearest_walls`` below is ``localisation.nearest_walls`` as it was at 9d83169 (vectorised
numpy), kept as the reference: on random walls (point segments among them) and random points
(signed zeros, points on walls and on their ends, far points, NaN), with finite and infinite
reaches and both paths (every segment, and the k-d tree's candidates), the compiled form must
give the same bytes in every output.
"""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.mapping.localisation import (
    AX,
    AY,
    BRUTE_FORCE_PAIRS,
    CANDIDATES,
    DEN,
    DX,
    DY,
    NX,
    NY,
    SAMPLE_SPACING,
    SEG,
    Correspondences,
    FloatArray,
    WallIndex,
    build_wall_index,
    nearest_walls,
    segment_terms,
)


def numpy_nearest_walls(index: WallIndex, q: FloatArray, reach: float = np.inf) -> Correspondences:
    """The numpy form ``nearest_walls`` had before its loops were compiled (9d83169).

    Up to ``BRUTE_FORCE_PAIRS`` point x segment pairs every segment is tried; beyond, the
    segments of the ``CANDIDATES`` nearest wall samples (k-d tree). Plain element-wise
    arithmetic on the segment terms computed once per index (``segment_terms``), no
    temporaries of shape (..., 2).
    """
    n = len(q)
    w = index.walls
    if n == 0 or len(w) == 0:
        return Correspondences(
            np.full(n, -1), np.zeros((n, 2)), np.zeros((n, 2)), np.full(n, np.inf)
        )
    terms = index.terms if index.terms is not None else segment_terms(w)
    rows = np.arange(n)
    qx, qy = q[:, 0:1], q[:, 1:2]
    if index.tree is None or n * len(w) <= BRUTE_FORCE_PAIRS:
        ax, ay, dx, dy, den = terms[AX], terms[AY], terms[DX], terms[DY], terms[DEN]  # (M,)
        table, col = terms, None
    else:
        upper = reach + SAMPLE_SPACING if np.isfinite(reach) else np.inf
        _, idx = index.tree.query(q, k=CANDIDATES, distance_upper_bound=upper)
        assert index.sample_terms is not None  # built with the tree
        ax, ay, dx, dy, den = index.sample_terms[AX : DEN + 1, idx]  # each (N, K)
        table, col = index.sample_terms, idx
    # the foot point's parameter on each candidate, clipped to the segment, and the squared
    # distance to it
    t_all = ((qx - ax) * dx + (qy - ay) * dy) / den
    t_all.clip(0.0, 1.0, out=t_all)  # (the method: np.clip's wrappers cost more than it)
    ex = qx - (ax + t_all * dx)
    ey = qy - (ay + t_all * dy)
    d2_all = ex * ex + ey * ey
    if col is not None:
        d2_all[col >= len(index.sample_segment)] = np.inf  # fewer than K samples in reach
    k = d2_all.argmin(axis=1)
    t, d2 = t_all[rows, k], d2_all[rows, k]
    dist = np.sqrt(d2)
    hit = dist <= reach if np.isfinite(reach) else np.isfinite(dist)
    dist[~hit] = np.inf
    # the nearest segment's terms (segment 0's where none is in reach)
    if col is None:
        nearest = table[:, np.where(hit, k, 0)]
    else:
        nearest = table[:, np.where(hit, col[rows, k], len(index.sample_segment))]
    seg = np.where(hit, nearest[SEG].astype(np.int64), -1)
    closest = np.empty((n, 2))
    closest[:, 0] = nearest[AX] + t * nearest[DX]
    closest[:, 1] = nearest[AY] + t * nearest[DY]
    # Residual direction: the wall's normal where the foot point is inside the segment,
    # the direction to the end point beyond it (point-to-point there).
    to_x = q[:, 0] - closest[:, 0]
    to_y = q[:, 1] - closest[:, 1]
    lq = np.hypot(to_x, to_y)
    use_dir = ((t <= 0.0) | (t >= 1.0)) & (lq > 1e-6)
    lq = np.maximum(lq, 1e-12)
    normal = np.empty((n, 2))
    normal[:, 0] = np.where(use_dir, to_x / lq, nearest[NX])
    normal[:, 1] = np.where(use_dir, to_y / lq, nearest[NY])
    return Correspondences(seg, closest, normal, dist)


# --- scan matching ----------------------------------------------------------------------


def _walls(rng: np.random.Generator) -> FloatArray:
    m = int(rng.integers(1, 60)) if rng.random() < 0.5 else int(rng.integers(150, 400))
    walls = rng.uniform(-5.0, 5.0, (m, 4))
    if rng.random() < 0.5:  # axis-aligned walls, as the maps draw them
        walls = np.round(walls, 1)
        flat = rng.random(m) < 0.5
        walls[flat, 3] = walls[flat, 1]
        walls[~flat, 2] = walls[~flat, 0]
    points = rng.random(m) < 0.05
    walls[points, 2:4] = walls[points, 0:2]  # point segments
    return walls


def _queries(rng: np.random.Generator, walls: FloatArray) -> FloatArray:
    n = int(rng.integers(1, 400))
    q = rng.uniform(-6.0, 6.0, (n, 2))
    pick = rng.integers(0, len(walls), n)
    t = rng.choice([0.0, 1.0, 0.5, -0.0, rng.random()], n)
    on = rng.random(n) < 0.3  # on a wall, at its ends, or a hair off it
    base = walls[pick, 0:2] + t[:, None] * (walls[pick, 2:4] - walls[pick, 0:2])
    q[on] = base[on] + rng.choice([0.0, 1e-9, -1e-7, 0.02], (int(on.sum()), 2))
    special = rng.random((n, 2)) < 0.03
    q[special] = rng.choice([0.0, -0.0, 1e3], int(special.sum()))
    if rng.random() < 0.1 and n * len(walls) <= BRUTE_FORCE_PAIRS:  # (the k-d tree refuses it)
        q[int(rng.integers(0, n))] = np.nan
    return q


def _same(a: Correspondences, b: Correspondences) -> None:
    for name in ("segment", "closest", "normal", "distance"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), (name, x, y)


@pytest.mark.parametrize("seed", range(6))
def test_compiled_nearest_walls_are_the_numpy_ones(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    paths = set()
    for _ in range(40):
        walls = _walls(rng)
        index = build_wall_index(walls)
        q = _queries(rng, walls)
        reach = float(rng.choice([np.inf, 0.1, 0.5, 0.05, 0.0, 3.0]))
        with np.errstate(invalid="ignore"):
            want = numpy_nearest_walls(index, q, reach)
        _same(nearest_walls(index, q, reach), want)
        paths.add(len(q) * len(walls) <= BRUTE_FORCE_PAIRS)
    assert paths == {True, False}  # both paths met


def test_compiled_nearest_walls_without_a_tree_and_empty() -> None:
    rng = np.random.default_rng(7)
    walls = rng.uniform(-3.0, 3.0, (12, 4))
    bare = WallIndex(walls, None, np.zeros(0, dtype=np.int64))  # no terms: computed per call
    q = rng.uniform(-4.0, 4.0, (50, 2))
    _same(nearest_walls(bare, q, 0.4), numpy_nearest_walls(bare, q, 0.4))
    empty = build_wall_index(np.zeros((0, 4)))
    _same(nearest_walls(empty, q), numpy_nearest_walls(empty, q))
    index = build_wall_index(walls)
    _same(nearest_walls(index, q[:0]), numpy_nearest_walls(index, q[:0]))
