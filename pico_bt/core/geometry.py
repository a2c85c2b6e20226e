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


# --- distances from points to segments ----------------------------------------------------


def closest_on_segments(points: FloatArray, segs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """From every point to every segment: the distance to the segment's nearest point, m,
    and where that point lies along it (0 at its first end, 1 at its second), both ``(K, N)``
    for points ``(K, 2)`` and segments ``(N, 4)`` (``x1, y1, x2, y2``). A segment of zero
    length is its first end (``t`` 0).

    The one computation of it the project shares (``pico_bt.worlds.maps.
    point_segment_distance`` is the one-point version it is tested against): component by
    component, no matrix products, so a row is the same whatever the other rows are."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(segs, dtype=np.float64).reshape(-1, 4)
    ax, ay = s[:, 0], s[:, 1]
    ex, ey = s[:, 2] - ax, s[:, 3] - ay
    len2 = ex * ex + ey * ey
    px, py = p[:, 0:1], p[:, 1:2]
    t = ((px - ax) * ex + (py - ay) * ey) / np.where(len2 > 0, len2, 1.0)
    np.clip(t, 0.0, 1.0, out=t)
    return np.hypot(px - (ax + t * ex), py - (ay + t * ey)), t


def segment_distances(points: FloatArray, segs: FloatArray) -> FloatArray:
    """Distance from every point ``(K, 2)`` to every segment ``(N, 4)``: ``(K, N)``, m
    (``closest_on_segments``)."""
    return closest_on_segments(points, segs)[0]
