"""The last velocity filter: what the base may do, whatever the tree asked for.

The runner passes every command through ``filter_command`` before it goes to the base, so no
bug inside the tree can bypass it. It is a pure function of the command and the current scan.

The method, in order:

1. **Sanity**: a NaN or infinite component stops the robot (all three components zero).
2. **Limits**: each component is clamped to PICO's per-component limits (0.5 m/s, 1.2 rad/s).
3. **Obstacles in the direction of motion**: only *supported* scan points count
   (``scan.supported_mask``: an isolated single-beam return is noise; a point beyond the
   laser's field, which only the IO layer's rear memory adds, counts with any other point
   within ``REMEMBERED_SUPPORT_M``, whatever its beam order). A point blocks the
   translation when it is closer than ``robot_radius + safety_distance`` to the centre *and*
   lies in the disc's swept band: ahead along the motion direction, with a lateral offset
   under ``robot_radius + swept_margin``. The velocity component toward each blocking point is
   removed (a projection onto the half-plane ``v . p_hat <= 0``), so the robot may still slide
   along a wall but not drive into it; walls parallel to the motion (a 0.5 m corridor leaves
   0.05 m each side of the disc) are outside the band and do not block.
4. **Unseen rear**: the laser covers only -2..+2 rad. Translation whose direction lies outside
   ``fov_half_angle - blind_margin`` is refused unless ``cmd.blind_reverse`` is set (parking
   backwards against a wall): its backward part is dropped, so a backward-sideways request
   keeps its sideways part and straight back becomes a stop (``project_into_seen_cone``).
   With ``blind_reverse`` the points in that rear sector do not block either (step 3): a
   laser that sees farther back (the real PICO's Hokuyo, +-135 degrees) sees the parking
   wall it is asked to touch.

Steps 3 and 4 are projections onto half-planes through the origin; they are repeated until
the translation satisfies both (or it is zeroed after ``MAX_PROJECTIONS``); a point that
blocked once keeps constraining the later projections. Each projection only shortens the
velocity, so the filter never speeds anything up. Rotation is never refused: a disc turning
in place sweeps no new area.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    PICO_ANGLE_MAX,
    ROBOT_RADIUS,
    Command,
    FloatArray,
)
from pico_bt.core.scan import ClosestPointParams, ScanPoints, supported_at

# Default clearance kept beyond the footprint: the team's "at least 0.15 m from walls".
SAFETY_DISTANCE = 0.15  # m
# The swept band is a little wider than the disc: laser noise is +-0.01 m, so 0.02 m keeps
# a point just grazing the disc inside it while a corridor wall 0.05 m away stays outside.
SWEPT_MARGIN = 0.02  # m
# How far inside the laser's edge (2.0 rad) a motion direction must lie to count as seen:
# the swept band's edge at about 0.8 m ahead is atan(0.2 / 0.8) ~ 0.25 rad off the direction.
# 2.0 - 0.25 = 1.75 rad (~100 deg) still allows pure side-driving (pi / 2).
BLIND_MARGIN = 0.25  # rad
MAX_SEEN_BEARING = PICO_ANGLE_MAX - BLIND_MARGIN  # rad, widest motion direction that is seen
# Below this speed a translation is treated as none (numerical residue of the projections).
MIN_SPEED = 1e-6  # m/s
# A point counts as "ahead" only beyond this along-track distance, so the point just
# projected out (now exactly abeam, along = 0 up to rounding) is not found again.
AHEAD_EPS = 1e-9  # m
# A velocity component toward a blocking point below this is rounding, not motion.
VIOLATION_EPS = 1e-9  # m/s
# Projections onto the seen cone land this far inside its edge, so rounding cannot leave
# them just outside and refused again.
EDGE_EPS = 1e-6  # rad
# m: a remembered point (beyond the laser's field) counts as real with another point this near
# (twice the scan's ``support_distance``: an edge-on wall's points lie 2-10 cm apart)
REMEMBERED_SUPPORT_M = 0.1
# Projections before giving up and stopping the translation (a cornered robot); each wall
# or corner needs a few, so sixteen is plenty.
MAX_PROJECTIONS = 16


@dataclass(frozen=True)
class FilterParams:
    """Parameters of ``filter_command``; distances in m, speeds in m/s and rad/s."""

    max_translation: float = MAX_TRANSLATION  # m/s, per component (vx and vy)
    max_rotation: float = MAX_ROTATION  # rad/s
    robot_radius: float = ROBOT_RADIUS  # m, disc footprint
    safety_distance: float = SAFETY_DISTANCE  # m of clearance beyond the footprint
    swept_margin: float = SWEPT_MARGIN  # m added to the radius for the swept band
    fov_half_angle: float = PICO_ANGLE_MAX  # rad, laser covers [-fov, +fov]
    blind_margin: float = BLIND_MARGIN  # rad, see BLIND_MARGIN
    support: ClosestPointParams = ClosestPointParams()  # which points are real

    @property
    def max_seen_bearing(self) -> float:
        """Widest motion direction (rad, either side of forward) that the laser covers."""
        return self.fov_half_angle - self.blind_margin


@dataclass(frozen=True)
class FilteredCommand:
    """What the base is allowed to do (m/s, m/s, rad/s), and why it differs from the request.

    * ``non_finite``: a component was NaN or infinite; everything is stopped.
    * ``clamped``: at least one component exceeded its limit and was clamped.
    * ``blocked``: translation was reduced because of an obstacle in the direction of motion;
      ``blocking_bearing`` (rad, robot frame) and ``blocking_distance`` (m, from the centre)
      describe the first point that blocked it.
    * ``blocked_reverse``: backward translation into the unseen rear was removed.
    * ``blind_reverse_used``: translation into the unseen rear was let through because the
      command asked for it (``Command.blind_reverse``).
    """

    vx: float
    vy: float
    va: float
    blind_reverse: bool = False
    non_finite: bool = False
    clamped: bool = False
    blocked: bool = False
    blocking_bearing: float | None = None
    blocking_distance: float | None = None
    blocked_reverse: bool = False
    blind_reverse_used: bool = False

    @property
    def command(self) -> Command:
        """The allowed command, ready to send."""
        return Command(self.vx, self.vy, self.va, blind_reverse=self.blind_reverse)

    @property
    def modified(self) -> bool:
        """True when the allowed command differs from the request."""
        return self.non_finite or self.clamped or self.blocked or self.blocked_reverse

    @property
    def reason(self) -> str:
        """A short human-readable account of what the filter changed."""
        parts: list[str] = []
        if self.non_finite:
            parts.append("non-finite command: stopped")
        if self.clamped:
            parts.append("clamped to limits")
        if self.blocked:
            assert self.blocking_bearing is not None and self.blocking_distance is not None
            parts.append(
                f"blocked toward obstacle {self.blocking_distance:.2f} m at "
                f"{math.degrees(self.blocking_bearing):+.0f} deg"
            )
        if self.blocked_reverse:
            parts.append("reverse into the unseen rear refused")
        if self.blind_reverse_used:
            parts.append("blind reverse allowed")
        return "; ".join(parts) if parts else "unchanged"


def clamp_components(
    cmd: Command, params: FilterParams = FilterParams()
) -> tuple[float, float, float, bool]:
    """``(vx, vy, va, clamped)``: each component within its limit."""
    lim = (params.max_translation, params.max_translation, params.max_rotation)
    raw = (cmd.vx, cmd.vy, cmd.va)
    out = tuple(min(max(v, -m), m) for v, m in zip(raw, lim, strict=True))
    return out[0], out[1], out[2], out != raw


def is_blind_direction(vx: float, vy: float, params: FilterParams = FilterParams()) -> bool:
    """True when translating along ``(vx, vy)`` heads into the laser's unseen rear."""
    if math.hypot(vx, vy) < MIN_SPEED:
        return False
    return abs(math.atan2(vy, vx)) > params.max_seen_bearing


def near_supported_points(points: ScanPoints, params: FilterParams = FilterParams()) -> FloatArray:
    """Supported points within ``robot_radius + safety_distance`` of the centre, (M, 2) m."""
    if len(points) == 0:
        return np.zeros((0, 2))
    reach = params.robot_radius + params.safety_distance
    xy = points.xy
    # the points within reach, then which of them are supported (``supported_at``: their
    # neighbours only, not the whole scan's mask), in beam order as ever
    near = (np.hypot(xy[:, 0], xy[:, 1]) < reach).nonzero()[0]
    ok = supported_at(points, near, params.support)
    if not ok.all():
        ok = ok | _remembered_and_backed(xy, near, params)
    return xy[near[ok]]


def _remembered_and_backed(
    xy: FloatArray, near: npt.NDArray[np.intp], params: FilterParams
) -> npt.NDArray[np.bool_]:
    """Which of the points ``xy[near]`` lie beyond the laser's field (only the rear memory
    puts points there) with another point within ``REMEMBERED_SUPPORT_M``, in any order.

    A remembered point's neighbours in bearing order come from other scans: a wall seen
    edge-on at the field's edge (a thin obstacle slanting away beside the robot) leaves
    points a few cm apart in range, none "supported" as a scan's neighbours are, and the
    base side-drove its flank into it (a generated course map, seed 12600). A lone remembered
    point (a spurious return) stays unsupported.
    """
    p = xy[near]
    beyond = np.abs(np.arctan2(p[:, 1], p[:, 0])) > params.fov_half_angle
    out = np.zeros(len(near), dtype=bool)
    for k in np.flatnonzero(beyond):
        d = np.hypot(xy[:, 0] - p[k, 0], xy[:, 1] - p[k, 1])
        d[near[k]] = np.inf
        out[k] = bool(d.min() <= REMEMBERED_SUPPORT_M)
    return out


def blocking_points(
    near: FloatArray, v: FloatArray, params: FilterParams = FilterParams()
) -> npt.NDArray[np.bool_]:
    """Mask of ``near`` points in the disc's swept band ahead along velocity ``v``."""
    speed = float(np.hypot(v[0], v[1]))
    if speed < MIN_SPEED or len(near) == 0:
        return np.zeros(len(near), dtype=bool)
    u = v / speed
    along = near @ u
    lateral = np.abs(near[:, 0] * u[1] - near[:, 1] * u[0])
    return (along > AHEAD_EPS) & (lateral < params.robot_radius + params.swept_margin)


def project_into_seen_cone(v: FloatArray, params: FilterParams = FilterParams()) -> FloatArray:
    """``v`` without its part that heads into the unseen rear.

    When the seen cone is wider than a half-plane (the default: +-1.75 rad) the backward part
    ``vx < 0`` is dropped, so straight back becomes a stop and backward-sideways becomes
    sideways. With a narrower cone, ``v`` is projected onto the cone's nearer edge (or zero).
    """
    if params.max_seen_bearing >= math.pi / 2:
        return np.array([max(float(v[0]), 0.0), float(v[1])])
    side = 1.0 if v[1] >= 0.0 else -1.0
    edge = params.max_seen_bearing - EDGE_EPS
    b_hat = np.array([math.cos(edge), side * math.sin(edge)])
    along = float(v @ b_hat)
    return along * b_hat if along > 0.0 else np.zeros(2)


# rad: a scan's own half field of view narrower than the parameters' by more than this counts
FOV_EPS = 1e-9


def _within_the_scans_field(points: ScanPoints, params: FilterParams) -> FilterParams:
    """``params`` with the field of view no wider than the scan's own (a laser narrower than
    the EMC framework's +-2 rad sees less; a wider one, the Hokuyo, is not trusted wider)."""
    if points.n_beams < 2:
        return params
    last = points.angle_min + points.angle_increment * (points.n_beams - 1)
    half = min(-points.angle_min, last)
    if half < params.fov_half_angle - FOV_EPS:
        return dataclasses.replace(params, fov_half_angle=half)
    return params


def filter_command(
    cmd: Command, points: ScanPoints, params: FilterParams = FilterParams()
) -> FilteredCommand:
    """The part of ``cmd`` the base may execute given the scan ``points`` (robot frame)."""
    if not all(math.isfinite(c) for c in (cmd.vx, cmd.vy, cmd.va)):
        return FilteredCommand(0.0, 0.0, 0.0, non_finite=True)
    vx, vy, va, clamped = clamp_components(cmd, params)
    params = _within_the_scans_field(points, params)

    near = near_supported_points(points, params)
    if cmd.blind_reverse and len(near):
        # The request is to back into the rear (parking against a wall): what lies there does
        # not block it, whether the laser sees it or not (the Hokuyo's 270 degrees see the
        # parking wall's ends at contact; the EMC laser's +-2 rad never did).
        rear = np.abs(np.arctan2(near[:, 1], near[:, 0])) > params.max_seen_bearing
        near = near[~rear]
    v = np.array([vx, vy], dtype=float)
    blocked = blocked_reverse = False
    bearing: float | None = None
    distance: float | None = None

    def refused_rear(v: FloatArray) -> bool:
        return not cmd.blind_reverse and is_blind_direction(float(v[0]), float(v[1]), params)

    # Unit vectors toward the points that blocked so far: once a point blocked, moving toward
    # it stays refused, so later projections cannot turn the velocity back onto it.
    normals = np.zeros((0, 2))
    for _ in range(MAX_PROJECTIONS):
        ahead = near[blocking_points(near, v, params)]
        if len(ahead):
            dist = np.hypot(ahead[:, 0], ahead[:, 1])
            if not blocked:
                k = int(dist.argmin())
                blocked = True
                bearing = float(math.atan2(ahead[k, 1], ahead[k, 0]))
                distance = float(dist[k])
            normals = np.vstack([normals, ahead / dist[:, None]])
        toward = normals @ v
        if len(toward) and float(toward.max()) > VIOLATION_EPS:
            k = int(toward.argmax())
            v = v - toward[k] * normals[k]
        elif refused_rear(v):
            blocked_reverse = True
            v = project_into_seen_cone(v, params)
        else:
            break
        if float(np.hypot(v[0], v[1])) < MIN_SPEED:
            v = np.zeros(2)
            break
    else:
        if float((normals @ v).max(initial=0.0)) > VIOLATION_EPS or refused_rear(v):
            v = np.zeros(2)  # cornered: no direction found that satisfies every constraint

    blind_used = cmd.blind_reverse and is_blind_direction(float(v[0]), float(v[1]), params)
    return FilteredCommand(
        vx=float(v[0]) + 0.0,  # + 0.0 turns -0.0 into 0.0
        vy=float(v[1]) + 0.0,
        va=va,
        blind_reverse=cmd.blind_reverse,
        clamped=clamped,
        blocked=blocked,
        blocking_bearing=bearing,
        blocking_distance=distance,
        blocked_reverse=blocked_reverse,
        blind_reverse_used=blind_used,
    )
