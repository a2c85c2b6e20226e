"""``PointWindow``: the last sets' points as columns, equal to stacking those sets again."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.perception.point_window import MIN_CAPACITY, PointWindow


def stacked(sets: list[np.ndarray], size: int) -> np.ndarray:
    kept = sets[-size:]
    return np.vstack(kept) if kept else np.zeros((0, 2))


@pytest.mark.parametrize("seed", range(25))
def test_the_window_is_the_last_sets_stacked(seed: int) -> None:
    rng = np.random.default_rng(seed)
    size = int(rng.integers(1, 60))
    window = PointWindow(size)
    sets: list[np.ndarray] = []
    for _ in range(int(rng.integers(1, 200))):
        # mostly scan-sized sets, some empty, some larger than the buffers
        n = int(rng.choice([0, rng.integers(1, 400), rng.integers(400, 2000)], p=[0.1, 0.8, 0.1]))
        if rng.random() < 0.02:
            n = MIN_CAPACITY + int(rng.integers(1, 5000))
        xy = rng.normal(0.0, 3.0, (n, 2))
        window.add(xy)
        sets.append(xy)
        want = stacked(sets, size)
        assert len(window) == len(want)
        x, y = window.columns()
        assert np.array_equal(x, want[:, 0]) and np.array_equal(y, want[:, 1])
        assert np.array_equal(window.stack(), want)
        cx, cy = (float(v) for v in rng.normal(0.0, 3.0, 2))
        limit2 = float(rng.uniform(0.0, 9.0))
        d = want - np.array([cx, cy])
        assert np.array_equal(
            window.nearer(cx, cy, limit2),
            (d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] < limit2).nonzero()[0],
        )


def test_an_empty_window_and_bad_sizes() -> None:
    window = PointWindow(3)
    assert len(window) == 0
    assert window.stack().shape == (0, 2)
    assert len(window.nearer(0.0, 0.0, 1.0)) == 0
    window.add(np.zeros((0, 2)))
    assert len(window) == 0
    with pytest.raises(ValueError, match="at least one set"):
        PointWindow(0)


def test_columns_are_read_only_views() -> None:
    window = PointWindow(2)
    window.add(np.array([[1.0, 2.0], [3.0, 4.0]]))
    x, _ = window.columns()
    with pytest.raises(ValueError):
        x[0] = 5.0
    window.add(np.array([[5.0, 6.0]]))  # the window still takes new sets
    assert window.stack().tolist() == [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]
    window.add(np.array([[7.0, 8.0]]))
    assert window.stack().tolist() == [[5.0, 6.0], [7.0, 8.0]]
