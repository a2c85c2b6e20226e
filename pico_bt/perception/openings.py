"""What lies beyond an opening, and how far the way ahead is free, in one laser scan.

A way out of a room leads into a corridor several metres deep; a gap between a cabinet and
a room corner, or between a block and a wall, looks like one in the wall lines
(``pico_bt.perception.exits``) but ends a few decimetres behind its jamb line. Two pure
functions tell them apart and keep a corridor drive honest:

* ``opening_depth``: how far the beams through the middle of a gap reach beyond the line
  through its jambs (the ``DEPTH_RANK``-th largest, so one stray beam does not count; an
  invalid beam, which hit nothing within range, reaches the laser's range). Seen at
  incidence ``theta`` (off the gap's normal), a corridor of width ``w`` shows at least about
  ``w / tan(theta)`` of depth: the beam past the near jamb meets the far side wall there;
  ``depth_verdict`` compares the two (``DepthVerdict``).
* ``seen_width``: how much of a gap was seen through where something stands in front of
  it (a block beside a jamb hides the beams that would reach deepest), the width the
  verdict expects a corridor's depth of;
* ``walls_beside``: how many points lie along both sides of a line (a corridor's walls
  behind a gap: the gap between a free-standing block and a wall has none);
  ``passage_band`` is its band, for callers that count the points their own way;
* ``free_ahead``: the distance the robot disc could drive straight along a bearing before a
  supported scan point enters its swept band; ``free_along``: how far a line (an exit's or
  a corridor's centre line) runs free within a narrow band (the dead end of a false
  corridor, the back wall of a recess seen face on).

Frames: the robot frame (x forward, y left), metres and radians.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.core.scan import ScanPoints, supported_mask

# The k-th deepest beam through the gap counts: two stray beams cannot make a recess deep.
DEPTH_RANK = 3
# Share of the gap's beams at either side left out: the beams grazing a jamb see its face.
DEPTH_TRIM = 0.125
# m: points this close behind a gap's line are the wall it is cut in (its jambs, the laser's
# noise), not the walls of a corridor behind it
BEHIND_LINE = 0.1


@dataclass(frozen=True)
class DepthParams:
    # m, a gap whose beams reach this far beyond its jamb line leads somewhere: deeper than
    # any cabinet (0.6 m) or recess beside one, shallower than an exit corridor (> 3 m).
    deep: float = 1.0
    # a gap showing less than this share of the depth a corridor would show from here
    # (``w / tan(theta)``, capped at ``deep``) is a recess, not an exit.
    consistency: float = 0.6


class DepthVerdict(enum.Enum):
    """What the depth seen through a gap says about it."""

    DEEP = "deep"  # it leads somewhere: an exit
    UNKNOWN = "unknown"  # seen too obliquely to tell; look again from in front of it
    SHALLOW = "shallow"  # a corridor would show more depth from here: a recess


def opening_depth(
    points: ScanPoints, first: FloatArray, second: FloatArray, range_max: float = 10.0
) -> float:
    """How far (m) the beams through the middle of the gap first..second reach beyond the
    line through the two jambs (robot frame); 0.0 when no beam passes through it."""
    a0 = math.atan2(float(first[1]), float(first[0]))
    a1 = math.atan2(float(second[1]), float(second[0]))
    lo, hi = min(a0, a1), max(a0, a1)
    if hi - lo > math.pi or points.angle_increment <= 0 or points.n_beams == 0:
        return 0.0
    beams = np.arange(points.n_beams)
    angles = points.angle_min + points.angle_increment * beams
    inside = np.flatnonzero((angles > lo) & (angles < hi))
    trim = int(len(inside) * DEPTH_TRIM)
    if trim:
        inside = inside[trim:-trim]
    if len(inside) == 0:
        return 0.0
    ranges = np.full(points.n_beams, range_max)  # invalid beams hit nothing within range
    ranges[points.index] = points.ranges
    along = np.asarray(second, dtype=float) - np.asarray(first, dtype=float)
    n = np.array([-along[1], along[0]]) / float(np.hypot(*along))
    offset = float(n @ first)
    u = np.column_stack([np.cos(angles[inside]), np.sin(angles[inside])])
    cos = u @ n
    with np.errstate(divide="ignore"):
        to_line = np.where(np.abs(cos) > 1e-9, offset / cos, np.inf)
    beyond = np.sort(ranges[inside] - to_line)
    return float(max(beyond[-min(DEPTH_RANK, len(beyond))], 0.0))


def seen_width(
    points: ScanPoints, first: FloatArray, second: FloatArray, range_max: float = 10.0
) -> float:
    """How much of the gap first..second (robot frame) its beams were seen through (m): its
    width, unless something stands in front of it (a small block before the gap, seen beside
    a jamb: beams of the middle ``opening_depth`` looks at ending over ``BEHIND_LINE`` short
    of the jamb line); then the width from the far jamb (the one the beams run toward behind
    the line, whose side wall they meet) to the ``DEPTH_RANK``-th furthest crossing of a
    beam that returned from the line or behind it (0.0 when fewer did). The depth a corridor shows is that width's over ``tan(theta)``: the beams the
    occluder took were those that would have reached deepest."""
    a0 = math.atan2(float(first[1]), float(first[0]))
    a1 = math.atan2(float(second[1]), float(second[0]))
    lo, hi = min(a0, a1), max(a0, a1)
    along = np.asarray(second, dtype=float) - np.asarray(first, dtype=float)
    width = float(np.hypot(*along))
    if hi - lo > math.pi or points.angle_increment <= 0 or points.n_beams == 0 or width <= 0:
        return width
    angles = points.angle_min + points.angle_increment * np.arange(points.n_beams)
    inside = np.flatnonzero((angles > lo) & (angles < hi))
    trim = int(len(inside) * DEPTH_TRIM)
    if trim:
        inside = inside[trim:-trim]
    if len(inside) == 0:
        return width
    ranges = np.full(points.n_beams, range_max)
    ranges[points.index] = points.ranges
    valid = np.zeros(points.n_beams, dtype=bool)
    valid[points.index] = True
    t = along / width
    n = np.array([-t[1], t[0]])
    offset = float(n @ first)
    u = np.column_stack([np.cos(angles[inside]), np.sin(angles[inside])])
    cos = u @ n
    ok = np.abs(cos) > 1e-9
    to_line = np.where(ok, offset / np.where(ok, cos, 1.0), np.inf)
    short = ranges[inside] - to_line < -BEHIND_LINE
    if not short.any():
        return width
    # the beams that returned from the line or behind it (a beam with no return among an
    # occluder's tells nothing: a dropout)
    reached = valid[inside] & ~short
    if np.count_nonzero(reached) < DEPTH_RANK:
        return 0.0
    # where each beam crosses the jamb line, from ``first`` along it
    at = (u[reached] * to_line[reached, None] - np.asarray(first, dtype=float)) @ t
    toward_second = float(np.median(u[reached] @ t)) > 0.0
    from_far = np.sort(width - at if toward_second else at)
    return float(min(max(from_far[-DEPTH_RANK], 0.0), width))


def depth_verdict(
    depth: float, width: float, incidence: float, params: DepthParams = DepthParams()
) -> DepthVerdict:
    """DEEP when ``depth`` reaches ``params.deep``; SHALLOW when a corridor ``width`` wide
    seen at ``incidence`` (rad off its normal) would show clearly more; UNKNOWN otherwise."""
    if depth >= params.deep:
        return DepthVerdict.DEEP
    expected = params.deep if incidence < 1e-6 else min(params.deep, width / math.tan(incidence))
    if depth < params.consistency * expected:
        return DepthVerdict.SHALLOW
    return DepthVerdict.UNKNOWN


def free_ahead(
    points: ScanPoints,
    bearing: float = 0.0,
    half_width: float = ROBOT_RADIUS,
    reach: float = 10.0,
) -> float:
    """How far (m) the disc's centre can move along ``bearing`` before a supported scan point
    comes within ``half_width`` of its path: the nearest such point's distance along the
    bearing less its depth into the disc (``reach`` when none within it)."""
    if len(points) == 0:
        return reach
    xy = points.xy[supported_mask(points)]
    u = np.array([math.cos(bearing), math.sin(bearing)])
    along = xy @ u
    lateral = np.abs(xy[:, 0] * u[1] - xy[:, 1] * u[0])
    hit = (along > 0) & (lateral < half_width)
    if not hit.any():
        return reach
    a, lat = along[hit], lateral[hit]
    stop = a - np.sqrt(np.maximum(half_width * half_width - lat * lat, 0.0))
    return float(min(max(stop.min(), 0.0), reach))


def free_along(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    reach: float = 10.0,
) -> float:
    """How far (m) the line from ``origin`` along ``direction`` (robot frame) runs before a
    supported scan point lies within ``half_width`` of it (``reach`` when none does)."""
    if len(points) == 0:
        return reach
    xy = points.xy[supported_mask(points)] - np.asarray(origin, dtype=float)
    u = np.asarray(direction, dtype=float)
    u = u / float(np.hypot(*u))
    along = xy @ u
    across = xy @ np.array([-u[1], u[0]])
    hit = (along > 0.0) & (np.abs(across) < half_width)
    return float(min(along[hit].min(), reach)) if hit.any() else reach


def walls_beside(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float = BEHIND_LINE,
) -> tuple[int, int]:
    """(left, right): supported points along the line from ``origin`` along ``direction``
    (robot frame), from ``start`` to ``depth`` along it, between ``half_width - slack`` and
    ``half_width + slack`` to its left and to its right: the walls of a passage
    ``2 half_width`` wide that runs on behind ``origin``. A ``start`` beyond the depth of
    what may stand at a jamb (a small block) leaves that out."""
    if len(points) == 0:
        return 0, 0
    band, across = passage_band(
        points.xy[supported_mask(points)], origin, direction, half_width, depth, slack, start
    )
    return int(np.count_nonzero(band & (across > 0))), int(np.count_nonzero(band & (across < 0)))


def passage_band(
    xy: FloatArray,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
) -> tuple[npt.NDArray[np.bool_], FloatArray]:
    """Which of the points ``xy`` (robot frame) lie where a passage's walls would (from
    ``start`` to ``depth`` along the line from ``origin`` along ``direction``, between
    ``half_width - slack`` and ``half_width + slack`` beside it), and each point's offset
    across the line (> 0: to its left): ``walls_beside``'s band, for callers that count the
    points their own way."""
    rel = xy - np.asarray(origin, dtype=float)
    u = np.asarray(direction, dtype=float)
    u = u / float(np.hypot(*u))
    along = rel @ u
    across = rel @ np.array([-u[1], u[0]])
    band = (along > start) & (along < depth) & (np.abs(np.abs(across) - half_width) < slack)
    return band, across
