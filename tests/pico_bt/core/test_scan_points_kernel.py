"""The compiled ``scan_to_points`` (one pass, the beams' angles, cosines and sines from tables of
the layout) gives the numpy form's points (``scan_to_points_numpy``), bit for bit: every
simulator profile's scans of a room (hits, no hits, the robot's own body at the field's edges
where the profile has it), and random ranges with the values on and around every limit."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.core import scan
from pico_bt.core.io import LaserData
from pico_bt.core.scan import SELF_RETURN_RANGE, ScanPoints, scan_to_points, scan_to_points_numpy
from pico_bt.sim import sensors
from pico_bt.sim.profiles import PROFILES
from pico_bt.worlds.maps import polygon_segments


def _assert_same(got: ScanPoints, want: ScanPoints) -> None:
    for name in ("xy", "ranges", "angles", "index"):
        a, b = getattr(got, name), getattr(want, name)
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert a.tobytes() == b.tobytes(), name
        assert a.flags.c_contiguous == b.flags.c_contiguous, name
    assert got.n_beams == want.n_beams
    assert (got.angle_min, got.angle_increment, got.timestamp) == (
        want.angle_min,
        want.angle_increment,
        want.timestamp,
    )


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_every_profiles_scans_are_numpys(name: str) -> None:
    p = PROFILES[name]
    room = polygon_segments([(0, 0), (30, 0), (30, 3), (0, 3)])  # far ends: no hit past range
    laser = sensors.LaserSensor(room, np.zeros((0, 3)), p)
    rng = np.random.default_rng(11)
    for k in range(80):
        x, y, yaw = rng.uniform(0.1, 29.9), rng.uniform(0.1, 2.9), rng.uniform(-4, 4)
        data = laser.compute(x, y, yaw, 0.1 * k, laser.draw(rng))
        _assert_same(scan_to_points(data), scan_to_points_numpy(data))


def _laser(ranges: np.ndarray, **layout: object) -> LaserData:
    fields = dict(range_min=0.01, range_max=10.0, angle_min=-2.0, angle_max=2.0)
    fields.update(angle_increment=4.0 / 999.0, ranges=ranges, timestamp=1.5)
    fields.update(layout)
    return LaserData(**fields)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", range(3))
def test_random_ranges_on_and_around_the_limits_are_numpys(seed: int) -> None:
    rng = np.random.default_rng(seed)
    limits = np.array([0.0, 0.01, SELF_RETURN_RANGE, 10.0, np.nextafter(10.0, 0.0)])
    odd = np.array([np.nan, np.inf, -np.inf, -0.0, -1.0, np.nextafter(SELF_RETURN_RANGE, 0.0)])
    for case in range(300):
        n = int(rng.integers(0, 1200))
        r = rng.uniform(0.0, 12.0, n)
        pick = rng.random(n)
        r[pick < 0.2] = rng.uniform(0.0, 0.3, int((pick < 0.2).sum()))  # short: body or not
        r[(pick >= 0.2) & (pick < 0.3)] = rng.choice(
            limits, int(((pick >= 0.2) & (pick < 0.3)).sum())
        )
        r[(pick >= 0.3) & (pick < 0.35)] = rng.choice(
            odd, int(((pick >= 0.3) & (pick < 0.35)).sum())
        )
        layout: dict[str, object] = {}
        if case % 3 == 1:  # another laser's layout (the real PICO's Hokuyo)
            layout = dict(angle_min=-2.356194496154785, angle_increment=0.004363323096185923)
        elif case % 3 == 2:  # a message's float32 fields and ranges
            layout = dict(range_min=np.float32(0.02), angle_min=np.float32(-2.0))
            layout.update(angle_increment=np.float32(0.004))
            r = r.astype(np.float32)
        data = _laser(r, **layout)
        _assert_same(scan_to_points(data), scan_to_points_numpy(data))


def test_a_tables_entry_is_what_numpy_gets_for_that_beam_among_any_others() -> None:
    """An element of numpy's ``cos``/``sin`` does not depend on where in the array it lies."""
    rng = np.random.default_rng(5)
    angles, cos, sin = scan._beam_tables(-2.0, 4.0 / 999.0, 1000)
    for _ in range(500):
        idx = np.flatnonzero(rng.random(1000) < rng.random())[: int(rng.integers(0, 1001))]
        ang = np.asarray(-2.0 + (4.0 / 999.0) * idx, dtype=np.float64)
        assert ang.tobytes() == angles[idx].tobytes()
        assert np.cos(ang).tobytes() == cos[idx].tobytes()
        assert np.sin(ang).tobytes() == sin[idx].tobytes()


def test_the_tables_are_kept_per_layout_and_few() -> None:
    a = scan._beam_tables(-2.0, 0.004, 1000)
    assert scan._beam_tables(-2.0, 0.004, 1000) is a
    assert scan._beam_tables(np.float32(-2.0), 0.004, 1000) is not a  # another type
    for k in range(2 * scan._TABLES_KEPT):
        scan._beam_tables(-2.0, 0.004, 10 + k)
    assert len(scan._TABLES) <= scan._TABLES_KEPT
    assert not a[0].flags.writeable


def test_a_profile_with_the_body_in_view_drops_it() -> None:
    """The edges' short runs (the body) go, a single short return stays, in both forms."""
    r = np.full(1000, 3.0)
    r[:6] = 0.1  # the body at one edge
    r[500] = 0.1  # a single spurious short return
    data = _laser(r)
    got = scan_to_points(data)
    _assert_same(got, scan_to_points_numpy(data))
    assert 500 in got.index and 3 not in got.index
