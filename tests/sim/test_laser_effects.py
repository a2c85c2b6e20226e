"""pico_bt.sim.laser_effects and the ``hokuyo`` profile: the real PICO laser in the simulator."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pico_bt.sim import SimIO, get_profile
from pico_bt.sim.laser_effects import apply_effects, grazing_loss, incidence_angles
from tests.sim.worlds import box_distances, box_map, open_map

HOKUYO = get_profile("hokuyo")
# the profile's effects one at a time, on no noise
QUIET = dataclasses.replace(
    HOKUYO,
    name="quiet",
    laser_noise_kind="none",
    laser_dropout_prob=0.0,
    laser_spurious_prob=0.0,
    laser_grazing_loss_max=0.0,
    laser_mixed_prob=0.0,
    laser_self_return_from_rad=math.inf,
)


def test_a_hokuyo_scan_has_the_real_geometry_and_timing():
    sio = SimIO(box_map(start=(2.0, 1.5, 0.0)), "hokuyo", seed=1)
    scan = sio.read_laser_data()
    assert scan is not None and len(scan.ranges) == 1081
    assert scan.angle_increment == pytest.approx(0.004363, abs=1e-6)
    assert scan.angles[-1] == pytest.approx(scan.angle_max)
    assert (scan.range_min, scan.range_max) == (0.023, 60.0)
    times = []
    for _ in range(10):  # one second of 10 Hz ticks: the tree reads only the newest scan
        sio.sleep(0.1)
        s = sio.read_laser_data()
        assert s is not None
        times.append(s.timestamp)
    assert times[-1] == pytest.approx(0.980)  # 35 scans of 28 ms, the last at or before 1 s
    assert np.all(np.asarray(times) - np.arange(1, 11) * 0.1 <= 1e-9)
    assert np.all(np.arange(1, 11) * 0.1 - np.asarray(times) < 0.028)


def test_no_return_reads_range_max_and_dropouts_read_below_range_min():
    sio = SimIO(
        open_map([(2.0, -0.5, 2.0, 0.5)]), dataclasses.replace(QUIET, laser_dropout_prob=0.05)
    )
    scan = sio.read_laser_data()
    assert scan is not None
    hit = np.abs(np.tan(scan.angles)) * 2.0 < 0.5
    hit &= np.abs(scan.angles) < math.pi / 2
    assert set(np.unique(scan.ranges[~hit])) <= {0.0, 60.0}
    assert (scan.ranges[~hit] == 60.0).mean() > 0.9
    assert ((scan.ranges[hit] == 0.0).mean()) == pytest.approx(0.05, abs=0.03)


def test_incidence_is_read_from_the_neighbouring_ranges():
    inc = HOKUYO.laser_angle_increment_rad
    angles = -0.5 + inc * np.arange(200)
    # a wall x = 1 seen from the origin: incidence = the beam's bearing
    r = 1.0 / np.cos(angles)
    alpha = incidence_angles(r, inc)
    assert alpha[1:-1] == pytest.approx(np.abs(angles[1:-1]), abs=2 * inc)
    # a depth jump on one side is not grazing: the other side decides
    r2 = r.copy()
    r2[100:] += 2.0
    alpha2 = incidence_angles(r2, inc)
    assert alpha2[99] == pytest.approx(abs(angles[99]), abs=0.05)
    assert alpha2[100] < math.radians(60)
    assert np.isnan(incidence_angles(np.array([np.inf, 1.0, np.inf]), inc)[1])


def test_returns_thin_out_at_grazing_incidence_only():
    p = dataclasses.replace(QUIET, laser_grazing_loss_max=HOKUYO.laser_grazing_loss_max)
    inc = p.laser_angle_increment_rad
    angles = np.linspace(-1.5, 1.5, 700)
    r = 1.0 / np.cos(angles)  # the wall x = 1
    loss = grazing_loss(r, inc, p)
    assert (loss[np.abs(angles) < math.radians(65)] == 0.0).all()
    assert loss[np.abs(angles) > math.radians(85)].min() > 0.5
    rng = np.random.default_rng(3)
    out = np.stack([apply_effects(r, angles, p, rng) for _ in range(40)])
    lost = np.isinf(out).mean(axis=0)
    assert lost[np.abs(angles) < math.radians(65)].max() == 0.0
    assert lost[np.abs(angles) > math.radians(85)].mean() > 0.5


def test_beams_beside_a_depth_jump_can_read_between_the_two_surfaces():
    p = dataclasses.replace(QUIET, laser_mixed_prob=1.0)
    angles = np.linspace(-0.5, 0.5, 101)
    r = np.where(angles < 0.0, 1.0, 3.0)
    out = apply_effects(r, angles, p, np.random.default_rng(0))
    edge = int(np.argmax(angles >= 0.0))
    between = (out > 1.0) & (out < 3.0)
    assert set(np.flatnonzero(between)) == {edge - 1, edge}
    assert (out[: edge - 1] == 1.0).all() and (out[edge + 1 :] == 3.0).all()
    # with no return behind the edge there is nothing to mix with
    out = apply_effects(np.where(angles < 0.0, 1.0, np.inf), angles, p, np.random.default_rng(0))
    assert not ((out > 1.0) & np.isfinite(out)).any()


def test_the_outermost_beams_see_the_robot_itself():
    sio = SimIO(
        box_map(start=(2.0, 1.5, 0.0)),
        dataclasses.replace(QUIET, laser_self_return_from_rad=HOKUYO.laser_self_return_from_rad),
    )
    scan = sio.read_laser_data()
    assert scan is not None
    body = np.abs(scan.angles) >= HOKUYO.laser_self_return_from_rad
    assert 10 <= body.sum() // 2 <= 30
    assert (scan.ranges[body] < 0.15).all() and (scan.ranges[body] > scan.range_min).all()
    assert (scan.ranges[~body] > 1.0).all()


def test_hokuyo_ranges_follow_the_room_with_the_effects_on_top():
    x, y, yaw = 2.0, 1.5, 0.3
    sio = SimIO(box_map(start=(x, y, yaw)), "hokuyo", seed=4)
    scan = sio.read_laser_data()
    assert scan is not None
    want = box_distances(x, y, scan.angles + yaw)
    ok = scan.valid & (scan.ranges < scan.range_max) & (scan.ranges > 0.15)
    err = scan.ranges[ok] - want[ok]
    assert np.median(np.abs(err)) < 0.01
    assert ok.mean() > 0.9


def test_a_seed_repeats_a_hokuyo_run_bit_for_bit():
    def ranges(seed: int) -> np.ndarray:
        sio = SimIO(box_map(start=(2.0, 1.5, 0.4)), "hokuyo", seed=seed)
        sio.send_base_reference(0.2, 0.0, 0.5)
        sio.sleep(0.5)
        scan = sio.read_laser_data()
        assert scan is not None
        return scan.ranges

    assert np.array_equal(ranges(5), ranges(5))
    assert not np.array_equal(ranges(5), ranges(6))
