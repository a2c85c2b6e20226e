"""Synthetic scans for the perception tests: segment worlds cast with ``sim.laser.cast_rays``.

Relative to the robot pose, with "no hit" reported as 0 (as the EMC simulator does), PICO's
uniform +-0.01 m noise, random dropouts and spurious short returns, all from a seeded
generator. Shared by the line, exit, furthest-point, feature and averaging tests.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    FloatArray,
    LaserData,
)
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.perception.exits import Exit
from pico_bt.sim.laser import cast_rays

INCREMENT = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)
BEAM_ANGLES: FloatArray = PICO_ANGLE_MIN + INCREMENT * np.arange(PICO_BEAMS, dtype=float)
NOISE = 0.01  # m, PICO's simulator: uniform +-0.01 m
Pose = tuple[float, float, float]

# --- worlds -------------------------------------------------------------------------------


def polyline(*pts: tuple[float, float]) -> FloatArray:
    p = np.asarray(pts, dtype=float)
    return np.hstack([p[:-1], p[1:]])


def closed_room(w: float = 6.0, h: float = 6.0) -> FloatArray:
    return polyline((0, 0), (w, 0), (w, h), (0, h), (0, 0))


def escape_room(
    width: float,
    *,
    w: float = 6.0,
    h: float = 6.0,
    centre: float = 3.0,
    corridor: float = 4.0,
    tilt_right: float = 0.0,
    tilt_left: float = 0.0,
) -> FloatArray:
    """A w x h room with its exit in the east wall (x = w), centred at y = ``centre``.

    The corridor runs east, perpendicular to the wall, open at its far end. ``tilt_right``
    and ``tilt_left`` (rad) turn the wall pieces below and above the gap about their jambs
    (a crooked wall).
    """
    j1 = (w, centre - width / 2)
    j2 = (w, centre + width / 2)
    x1 = w + j1[1] * math.tan(tilt_right)  # where the lower piece meets y = 0
    x2 = w - (h - j2[1]) * math.tan(tilt_left)  # where the upper piece meets y = h
    room = polyline(j1, (x1, 0.0), (0.0, 0.0), (0.0, h), (x2, h), j2)
    a = 0.5 * (tilt_right + tilt_left)
    out = np.array([math.cos(a), math.sin(a)]) * corridor
    corr = np.vstack(
        [
            polyline(j1, (j1[0] + out[0], j1[1] + out[1])),
            polyline(j2, (j2[0] + out[0], j2[1] + out[1])),
        ]
    )
    return np.vstack([room, corr])


def laser_scan(
    segments: FloatArray,
    pose: Pose,
    *,
    seed: int | None = 0,
    noise: float = NOISE,
    dropout: float = 0.0,
    spurious: int = 0,
    blank: tuple[int, int] | None = None,
) -> LaserData:
    """A PICO scan from ``pose`` (world x, y, yaw): 0 for no hit, seeded noise and faults."""
    x, y, yaw = pose
    r = cast_rays(np.array([x, y]), yaw + BEAM_ANGLES, segments, max_range=PICO_RANGE_MAX)
    r = np.where(np.isfinite(r), r, 0.0)
    if seed is not None:
        rng = np.random.default_rng(seed)
        hit = r > 0
        r = np.where(hit, r + rng.uniform(-noise, noise, len(r)), 0.0)
        if dropout:
            r[rng.random(len(r)) < dropout] = 0.0
        if spurious:
            candidates = np.flatnonzero(r > 0.5)
            k = rng.choice(candidates, spurious, replace=False)
            r[k] *= rng.uniform(0.3, 0.7, spurious)
    if blank is not None:
        r[blank[0] : blank[1]] = 0.0
    return LaserData(
        PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, INCREMENT, r, 0.0
    )


def points_of(segments: FloatArray, pose: Pose, **kw: Any) -> ScanPoints:
    return scan_to_points(laser_scan(segments, pose, **kw))


def to_robot(p: tuple[float, float] | FloatArray, pose: Pose) -> FloatArray:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = float(p[0]) - x, float(p[1]) - y
    return np.array([c * dx + s * dy, -s * dx + c * dy])


def bearing(p: FloatArray) -> float:
    return math.atan2(float(p[1]), float(p[0]))


def pose_facing(
    target: tuple[float, float],
    distance: float,
    incidence_deg: float,
    yaw_offset: float = 0.0,
    normal_deg: float = 0.0,
) -> Pose:
    """A pose ``distance`` from ``target``, seeing it ``incidence_deg`` off the wall normal
    ``normal_deg`` (the normal points from the robot through the target), facing it plus
    ``yaw_offset`` rad."""
    a = math.radians(normal_deg + incidence_deg)
    x = target[0] - distance * math.cos(a)
    y = target[1] - distance * math.sin(a)
    return (x, y, a + yaw_offset)


EXIT_X, EXIT_Y = 6.0, 3.0  # the gap centre of ``escape_room``


def jambs(width: float) -> tuple[tuple[float, float], tuple[float, float]]:
    return (EXIT_X, EXIT_Y - width / 2), (EXIT_X, EXIT_Y + width / 2)


def exit_error(ex: Exit, width: float, pose: Pose) -> float:
    """Largest endpoint error of a right-to-left exit against the true jambs, m."""
    j1, j2 = jambs(width)
    first, second = ex.first, ex.second
    return max(
        float(np.hypot(*(first - to_robot(j1, pose)))),
        float(np.hypot(*(second - to_robot(j2, pose)))),
    )
