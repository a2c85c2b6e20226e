"""Following a planned path closely with a holonomic base, centred between what the laser sees.

Method: a guidance vector field along the polyline (the "vector field" path follower of
Nelson et al., "Vector field path following for miniature air vehicles", IEEE T-RO 2007,
in its plain holonomic form): the velocity is the path's tangent at the robot's projection
on it, at the speed the path allows there, plus a proportional pull back onto the path
across it (``cross_gain`` times the cross-track error). PICO's base drives in any direction
while it turns, so the position follows the path within a few centimetres whatever the
heading does; the heading turns toward the path's direction a little ahead (the laser sees
only the front 4 rad, and the velocity filter refuses motion into the unseen rear).

* At a vertex the tangent is blended from one segment's to the next's over ``blend_m``
  before and after it, so the path is rounded by a few centimetres, not cut by a lookahead.
* The speed is the team's 0.5 m/s, less where the path needs it: braking to a stop at the
  end, to the corner speed ``v_c = v_max cos^2(theta / 2)`` before a vertex turning by
  ``theta`` (a sharp turn is taken slowly), and to ``narrow_speed`` where the path's
  clearance is below ``narrow_clearance`` (a door, clutter), all with the acceleration limit
  (``v <= sqrt(v_next^2 + 2 a d)``).
* In a passage the laser shows on both sides (a door's jambs, a gap between clutter and a
  wall: points beside the robot within ``balance_reach`` of the footprint), the cross-track
  pull is replaced by a pull to the middle of what the laser sees (``lateral_balance``): the
  grid the path was planned on is 5 cm coarse and the pose a few centimetres off, the
  jambs seen now are not. With one side only near, closer than the safety distance plus
  ``keep_margin``, the pull is away from it.

Pure functions; the path and the pose in one frame (global, m, rad), points in the robot
frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.control.drive import DriveParams, limit_command
from pico_bt.control.velocity_filter import MAX_SEEN_BEARING, SAFETY_DISTANCE
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, Command, FloatArray


@dataclass(frozen=True)
class TrackParams:
    max_speed: float = 0.5  # m/s, the team's limit
    acceleration: float = 0.8  # m/s^2 the speed profile plans with (below the drive's 1.0)
    cross_gain: float = 2.5  # 1/s: the pull back onto the path per metre off it
    max_cross_speed: float = 0.2  # m/s: at most this across the path
    blend_m: float = 0.12  # m before and after a vertex where the tangent turns
    min_corner_speed: float = 0.08  # m/s: a hairpin is still taken, slowly
    narrow_clearance: float = ROBOT_RADIUS + 0.2  # m: the path this close to walls is narrow
    narrow_speed: float = 0.25  # m/s there
    heading_lookahead: float = 0.5  # m along the path: the heading looks there
    heading_gain: float = 2.5  # 1/s
    # laser-based centring: points beside the robot within this of the footprint count ...
    balance_reach: float = 0.25  # m
    balance_behind: float = ROBOT_RADIUS  # m behind the centre ...
    balance_ahead: float = 0.35  # m ... to this far ahead of it, along the motion
    keep_margin: float = 0.03  # m beyond the safety distance, one side only
    balance_gain: float = 2.5  # 1/s
    max_balance_speed: float = 0.15  # m/s


@dataclass(frozen=True, eq=False)
class PathTrack:
    """A polyline prepared for tracking: points ``(K, 2)``, their cumulative length and the
    smallest clearance along each segment (``(K - 1,)`` m, inf where not known)."""

    points: FloatArray
    cumulative: FloatArray  # (K,) m
    clearance: FloatArray  # (K - 1,) m

    @staticmethod
    def of(points: FloatArray, clearance: FloatArray | None = None) -> PathTrack:
        """From points and (optionally) each segment's clearance; repeated points dropped."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        c = (
            np.full(max(len(p) - 1, 0), np.inf)
            if clearance is None
            else np.asarray(clearance, dtype=float).reshape(-1)
        )
        if len(c) != max(len(p) - 1, 0):
            raise ValueError(f"{len(p)} points need {max(len(p) - 1, 0)} clearances, not {len(c)}")
        keep = np.ones(len(p), dtype=bool)  # a repeated point makes no segment
        keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-9
        c = c[keep[1:]] if len(c) else c
        p = p[keep]
        seg = np.hypot(*np.diff(p, axis=0).T) if len(p) > 1 else np.zeros(0)
        return PathTrack(p, np.concatenate([[0.0], np.cumsum(seg)]), c)

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])

    def point_at(self, s: float) -> FloatArray:
        """The point ``s`` m along the path (clamped to its ends)."""
        if len(self.points) == 1:
            return np.asarray(self.points[0], dtype=float)
        s = min(max(s, 0.0), self.length)
        i = int(
            np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, len(self.points) - 2)
        )
        d = self.cumulative[i + 1] - self.cumulative[i]
        t = (s - self.cumulative[i]) / d if d > 0 else 0.0
        return np.asarray(self.points[i] + t * (self.points[i + 1] - self.points[i]))


def project(track: PathTrack, xy: FloatArray, s_from: float, window_m: float = 1.5) -> float:
    """Arc length of the nearest point of the path to ``xy`` at or after ``s_from`` and at
    most ``window_m`` beyond it (progress never goes back; a path that passes near itself
    is not skipped)."""
    p, cum = track.points, track.cumulative
    if len(p) == 1:
        return 0.0
    here = np.asarray(xy, dtype=float)
    a, d = p[:-1], np.diff(p, axis=0)
    seg = np.diff(cum)
    t = np.einsum("ij,ij->i", here - a, d) / np.maximum(seg * seg, 1e-18)
    # each segment's nearest point, kept within [s_from, s_from + window_m] along the path
    lo = np.clip((s_from - cum[:-1]) / np.maximum(seg, 1e-18), 0.0, 1.0)
    hi = np.clip((s_from + window_m - cum[:-1]) / np.maximum(seg, 1e-18), 0.0, 1.0)
    ok = cum[1:] >= s_from
    ok &= cum[:-1] <= s_from + window_m
    if not ok.any():
        return min(s_from, track.length)
    t = np.clip(t, lo, hi)
    q = a + t[:, None] * d
    dist = np.where(ok, np.hypot(*(q - here).T), np.inf)
    k = int(np.argmin(dist))
    return float(cum[k] + t[k] * seg[k])


def tangent_at(track: PathTrack, s: float, blend_m: float) -> FloatArray:
    """The unit direction of travel at ``s``, blended across a vertex within ``blend_m``."""
    p, cum = track.points, track.cumulative
    if len(p) == 1:
        return np.zeros(2)
    i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(p) - 2))
    u = _unit(p[i + 1] - p[i])
    to_end = cum[i + 1] - s
    from_start = s - cum[i]
    if i + 1 < len(p) - 1 and to_end < blend_m:  # approaching the next vertex
        w = 0.5 + 0.5 * to_end / blend_m
        return _unit(w * u + (1.0 - w) * _unit(p[i + 2] - p[i + 1]))
    if i > 0 and from_start < blend_m:  # just past the previous one
        w = 0.5 + 0.5 * from_start / blend_m
        return _unit(w * u + (1.0 - w) * _unit(p[i] - p[i - 1]))
    return u


def _unit(v: FloatArray) -> FloatArray:
    n = float(np.hypot(*v))
    return np.asarray(v / n) if n > 1e-12 else np.zeros(2)


def speed_limit(track: PathTrack, s: float, params: TrackParams) -> float:
    """The speed the path allows at ``s`` (module docstring): stop at the end, corners and
    narrow stretches ahead, each reachable at the planned deceleration."""
    a = params.acceleration
    v = min(params.max_speed, math.sqrt(2.0 * a * max(track.length - s, 0.0)))
    p, cum, clear = track.points, track.cumulative, track.clearance
    horizon = params.max_speed**2 / (2.0 * a)  # m: farther limits do not bind now
    for k in range(1, len(p) - 1):
        d = cum[k] - s
        if d < -params.blend_m:
            continue
        if d > horizon:
            break
        turn = abs(
            wrap_angle(math.atan2(*(p[k + 1] - p[k])[::-1]) - math.atan2(*(p[k] - p[k - 1])[::-1]))
        )
        vc = max(params.max_speed * math.cos(turn / 2.0) ** 2, params.min_corner_speed)
        v = min(v, math.sqrt(vc * vc + 2.0 * a * max(d - params.blend_m, 0.0)))
    # a narrow segment binds from its start, until its end is behind
    narrow = (clear < params.narrow_clearance) & (cum[1:] >= s) & (cum[:-1] <= s + horizon)
    if narrow.any():
        d = max(float(cum[:-1][narrow].min()) - s, 0.0)
        v = min(v, math.sqrt(params.narrow_speed**2 + 2.0 * a * d))
    return v


def lateral_balance(xy: FloatArray, direction: FloatArray, params: TrackParams) -> float | None:
    """How far (m, + to the left of ``direction``) the middle of what the laser sees beside
    the robot lies (robot-frame points ``xy``, unit ``direction`` of motion in that frame);
    None when nothing is near enough to matter (module docstring)."""
    if len(xy) == 0 or float(np.hypot(*direction)) < 1e-9:
        return None
    u = np.asarray(direction, dtype=float)
    n = np.array([-u[1], u[0]])
    along = xy @ u
    lat = xy @ n
    reach = ROBOT_RADIUS + params.balance_reach
    beside = (
        (along >= -params.balance_behind)
        & (along <= params.balance_ahead)
        & (np.abs(lat) >= ROBOT_RADIUS - 0.1)
        & (np.abs(lat) <= reach)
    )
    left = lat[beside & (lat > 0)]
    right = -lat[beside & (lat < 0)]
    if len(left) and len(right):
        return 0.5 * (float(left.min()) - float(right.min()))
    keep = ROBOT_RADIUS + SAFETY_DISTANCE + params.keep_margin
    if len(left) and float(left.min()) < keep:
        return -(keep - float(left.min()))
    if len(right) and float(right.min()) < keep:
        return keep - float(right.min())
    return None


@dataclass(frozen=True)
class TrackStep:
    command: Command
    s: float  # m along the path (the robot's projection)
    cross_track: float  # m, + left of the path
    balance: float | None  # m, the laser's middle beside the robot (None: not used)


def track_path(
    track: PathTrack,
    pose: tuple[float, float, float],
    s_prev: float,
    points: FloatArray,
    previous: Command,
    dt: float,
    params: TrackParams = TrackParams(),
    final_yaw: float | None = None,
    drive: DriveParams | None = None,
) -> TrackStep:
    """One control step along ``track`` from the global ``pose`` (module docstring)."""
    x, y, yaw = pose
    here = np.array([x, y])
    s = project(track, here, s_prev)
    q = track.point_at(s)
    u = tangent_at(track, s, params.blend_m)
    if float(np.hypot(*u)) < 1e-9:
        u = _unit(track.points[-1] - here)
    n = np.array([-u[1], u[0]])
    e = float((here - q) @ n)
    speed = speed_limit(track, s, params)
    # across: back onto the path, or to the middle of the passage the laser shows
    c, sn = math.cos(yaw), math.sin(yaw)
    u_robot = np.array([c * u[0] + sn * u[1], -sn * u[0] + c * u[1]])
    balance = lateral_balance(np.asarray(points, dtype=float).reshape(-1, 2), u_robot, params)
    if balance is not None:
        across = float(
            np.clip(
                params.balance_gain * balance, -params.max_balance_speed, params.max_balance_speed
            )
        )
    else:
        across = float(
            np.clip(-params.cross_gain * e, -params.max_cross_speed, params.max_cross_speed)
        )
    # the last stretch: straight to the end point (the path's own end may lie off a line)
    to_end = track.points[-1] - here
    if track.length - s < params.blend_m:
        v = _unit(to_end) * min(speed, float(np.hypot(*to_end)) / max(dt, 1e-3))
    else:
        v = speed * u + across * n
    # heading: along the path ahead, or the final heading near the end
    ahead = track.point_at(s + params.heading_lookahead) - here
    if final_yaw is not None and track.length - s < params.heading_lookahead:
        want = final_yaw
    elif float(np.hypot(*ahead)) > 0.05:
        want = math.atan2(float(ahead[1]), float(ahead[0]))
    else:
        want = yaw
    err = wrap_angle(want - yaw)
    va = params.heading_gain * err
    # robot frame; no translation into the unseen rear (turn first)
    vx, vy = c * v[0] + sn * v[1], -sn * v[0] + c * v[1]
    bearing = math.atan2(vy, vx)
    if math.hypot(vx, vy) > 1e-9 and abs(bearing) > MAX_SEEN_BEARING - 0.05:
        vx = vy = 0.0
    cmd = limit_command(previous, vx, vy, va, dt, drive if drive is not None else DriveParams())
    return TrackStep(cmd, s, e, balance)
