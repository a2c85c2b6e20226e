"""pico_bt.sim.simio.SimIO: the RobotIO contract, sensors, watchdog, determinism, ground truth."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    PICO_BEAMS,
    ROBOT_RADIUS,
    ControlEffort,
    LaserData,
    OdometryData,
    RobotIO,
)
from pico_bt.sim import SimIO, get_profile
from pico_bt.sim.simio import PARKED_PHRASE
from pico_bt.worlds.maps import MapObject
from tests.sim.worlds import box_distances, box_map, open_map

TICK = 0.1  # s


def drive(sio: SimIO, commands, seconds: float, collect: bool = False):
    """Send ``commands(t)`` every 0.1 s tick for ``seconds``; optionally collect messages."""
    scans, odoms, efforts = [], [], []
    for _ in range(round(seconds / TICK)):
        laser, odom, effort = (
            sio.read_laser_data(),
            sio.read_odometry_data(),
            sio.read_control_effort(),
        )
        if collect:
            scans.append(laser)
            odoms.append(odom)
            efforts.append(effort)
        sio.send_base_reference(*commands(sio.now()))
        sio.sleep(TICK)
    return scans, odoms, efforts


def wiggle(t: float) -> tuple[float, float, float]:
    return 0.3, 0.1 * math.sin(t), 0.8 * math.sin(0.7 * t)


# -- the contract ----------------------------------------------------------------------------


def test_simio_implements_robot_io():
    sio = SimIO(box_map())
    assert isinstance(sio, RobotIO)
    assert sio.ok() and sio.now() == 0.0
    sio.shutdown()
    assert not sio.ok()


def test_messages_are_returned_once_then_none_until_the_next():
    sio = SimIO(box_map(), "emc2018")
    first = sio.read_laser_data(), sio.read_odometry_data(), sio.read_control_effort()
    assert isinstance(first[0], LaserData) and isinstance(first[1], OdometryData)
    assert isinstance(first[2], ControlEffort)
    assert all(m.timestamp == 0.0 for m in first)
    assert sio.read_laser_data() is None
    assert sio.read_odometry_data() is None
    assert sio.read_control_effort() is None
    sio.sleep(0.05)  # half a period: nothing new
    assert sio.read_laser_data() is None and sio.read_odometry_data() is None
    sio.sleep(0.05)
    scan = sio.read_laser_data()
    assert scan is not None and scan.timestamp == pytest.approx(0.1)
    assert sio.read_laser_data() is None
    odom = sio.read_odometry_data()
    assert odom is not None and odom.timestamp == pytest.approx(0.1)
    sio.sleep(0.3)  # three scans produced, only the newest is kept
    scan = sio.read_laser_data()
    assert scan is not None and scan.timestamp == pytest.approx(0.4)
    assert sio.read_laser_data() is None


def test_sleep_runs_whole_physics_steps_and_carries_the_remainder():
    sio = SimIO(box_map(), "emc2018")
    sio.sleep(0.015)
    assert sio.now() == pytest.approx(0.01)
    sio.sleep(0.015)
    assert sio.now() == pytest.approx(0.03)
    with pytest.raises(ValueError):
        sio.sleep(-1.0)


def test_commands_are_clamped_to_the_limits_and_must_be_finite():
    sio = SimIO(box_map(), "emc2018")
    sio.send_base_reference(2.0, -3.0, 9.0)
    assert sio.command == (MAX_TRANSLATION, -MAX_TRANSLATION, MAX_ROTATION)
    with pytest.raises(ValueError):
        sio.send_base_reference(math.nan, 0.0, 0.0)


def test_speech_is_recorded_with_its_time():
    sio = SimIO(box_map(), "emc2018")
    sio.sleep(0.5)
    sio.speak("hello")
    assert sio.speech.lines == [(pytest.approx(0.5), "hello")]


# -- laser -----------------------------------------------------------------------------------


@pytest.mark.parametrize("pose", [(1.0, 1.5, 0.0), (3.1, 0.7, 2.3), (0.6, 2.4, -1.9)])
def test_laser_ranges_match_the_room_within_the_emc_noise(pose):
    sio = SimIO(box_map(start=pose), "emc2018", seed=3)
    scan = sio.read_laser_data()
    assert scan is not None and len(scan.ranges) == PICO_BEAMS
    assert (scan.angle_min, scan.angle_max) == (-2.0, 2.0)
    assert scan.angle_increment == pytest.approx(4.0 / 999)
    assert (scan.range_min, scan.range_max) == (0.01, 10.0)
    want = box_distances(pose[0], pose[1], scan.angles + pose[2])
    err = scan.ranges - want
    # +-1 cm of noise, then rounded to the laser's whole millimetres
    assert np.abs(err).max() <= 0.01 + 0.0005 + 1e-9
    assert err.std() == pytest.approx(0.01 / math.sqrt(3), rel=0.1)  # uniform on +-1 cm
    np.testing.assert_allclose(sio.true_ranges(), want, atol=1e-5)


def test_beam_zero_is_on_the_right():
    # one wall on the robot's right (-y), nothing else: only the right-hand beams see it
    sio = SimIO(open_map([(-3.0, -1.0, 3.0, -1.0)]), "emc2018")
    scan = sio.read_laser_data()
    assert scan is not None
    seen = scan.valid
    assert seen[:300].all() and not seen[-300:].any()
    assert scan.ranges[int(round((-math.pi / 2 + 2.0) / scan.angle_increment))] == pytest.approx(
        1.0, abs=0.011
    )


def test_no_hit_and_beyond_range_max_read_zero():
    far = 12.0  # beyond range_max
    sio = SimIO(open_map([(2.0, -0.5, 2.0, 0.5), (-far, -20.0, -far, 20.0)]), "emc2018")
    scan = sio.read_laser_data()
    assert scan is not None
    hit = np.abs(np.tan(scan.angles)) * 2.0 < 0.5
    assert (scan.ranges[hit] > 1.98).all()
    assert (scan.ranges[~hit] == 0.0).all()
    assert not scan.valid[~hit].any()


def test_circle_objects_are_seen_by_the_laser():
    post = MapObject(name="post", circle={"center": (3.0, 1.5), "radius": 0.3})
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0), objects=(post,)), "emc2018")
    scan = sio.read_laser_data()
    assert scan is not None
    centre = np.abs(scan.angles) < 0.01
    assert scan.ranges[centre] == pytest.approx(1.7, abs=0.011)
    edge = math.asin(0.3 / 2.0)
    beside = (np.abs(scan.angles) > edge + 0.01) & (np.abs(scan.angles) < 0.4)
    assert (scan.ranges[beside] > 2.9).all()  # the far wall, past the post


def test_realistic_laser_has_rare_dropouts_and_rarer_spurious_short_returns():
    sio = SimIO(box_map(start=(2.0, 1.5, 0.3)), "realistic", seed=11)
    want = box_distances(2.0, 1.5, np.linspace(-2, 2, PICO_BEAMS) + 0.3)
    zeros = short = 0
    scans = 0
    for _ in range(50):
        sio.sleep(0.1)
        scan = sio.read_laser_data()
        assert scan is not None
        scans += 1
        zeros += int((scan.ranges == 0.0).sum())
        short += int((scan.ranges[scan.ranges > 0] < want[scan.ranges > 0] - 0.05).sum())
        err = scan.ranges - want
        good = (scan.ranges > 0) & (np.abs(err) < 0.05)
        assert np.abs(err[good]).std() < 0.01  # small Gaussian noise
    n = scans * PICO_BEAMS
    assert 0.005 < zeros / n < 0.02  # ~1 % dropouts
    assert 0 < short / n < 0.003  # ~0.1 % spurious


def test_hidden_object_appears_only_after_i_am_parked():
    box = MapObject(
        name="object",
        polygon=[(2.5, 1.3), (2.9, 1.3), (2.9, 1.7), (2.5, 1.7)],
        appears="after_parking",
    )
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0), objects=(box,)), "emc2018")
    ahead = 499
    assert sio.true_ranges()[ahead] == pytest.approx(3.0, abs=1e-3)  # the far wall
    sio.speak("I am almost parked")
    assert sio.true_ranges()[ahead] == pytest.approx(3.0, abs=1e-3)
    sio.speak(PARKED_PHRASE)
    assert sio.true_ranges()[ahead] == pytest.approx(1.5, abs=1e-3)
    sio.sleep(0.1)
    scan = sio.read_laser_data()
    assert scan is not None and scan.ranges[ahead] == pytest.approx(1.5, abs=0.011)
    assert sio.speech.said(PARKED_PHRASE)


# -- base: stall, effort, watchdog -----------------------------------------------------------


@pytest.mark.parametrize("profile", ["emc2018", "realistic"])
def test_stall_against_a_wall(profile):
    sio = SimIO(box_map(start=(1.0, 1.5, math.pi)), profile, seed=5)
    _, _, efforts = drive(sio, lambda t: (0.5, 0.0, 0.0), 3.0, collect=True)
    traj = sio.truth.trajectory
    assert traj[-1, 0] == pytest.approx(3.0)
    # the position stops ...
    late = traj[traj[:, 0] >= 2.5]
    assert np.ptp(late[:, 1]) < 1e-3 and np.ptp(late[:, 2]) < 1e-3
    assert traj[-1, 1] == pytest.approx(ROBOT_RADIUS, abs=0.005)
    # ... without sinking into the wall ...
    assert traj[:, 1].min() > ROBOT_RADIUS - 0.005
    assert sio.truth.min_clearance > -0.005
    # ... one contact is counted ...
    assert sio.truth.collisions == 1
    # ... and the effort on the pushed (forward) axis rises above its free-driving level
    free = [e.x for e in efforts if e is not None and 0.5 <= e.timestamp <= 1.5]
    stalled = [e.x for e in efforts if e is not None and e.timestamp >= 2.5]
    assert max(abs(f) for f in free) < 0.3
    assert min(stalled) > 0.8
    assert all(abs(e.y) < 0.1 for e in efforts if e is not None)


def test_effort_during_acceleration_stays_below_the_stall_level():
    sio = SimIO(box_map(start=(0.5, 1.5, 0.0)), "emc2018")
    _, _, efforts = drive(
        sio, lambda t: (0.5, 0.0, 0.0) if t < 1.0 else (-0.5, 0.0, 0.0), 2.0, collect=True
    )
    assert max(abs(e.x) for e in efforts if e is not None) < 0.5
    assert sio.truth.collisions == 0


def test_watchdog_on_lapses_a_command_after_half_a_second():
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0)), "realistic")
    sio.send_base_reference(0.3, 0.0, 0.0)
    sio.sleep(0.49)
    assert sio.command == (0.3, 0.0, 0.0)
    sio.sleep(0.01)
    assert sio.command == (0.0, 0.0, 0.0)
    sio.sleep(0.51)
    x1 = sio.truth.pose[0]
    sio.sleep(1.0)
    assert sio.truth.pose[0] == pytest.approx(x1, abs=1e-9)  # stopped
    assert x1 - 1.0 == pytest.approx(0.3 * 0.5, abs=0.01)


def test_watchdog_on_keeps_driving_while_commands_are_renewed():
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0)), "realistic")
    drive(sio, lambda t: (0.3, 0.0, 0.0), 2.0)
    assert sio.truth.pose[0] - 1.0 == pytest.approx(0.6, abs=0.02)


def test_watchdog_off_a_command_persists_until_replaced():
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0)), "emc2018")
    sio.send_base_reference(0.3, 0.0, 0.0)
    sio.sleep(2.0)
    assert sio.command == (0.3, 0.0, 0.0)
    assert sio.truth.pose[0] - 1.0 == pytest.approx(0.6, abs=0.02)
    sio.send_base_reference(0.0, 0.0, 0.0)
    sio.sleep(0.5)
    x = sio.truth.pose[0]
    sio.sleep(0.5)
    assert sio.truth.pose[0] == x


# -- odometry --------------------------------------------------------------------------------


def start_frame(pose, start):
    x0, y0, yaw0 = start
    c, s = math.cos(yaw0), math.sin(yaw0)
    dx, dy = pose[0] - x0, pose[1] - y0
    return c * dx + s * dy, -s * dx + c * dy, math.remainder(pose[2] - yaw0, 2 * math.pi)


def test_odometry_is_exact_under_emc2018():
    start = (1.0, 1.0, 0.7)
    sio = SimIO(box_map(start=start), "emc2018")
    odom = sio.read_odometry_data()
    assert odom is not None and (odom.x, odom.y, odom.a) == (0.0, 0.0, 0.0)
    _, odoms, _ = drive(sio, wiggle, 6.0, collect=True)
    last = [o for o in odoms if o is not None][-1]
    row = sio.truth.trajectory[np.argmin(np.abs(sio.truth.trajectory[:, 0] - last.timestamp))]
    want = start_frame(row[1:], start)
    assert (last.x, last.y, last.a) == pytest.approx(want, abs=1e-9)
    assert sio.truth.collisions == 0


def test_odometry_is_biased_under_realistic():
    start = (0.5, 1.5, 0.0)
    sio = SimIO(box_map(start=start), "realistic", seed=2)
    drive(sio, lambda t: (0.4, 0.0, 0.0), 6.0)
    sio.sleep(0.1)
    odom = sio.read_odometry_data()
    assert odom is not None
    true = start_frame(sio.truth.pose, start)
    assert true[0] == pytest.approx(2.4, abs=0.05)
    assert abs(odom.x / true[0] - 1.0) > 0.009  # gain error of 1-2 %
    assert abs(odom.x / true[0] - 1.0) < 0.021
    assert abs(odom.a) > 0.005  # heading drift while driving straight
    # turning on the spot: rotation gain error
    sio2 = SimIO(box_map(start=(2.0, 1.5, 0.0)), "realistic", seed=2)
    drive(sio2, lambda t: (0.0, 0.0, 1.0), 1.5)
    sio2.sleep(0.5)
    odom2 = sio2.read_odometry_data()
    assert odom2 is not None
    turned = sio2.truth.pose[2] - 0.0
    assert abs(odom2.a / turned - 1.0) > 0.014


# -- determinism and ground truth ------------------------------------------------------------


def run(seed: int, profile: str = "realistic"):
    sio = SimIO(box_map(start=(1.0, 1.0, 0.3)), profile, seed=seed)
    scans, odoms, efforts = drive(sio, wiggle, 8.0, collect=True)  # ends pushing into a wall
    return sio, scans, odoms, efforts


def test_same_seed_repeats_a_run_bit_for_bit():
    a, scans_a, odoms_a, eff_a = run(7)
    b, scans_b, odoms_b, eff_b = run(7)
    assert a.truth.collisions >= 1  # the run includes contact
    assert all(
        np.array_equal(s.ranges, t.ranges)
        for s, t in zip(scans_a, scans_b, strict=True)
        if s is not None
    )
    assert [s is None for s in scans_a] == [s is None for s in scans_b]
    assert odoms_a == odoms_b
    assert eff_a == eff_b
    assert np.array_equal(a.truth.trajectory, b.truth.trajectory)
    assert a.truth.contacts == b.truth.contacts


def test_different_seeds_differ_under_realistic():
    a, scans_a, odoms_a, _ = run(7)
    b, scans_b, odoms_b, _ = run(8)
    assert not np.array_equal(scans_a[0].ranges, scans_b[0].ranges)
    assert odoms_a[-1] != odoms_b[-1]
    # the world itself is not random: the same commands give the same true motion
    assert np.array_equal(a.truth.trajectory, b.truth.trajectory)


def test_ground_truth_accessors():
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0)), "emc2018")
    drive(sio, lambda t: (0.5, 0.0, 0.0), 2.0)
    tr = sio.truth
    traj = tr.trajectory
    assert traj.shape == (201, 4)
    assert traj[0].tolist() == [0.0, 1.0, 1.5, 0.0]
    assert tr.pose == tuple(traj[-1, 1:])
    assert tr.distance == pytest.approx(traj[-1, 1] - 1.0, abs=1e-9)
    assert tr.clearance_now == pytest.approx(min(4.0 - traj[-1, 1], 1.5) - ROBOT_RADIUS, abs=1e-9)
    # the smallest clearance was at the start, to the x = 0 wall
    assert tr.min_clearance == pytest.approx(1.0 - ROBOT_RADIUS, abs=1e-9)
    assert tr.collisions == 0 and tr.contacts == [] and tr.parking_contacts == []


def test_ranges_are_whole_millimetres_decoded_exactly():
    """A run log stores ranges as integer millimetres: decoding must give the same floats."""
    scan = SimIO(box_map(), "realistic", seed=5).read_laser_data()
    assert scan is not None
    mm = np.round(scan.ranges * 1000.0).astype(np.uint16)
    assert np.array_equal(mm / 1000.0, scan.ranges)


def test_profile_object_and_name_are_both_accepted():
    custom = dataclasses.replace(get_profile("emc2018"), name="quiet", laser_noise_kind="none")
    sio = SimIO(box_map(), custom)
    scan = sio.read_laser_data()
    assert scan is not None
    np.testing.assert_allclose(scan.ranges, sio.true_ranges(), atol=0.0005 + 1e-9)  # whole mm
    with pytest.raises(KeyError, match="valid profiles"):
        SimIO(box_map(), "nope")
