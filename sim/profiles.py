"""Simulator realism profiles: every knob that makes the simulated PICO differ from ideal.

``emc2018`` reproduces the EMC 2018 simulator (exact odometry, uniform +-1 cm laser noise,
a velocity command persists until replaced); ``realistic`` (the default) models what the
team met on the real robot: odometry gain errors and heading drift, a command watchdog,
laser dropouts and rare spurious short returns.

Per-run errors (odometry gains, drift) are drawn once from the run's seed: each error's
magnitude is uniform in [half, full] of the profile value with a random sign, so every
realistic run is noticeably biased but no two seeds are biased alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

LaserNoiseKind = Literal["none", "uniform", "gaussian"]

MAX_PHYSICS_STEP_S = 0.01  # s: the robot moves at most 5 mm per step at 0.5 m/s
_RATE_TOLERANCE = 1e-9  # relative: a message period must be a whole number of physics steps


@dataclass(frozen=True)
class SimProfile:
    """How the simulated robot deviates from an ideal one (units in the names)."""

    name: str
    # Odometry: measured = true * (1 + gain error); heading drifts with distance driven
    # (wheel odometry does not drift at standstill).
    odom_translation_gain_error_frac: float = 0.0
    odom_rotation_gain_error_frac: float = 0.0
    odom_heading_drift_rad_per_m: float = 0.0
    # Laser: noise on every hit beam; a dropout reads 0 (invalid); a spurious return reads a
    # short range drawn uniformly in [min, max] (never beyond the true range).
    laser_noise_kind: LaserNoiseKind = "uniform"
    laser_noise_m: float = 0.01  # half-width (uniform) or standard deviation (gaussian)
    laser_dropout_prob: float = 0.0
    laser_spurious_prob: float = 0.0
    laser_spurious_min_m: float = 0.05
    laser_spurious_max_m: float = 1.0
    # Command watchdog: without a new command for the timeout, the base stops.
    watchdog: bool = False
    watchdog_timeout_s: float = 0.5
    # Message rates and the fixed physics step.
    laser_rate_hz: float = 10.0
    odometry_rate_hz: float = 10.0
    effort_rate_hz: float = 10.0
    physics_step_s: float = 0.01

    def __post_init__(self) -> None:
        if not 0.0 < self.physics_step_s <= MAX_PHYSICS_STEP_S:
            raise ValueError(
                f"physics_step_s must be in (0, {MAX_PHYSICS_STEP_S}] s, got {self.physics_step_s}"
            )
        for knob in ("laser_rate_hz", "odometry_rate_hz", "effort_rate_hz"):
            rate = getattr(self, knob)
            if rate <= 0.0:
                raise ValueError(f"{knob} must be positive, got {rate}")
            steps = 1.0 / (rate * self.physics_step_s)
            if abs(steps - round(steps)) > _RATE_TOLERANCE * steps:
                raise ValueError(
                    f"{knob}={rate} Hz is not a whole number of physics steps of "
                    f"{self.physics_step_s} s"
                )
        for knob in ("laser_dropout_prob", "laser_spurious_prob"):
            p = getattr(self, knob)
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"{knob} must be a probability, got {p}")
        if self.laser_noise_m < 0.0 or not math.isfinite(self.laser_noise_m):
            raise ValueError(f"laser_noise_m must be finite and >= 0, got {self.laser_noise_m}")
        if not 0.0 <= self.laser_spurious_min_m <= self.laser_spurious_max_m:
            raise ValueError("need 0 <= laser_spurious_min_m <= laser_spurious_max_m")
        if self.watchdog_timeout_s <= 0.0:
            raise ValueError(f"watchdog_timeout_s must be positive, got {self.watchdog_timeout_s}")

    def steps_per(self, rate_hz: float) -> int:
        """Physics steps between two messages at ``rate_hz``."""
        return round(1.0 / (rate_hz * self.physics_step_s))


PROFILES: dict[str, SimProfile] = {
    "emc2018": SimProfile(
        name="emc2018",
        laser_noise_kind="uniform",
        laser_noise_m=0.01,
        watchdog=False,
    ),
    "realistic": SimProfile(
        name="realistic",
        odom_translation_gain_error_frac=0.02,
        odom_rotation_gain_error_frac=0.03,  # turns drift worse than straight lines
        odom_heading_drift_rad_per_m=0.01,
        laser_noise_kind="gaussian",
        laser_noise_m=0.005,
        laser_dropout_prob=0.01,
        laser_spurious_prob=0.001,
        watchdog=True,
        watchdog_timeout_s=0.5,
    ),
}

DEFAULT_PROFILE = "realistic"


def get_profile(name: str) -> SimProfile:
    """The named profile; ``KeyError`` naming the valid ones otherwise."""
    try:
        return PROFILES[name]
    except KeyError:
        raise KeyError(
            f"unknown simulator profile {name!r}; valid profiles: {', '.join(sorted(PROFILES))}"
        ) from None
