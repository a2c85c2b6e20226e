"""pico_bt.sim.laser: vectorised ray casting against analytic and float64 reference ranges."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.sim.laser import VERTEX_OVERLAP, RayCaster, cast_rays
from pico_bt.worlds.maps import polygon_segments
from tests.sim.worlds import box_distances

BEAMS = np.linspace(-2.0, 2.0, 1000)
MM = 1e-3


def reference_cast(origin, angles, segments, max_range=np.inf):
    """The textbook float64 cast (no culling, no float32), segments overlapped like sim.laser."""
    a = segments[:, 0:2]
    e = segments[:, 2:4] - a
    stretch = VERTEX_OVERLAP / np.hypot(e[:, 0], e[:, 1])
    a = a - e * stretch[:, None]
    e = e * (1 + 2 * stretch)[:, None]
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    ax, ay = a[:, 0] - origin[0], a[:, 1] - origin[1]
    den = dx * e[:, 1] - dy * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (ax * e[:, 1] - ay * e[:, 0]) / den
        t = (ax * dy - ay * dx) / den
    s = np.where((s > 0) & (t >= 0) & (t <= 1), s, np.inf).min(axis=1)
    s[s > max_range] = np.inf
    return s


def clutter(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    room = polygon_segments([(0, 0), (5, 0), (5, 4), (0, 4)])
    return np.vstack([room, rng.uniform(0.2, 4.8, (52, 4))])


def test_box_ranges_match_analytic_distances():
    segs = polygon_segments([(0, 0), (4, 0), (4, 3), (0, 3)])
    for x, y, yaw in [(1.0, 1.5, 0.0), (3.2, 0.4, 2.0), (0.5, 2.5, -2.9)]:
        want = box_distances(x, y, BEAMS + yaw)
        got = cast_rays(np.array([x, y]), BEAMS + yaw, segs)
        np.testing.assert_allclose(got, want, atol=0.01 * MM)
        got_rc = RayCaster(segs, BEAMS).scan(x, y, yaw)
        np.testing.assert_allclose(got_rc, want, atol=0.01 * MM)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_raycaster_and_cast_rays_agree_with_float64_reference_within_1mm(seed):
    segs = clutter(seed)
    caster = RayCaster(segs, BEAMS, max_range=10.0)
    rng = np.random.default_rng(100 + seed)
    for _ in range(50):
        x, y = rng.uniform(0.2, 4.8, 2)
        yaw = rng.uniform(-np.pi, np.pi)
        want = reference_cast((x, y), BEAMS + yaw, segs, max_range=10.0)
        for got in (
            caster.scan(x, y, yaw),
            cast_rays(np.array([x, y]), BEAMS + yaw, segs, max_range=10.0),
        ):
            assert np.array_equal(np.isfinite(got), np.isfinite(want))
            assert not np.isneginf(got).any()
            finite = np.isfinite(want)
            assert np.abs(got[finite] - want[finite]).max() < MM


def test_no_hit_is_inf_and_max_range_cuts():
    segs = np.array([[2.0, -1.0, 2.0, 1.0]])  # a wall 2 m ahead, 2 m wide
    got = cast_rays(np.zeros(2), BEAMS, segs)
    ahead = np.abs(np.tan(BEAMS)) * 2.0 < 1.0 - 1e-6
    np.testing.assert_allclose(got[ahead], 2.0 / np.cos(BEAMS[ahead]), atol=0.01 * MM)
    assert np.isposinf(got[np.abs(BEAMS) > np.pi / 2]).all()  # pointing away
    assert np.isposinf(cast_rays(np.zeros(2), BEAMS, segs, max_range=1.9)).all()
    assert np.isposinf(RayCaster(segs, BEAMS, max_range=1.9).scan(0.0, 0.0, 0.0)).all()


def test_segment_behind_the_laser_is_not_seen_but_one_beside_it_is():
    behind = np.array([[-1.0, -0.5, -1.0, 0.5]])
    caster = RayCaster(behind, BEAMS)
    assert np.isposinf(caster.scan(0.0, 0.0, 0.0)).all()
    # turned round, the same segment is straight ahead, 1 m away
    assert caster.scan(0.0, 0.0, np.pi)[499:501] == pytest.approx(1.0, abs=0.01 * MM)
    # a long segment whose ends are both behind but which crosses the fan must be seen
    across = np.array([[-1.0, -5.0, -1.0, 5.0], [-3.0, 2.0, 3.0, 2.0]])
    caster = RayCaster(across, BEAMS)
    got = caster.scan(0.0, 0.0, 0.0)
    want = reference_cast((0.0, 0.0), BEAMS, across)
    assert np.array_equal(np.isfinite(got), np.isfinite(want))


def test_beam_through_a_shared_vertex_does_not_leak():
    # two walls meeting at (2, 0); the beam along +x hits exactly the vertex
    segs = np.array([[2.0, -1.0, 2.0, 0.0], [2.0, 0.0, 2.0, 1.0]])
    assert cast_rays(np.zeros(2), np.array([0.0]), segs)[0] == pytest.approx(2.0)
    segs = np.array([[2.0, 0.0, 1.0, 1.0], [2.0, 0.0, 3.0, 1.0]])  # a V opening away
    assert cast_rays(np.zeros(2), np.array([0.0]), segs)[0] == pytest.approx(2.0)


def test_circles_outside_and_inside():
    circles = np.array([[3.0, 0.0, 0.5]])
    got = cast_rays(np.zeros(2), np.array([0.0, np.pi / 2]), np.zeros((0, 4)), circles)
    assert got[0] == pytest.approx(2.5)
    assert np.isinf(got[1])
    inside = cast_rays(np.array([3.0, 0.0]), np.array([0.0, 1.0]), np.zeros((0, 4)), circles)
    np.testing.assert_allclose(inside, 0.5)
    caster = RayCaster(np.zeros((0, 4)), BEAMS, circles)
    ranges = caster.scan(0.0, 0.0, 0.0)
    finite = np.isfinite(ranges)
    assert finite.sum() > 0 and np.abs(BEAMS[finite]).max() < np.arcsin(0.5 / 3.0) + 0.005
    assert ranges[finite].min() == pytest.approx(2.5, abs=1e-4)


def test_circle_and_segment_nearest_wins():
    segs = np.array([[2.0, -1.0, 2.0, 1.0]])
    circles = np.array([[1.0, 0.0, 0.25]])
    got = RayCaster(segs, BEAMS, circles).scan(0.0, 0.0, 0.0)
    assert got[499] == pytest.approx(0.75, abs=1e-4)
    assert np.isposinf(got[0])


def test_raycaster_geometry_can_change():
    caster = RayCaster(np.array([[2.0, -1.0, 2.0, 1.0]]), BEAMS)
    assert caster.scan(0.0, 0.0, 0.0)[500] == pytest.approx(2.0, abs=1e-4)
    caster.set_geometry(np.array([[1.0, -1.0, 1.0, 1.0]]))
    assert caster.scan(0.0, 0.0, 0.0)[500] == pytest.approx(1.0, abs=1e-4)
    assert caster.n_beams == 1000
