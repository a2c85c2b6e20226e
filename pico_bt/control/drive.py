"""Drive control: track a setpoint in local coordinates with a holonomic base.

The team's drive control turned toward a setpoint and drove the step, tracking it with
odometry *reset to zero before each move*: the setpoint is kept in the frame of the pose where
the move began, and each tick it is re-expressed in the robot's current frame from the
odometry delta since then (``pose_delta`` then ``to_local``). Odometry drift therefore only
accumulates over one short move, not over the mission.

``drive_to_setpoint`` is a proportional controller with saturation, per axis of the motion:

* translation straight toward the target (holonomic: any direction, while turning), speed
  ``min(k_v d, v_brake(d), d / dt, v_max)``;
* rotation toward the target yaw, rate ``min(k_w |e|, w_brake(|e|), |e| / dt, w_max)``;
* ``v_brake`` is the discrete-time braking curve: the highest speed from which braking at the
  acceleration limit every control period stops within the remaining distance,
  ``v^2 / (2 a) + v dt / 2 <= d`` (the continuous ``sqrt(2 a d)`` less the one period of
  travel at the current speed). Together with ``d / dt`` (never pass the target within one
  period) this gives no overshoot when starting from rest;
* the change from the previous command is limited to ``a dt`` (translation, as a vector, so
  the direction is kept) and ``alpha dt`` (rotation);
* per-component limits of the base (0.5 m/s, 0.5 m/s, 1.2 rad/s) and the team's 0.5 m/s on
  the translation speed.

The laser sees only -2..+2 rad and the velocity filter refuses translation into the unseen
rear, so the controller never asks for it: it translates only while the target's bearing is
within ``max_translation_bearing``, and it limits its rotation so the target stays
``TURN_IN_MARGIN`` inside that bearing (a target behind the robot makes it turn toward the
target first, then drive).

All functions are pure: no clock, no IO. Units: m, rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from pico_bt.control.velocity_filter import MAX_SEEN_BEARING
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import MAX_ROTATION, MAX_TRANSLATION, Command, OdometryData

# Acceleration limits: gentle enough for the omni-wheels not to slip on the EMC floors.
MAX_ACCELERATION = 1.0  # m/s^2, translation
MAX_ANGULAR_ACCELERATION = 3.0  # rad/s^2
# Proportional gains: k dt < 1 at any control rate of 5 Hz or more, so one period never
# overshoots; 1.5 / s reaches 0.5 m/s at 0.33 m from the target.
TRANSLATION_GAIN = 1.5  # 1/s
ROTATION_GAIN = 2.0  # 1/s
# Reach tolerances: the team's setpoints are 0.2 m apart; 3 cm and 1.7 deg are well inside
# the 0.05 m world-model margin and the laser noise (0.01 m).
POSITION_TOLERANCE = 0.03  # m
YAW_TOLERANCE = 0.03  # rad
# When the target is outside the driven cone the robot turns until it is this far inside,
# so floating-point rounding at the cone's edge cannot leave it turning by nothing forever.
TURN_IN_MARGIN = 0.1  # rad


class Setpoint(NamedTuple):
    """A target pose: x, y in m, yaw in rad (None: any final heading)."""

    x: float
    y: float
    yaw: float | None = None


class Pose2D(NamedTuple):
    """A pose: x, y in m, yaw in rad."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class DriveParams:
    """Parameters of the drive controller (m, rad, s)."""

    max_vx: float = MAX_TRANSLATION  # m/s, base limit on vx
    max_vy: float = MAX_TRANSLATION  # m/s, base limit on vy
    max_speed: float = MAX_TRANSLATION  # m/s, on |(vx, vy)|: the team's "at most 0.5 m/s"
    max_va: float = MAX_ROTATION  # rad/s, base limit on va
    max_acceleration: float = MAX_ACCELERATION  # m/s^2
    max_angular_acceleration: float = MAX_ANGULAR_ACCELERATION  # rad/s^2
    translation_gain: float = TRANSLATION_GAIN  # 1/s
    rotation_gain: float = ROTATION_GAIN  # 1/s
    position_tolerance: float = POSITION_TOLERANCE  # m
    yaw_tolerance: float = YAW_TOLERANCE  # rad
    max_translation_bearing: float = MAX_SEEN_BEARING  # rad, widest direction driven


@dataclass(frozen=True)
class DriveOutput:
    """One control step.

    ``distance`` (m) to the target position and ``heading_error`` (rad, wrapped target yaw;
    0.0 when the target has no yaw) are those of the input target. ``reached`` means both
    are within tolerance; the command is then STOP.
    """

    command: Command
    reached: bool
    distance: float
    heading_error: float


def braking_speed(distance: float, acceleration: float, dt: float) -> float:
    """Highest speed that braking at ``acceleration`` each period ``dt`` stops within ``distance``.

    Solves ``v^2 / (2 a) + v dt / 2 = d`` for ``v`` (the travel while braking in steps of
    ``a dt``, one period at the current speed included). When ``v / (a dt)`` is not a whole
    number of periods the last partial period may add up to ``a dt^2 / 8``; the controller's
    ``d / dt`` cap removes it.
    """
    if distance <= 0.0:
        return 0.0
    half = 0.5 * acceleration * dt
    return -half + math.sqrt(half * half + 2.0 * acceleration * distance)


def approach_speed(
    error: float, gain: float, acceleration: float, dt: float, limit: float
) -> float:
    """Saturated proportional speed (>= 0) toward an ``error`` (>= 0) that stops without overshoot."""
    return max(0.0, min(gain * error, braking_speed(error, acceleration, dt), error / dt, limit))


def _step_toward(previous: float, desired: float, max_change: float) -> float:
    return previous + min(max(desired - previous, -max_change), max_change)


def _limit_translation(
    previous: Command, vx: float, vy: float, dt: float, params: DriveParams
) -> tuple[float, float]:
    """Apply the acceleration limit (as a vector) and the per-component limits."""
    dvx, dvy = vx - previous.vx, vy - previous.vy
    change = math.hypot(dvx, dvy)
    max_change = params.max_acceleration * dt
    if change > max_change:
        dvx, dvy = dvx * max_change / change, dvy * max_change / change
    vx, vy = previous.vx + dvx, previous.vy + dvy
    scale = 1.0
    speed = math.hypot(vx, vy)
    if speed > params.max_speed:
        scale = params.max_speed / speed
    if abs(vx) * scale > params.max_vx:
        scale = params.max_vx / abs(vx)
    if abs(vy) * scale > params.max_vy:
        scale = params.max_vy / abs(vy)
    return vx * scale, vy * scale


def _limit_rotation(previous: Command, va: float, dt: float, params: DriveParams) -> float:
    va = _step_toward(previous.va, va, params.max_angular_acceleration * dt)
    return min(max(va, -params.max_va), params.max_va)


def _rotation_rate(error: float, dt: float, params: DriveParams) -> float:
    rate = approach_speed(
        abs(error), params.rotation_gain, params.max_angular_acceleration, dt, params.max_va
    )
    return math.copysign(rate, error)


def _check_dt(dt: float) -> None:
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")


def drive_to_setpoint(
    target: Setpoint | tuple[float, float, float | None],
    previous: Command,
    dt: float,
    params: DriveParams = DriveParams(),
) -> DriveOutput:
    """The command that drives toward ``target`` (robot's current frame) over the next ``dt`` s.

    ``previous`` is the command sent last period (the acceleration limits are relative to it).
    """
    _check_dt(dt)
    x, y, yaw = target
    distance = math.hypot(x, y)
    heading_error = wrap_angle(yaw) if yaw is not None else 0.0
    position_reached = distance <= params.position_tolerance
    if position_reached and abs(heading_error) <= params.yaw_tolerance:
        return DriveOutput(Command(), True, distance, heading_error)

    # Translation: straight toward the target while it lies in the seen cone.
    vx_des = vy_des = 0.0
    rotation_error = heading_error
    if not position_reached:
        bearing = math.atan2(y, x)
        limit = params.max_translation_bearing
        if abs(bearing) <= limit:
            speed = approach_speed(
                distance, params.translation_gain, params.max_acceleration, dt, params.max_speed
            )
            vx_des, vy_des = speed * x / distance, speed * y / distance
        # Turning by theta moves the bearing to bearing - theta: keep it inside the cone.
        keep = limit - TURN_IN_MARGIN
        rotation_error = min(max(heading_error, bearing - keep), bearing + keep)

    vx, vy = _limit_translation(previous, vx_des, vy_des, dt, params)
    va = _limit_rotation(previous, _rotation_rate(rotation_error, dt, params), dt, params)
    return DriveOutput(Command(vx, vy, va), False, distance, heading_error)


def turn_command(
    angle_error: float, previous: Command, dt: float, params: DriveParams = DriveParams()
) -> Command:
    """A turn in place by ``angle_error`` (rad, CCW positive); any translation is braked to zero.

    Within ``yaw_tolerance`` the rotation is stopped.
    """
    _check_dt(dt)
    error = wrap_angle(angle_error)
    vx, vy = _limit_translation(previous, 0.0, 0.0, dt, params)
    if abs(error) <= params.yaw_tolerance:
        return Command(vx, vy, 0.0)
    return Command(vx, vy, _limit_rotation(previous, _rotation_rate(error, dt, params), dt, params))


# A remaining turn is clipped just inside +-pi before turn_command wraps it, so the rest of a
# turn of more than half a revolution keeps its direction instead of flipping at the wrap.
_HALF_TURN = math.pi - 1e-6  # rad


def remaining_turn_command(
    remaining: float, previous: Command, dt: float, params: DriveParams = DriveParams()
) -> Command:
    """A turn in place with ``remaining`` rad still to go (CCW positive, *not* wrapped: 3.5 rad
    to go turns CCW, where ``turn_command(3.5)`` would take the short way clockwise)."""
    return turn_command(max(-_HALF_TURN, min(_HALF_TURN, remaining)), previous, dt, params)


def pose_delta(start: OdometryData, now: OdometryData) -> Pose2D:
    """The pose ``now`` expressed in the frame of the pose ``start`` (the move's origin).

    This is "odometry reset to zero" at ``start``: x forward and y left of where the move began.
    """
    dx, dy = now.x - start.x, now.y - start.y
    c, s = math.cos(start.a), math.sin(start.a)
    return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(now.a - start.a))


def to_local(target: Setpoint | tuple[float, float, float | None], pose: Pose2D) -> Setpoint:
    """``target`` given in the move's frame, seen from the robot at ``pose`` in that frame."""
    tx, ty, tyaw = target
    dx, dy = tx - pose.x, ty - pose.y
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    yaw = wrap_angle(tyaw - pose.yaw) if tyaw is not None else None
    return Setpoint(c * dx + s * dy, -s * dx + c * dy, yaw)


def to_move_frame(local: Setpoint | tuple[float, float, float | None], pose: Pose2D) -> Setpoint:
    """Inverse of ``to_local``: a target in the robot's frame at ``pose``, in the move's frame."""
    lx, ly, lyaw = local
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    yaw = wrap_angle(lyaw + pose.yaw) if lyaw is not None else None
    return Setpoint(pose.x + c * lx - s * ly, pose.y + s * lx + c * ly, yaw)
