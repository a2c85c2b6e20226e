"""pico_bt.sim.profiles: the realism knobs and their validation."""

from __future__ import annotations

import dataclasses

import pytest

from pico_bt.sim.profiles import PROFILES, SimProfile, get_profile


def test_both_profiles_exist_and_get_profile_names_the_valid_ones():
    assert set(PROFILES) == {"emc2018", "realistic"}
    assert get_profile("emc2018") is PROFILES["emc2018"]
    with pytest.raises(KeyError, match="emc2018, realistic"):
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
    for prof in PROFILES.values():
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
