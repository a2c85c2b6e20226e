"""``moving_view.covered_beams`` and ``looked_at``: which beams lie in a covered sector, and
which places a scan looked at, and which of those through a covered sector."""

from __future__ import annotations

import numpy as np

from pico_bt.core.io import LaserData
from pico_bt.perception.moving_view import COVERED_BEAMS, covered_beams, looked_at

N = 1000
INC = 4.0 / (N - 1)


def _scan(ranges: np.ndarray) -> LaserData:
    return LaserData(0.01, 10.0, -2.0, 2.0, INC, ranges, 0.0)


def test_only_runs_of_covered_beams_or_more_are_covered() -> None:
    r = np.full(N, 3.0)
    r[100] = 0.0  # a lost beam
    r[200 : 200 + COVERED_BEAMS - 1] = 0.0  # one short of covered
    r[600:700] = 0.0  # a hand
    cov = covered_beams(_scan(r))
    assert not cov[100] and not cov[200:250].any()
    assert cov[600:700].all() and not cov[599] and not cov[700]


def test_places_behind_or_out_of_range_are_not_looked_at() -> None:
    r = np.full(N, 3.0)
    r[600:700] = 0.0  # covered from beam 600 (0.4 rad) to 699 (0.8 rad)
    places = np.array(
        [
            [1.0, 0.0],  # ahead, seen
            [np.cos(0.6), np.sin(0.6)],  # in the covered sector
            [-1.0, 0.0],  # behind: outside the field
            [12.0, 0.0],  # beyond the range
        ]
    )
    looked, blind = looked_at(_scan(r), places)
    assert looked.tolist() == [True, True, False, False]
    assert blind.tolist() == [False, True, False, False]
