"""Planar rigid-body transforms (SE(2)) between the robot, odometry and world frames.

A pose is ``(x, y, yaw)``: the frame's origin and heading expressed in the parent frame.
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.io import FloatArray

Pose2 = tuple[float, float, float]


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi), rad."""
    return float((a + math.pi) % (2.0 * math.pi) - math.pi)


def compose(a: Pose2, b: Pose2) -> Pose2:
    """Pose ``b`` (given in frame ``a``) expressed in ``a``'s parent frame: a (+) b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_angle(a[2] + b[2]))


def inverse(a: Pose2) -> Pose2:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], wrap_angle(-a[2]))


def relative(a: Pose2, b: Pose2) -> Pose2:
    """Pose ``b`` expressed in frame ``a`` (both given in the same parent): (-a) (+) b."""
    return compose(inverse(a), b)


def to_parent(pose: Pose2, pts: FloatArray) -> FloatArray:
    """Points ``(N, 2)`` (or ``(2,)``) from the frame ``pose`` into its parent frame."""
    p = np.asarray(pts, dtype=float)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(p @ rot.T + np.array([pose[0], pose[1]]))


def to_child(pose: Pose2, pts: FloatArray) -> FloatArray:
    """Points from the parent frame into the frame ``pose``."""
    p = np.asarray(pts, dtype=float) - np.array([pose[0], pose[1]])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rot = np.array([[c, s], [-s, c]])
    return np.asarray(p @ rot.T)


def rotate(v: FloatArray, angle: float) -> FloatArray:
    """Vector(s) rotated by ``angle`` (rad)."""
    return to_parent((0.0, 0.0, angle), v)
