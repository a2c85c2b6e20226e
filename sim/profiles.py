"""Simulator realism profiles: every knob that makes the simulated PICO differ from ideal.

``emc2018`` reproduces the EMC 2018 simulator (exact odometry, uniform +-1 cm laser noise,
a velocity command persists until replaced); ``realistic`` (the default) models what the
team met on the real robot: odometry gain errors and heading drift, a command watchdog,
laser dropouts and rare spurious short returns. Both keep the EMC framework's laser (1000
beams over +-2 rad, 0.01-10 m, 10 Hz, "no hit" read as 0). ``hokuyo`` is the real PICO's
Hokuyo as its ROS driver reports it (1081 beams over +-135 degrees, increment 0.004363 rad,
0.023-60 m, ~36 Hz, "no return" read as range_max) with the effects of a real laser
(``laser_effects``: sparse returns at grazing incidence, mixed returns at depth jumps,
self-returns off the robot's own body) on top of the realistic errors; the tree ticks at
its own rate and reads the newest scan.

Per-run errors (odometry gains, drift) are drawn once from the run's seed: each error's
magnitude is uniform in [half, full] of the profile value with a random sign, so every
realistic run is noticeably biased but no two seeds are biased alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
)

LaserNoiseKind = Literal["none", "uniform", "gaussian"]

# The real PICO's Hokuyo (UTM-30LX class) as its ROS driver reports it.
HOKUYO_BEAMS = 1081
HOKUYO_ANGLE_MAX = math.radians(135.0)  # rad, +-2.356: increment 4.712 / 1080 = 0.004363 rad
HOKUYO_RANGE_MIN = 0.023  # m
HOKUYO_RANGE_MAX = 60.0  # m, also the reading of a beam without a return
# 7 physics steps of 4 ms: 0.028 s, 35.7 Hz (the Hokuyo runs at about 36 Hz); 10 Hz odometry
# and control ticks are 25 steps.
HOKUYO_PHYSICS_STEP_S = 0.004  # s
HOKUYO_RATE_HZ = 1.0 / 0.028  # Hz
HOKUYO_NOISE_M = 0.01  # m, std: the UTM-30LX's +-30 mm (3 sigma) below 10 m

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
    # Laser geometry (default: the EMC framework's), as the message reports it: beam 0 at angle_min (right), the last beam
    # at angle_max, evenly spaced; a beam without a return reads ``laser_no_return_m``.
    laser_beams: int = PICO_BEAMS
    laser_angle_min_rad: float = PICO_ANGLE_MIN
    laser_angle_max_rad: float = PICO_ANGLE_MAX
    laser_range_min_m: float = PICO_RANGE_MIN
    laser_range_max_m: float = PICO_RANGE_MAX
    laser_no_return_m: float = 0.0  # the EMC simulator's "no hit"; a Hokuyo reads range_max
    # Real-laser effects (``laser_effects``), all off by default. Grazing incidence: beyond
    # ``laser_grazing_onset_rad`` from the surface normal the chance of a return falls
    # linearly to ``1 - laser_grazing_loss_max`` at 90 degrees (a lost beam reads no return).
    laser_grazing_onset_rad: float = math.pi / 2
    laser_grazing_loss_max: float = 0.0
    # Mixed returns: a beam next to a depth jump of more than ``laser_mixed_jump_m`` reads,
    # with this probability, a range between the near and the far surface.
    laser_mixed_prob: float = 0.0
    laser_mixed_jump_m: float = 0.1
    # Self-returns: beams beyond this bearing (either side) see the robot's own body and
    # read a range uniform in [min, max] (inside the footprint).
    laser_self_return_from_rad: float = math.inf
    laser_self_return_min_m: float = 0.05
    laser_self_return_max_m: float = 0.12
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
        for knob in (
            "laser_dropout_prob",
            "laser_spurious_prob",
            "laser_grazing_loss_max",
            "laser_mixed_prob",
        ):
            p = getattr(self, knob)
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"{knob} must be a probability, got {p}")
        if self.laser_noise_m < 0.0 or not math.isfinite(self.laser_noise_m):
            raise ValueError(f"laser_noise_m must be finite and >= 0, got {self.laser_noise_m}")
        if not 0.0 <= self.laser_spurious_min_m <= self.laser_spurious_max_m:
            raise ValueError("need 0 <= laser_spurious_min_m <= laser_spurious_max_m")
        if self.laser_beams < 2 or not self.laser_angle_min_rad < self.laser_angle_max_rad:
            raise ValueError("need laser_beams >= 2 and laser_angle_min_rad < laser_angle_max_rad")
        if not 0.0 <= self.laser_range_min_m < self.laser_range_max_m:
            raise ValueError("need 0 <= laser_range_min_m < laser_range_max_m")
        if not 0.0 <= self.laser_self_return_min_m <= self.laser_self_return_max_m:
            raise ValueError("need 0 <= laser_self_return_min_m <= laser_self_return_max_m")
        if self.watchdog_timeout_s <= 0.0:
            raise ValueError(f"watchdog_timeout_s must be positive, got {self.watchdog_timeout_s}")

    @property
    def laser_angle_increment_rad(self) -> float:
        """Angle between neighbouring beams, rad."""
        return (self.laser_angle_max_rad - self.laser_angle_min_rad) / (self.laser_beams - 1)

    @property
    def has_laser_effects(self) -> bool:
        """Whether any real-laser effect (``laser_effects``) is on."""
        return (
            self.laser_mixed_prob > 0.0
            or self.laser_grazing_loss_max > 0.0
            or math.isfinite(self.laser_self_return_from_rad)
        )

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
    "hokuyo": SimProfile(
        name="hokuyo",
        # the realistic profile's errors ...
        odom_translation_gain_error_frac=0.02,
        odom_rotation_gain_error_frac=0.03,
        odom_heading_drift_rad_per_m=0.01,
        laser_noise_kind="gaussian",
        laser_noise_m=HOKUYO_NOISE_M,
        laser_dropout_prob=0.01,
        laser_spurious_prob=0.001,
        watchdog=True,
        watchdog_timeout_s=0.5,
        # ... on the real laser's geometry and rate ...
        laser_beams=HOKUYO_BEAMS,
        laser_angle_min_rad=-HOKUYO_ANGLE_MAX,
        laser_angle_max_rad=HOKUYO_ANGLE_MAX,
        laser_range_min_m=HOKUYO_RANGE_MIN,
        laser_range_max_m=HOKUYO_RANGE_MAX,
        laser_no_return_m=HOKUYO_RANGE_MAX,
        laser_rate_hz=HOKUYO_RATE_HZ,
        physics_step_s=HOKUYO_PHYSICS_STEP_S,
        # ... with its effects: returns thin out beyond 70 degrees of incidence (a quarter
        # left at 90), about one beam in three next to a depth jump is mixed, and the
        # outermost ~20 beams each side see the robot's body.
        laser_grazing_onset_rad=math.radians(70.0),
        laser_grazing_loss_max=0.75,
        laser_mixed_prob=0.3,
        laser_mixed_jump_m=0.1,
        laser_self_return_from_rad=math.radians(130.0),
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
