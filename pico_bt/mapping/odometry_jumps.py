"""Odometry jumps: a move between two odometry messages that the base cannot have driven.

Pure functions on the odometry messages (plain floats: three numbers, where numpy's arrays
cost more than the arithmetic; the public ones return the arrays their callers and tests
take). Two tests: faster than the base's limits (``odometry_jump``), and farther than any mix
of standing still and the velocities it was commanded (``commanded_jump``).
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import MAX_ROTATION, MAX_TRANSLATION, OdometryData

# Odometry that moves faster than the base can (its limits times JUMP_SPEED_FACTOR, plus the
# slack) between two messages has jumped: that is no motion the scan can be mapped with.
JUMP_SPEED_FACTOR = 1.5
JUMP_SLACK_M = 0.02  # m
JUMP_SLACK_RAD = 0.02  # rad


def step_between(previous: OdometryData, odom: OdometryData) -> tuple[float, float, float]:
    """The odometry's move from ``previous`` to ``odom`` in the frame of ``previous``: what
    ``relative`` computes, in plain floats (three numbers: numpy's arrays cost more than the
    arithmetic here)."""
    c, s = math.cos(previous.a), math.sin(previous.a)
    dx, dy = odom.x - previous.x, odom.y - previous.y
    return c * dx + s * dy, -s * dx + c * dy, wrap_angle(odom.a - previous.a)


def jump_beyond_limits(
    step: tuple[float, float, float], dt: float
) -> tuple[float, float, float] | None:
    reach = JUMP_SPEED_FACTOR * MAX_TRANSLATION * dt + JUMP_SLACK_M
    turn = JUMP_SPEED_FACTOR * MAX_ROTATION * dt + JUMP_SLACK_RAD
    if math.hypot(step[0], step[1]) <= reach and abs(step[2]) <= turn:
        return None
    return abs(step[0]), abs(step[1]), abs(step[2])


def odometry_jump(previous: OdometryData, odom: OdometryData) -> np.ndarray | None:
    """The unexplained part (|x|, |y|, |yaw| of the delta, odometry frame) when the odometry
    moved from ``previous`` to ``odom`` faster than PICO's base can, else None."""
    dt = max(0.0, odom.timestamp - previous.timestamp)
    jump = jump_beyond_limits(step_between(previous, odom), dt)
    return None if jump is None else np.array(jump)


# The base follows a velocity command within 0.04 s (12 m/s^2): between two odometry messages
# it moved at a mix of the velocity it had, the commands sent since (the last
# COMMAND_HISTORY ticks' worth: a command latency up to 0.3 s) and standing still (a stall
# against a wall). An odometry step farther than UNEXPLAINED_M (or turned UNEXPLAINED_RAD)
# from every such mix has jumped though it is no faster than the base: a 0.1 m jump against
# 0.05 m of motion leaves a step of 0.05 m backwards (one of the generated maps under
# odometry_jump, seed 3: driven on 0.1 m off, walls mapped there: see test_localise_commanded_jump).
COMMAND_HISTORY = 4
UNEXPLAINED_M = 0.03  # m: odometry gain errors and a sliding contact stay below 0.015 m
UNEXPLAINED_RAD = 0.03  # rad


def _unexplained(
    step: tuple[float, float, float] | np.ndarray,
    dt: float,
    velocities: list[tuple[float, float, float]] | list[np.ndarray],
) -> tuple[float, float, float]:
    # every pair (i, j) of the references (standing still, each velocity times dt), a point
    # itself where i == j, in the order of the (k, k) arrays this was written with first; the
    # first nearest pair wins, as ``argmin`` picks it
    refs = [(0.0, 0.0, 0.0), *((v[0] * dt, v[1] * dt, v[2] * dt) for v in velocities)]
    sx, sy = float(step[0]), float(step[1])
    best = math.inf
    nx = ny = 0.0
    for ax, ay, _ in refs:
        qx, qy = sx - ax, sy - ay
        for bx, by, _ in refs:
            abx, aby = bx - ax, by - ay
            length2 = abx * abx + aby * aby
            t = (qx * abx + qy * aby) / length2 if length2 > 0 else 0.0
            t = min(max(t, 0.0), 1.0)
            ox = sx - (ax + t * abx)
            oy = sy - (ay + t * aby)
            d2 = ox * ox + oy * oy
            if d2 < best:
                best, nx, ny = d2, ox, oy
    yaws = [r[2] for r in refs]
    turn = max(min(yaws) - float(step[2]), float(step[2]) - max(yaws), 0.0)
    return abs(nx), abs(ny), turn


def unexplained_motion(step: np.ndarray, dt: float, velocities: list[np.ndarray]) -> np.ndarray:
    """|x|, |y|, |yaw| of the part of the odometry ``step`` (x, y, yaw in the frame of the
    message before) that no mix of standing still and driving at two of ``velocities``
    ((vx, vy, va), robot frame, m/s and rad/s) for ``dt`` s explains: the distance from the
    step to the nearest point on a segment between two of them (or zero)."""
    return np.array(_unexplained(step, dt, velocities))


def jump_beyond_commands(
    step: tuple[float, float, float],
    dt: float,
    velocities: list[tuple[float, float, float]] | list[np.ndarray],
) -> tuple[float, float, float] | None:
    r = _unexplained(step, dt, velocities)
    if math.hypot(r[0], r[1]) <= UNEXPLAINED_M and r[2] <= UNEXPLAINED_RAD:
        return None
    return r


def commanded_jump(
    previous: OdometryData, odom: OdometryData, velocities: list[np.ndarray]
) -> np.ndarray | None:
    """The unexplained part of the odometry's move from ``previous`` to ``odom`` when it is
    more than UNEXPLAINED_M / UNEXPLAINED_RAD (``unexplained_motion``), else None."""
    dt = odom.timestamp - previous.timestamp
    if dt <= 0.0:
        return None
    r = jump_beyond_commands(step_between(previous, odom), dt, velocities)
    return None if r is None else np.array(r)
