"""pico_bt.sim.profiles: the realism knobs and their validation."""

from __future__ import annotations

import dataclasses

import pytest

from pico_bt.sim.profiles import PROFILES, SimProfile, get_profile


def test_both_profiles_exist_and_get_profile_names_the_valid_ones():
    assert set(PROFILES) == {"emc2018", "realistic", "hokuyo"}
    assert get_profile("emc2018") is PROFILES["emc2018"]
    with pytest.raises(KeyError, match="emc2018, hokuyo, realistic"):
        get_profile("real")


def test_emc2018_is_the_2018_simulator():
    p = get_profile("emc2018")
    assert p.odom_translation_gain_error_frac == 0.0
    assert p.odom_rotation_gain_error_frac == 0.0
    assert p.odom_heading_drift_rad_per_m == 0.0
    assert (p.laser_noise_kind, p.laser_noise_m) == ("uniform", 0.01)
    assert p.laser_dropout_prob == 0.0 and p.laser_spurious_prob == 0.0
    assert p.watchdog is False


def test_realistic_has_errors_watchdog_and_rare_laser_faults():
    p = get_profile("realistic")
    assert p.odom_translation_gain_error_frac == pytest.approx(0.02)
    assert p.odom_heading_drift_rad_per_m > 0.0
    assert p.watchdog is True and p.watchdog_timeout_s == 0.5
    assert p.laser_dropout_prob == pytest.approx(0.01)
    assert 0.0 < p.laser_spurious_prob <= 0.001
    assert p.laser_noise_kind == "gaussian"
    for prof in (PROFILES["emc2018"], p):
        assert prof.laser_rate_hz == 10.0 and prof.physics_step_s <= 0.01
        assert prof.steps_per(prof.laser_rate_hz) == 10


def test_profiles_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        get_profile("realistic").watchdog = False  # type: ignore[misc]


@pytest.mark.parametrize(
    "change, message",
    [
        ({"physics_step_s": 0.02}, "physics_step_s"),
        ({"physics_step_s": 0.0}, "physics_step_s"),
        ({"laser_rate_hz": 7.0}, "whole number of physics steps"),
        ({"odometry_rate_hz": -1.0}, "positive"),
        ({"laser_dropout_prob": 1.5}, "probability"),
        ({"laser_noise_m": -0.1}, "laser_noise_m"),
        ({"laser_spurious_min_m": 2.0, "laser_spurious_max_m": 1.0}, "spurious"),
        ({"watchdog_timeout_s": 0.0}, "watchdog_timeout_s"),
    ],
)
def test_invalid_knobs_are_refused(change, message):
    with pytest.raises(ValueError, match=message):
        SimProfile(name="bad", **change)


def test_a_custom_profile_with_a_finer_step_is_accepted():
    p = dataclasses.replace(
        get_profile("emc2018"), name="fine", physics_step_s=0.005, laser_rate_hz=20.0
    )
    assert p.steps_per(20.0) == 10


def test_the_emc_profiles_keep_the_emc_framework_laser():
    for name in ("emc2018", "realistic"):
        p = get_profile(name)
        assert (p.laser_beams, p.laser_angle_min_rad, p.laser_angle_max_rad) == (1000, -2.0, 2.0)
        assert p.laser_angle_increment_rad == 4.0 / 999.0
        assert (p.laser_range_min_m, p.laser_range_max_m, p.laser_no_return_m) == (0.01, 10.0, 0.0)
        assert not p.has_laser_effects


def test_hokuyo_is_the_real_pico_laser_on_the_realistic_errors():
    p, r = get_profile("hokuyo"), get_profile("realistic")
    assert p.laser_beams == 1081
    assert p.laser_angle_min_rad == pytest.approx(-2.356, abs=1e-3)
    assert p.laser_angle_max_rad == pytest.approx(2.356, abs=1e-3)
    assert p.laser_angle_increment_rad == pytest.approx(0.004363, abs=1e-6)
    assert (p.laser_range_min_m, p.laser_range_max_m) == (0.023, 60.0)
    assert p.laser_no_return_m == p.laser_range_max_m
    assert 35.0 < p.laser_rate_hz < 37.0 and p.steps_per(p.laser_rate_hz) == 7
    assert p.steps_per(10.0) == 25  # the control tick and odometry stay whole steps
    assert p.has_laser_effects and p.laser_self_return_max_m < 0.15
    for knob in ("odom_translation_gain_error_frac", "odom_heading_drift_rad_per_m", "watchdog"):
        assert getattr(p, knob) == getattr(r, knob)
    assert p.laser_dropout_prob == r.laser_dropout_prob
    assert p.laser_spurious_prob == r.laser_spurious_prob


@pytest.mark.parametrize(
    "change, message",
    [
        ({"laser_beams": 1}, "laser_beams"),
        ({"laser_angle_min_rad": 2.0}, "laser_angle_min_rad"),
        ({"laser_range_min_m": 20.0}, "laser_range_min_m"),
        ({"laser_mixed_prob": 2.0}, "probability"),
        ({"laser_grazing_loss_max": -0.5}, "probability"),
        ({"laser_self_return_min_m": 0.2, "laser_self_return_max_m": 0.1}, "self_return"),
    ],
)
def test_invalid_laser_knobs_are_refused(change, message):
    with pytest.raises(ValueError, match=message):
        SimProfile(name="bad", **change)
