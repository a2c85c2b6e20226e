"""merge_walls asks _same_wall only about the walls _may_be_same_wall keeps: the same walls
as asking it about every wall in order, also at the tolerances' very edges."""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.wall_merge import (
    WallMergeParams,
    _may_be_same_wall,
    _merge_two,
    _same_wall,
    merge_walls,
)


def _merge_asking_all(walls: np.ndarray, lines: np.ndarray, p: WallMergeParams) -> np.ndarray:
    """merge_walls as it was: every wall asked, in order."""
    out = [np.asarray(w, dtype=float) for w in np.asarray(walls, dtype=float).reshape(-1, 4)]
    for line in np.asarray(lines, dtype=float).reshape(-1, 4):
        if float(np.hypot(*(line[2:4] - line[0:2]))) < p.min_length:
            continue
        seg, merged = line, True
        while merged:
            merged = False
            for i, w in enumerate(out):
                if _same_wall(w, seg, p):
                    seg = _merge_two(w, seg)
                    del out[i]
                    merged = True
                    break
        out.append(seg)
    return np.asarray(out, dtype=float).reshape(-1, 4)


def _lines_near(base: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Lines beside ``base`` at angles, offsets and gaps on and either side of the limits."""
    d = base[2:4] - base[0:2]
    u = d / max(float(np.hypot(*d)), 1e-12)
    n = np.array([-u[1], u[0]])
    out = []
    for _ in range(int(rng.integers(1, 6))):
        ang = float(rng.choice([0.0, 0.02, 0.049, 0.05, 0.0501, 0.3, 1.5])) * rng.choice([-1, 1])
        off = float(rng.choice([0.0, 0.03, 0.049, 0.05, 0.051, 0.2]))
        gap = float(rng.choice([-0.5, 0.0, 0.099, 0.1, 0.101, 0.15, 0.3]))
        c, s = np.cos(ang), np.sin(ang)
        v = np.array([c * u[0] - s * u[1], s * u[0] + c * u[1]])
        start = base[2:4] + u * gap + n * off * rng.choice([-1, 1])
        out.append(np.concatenate([start, start + v * rng.uniform(0.05, 2.0)]))
    return np.array(out)


def test_the_same_walls_as_asking_every_wall() -> None:
    p = WallMergeParams()
    rng = np.random.default_rng(7)
    merges = 0
    for _ in range(600):
        walls = _merge_asking_all(np.zeros((0, 4)), rng.uniform(-3, 3, (rng.integers(0, 12), 4)), p)
        base = walls[rng.integers(0, len(walls))] if len(walls) else rng.uniform(-3, 3, 4)
        lines = _lines_near(base, rng)
        expected = _merge_asking_all(walls, lines, p)
        got = merge_walls(walls, lines, p)
        assert np.array_equal(got, expected)
        merges += len(walls) + len(lines) - len(expected)
    assert merges > 200  # the edges were met: many lines joined a wall


def test_kept_whenever_same_wall_says_so() -> None:
    p = WallMergeParams()
    rng = np.random.default_rng(3)
    said = 0
    for _ in range(2000):
        walls = rng.uniform(-3, 3, (8, 4))
        seg = _lines_near(walls[0], rng)[0]
        keep = _may_be_same_wall(list(walls), seg, p)
        same = np.array([_same_wall(w, seg, p) for w in walls])
        assert not (same & ~keep).any()
        said += int(same.sum())
    assert said > 100
