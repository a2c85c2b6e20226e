"""Exits (doors, corridor mouths) in one laser scan, from its wall lines (``lines``).

Exits, after the team's design: a door is where the points leave a wall line and come back
*farther*: the beams through the gap see farther walls or nothing (invalid) until they
rejoin the extrapolated wall line. ``detect_exits`` follows the lines in one direction
(right to left = increasing beam index, or back); from the gap end of each wall line it
looks for the next line that rejoins the extrapolation a door's width away: first a
collinear line whose near end lies on it (a gap in a straight wall), else a line that
crosses it (a corridor flush with a side wall, which runs on past the gap). The gap is an
exit when it is 0.5-1.5 m wide (plus a measuring tolerance), seen at most
``max_incidence`` off its normal, nothing lies in front of the line through the jambs (an
occluding corner) and the wall does not visibly go on inside it (lost beams).

The jambs: where a wall turns a corner into the next line of its cluster (a corridor wall
meeting the jamb), the crossing of the two lines; otherwise half-way between the last wall
point and where the next beam crosses the wall line (the true edge lies uniformly between
the two, so this removes the half-spacing bias). The second jamb is where the points come
back onto the extrapolated line: where the rejoining line reaches it, unless a run of
points on it lies before that, beginning at an edge (a wall stub too short to be a line,
between the jamb and a corner; ``_rejoin_onset``). Where the gap so measured fails (the
wall seems to go on inside it), the first jamb is carried on over a piece of the same wall
that resumes less than a door's width on (a notch, lost beams, a jagged stretch;
``_carried_jamb``) and the gap tested again from there. The search in both directions and
the averaging of coincident results is ``pico_bt.perception.features``.

Frames: the robot frame (x forward, y left), metres and radians, beam order = increasing
angle (right to left).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import (
    ScanPoints,
)
from pico_bt.perception.lines import (
    BoolArray,
    LineBounds,
    LineGeometry,
    LineParams,
    LineSegment,
    ScanLines,
    breakpoint_factors,
    reject_isolated_returns,
    segment_scan,
)

# A ray whose cosine with the wall normal is below this is parallel to the wall: no crossing.
_PARALLEL_COS = 1e-6


@dataclass(frozen=True)
class ExitParams:
    """Exits (doors): gaps between collinear wall lines."""

    lines: LineParams = field(default_factory=LineParams)
    # m, doors and exits are 0.5-1.5 m wide (mission spec) ...
    min_width: float = 0.5
    max_width: float = 1.5
    # m, ... measured with this much error at the jambs (beam spacing + noise at 3 m, 60 deg).
    width_tolerance: float = 0.05
    # rad, the wall on the far side of the gap may turn this much (slightly crooked walls).
    max_angle: float = math.radians(10.0)
    # m, the far jamb must lie this close to the extrapolated wall line to "rejoin" it.
    rejoin_distance: float = 0.1
    # points back on the extrapolated line (within ``band``) next to the far jamb but on no
    # wall line are a piece of the wall (a stub too short for a line) when at least this many:
    # one alone may be where a surface crossing the line (a corridor wall) passes it.
    min_rejoin_points: int = 2
    # m, a point inside the gap this far in front of the wall line is an occluder, not a gap ...
    front_margin: float = 0.05
    # ... when at least this many are (fewer are stray returns next to a jamb).
    min_evidence_points: int = 3
    # m, points in front of the gap that form small free-standing objects (each run of them
    # no longer than this, beams behind the jamb line on both its sides) are a block standing
    # before the exit, not an occluding corner: they do not veto the gap. 0: every one does.
    max_occluder: float = 0.0
    # m, points inside the gap within this band of the wall line continue the wall ...
    band: float = 0.05
    # m, ... unless it is this close to a jamb (a corridor wall meeting the jamb).
    jamb_clearance: float = 0.1
    # m, a piece of the wall that carries the near jamb on past a notch or lost beams
    # (``_carried_jamb``) lies within ``band`` behind the wall line and within this in
    # front of it: a jagged stretch (walls drawn at 0.025 m/px step out by 2-3 pixels).
    # Behind the line only ``band``: what leaves it behind is the gap's own (a corridor
    # wall, the face of a jamb).
    piece_band: float = 0.1
    # carry the near jamb on over a piece of the same wall (``_carried_jamb``) where the exit
    # measured from the wall line's end fails: on for the exits a mission's own behaviours
    # look for (a notch before a flush exit, course rooms 1930 and 2107), off for the doors
    # the room features count, where it made false doors across the chain map's rooms
    # (tests/e2e/test_perception.py)
    carry_jamb: bool = False
    # rad, gaps seen more obliquely than this are refused: beyond it the beams on the wall
    # are over 4 times sparser than face-on and the jamb positions degrade.
    max_incidence: float = math.radians(75.0)
    # m, the next beam's crossing of the wall line, or the corner with the next line, may
    # move a jamb by at most this much from the wall line's end.
    max_jamb_extension: float = 0.1
    # rad, two lines of one cluster meeting at this angle or more make a corner.
    min_corner_angle: float = math.radians(30.0)
    # m, the wall line extrapolated across the gap must be known this well at its far side
    # (its standard error there, from its RMS, points and length): a short glimpse of a wall
    # cannot be extrapolated a door's width. The jamb accuracy target.
    max_extrapolation_error: float = 0.03


class ScanDirection(enum.Enum):
    """The order in which a search follows the beams."""

    RIGHT_TO_LEFT = "right_to_left"  # increasing beam index (beam 0 is on the right)
    LEFT_TO_RIGHT = "left_to_right"


@dataclass(frozen=True, eq=False)
class Exit:
    """A gap 0.5-1.5 m wide between two collinear wall lines, robot frame.

    ``first`` is the jamb where the points leave the reference wall line (in the search
    direction) and ``second`` the jamb where they rejoin its extrapolation.
    """

    first: FloatArray  # (2,), m
    second: FloatArray  # (2,), m
    centre: FloatArray  # (2,), m
    width: float  # m, |second - first|
    normal: FloatArray  # (2,), unit, away from the robot, out through the gap
    incidence: float  # rad, angle between the normal and the line of sight to the centre
    direction: ScanDirection
    lines: tuple[int, int]  # indices into ScanLines.lines: (reference line, rejoining line)
    rejoin_residual: float  # m, distance of the second jamb from the extrapolated reference line
    angle_difference: float  # rad, between the two wall lines
    gap_beams: int  # beams between the two jambs
    far_beams: int  # of them, valid and behind the wall line
    invalid_beams: int  # of them, invalid or isolated returns (no usable point)


def _beam_of(points: ScanPoints, xy: FloatArray) -> float:
    """The (fractional) beam index whose ray passes through ``xy``."""
    return (math.atan2(float(xy[1]), float(xy[0])) - points.angle_min) / points.angle_increment


def line_crossing(a: LineSegment, b: LineSegment) -> FloatArray | None:
    """Where the infinite lines of ``a`` and ``b`` cross, or None if they are parallel."""
    (a0, a1), (b0, b1) = a.normal.tolist(), b.normal.tolist()
    det = a0 * b1 - a1 * b0
    if abs(det) < _PARALLEL_COS:
        return None
    return np.array([(a.offset * b1 - a1 * b.offset) / det, (a0 * b.offset - a.offset * b0) / det])


def _jamb(
    points: ScanPoints,
    lines: tuple[LineSegment, ...],
    i: int,
    at_end: bool,
    params: ExitParams,
    geoms: list[LineGeometry] | None = None,
) -> FloatArray:
    """The edge of line ``i`` toward the gap (its end if ``at_end``, else its start).

    Where the wall turns a corner into the next line of its cluster (a corridor wall meeting
    the jamb), the edge is the corner: the crossing of the two lines. Otherwise the true edge
    lies between the last wall point and where the next beam crosses the wall line, and the
    midpoint of the two removes the half-spacing bias. ``geoms``: the lines' ``LineGeometry``.
    """
    line = lines[i]
    k = i + 1 if at_end else i - 1
    neighbour = 0 <= k < len(lines) and lines[k].cluster == line.cluster
    if geoms is None:
        g = LineGeometry.of(line)
        h = LineGeometry.of(lines[k]) if neighbour else g
    else:
        g, h = geoms[i], geoms[k] if neighbour else geoms[i]
    if at_end:
        ex, ey, ox, oy, beam = g.ex, g.ey, g.dx, g.dy, int(points.index[line.last]) + 1
    else:
        ex, ey, ox, oy, beam = g.sx, g.sy, -g.dx, -g.dy, int(points.index[line.first]) - 1
    if neighbour:
        turn = math.acos(min(1.0, abs(g.dx * h.dx + g.dy * h.dy)))
        det = g.nx * h.ny - g.ny * h.nx  # as in ``line_crossing``
        if turn >= params.min_corner_angle and abs(det) >= _PARALLEL_COS:
            cx = (g.offset * h.ny - g.ny * h.offset) / det
            cy = (g.nx * h.offset - g.offset * h.nx) / det
            if math.hypot(cx - ex, cy - ey) <= params.max_jamb_extension:
                return np.array([cx, cy])
    return np.array(_half_beam_edge(points, g.nx, g.ny, g.offset, ex, ey, ox, oy, beam, params))


def _half_beam_edge(
    points: ScanPoints,
    nx: float,
    ny: float,
    offset: float,
    ex: float,
    ey: float,
    ox: float,
    oy: float,
    beam: int,
    params: ExitParams,
) -> tuple[float, float]:
    """Half-way from the edge ``(ex, ey)`` (the last point on the line ``n . p = offset``,
    projected on it) to where ``beam``, the next beam toward the gap, crosses the line: the
    true edge lies uniformly between the two. The edge itself if the crossing is not within
    ``max_jamb_extension`` beyond it along ``(ox, oy)`` (outward, unit)."""
    a = points.angle_min + points.angle_increment * beam
    ux, uy = math.cos(a), math.sin(a)
    cos = ux * nx + uy * ny
    if cos < _PARALLEL_COS:
        return ex, ey
    t = offset / cos
    ext = (ux * t - ex) * ox + (uy * t - ey) * oy
    if 0.0 < ext <= params.max_jamb_extension:
        half = 0.5 * ext
        return ex + half * ox, ey + half * oy
    return ex, ey


@dataclass(frozen=True)
class _Rejoin:
    """Where the points after a gap come back to the extrapolated reference line."""

    point: FloatArray  # (2,), the second jamb, m
    beam: float  # beam index of the second jamb (the gap's beams lie before it)
    residual: float  # m, distance of the rejoining line's end from the reference line
    angle: float  # rad, between the reference and the rejoining line


def _rejoin(
    points: ScanPoints,
    lines: tuple[LineSegment, ...],
    geoms: list[LineGeometry],
    i: int,
    j: int,
    forward: bool,
    crossing: bool,
    params: ExitParams,
) -> _Rejoin | None:
    """Whether and where line ``j`` rejoins the extrapolation of line ``i`` (``ref``).

    Without ``crossing``: a line at most ``max_angle`` off ``ref`` rejoins at its near end
    (its jamb) if that lies within ``rejoin_distance`` of the extrapolated line (a gap in a
    straight wall). With ``crossing``: a line across ``ref`` rejoins where it crosses the
    extrapolated line, if the crossing lies on what was seen of it (a corridor flush with a
    side wall, which runs on past the gap).
    """
    g, h = geoms[i], geoms[j]
    cos = min(1.0, abs(g.dx * h.dx + g.dy * h.dy))
    collinear = cos >= math.cos(params.max_angle)
    if not crossing:
        if not collinear:
            return None
        nx, ny = (h.sx, h.sy) if forward else (h.ex, h.ey)
        residual = abs(g.nx * nx + g.ny * ny - g.offset)
        if residual > params.rejoin_distance:
            return None
        point = _jamb(points, lines, j, not forward, params, geoms)
        beam = float(points.index[lines[j].first if forward else lines[j].last])
        return _Rejoin(point, beam, residual, math.acos(cos))
    if collinear:
        return None
    det = g.nx * h.ny - g.ny * h.nx
    if abs(det) < _PARALLEL_COS:
        return None
    x = (g.offset * h.ny - g.ny * h.offset) / det
    y = (g.nx * h.offset - g.offset * h.nx) / det
    if h.distance_to_segment(x, y) > params.rejoin_distance:
        return None
    point = np.array([x, y])
    return _Rejoin(point, _beam_of(points, point), 0.0, math.acos(cos))


def _distance(g: LineGeometry, xy: FloatArray, pos: int) -> float:
    """Signed distance of point ``pos`` from the line ``g``, m."""
    x, y = xy[pos].tolist()
    return float(g.nx * x + g.ny * y - g.offset)


def _is_break(points: ScanPoints, a: int, b: int, params: LineParams) -> bool:
    """``break_between`` for one pair of points (positions ``a``, ``b``), in floats."""
    inc = abs(points.angle_increment)
    (xa, ya), (xb, yb) = points.xy[a].tolist(), points.xy[b].tolist()
    dbeam = abs(int(points.index[b]) - int(points.index[a]))
    if dbeam * inc > params.max_missing_angle:
        return True
    factor = breakpoint_factors(inc, params.breakpoint_angle)
    r = min(float(points.ranges[a]), float(points.ranges[b]))
    limit = min(
        r * float(factor[min(dbeam, len(factor) - 1)]) + params.breakpoint_noise, params.max_jump
    )
    dx, dy = xb - xa, yb - ya
    return dx * dx + dy * dy > limit * limit


def _rejoin_onset(
    points: ScanPoints,
    sl: ScanLines,
    bounds: LineBounds,
    i: int,
    g: LineGeometry,
    rejoin: _Rejoin,
    forward: bool,
    params: ExitParams,
) -> _Rejoin:
    """Where the points come back onto the extrapolated reference line ``g`` (line ``i``):
    the first point, toward the gap, of the run of points on it (within ``band``) that ends
    at the rejoin point, if the run begins at an edge.

    A short piece of wall between the gap and the next fitted line (a wall stub between the
    jamb and a corner, too short to be a line itself, or absorbed into the end of the next
    wall's line) lies on the extrapolated line: the second jamb is where it begins, not
    where the next line meets the extrapolation. The points are walked from the rejoin point
    toward the gap (isolated returns skipped) to the first point off the line. The run must
    hold ``min_rejoin_points`` and that point must lie across a breakpoint (``LineParams``)
    from it: the piece of wall ends at an edge. A surface that leaves the line without one
    (the next wall crossing it, a corridor wall, the face of a jamb) only passes through the
    band, and ``rejoin`` stands; so it does if the walk reaches the reference line (the wall
    goes on). The run's first point, projected on the run's line (parallel to the
    reference, at the run's mean offset from it) and moved half-way to where the next beam
    toward the gap crosses that line (as in ``_jamb``), is the jamb; the rejoin residual is
    the run's mean offset.
    """
    index = points.index
    n = len(index)
    if forward:  # the gap lies at lower beam indices
        pos, step = int(index.searchsorted(rejoin.beam, side="left")) - 1, -1
        ref_edge = bounds.lasts[i]
    else:
        pos, step = int(index.searchsorted(rejoin.beam, side="right")), 1
        ref_edge = bounds.firsts[i]
    xy, inliers, band = points.xy, sl.inliers, params.band
    onset, total, count = -1, 0.0, 0
    off = False  # the walk met a point off the line
    while not off and 0 <= pos < n and pos != ref_edge:
        k, edge = bounds.locate(pos, forward)
        if k >= 0:  # a fitted line: its points lie on a straight line, without breakpoints
            d, d_edge = _distance(g, xy, pos), _distance(g, xy, edge)
            if abs(d) > band:
                break
            if abs(d_edge) > band or k == i:
                return rejoin  # it leaves the line smoothly, or is the reference itself
            onset, total, count = edge, total + d + d_edge, count + 2
            pos = edge + step
            continue
        while pos != edge:  # points on no line, up to the next line or the scan's end
            if inliers[pos]:
                d = _distance(g, xy, pos)
                if abs(d) > band:
                    off = True
                    break
                onset, total, count = pos, total + d, count + 1
            pos += step
    if not off and not (0 <= pos < n and pos != ref_edge):
        return rejoin  # the scan's end, or the reference line: the wall goes on
    if count < params.min_rejoin_points or not _is_break(points, onset, pos, params.lines):
        return rejoin
    # the run's own line: parallel to the reference, at the run's mean offset (a crooked
    # wall's next piece may lie a few centimetres off the extrapolated line)
    shift = total / count
    px, py = xy[onset].tolist()
    d = g.nx * px + g.ny * py - g.offset - shift
    ex, ey = px - d * g.nx, py - d * g.ny  # the first point, projected on that line
    ox, oy = (-g.dx, -g.dy) if forward else (g.dx, g.dy)  # toward the gap
    rx, ry = rejoin.point.tolist()
    if (rx - ex) * ox + (ry - ey) * oy >= 0.0:
        return rejoin  # not before the rejoin point: nothing to move
    beam = int(index[onset])
    offset = g.offset + shift
    point = _half_beam_edge(points, g.nx, g.ny, offset, ex, ey, ox, oy, beam + step, params)
    return _Rejoin(np.array(point), float(beam), abs(shift), rejoin.angle)


def _gap_evidence(
    points: ScanPoints,
    inliers: BoolArray,
    first: FloatArray,
    second: FloatArray,
    beams: tuple[float, float],
    params: ExitParams,
) -> tuple[int, int, int] | None:
    """(gap beams, far beams, invalid beams) of the gap, or None if it is not an opening.

    The usable points seen between the jambs must not lie in front of the line through the
    jambs (an occluder) nor on it away from the jambs (the wall goes on: not an opening).
    The line through the jambs rather than the wall line: in a crooked wall the far jamb may
    lie a few centimetres off the extrapolated wall, and so may what is seen next to it.
    """
    lo, hi = min(beams), max(beams)
    i0 = int(np.searchsorted(points.index, lo, side="right"))
    i1 = int(np.searchsorted(points.index, hi, side="left"))
    idx = np.arange(i0, i1)
    usable = idx[inliers[idx]]
    gap_beams = max(int(math.ceil(hi)) - int(math.floor(lo)) - 1, 0)
    if len(usable) == 0:
        return gap_beams, 0, gap_beams
    pts = points.xy[usable]
    width = float(np.hypot(*(second - first)))
    along = (second - first) / width
    normal = np.array([along[1], -along[0]])
    if float(normal @ first) < 0.0:
        normal = -normal  # away from the robot
    sd = (pts - first) @ normal
    front = sd < -params.front_margin
    if params.max_occluder > 0.0 and front.any():
        front &= ~_small_objects(pts, front, params.max_occluder)
    if np.count_nonzero(front) >= params.min_evidence_points:
        return None  # something in front of the wall inside the gap: an occluder
    on_wall = np.abs(sd) <= params.band
    if on_wall.any():
        t = (pts[on_wall] - first) @ along
        inside = (t > params.jamb_clearance) & (t < width - params.jamb_clearance)
        if np.count_nonzero(inside) >= params.min_evidence_points:
            return None  # the wall continues inside the gap: not an opening
    far = int(np.count_nonzero(sd > params.band))
    return gap_beams, far, gap_beams - len(usable)


# m: consecutive points of one object in front of a gap lie closer than this to each other
_OBJECT_STEP = 0.1


def _small_objects(pts: FloatArray, front: BoolArray, longest: float) -> BoolArray:
    """Which of the ``front`` points belong to runs (consecutive in beam order, each step
    under ``_OBJECT_STEP``) no longer than ``longest`` with a point behind the line on both
    sides: small objects standing free in front of the gap."""
    out = np.zeros(len(pts), dtype=bool)
    k = front.nonzero()[0]
    if len(k) == 0:
        return out
    cut = (np.diff(k) > 1) | (np.hypot(*np.diff(pts[k], axis=0).T) > _OBJECT_STEP)
    runs = np.split(k, cut.nonzero()[0] + 1)
    for run in runs:
        lo, hi = int(run[0]), int(run[-1])
        if lo == 0 or hi == len(pts) - 1 or front[lo - 1] or front[hi + 1]:
            continue  # runs on into the gap's edge: attached to a jamb, an occluding corner
        if float(np.hypot(*(pts[hi] - pts[lo]))) <= longest:
            out[run] = True
    return out


def _exit_from(
    points: ScanPoints,
    sl: ScanLines,
    i: int,
    j: int,
    first: FloatArray,
    rejoin: _Rejoin,
    direction: ScanDirection,
    params: ExitParams,
    near_beam: float | None = None,
) -> Exit | None:
    """The exit from line ``i``'s jamb ``first`` to the rejoin point on line ``j``, if any.

    ``near_beam``: the beam of the last wall point before the gap, if not line ``i``'s end
    (a jamb carried on over a piece of the same wall, ``_carried_jamb``)."""
    ref = sl.lines[i]
    second = rejoin.point
    width = float(np.hypot(*(second - first)))
    tol = params.width_tolerance
    if not params.min_width - tol <= width <= params.max_width + tol:
        return None
    centre = 0.5 * (first + second)
    dist = float(np.hypot(*centre))
    if dist <= 0.0:
        return None
    incidence = math.acos(min(1.0, float(centre @ ref.normal) / dist))
    if incidence > params.max_incidence:
        return None
    if near_beam is None:
        edge = ref.last if direction is ScanDirection.RIGHT_TO_LEFT else ref.first
        near_beam = float(points.index[edge])
    beams = (near_beam, rejoin.beam)
    evidence = _gap_evidence(points, sl.inliers, first, second, beams, params)
    if evidence is None:
        return None
    gap_beams, far, invalid = evidence
    return Exit(
        first=first,
        second=second,
        centre=centre,
        width=width,
        normal=ref.normal.copy(),
        incidence=incidence,
        direction=direction,
        lines=(i, j),
        rejoin_residual=rejoin.residual,
        angle_difference=rejoin.angle,
        gap_beams=gap_beams,
        far_beams=far,
        invalid_beams=invalid,
    )


def _carried_jamb(
    points: ScanPoints,
    sl: ScanLines,
    i: int,
    g: LineGeometry,
    first: FloatArray,
    rejoin: _Rejoin,
    forward: bool,
    params: ExitParams,
) -> tuple[FloatArray, float] | None:
    """The near jamb carried on from line ``i``'s jamb ``first`` over the pieces of the same
    wall that follow it toward the gap, and the beam of the last of their points; None if
    fewer than ``min_rejoin_points`` points carry it.

    A wall's last stretch before an exit may break away from its line: a notch or lost
    beams leave a short collinear piece of its own (a line, or points too few or too jagged
    for one) that the gap test would see as the wall going on inside the gap. The points
    between the jamb and the rejoin point are walked toward the gap: a point on the
    extrapolated line ``g`` (within ``band`` behind it, ``piece_band`` in front) more than
    ``jamb_clearance`` beyond the jamb (nearer, it is the jamb's own corner, which the gap
    test passes too) and less than a door's width (``min_width - width_tolerance``) beyond
    the last one carries the jamb on to it; points behind the line (the notch, the gap) are
    passed; the walk ends at a point in front of the line (a corner,
    an occluder: the gap test's to judge) or at the first on the line a door's width on (the
    far side). The jamb is the farthest point carried, projected on ``g`` (the long reference
    line's geometry extends the wall) and moved half-way to the next beam's crossing (as in
    ``_jamb``); the gap's beams begin after the last point carried in beam order.
    """
    index, ref = points.index, sl.lines[i]
    if forward:  # the gap lies at higher beam indices
        stop = int(index.searchsorted(rejoin.beam, side="left"))
        pos = np.arange(ref.last + 1, stop)
    else:
        stop = int(index.searchsorted(rejoin.beam, side="right"))
        pos = np.arange(ref.first - 1, stop - 1, -1)
    pos = pos[sl.inliers[pos]]
    if len(pos) < params.min_rejoin_points:
        return None
    xy = points.xy[pos]
    ox, oy = (g.dx, g.dy) if forward else (-g.dx, -g.dy)  # outward, toward the gap
    fx, fy = first.tolist()
    along = ((xy[:, 0] - fx) * ox + (xy[:, 1] - fy) * oy).tolist()
    behind = (xy[:, 0] * g.nx + xy[:, 1] * g.ny - g.offset) * math.copysign(1.0, g.offset)
    shortest = params.min_width - params.width_tolerance
    last, farthest, final, count = 0.0, -1, -1, 0
    for k, d in enumerate(behind.tolist()):
        if d < -params.piece_band:
            break  # in front of the wall line
        if d > params.band:
            continue  # behind it: a notch, or the gap
        if along[k] <= params.jamb_clearance:
            continue  # at the jamb: its corner (a corridor wall meeting it), not a piece
        if along[k] - last >= shortest:
            break  # the wall resumes a door's width on: the far side
        if along[k] > last:
            last, farthest = along[k], k
        final, count = k, count + 1
    if count < params.min_rejoin_points or farthest < 0:
        return None
    px, py = xy[farthest].tolist()
    d = g.nx * px + g.ny * py - g.offset
    ex, ey = px - d * g.nx, py - d * g.ny  # on the reference line
    beam = int(index[pos[farthest]]) + (1 if forward else -1)
    point = _half_beam_edge(points, g.nx, g.ny, g.offset, ex, ey, ox, oy, beam, params)
    # the gap's beams begin after the last point carried (in beam order)
    return np.array(point), float(index[pos[final]])


def _exit_past_piece(
    points: ScanPoints,
    sl: ScanLines,
    i: int,
    j: int,
    g: LineGeometry,
    first: FloatArray,
    rejoin: _Rejoin,
    direction: ScanDirection,
    params: ExitParams,
) -> Exit | None:
    """The exit from the near jamb carried on past a piece of the same wall
    (``_carried_jamb``) to the rejoin point on line ``j``, if any."""
    forward = direction is ScanDirection.RIGHT_TO_LEFT
    carried = _carried_jamb(points, sl, i, g, first, rejoin, forward, params)
    if carried is None:
        return None
    near, beam = carried
    return _exit_from(points, sl, i, j, near, rejoin, direction, params, beam)


def detect_exits(
    points: ScanPoints,
    params: ExitParams = ExitParams(),
    lines: tuple[LineSegment, ...] | ScanLines | None = None,
    direction: ScanDirection = ScanDirection.RIGHT_TO_LEFT,
) -> tuple[Exit, ...]:
    """Exits of one scan, following the wall lines in ``direction`` (module docstring).

    ``lines`` is ``segment_scan(points, params.lines)`` (or its ``.lines``, or
    ``fit_lines(points, params.lines)``); pass it if already computed. From the gap end of
    each line, the next lines in ``direction`` are tried until one rejoins its extrapolation
    at least a door's width away (``_rejoin``); the gap up to there is then tested and the
    search from that line ends. ``Exit.lines`` index into these lines.
    """
    if lines is None:
        sl = segment_scan(points, params.lines)
    elif isinstance(lines, ScanLines):
        sl = lines
    else:
        sl = ScanLines(tuple(lines), reject_isolated_returns(points, params.lines))
    n = len(sl.lines)
    forward = direction is ScanDirection.RIGHT_TO_LEFT
    shortest = params.min_width - params.width_tolerance
    longest = params.max_width + params.width_tolerance
    search = sl._search
    geoms, slope_error, bounds = search.geoms, search.slope_errors, search.bounds
    found: list[Exit] = []
    for i in range(n):
        g = geoms[i]
        ox, oy = (g.dx, g.dy) if forward else (-g.dx, -g.dy)  # outward, toward the gap
        first: FloatArray | None = None  # the jamb, found when a candidate needs it
        # a collinear wall first (the jamb is seen), else a wall across the extrapolated line
        for crossing in (False, True):
            ex = None
            for j in range(i + 1, n) if forward else range(i - 1, -1, -1):
                rejoin = _rejoin(points, sl.lines, geoms, i, j, forward, crossing, params)
                if rejoin is None:
                    continue
                if first is None:
                    first = _jamb(points, sl.lines, i, forward, params, geoms)
                fx, fy = first.tolist()
                px, py = rejoin.point.tolist()
                along = (px - fx) * ox + (py - fy) * oy
                if along < shortest:
                    continue  # a corner at the jamb, or the wall resuming after lost beams
                # the onset only moves the rejoin point toward the gap: if it comes back less
                # than a door's width from the jamb, the wall goes on, and there is no exit
                rejoin = _rejoin_onset(points, sl, bounds, i, g, rejoin, forward, params)
                px, py = rejoin.point.tolist()
                along = (px - fx) * ox + (py - fy) * oy
                if along >= shortest and along * slope_error[i] <= params.max_extrapolation_error:
                    if along <= longest:
                        ex = _exit_from(points, sl, i, j, first, rejoin, direction, params)
                    if ex is None and params.carry_jamb:  # the wall may go on past the jamb
                        ex = _exit_past_piece(points, sl, i, j, g, first, rejoin, direction, params)
                break
            if ex is not None:
                found.append(ex)
                break
    if not forward:
        found.reverse()
    return tuple(found)
