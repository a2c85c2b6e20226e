"""PICO's sensors as the simulator models them: laser, odometry, control effort.

Each takes the true state from the world and the profile's error model, and draws its
randomness from the run's single ``numpy.random.Generator`` in a fixed order (the same
number of draws every scan, whatever the scene), so a seed repeats a run bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, types

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    ControlEffort,
    FloatArray,
    LaserData,
    OdometryData,
)

from .laser import RayCaster
from .laser_effects import EffectDraws, apply_drawn_effects, draw_effects
from .profiles import SimProfile
from .world import DriveLoad

PICO_ANGLE_INCREMENT = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)  # rad
NO_HIT_READING = 0.0  # m: the EMC simulator reports 0 for "no hit" (``laser_no_return_m``)
# m: a dropout (no usable echo) reads 0, below every range_min: invalid, as a Hokuyo's
# error codes (below 20 mm) are
DROPOUT_READING = 0.0

# Control effort: the drive's force fraction, low-passed like a filtered motor current.
EFFORT_TIME_CONSTANT_S = 0.25  # an acceleration burst (0.04 s) stays below 0.2
EFFORT_ROLLING_FRAC = 0.1  # baseline effort at full speed (rolling resistance)


RANGE_RESOLUTION_M = 0.001  # m, the laser's range quantum
MM_PER_M = 1000.0  # ranges are whole millimetres divided by this, so q / 1000 decodes them exactly


def _draw_sign_and_size(rng: np.random.Generator, size: float) -> float:
    """A per-run error of magnitude uniform in [size/2, size] and random sign."""
    magnitude = size * rng.uniform(0.5, 1.0)
    return magnitude if rng.random() < 0.5 else -magnitude


class LaserSensor:
    """PICO's laser at the robot centre: the profile's geometry, effects and noise model
    (by default the EMC framework's 1000 beams over +-2 rad)."""

    def __init__(self, segments: FloatArray, circles: FloatArray, profile: SimProfile) -> None:
        self.profile = p = profile
        self.increment = p.laser_angle_increment_rad
        self.angles: FloatArray = np.asarray(
            p.laser_angle_min_rad + self.increment * np.arange(p.laser_beams), dtype=np.float64
        )
        self.caster = RayCaster(segments, self.angles, circles, max_range=p.laser_range_max_m)

    def set_geometry(self, segments: FloatArray, circles: FloatArray) -> None:
        self.caster.set_geometry(segments, circles)

    def true_ranges(self, x: float, y: float, yaw: float) -> FloatArray:
        """Noise-free ranges, ``inf`` where nothing is hit within range_max."""
        return self.caster.scan(x, y, yaw)

    def measure(
        self, x: float, y: float, yaw: float, t: float, rng: np.random.Generator
    ) -> LaserData:
        """The scan from pose (x, y, yaw) at time ``t``, its randomness drawn from ``rng``."""
        return self.compute(x, y, yaw, t, self.draw(rng))

    def draw(self, rng: np.random.Generator) -> LaserDraws:
        """Every random value one scan uses, in the order ``measure`` has always drawn them:
        the effects', the noise, the spurious returns', the dropouts'. The counts depend on
        the profile only, so a scan can be drawn when it is due and cast when it is read
        (``SimIO``: a 36 Hz laser's scans between two ticks of a 10 Hz tree are never read)."""
        p = self.profile
        n = len(self.angles)
        effects = draw_effects(n, p, rng) if p.has_laser_effects else None
        if p.laser_noise_kind == "uniform":
            noise = rng.uniform(-p.laser_noise_m, p.laser_noise_m, n)
        elif p.laser_noise_kind == "gaussian":
            noise = rng.normal(0.0, p.laser_noise_m, n)
        else:
            noise = np.zeros(n)
        spurious = short = dropout = None
        if p.laser_spurious_prob > 0.0:
            spurious = rng.random(n)
            short = rng.uniform(p.laser_spurious_min_m, p.laser_spurious_max_m, n)
        if p.laser_dropout_prob > 0.0:
            dropout = rng.random(n)
        return LaserDraws(effects, noise, spurious, short, dropout)

    def compute(self, x: float, y: float, yaw: float, t: float, draws: LaserDraws) -> LaserData:
        """The scan from pose (x, y, yaw) at time ``t`` with its random values ``draws``."""
        p = self.profile
        true = self.true_ranges(x, y, yaw)
        if draws.effects is not None:
            true = apply_drawn_effects(true, self.angles, p, draws.effects)
        ranges = _readings(
            np.asarray(true, dtype=np.float64),
            draws.noise,
            p.laser_no_return_m,
            _NONE if draws.spurious is None or draws.short is None else draws.spurious,
            _NONE if draws.spurious is None or draws.short is None else draws.short,
            p.laser_spurious_prob,
            _NONE if draws.dropout is None else draws.dropout,
            p.laser_dropout_prob,
        )
        return LaserData(
            range_min=p.laser_range_min_m,
            range_max=p.laser_range_max_m,
            angle_min=p.laser_angle_min_rad,
            angle_max=p.laser_angle_max_rad,
            angle_increment=self.increment,
            ranges=ranges,
            timestamp=t,
        )


def readings_numpy(true: FloatArray, p: SimProfile, draws: LaserDraws) -> FloatArray:
    """The readings of the true ranges ``true`` (after the effects) with ``draws``: the numpy
    form of ``_readings``, which computes the same bits in one pass (its tests compare them)."""
    hit = np.isfinite(true)
    ranges = np.where(hit, true + draws.noise, p.laser_no_return_m)
    if draws.spurious is not None and draws.short is not None:
        spurious = draws.spurious < p.laser_spurious_prob
        short = draws.short
        spurious &= short < np.where(hit, true, np.inf)
        ranges = np.where(spurious, short, ranges)
    if draws.dropout is not None:
        ranges[draws.dropout < p.laser_dropout_prob] = DROPOUT_READING
    # A laser reports whole millimetres (as PICO's Hokuyo does); this also lets a run log
    # store scans exactly as integers, so an input replay sees bit-identical ranges.
    return np.asarray((ranges / RANGE_RESOLUTION_M).round() / MM_PER_M)  # (np.round's method)


_NONE = np.zeros(0)  # (no draws of a kind: an empty array, the kernel skips that kind)
_VALUES = types.Array(types.float64, 1, "A", readonly=True)


@njit((_VALUES, _VALUES, types.float64, _VALUES, _VALUES, types.float64, _VALUES,
       types.float64), cache=True)  # fmt: skip
def _readings(
    true: FloatArray,
    noise: FloatArray,
    no_return: float,
    spurious: FloatArray,
    short: FloatArray,
    spurious_prob: float,
    dropout: FloatArray,
    dropout_prob: float,
) -> FloatArray:
    """``readings_numpy`` beam by beam (the same operations on each beam, no fastmath: the
    same bits): a hit plus its noise, else ``no_return``; a spurious short return where drawn
    and shorter than the hit; a dropout where drawn; whole millimetres (``np.rint``, the
    half-to-even rounding of ``ndarray.round``)."""
    n = true.shape[0]
    out = np.empty(n)
    with_spurious = spurious.shape[0] > 0
    with_dropout = dropout.shape[0] > 0
    for k in range(n):
        t = true[k]
        hit = np.isfinite(t)
        r = t + noise[k] if hit else no_return
        if with_spurious and spurious[k] < spurious_prob and short[k] < (t if hit else np.inf):
            r = short[k]
        if with_dropout and dropout[k] < dropout_prob:
            r = DROPOUT_READING
        out[k] = np.rint(r / RANGE_RESOLUTION_M) / MM_PER_M
    return out


@dataclass(frozen=True, eq=False)
class LaserDraws:
    """One scan's random values (``LaserSensor.draw``), ``None`` where the profile draws none."""

    effects: EffectDraws | None
    noise: FloatArray  # (n,) m
    spurious: FloatArray | None  # (n,) uniform [0, 1): whether a beam returns short
    short: FloatArray | None  # (n,) m, the short return's range
    dropout: FloatArray | None  # (n,) uniform [0, 1): whether a beam drops out


class OdometrySensor:
    """Wheel odometry: the true motion per physics step, with per-run gain and drift errors,
    composed in SE(2) from (0, 0, 0) at the start pose (exact when the errors are 0)."""

    def __init__(
        self, start: tuple[float, float, float], profile: SimProfile, rng: np.random.Generator
    ) -> None:
        self.translation_gain = 1.0 + _draw_sign_and_size(
            rng, profile.odom_translation_gain_error_frac
        )
        self.rotation_gain = 1.0 + _draw_sign_and_size(rng, profile.odom_rotation_gain_error_frac)
        self.drift_rad_per_m = _draw_sign_and_size(rng, profile.odom_heading_drift_rad_per_m)
        self._last = start
        self.x = 0.0
        self.y = 0.0
        self.a = 0.0

    def update(self, x: float, y: float, yaw: float) -> None:
        """Integrate the motion from the previous true pose to (x, y, yaw)."""
        x0, y0, yaw0 = self._last
        self._last = (x, y, yaw)
        c0, s0 = math.cos(yaw0), math.sin(yaw0)
        dxw, dyw = x - x0, y - y0
        # the step in the previous robot frame
        dx = c0 * dxw + s0 * dyw
        dy = -s0 * dxw + c0 * dyw
        da = yaw - yaw0
        if self.translation_gain != 1.0:
            dx *= self.translation_gain
            dy *= self.translation_gain
        if self.rotation_gain != 1.0 or self.drift_rad_per_m != 0.0:
            da = da * self.rotation_gain + self.drift_rad_per_m * math.hypot(dx, dy)
        c, s = math.cos(self.a), math.sin(self.a)
        self.x += c * dx - s * dy
        self.y += s * dx + c * dy
        self.a += da

    def update_pushed(self, x: float, y: float, yaw: float, dx: float, dy: float) -> None:
        """The base moved to (x, y, yaw), ``(dx, dy)`` m of it (world frame) a push the wheels
        did not see: they see (and odometry integrates) only the rest, the base's own motion."""
        self.update(x - dx, y - dy, yaw)
        self._last = (x, y, yaw)

    def message(self, t: float) -> OdometryData:
        a = math.remainder(self.a, 2.0 * math.pi)  # (-pi, pi]
        return OdometryData(x=self.x, y=self.y, a=a, timestamp=t)


class EffortSensor:
    """Motor-current proxy per axis: the drive's force fraction (|.| <= 1, 1 at the force
    limit) plus a rolling baseline, low-passed with ``EFFORT_TIME_CONSTANT_S``."""

    def __init__(self, physics_step_s: float) -> None:
        self._alpha = 1.0 - math.exp(-physics_step_s / EFFORT_TIME_CONSTANT_S)
        self.x = 0.0
        self.y = 0.0
        self.th = 0.0

    def update(
        self, load: DriveLoad, vx: float, vy: float, va: float, vmax: float, wmax: float
    ) -> None:
        """``vx, vy, va``: the true velocity in the robot frame."""
        k = self._alpha
        self.x += k * (load.x + EFFORT_ROLLING_FRAC * vx / vmax - self.x)
        self.y += k * (load.y + EFFORT_ROLLING_FRAC * vy / vmax - self.y)
        self.th += k * (load.th + EFFORT_ROLLING_FRAC * va / wmax - self.th)

    def message(self, t: float) -> ControlEffort:
        return ControlEffort(x=self.x, y=self.y, th=self.th, timestamp=t)
