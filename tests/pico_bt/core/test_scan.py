"""pico_bt.core.scan: which beams become points, whatever laser sent the scan."""

from __future__ import annotations

import numpy as np

from pico_bt.core.io import LaserData
from pico_bt.core.scan import SELF_RETURN_RANGE, scan_to_points


def hokuyo_scan(ranges: np.ndarray) -> LaserData:
    n = len(ranges)
    return LaserData(0.023, 60.0, -2.356, 2.356, 4.712 / (n - 1), np.asarray(ranges, float), 0.0)


def test_a_reading_at_range_max_is_no_return():
    r = np.full(1081, 2.0)
    r[100:110] = 60.0  # a Hokuyo's "no return"
    pts = scan_to_points(hokuyo_scan(r))
    assert len(pts) == 1071 and not np.isin(np.arange(100, 110), pts.index).any()
    assert not hokuyo_scan(r).valid[100:110].any()


def test_the_beam_count_and_spacing_come_from_the_message():
    pts = scan_to_points(hokuyo_scan(np.full(1081, 1.0)))
    assert pts.n_beams == 1081
    assert pts.angles[0] == -2.356 and abs(pts.angles[-1] - 2.356) < 1e-12
    assert pts.angle_increment == 4.712 / 1080


def test_the_robots_own_body_is_not_a_point_but_a_single_short_return_is_left_to_later_steps():
    r = np.full(1081, 2.0)
    r[:20] = 0.08  # the body, seen by the outermost beams
    r[-20:] = 0.1
    r[500] = 0.1  # one spurious short return: the isolated-return steps judge it
    r[700] = 0.01  # below range_min: invalid
    pts = scan_to_points(hokuyo_scan(r))
    assert (pts.ranges >= SELF_RETURN_RANGE).sum() == 1081 - 41 - 1
    assert 500 in pts.index and not np.isin(np.r_[0:20, 1061:1081, 700], pts.index).any()
