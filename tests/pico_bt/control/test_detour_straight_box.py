"""``straight_is_clear`` with the points outside the segment's box left out first (issue 13,
speed only) answers what the test over every point answers."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.control.detour import DetourParams, _segment_distances, straight_is_clear


def clear_over_every_point(obstacles: np.ndarray, goal: np.ndarray, params: DetourParams) -> bool:
    """``straight_is_clear`` as it was written before the box (every point measured)."""
    if len(obstacles) == 0:
        return True
    d, t = _segment_distances(obstacles, goal)
    ell = float(np.hypot(*goal))
    need = np.where(t >= ell - params.goal_zone, params.goal_clearance, params.clearance)
    start = np.hypot(obstacles[:, 0], obstacles[:, 1]) < params.clearance
    return bool(np.all((d >= need) | (start & (t <= 0.0))))


@pytest.mark.parametrize("seed", range(60))
def test_the_box_changes_no_answer(seed: int) -> None:
    rng = np.random.default_rng(seed)
    params = DetourParams()
    answers = set()
    for _ in range(40):
        goal = rng.uniform(-2.5, 2.5, 2) * float(rng.choice([1.0, 1e-10]))
        n = int(rng.integers(0, 600))
        # points scattered about, many near the segment and its ends
        along = rng.uniform(-0.5, 1.5, (n, 1)) * goal
        obstacles = along + rng.normal(0.0, float(rng.choice([0.1, 0.3, 1.5])), (n, 2))
        if n and rng.random() < 0.3:  # points exactly at the clearance from the segment's end
            u = rng.normal(0.0, 1.0, 2)
            u /= np.hypot(*u)
            obstacles[0] = goal + params.goal_clearance * u
            obstacles[-1] = params.clearance * u
        want = clear_over_every_point(obstacles, goal, params)
        assert straight_is_clear(obstacles, goal, params) == want
        answers.add(want)
    assert answers == {True, False} or seed % 7 == 0  # both answers come up


def test_nan_points_still_block_as_before() -> None:
    params = DetourParams()
    goal = np.array([1.0, 0.0])
    far = np.array([[5.0, 5.0]])
    assert straight_is_clear(far, goal, params) is True
    with_nan = np.array([[5.0, 5.0], [np.nan, 0.0]])
    assert straight_is_clear(with_nan, goal, params) == clear_over_every_point(
        with_nan, goal, params
    )
    assert straight_is_clear(np.zeros((0, 2)), goal, params) is True
