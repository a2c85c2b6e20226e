"""The shared many-to-many point-to-segment distance (``pico_bt.core.geometry``) against the
one-point version (``pico_bt.worlds.maps.point_segment_distance``) and a scalar reference."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pico_bt.core.geometry import closest_on_segments, segment_distances
from pico_bt.worlds.maps import point_segment_distance

coord = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)


def points_and_segments() -> st.SearchStrategy[tuple[np.ndarray, np.ndarray]]:
    """K points (1..12) and N segments (1..12), some of zero length, some sharing ends."""

    def build(k: int, n: int) -> st.SearchStrategy[tuple[np.ndarray, np.ndarray]]:
        pts = arrays(np.float64, (k, 2), elements=coord)
        segs = arrays(np.float64, (n, 4), elements=coord)
        degenerate = st.lists(st.booleans(), min_size=n, max_size=n)

        def shape(p: np.ndarray, s: np.ndarray, zero: list[bool]) -> tuple[np.ndarray, np.ndarray]:
            s = s.copy()
            s[zero, 2:4] = s[zero, 0:2]  # a zero-length segment: both ends the same
            return p, s

        return st.tuples(pts, segs, degenerate).map(lambda a: shape(*a))

    return st.tuples(st.integers(1, 12), st.integers(1, 12)).flatmap(lambda kn: build(*kn))


def scalar_distance(p: tuple[float, float], s: tuple[float, float, float, float]) -> float:
    """Plain-Python reference: the nearest point of the segment by its clamped projection."""
    (px, py), (ax, ay, bx, by) = p, s
    ex, ey = bx - ax, by - ay
    len2 = ex * ex + ey * ey
    t = 0.0 if len2 == 0.0 else min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / len2))
    return math.hypot(px - (ax + t * ex), py - (ay + t * ey))


@settings(max_examples=300, deadline=None)
@given(points_and_segments())
def test_many_to_many_is_the_one_point_version_row_by_row(
    case: tuple[np.ndarray, np.ndarray],
) -> None:
    pts, segs = case
    got = segment_distances(pts, segs)
    assert got.shape == (len(pts), len(segs))
    for k, p in enumerate(pts):
        one = point_segment_distance(p, segs)
        np.testing.assert_allclose(got[k], one, rtol=1e-12, atol=1e-12)
        ref = [scalar_distance((p[0], p[1]), tuple(s)) for s in segs]
        np.testing.assert_allclose(got[k], ref, rtol=1e-12, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(points_and_segments())
def test_closest_point_lies_on_the_segment_at_that_distance(
    case: tuple[np.ndarray, np.ndarray],
) -> None:
    pts, segs = case
    d, t = closest_on_segments(pts, segs)
    assert np.all((t >= 0.0) & (t <= 1.0))
    a, e = segs[:, 0:2], segs[:, 2:4] - segs[:, 0:2]
    closest = a[None] + t[..., None] * e[None]  # (K, N, 2)
    np.testing.assert_allclose(
        np.hypot(*np.moveaxis(closest - pts[:, None], -1, 0)), d, rtol=1e-12, atol=1e-12
    )
    # no end of a segment is nearer than its nearest point
    for end in (segs[:, 0:2], segs[:, 2:4]):
        to_end = np.hypot(*np.moveaxis(end[None] - pts[:, None], -1, 0))
        assert np.all(d <= to_end + 1e-9)


def test_zero_length_segment_is_its_first_end_and_rows_do_not_mix() -> None:
    segs = np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 4.0, 0.0]])
    pts = np.array([[4.0, 5.0], [2.0, -3.0], [-3.0, 0.0]])
    d, t = closest_on_segments(pts, segs)
    np.testing.assert_allclose(d[:, 0], [5.0, math.hypot(1.0, 4.0), math.hypot(4.0, 1.0)])
    np.testing.assert_array_equal(t[:, 0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(d[:, 1], [5.0, 3.0, 3.0])
    np.testing.assert_allclose(t[:, 1], [1.0, 0.5, 0.0])
    # one point, one segment, or a flat (4,) segment: the same numbers as in the full table
    np.testing.assert_array_equal(segment_distances(pts[1], segs), d[1:2])
    np.testing.assert_array_equal(segment_distances(pts, segs[1]), d[:, 1:2])
    # a row does not depend on the other rows
    np.testing.assert_array_equal(segment_distances(pts[::-1], segs)[::-1], d)
