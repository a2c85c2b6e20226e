"""Detection on one laser scan: wall lines, exits (doors), the furthest and closest points.

Pure numpy functions of a ``ScanPoints`` (``pico_bt.core.scan``) and a frozen parameters object.

Wall lines: **split-and-merge** (Pavlidis & Horowitz, "Segmentation of plane curves", IEEE
Trans. Computers 23(8), 1974), in the form compared by Nguyen, Martinelli, Tomatis &
Siegwart, "A comparison of line extraction algorithms using 2D laser rangefinder for indoor
mobile robotics" (IROS 2005), which found it the fastest of the accurate methods:

1. ``reject_isolated_returns``: drop stray returns (dust, reflections), so a spurious
   return does not cut a wall in two: a run of fewer than ``min_cluster_points`` beams cut
   off on both sides that is closer than the points either side of it, or whose neighbours
   would join without it (two passes, for two stray beams in a row).
2. ``split_into_clusters``: cut the beam sequence where consecutive points are farther apart
   than the *adaptive breakpoint* distance of Borges & Aldon ("Line extraction in 2D range
   images for mobile robotics", J. Intelligent & Robotic Systems 40, 2004):
   ``r sin(dphi) / sin(lambda - dphi) + noise``, capped at ``max_jump``, or where beams are
   missing over more than ``max_missing_angle``.
3. ``split_cluster``: fit a line to a run of points by total least squares; if a point lies
   farther than ``split_distance`` from it, split the run at the point off the line that is
   farthest from the chord (the iterative end-point rule, which finds the corner of an L
   where the fitted line would not, while the fitted line keeps a short tail of another
   surface at a run's end from misleading the chord) and recurse.
4. ``merge_collinear``: join neighbouring runs of a cluster whose common fit has no point
   farther than ``split_distance``.
5. ``refine_breakpoints``: move the boundary between two neighbouring runs to the point that
   minimises the squared residuals of both lines (the split point is only the chord's
   farthest point, which noise can move by a beam or two).
6. ``fit_segment``: refit every run by total least squares (orthogonal regression: the
   line through the centroid along the principal axis of the scatter matrix, closed form as
   in Arras & Siegwart, "Feature extraction and scene interpretation for map-based navigation
   and map building", SPIE 1997) and keep it if it has ``min_points`` and ``min_length``.
   All fits come in O(1) from prefix sums of x, y, x^2, y^2 and xy.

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
between the jamb and a corner; ``_rejoin_onset``). The search in both directions and the
averaging of coincident results is ``pico_bt.perception.features``.

The furthest point is the farthest of at least ``min_beams`` consecutive valid beams whose
ranges agree (the team's rule: at least 5 consecutive consistent beams). The closest point
(collision avoidance) is ``pico_bt.core.scan.closest_point``, re-exported here.

Frames: the robot frame (x forward, y left), metres and radians, beam order = increasing
angle (right to left).
"""

from __future__ import annotations

import bisect
import enum
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import (
    ClosestPoint,
    ClosestPointParams,
    IntArray,
    ScanPoints,
    closest_point,
)

BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "ClosestPoint",
    "ClosestPointParams",
    "Exit",
    "ExitParams",
    "FurthestPoint",
    "FurthestPointParams",
    "LineParams",
    "LineSegment",
    "ScanDirection",
    "ScanLines",
    "closest_point",
    "detect_exits",
    "fit_lines",
    "fit_segment",
    "furthest_point",
    "line_crossing",
    "reject_isolated_returns",
    "segment_scan",
    "split_into_clusters",
]

# Below this squared chord length (m^2) a chord has no direction; distances are measured to its start.
_DEGENERATE_CHORD2 = 1e-12
# Two passes of the run-by-run test: dropping one stray beam can expose its neighbour.
_ISOLATION_PASSES = 2
# A ray whose cosine with the wall normal is below this is parallel to the wall: no crossing.
_PARALLEL_COS = 1e-6


# --- parameters ---------------------------------------------------------------------------


@dataclass(frozen=True)
class LineParams:
    """Split-and-merge line extraction."""

    # A run of fewer beams than this, cut off on both sides, is a spurious return, not an object.
    min_cluster_points: int = 3
    # rad, worst beam-to-wall angle still one surface (Borges & Aldon's lambda): walls seen at up
    # to 80 degrees off their normal stay in one piece.
    breakpoint_angle: float = math.radians(10.0)
    # m, range noise allowance between two neighbours: twice PICO's +-0.01 m plus margin.
    breakpoint_noise: float = 0.03
    # m, a jump this long always separates objects: a doorway is at least 0.5 m wide.
    max_jump: float = 0.3
    # rad, beams missing over more than this (12 invalid PICO beams in a row) leave the gap
    # unknown: cut there.
    max_missing_angle: float = 0.05
    # m, a point farther than this from the fitted line splits it: four times PICO's noise
    # half-width, so noise never splits a straight wall but a 90 degree corner always does.
    split_distance: float = 0.04
    # points either side of a split that may move to the neighbouring line when refining.
    refine_window: int = 5
    # a wall line has at least this many points: fewer is a glimpse, not a wall.
    min_points: int = 6
    # m, and is at least this long.
    min_length: float = 0.1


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
    # m, points inside the gap within this band of the wall line continue the wall ...
    band: float = 0.05
    # m, ... unless it is this close to a jamb (a corridor wall meeting the jamb).
    jamb_clearance: float = 0.1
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


@dataclass(frozen=True)
class FurthestPointParams:
    # the team's rule: at least 5 consecutive valid beams ...
    min_beams: int = 5
    # m, ... whose ranges lie within this of each other (one surface, not a stray beam).
    range_tolerance: float = 0.1


# --- results ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LineSegment:
    """A wall line fitted to a run of scan points, robot frame."""

    start: FloatArray  # (2,), m: first point projected on the line
    end: FloatArray  # (2,), m: last point projected on the line
    first: int  # index into ScanPoints of the first point
    last: int  # index into ScanPoints of the last point (inclusive)
    n: int  # points used in the fit (isolated returns inside the run excluded)
    rms: float  # m, RMS orthogonal distance of the points to the line
    direction: FloatArray  # (2,), unit, from start to end (beam order)
    normal: FloatArray  # (2,), unit, pointing away from the robot
    offset: float  # m, distance from the robot to the infinite line (normal . p = offset)
    length: float  # m, |end - start|
    cluster: int  # breakpoint cluster: lines of one cluster follow each other without a jump

    def signed_distance(self, xy: FloatArray) -> FloatArray:
        """Distance of points (N, 2) to the line, positive behind it (away from the robot), m."""
        return np.asarray(xy @ self.normal - self.offset)

    def along(self, xy: FloatArray) -> FloatArray:
        """Position of points (N, 2) along the line from ``start``, m."""
        return np.asarray((xy - self.start) @ self.direction)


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


@dataclass(frozen=True)
class FurthestPoint:
    xy: FloatArray  # (2,), robot frame, m
    distance: float  # m, range of the window's centre beam
    bearing: float  # rad, robot frame
    index: int  # position in ScanPoints of the window's centre beam
    window_min: float  # m, the shortest range of the consistent window


# --- line extraction ----------------------------------------------------------------------


@functools.lru_cache(maxsize=8)
def _breakpoint_factors(increment: float, lam: float) -> FloatArray:
    """Borges & Aldon's sin(dphi) / sin(lambda - dphi) for dphi = 0, 1, 2... beams.

    The last entry (inf) stands for every gap of lambda or more, where only ``max_jump``
    applies. Cached: it depends only on the laser's increment and the parameter.
    """
    if increment <= 0.0:
        return np.full(1, np.inf)  # no beam geometry: only max_jump applies
    k_max = max(int(math.ceil(lam / increment)), 1)
    dphi = np.arange(k_max + 1) * increment
    factor = np.full(k_max + 2, np.inf)
    below = dphi < lam
    factor[: k_max + 1][below] = np.sin(dphi[below]) / np.sin(lam - dphi[below])
    factor.flags.writeable = False
    return factor


def _break_between(
    xy_a: FloatArray,
    xy_b: FloatArray,
    r_a: FloatArray,
    r_b: FloatArray,
    dbeam: IntArray,
    increment: float,
    params: LineParams,
) -> BoolArray:
    """Whether point pairs (a, b), ``dbeam`` beams apart, lie on different surfaces."""
    inc = abs(increment)
    d = xy_b - xy_a
    step2 = d[:, 0] * d[:, 0]
    step2 += d[:, 1] * d[:, 1]
    factor = _breakpoint_factors(inc, params.breakpoint_angle)
    limit = np.minimum(r_a, r_b)
    limit *= factor[np.minimum(dbeam, len(factor) - 1)]
    limit += params.breakpoint_noise
    np.minimum(limit, params.max_jump, out=limit)
    limit *= limit
    out = step2 > limit
    out |= dbeam * inc > params.max_missing_angle
    return out


def _breaks(
    xy: FloatArray, ranges: FloatArray, beam: IntArray, increment: float, params: LineParams
) -> BoolArray:
    """``out[i]`` is True when points ``i`` and ``i + 1`` belong to different clusters."""
    if len(xy) < 2:
        return np.zeros(0, dtype=bool)
    return _break_between(
        xy[:-1], xy[1:], ranges[:-1], ranges[1:], np.diff(beam), increment, params
    )


@dataclass(frozen=True, eq=False)
class _Runs:
    """The kept points cut at breakpoints: ``kept[starts[i]..ends[i]]`` is run ``i``."""

    kept: IntArray  # ScanPoints indices of the kept points
    starts: IntArray
    ends: IntArray  # inclusive

    @property
    def sizes(self) -> IntArray:
        return np.asarray(self.ends - self.starts + 1)


def _runs(kept: IntArray, brk: BoolArray) -> _Runs:
    """The kept points (ScanPoints indices) cut where ``brk`` (between neighbours) is set."""
    if len(kept) == 0:
        z = np.zeros(0, dtype=np.int64)
        return _Runs(kept, z, z)
    cut = np.flatnonzero(brk)
    starts = np.empty(len(cut) + 1, dtype=np.int64)
    starts[0] = 0
    np.add(cut, 1, out=starts[1:])
    ends = np.empty(len(cut) + 1, dtype=np.int64)
    ends[:-1] = cut
    ends[-1] = len(kept) - 1
    return _Runs(kept, starts, ends)


def _rebreak(
    points: ScanPoints, kept: IntArray, survivors: IntArray, brk: BoolArray, params: LineParams
) -> BoolArray:
    """``_breaks`` of the kept points after some were dropped, from ``brk`` before: the
    ``survivors`` (positions in the old kept sequence) that were neighbours keep theirs."""
    if len(kept) < 2:
        return np.zeros(0, dtype=bool)
    adjacent = np.diff(survivors) == 1
    out = np.empty(len(kept) - 1, dtype=bool)
    out[adjacent] = brk[survivors[:-1][adjacent]]
    bridged = np.flatnonzero(~adjacent)  # pairs that had dropped points between them
    a, b = kept[bridged], kept[bridged + 1]
    out[bridged] = _break_between(
        points.xy[a],
        points.xy[b],
        points.ranges[a],
        points.ranges[b],
        points.index[b] - points.index[a],
        points.angle_increment,
        params,
    )
    return out


def _stray_runs(points: ScanPoints, runs: _Runs, params: LineParams) -> BoolArray:
    """Which runs are stray returns (one vectorised pass).

    A run of fewer than ``min_cluster_points`` points, cut off on both sides, is a stray
    return when it is closer than the points on both sides of it (a spurious short return:
    dust, a reflection) or when those points lie on one surface (they would join without it).
    A short run at either end of the scan is too short to be anything.
    """
    small = runs.sizes < params.min_cluster_points
    if not small.any():
        return small
    inner = small.copy()
    inner[0] = inner[-1] = False  # the end runs have no neighbour on one side
    idx = runs.kept
    before, after = idx[runs.starts[inner] - 1], idx[runs.ends[inner] + 1]
    r = points.ranges
    run_far = np.maximum.reduceat(r[idx], runs.starts)[inner]  # farthest point of each run
    closer = run_far < np.minimum(r[before], r[after])
    joins = ~_break_between(
        points.xy[before],
        points.xy[after],
        r[before],
        r[after],
        points.index[after] - points.index[before],
        points.angle_increment,
        params,
    )
    stray = small.copy()  # short end runs: stray
    stray[inner] = closer | joins
    return stray


def _clusters(points: ScanPoints, params: LineParams) -> tuple[BoolArray, _Runs]:
    """The inlier mask and the clusters of the inliers (steps 1 and 2)."""
    keep = np.ones(len(points), dtype=bool)
    kept = np.arange(len(points))
    brk = _breaks(points.xy, points.ranges, points.index, points.angle_increment, params)
    runs = _runs(kept, brk)
    for _ in range(_ISOLATION_PASSES):
        stray = _stray_runs(points, runs, params)
        if not stray.any():
            break
        drop = np.repeat(stray, runs.sizes)  # over the kept points
        keep[kept[drop]] = False
        survivors = np.flatnonzero(~drop)
        kept = kept[survivors]
        brk = _rebreak(points, kept, survivors, brk, params)
        runs = _runs(kept, brk)
    return keep, runs


def reject_isolated_returns(points: ScanPoints, params: LineParams = LineParams()) -> BoolArray:
    """Mask of the points that are not isolated returns (module docstring, step 1).

    Two passes: the second of two stray beams in a row is only isolated once the first is
    gone (and a stray beam next to a jamb is removed without taking the jamb with it).
    """
    return _clusters(points, params)[0]


def split_into_clusters(points: ScanPoints, params: LineParams = LineParams()) -> list[IntArray]:
    """The inliers cut into clusters at breakpoints: a list of ScanPoints index arrays."""
    _, runs = _clusters(points, params)
    return _cluster_list(runs)


def _cluster_list(runs: _Runs) -> list[IntArray]:
    k = runs.kept
    return [k[s : e + 1] for s, e in zip(runs.starts.tolist(), runs.ends.tolist(), strict=True)]


class _Moments:
    """Prefix sums of x, y, x^2, y^2, xy: the TLS fit of any run in O(1).

    ``cols`` are the five columns of ``xy`` (``_moment_columns``), if already computed (for
    a run of a larger array: one pass over the scan's points).
    """

    __slots__ = ("_fits", "c")

    def __init__(self, xy: FloatArray, cols: FloatArray | None = None) -> None:
        if cols is None:
            cols = _moment_columns(xy)
        c = np.empty((len(cols) + 1, 5))
        c[0] = 0.0
        np.cumsum(cols, axis=0, out=c[1:])
        self.c = c
        # the steps fit the same runs again (a split's leaf is merged, refined and kept)
        self._fits: dict[tuple[int, int], tuple[float, float, float, float, float]] = {}

    def fit_floats(self, s: int, e: int) -> tuple[float, float, float, float, float]:
        """``fit`` as floats: centroid x, y, unit normal x, y, mean squared residual."""
        fit = self._fits.get((s, e))
        if fit is None:
            fit = self._fits[s, e] = self._fit(s, e)
        return fit

    def _fit(self, s: int, e: int) -> tuple[float, float, float, float, float]:
        n = e - s + 1
        hi, lo = self.c[e + 1].tolist(), self.c[s].tolist()
        sx, sy = (hi[0] - lo[0]) / n, (hi[1] - lo[1]) / n
        cxx = (hi[2] - lo[2]) / n - sx * sx
        cyy = (hi[3] - lo[3]) / n - sy * sy
        cxy = (hi[4] - lo[4]) / n - sx * sy
        theta = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)  # direction of the principal axis
        half = 0.5 * (cxx + cyy)
        lam_min = half - math.hypot(0.5 * (cxx - cyy), cxy)
        return sx, sy, -math.sin(theta), math.cos(theta), max(lam_min, 0.0)

    def fit(self, s: int, e: int) -> tuple[FloatArray, FloatArray, float]:
        """Centroid, unit normal and mean squared residual of the TLS line of points s..e."""
        sx, sy, nx, ny, ms = self.fit_floats(s, e)
        return np.array([sx, sy]), np.array([nx, ny]), ms


def _moment_columns(xy: FloatArray) -> FloatArray:
    """x, y, x^2, y^2, xy of points (N, 2), as (N, 5)."""
    x, y = xy[:, 0], xy[:, 1]
    cols = np.empty((len(xy), 5))
    cols[:, :2] = xy
    np.multiply(x, x, out=cols[:, 2])
    np.multiply(y, y, out=cols[:, 3])
    np.multiply(x, y, out=cols[:, 4])
    return cols


def _distances_to(xy: FloatArray, centroid: FloatArray, normal: FloatArray) -> FloatArray:
    d = (xy - centroid) @ normal
    return np.asarray(np.abs(d, out=d))


def split_cluster(
    xy: FloatArray, mom: _Moments, s: int, e: int, params: LineParams
) -> list[tuple[int, int]]:
    """Runs (inclusive positions into ``xy``) from recursively splitting ``s..e`` (step 3)."""
    out: list[tuple[int, int]] = []
    stack = [(s, e)]
    limit = params.split_distance
    while stack:
        a, b = stack.pop()
        if b - a + 1 < 3:
            out.append((a, b))
            continue
        cx, cy, nx, ny, ms = mom.fit_floats(a, b)
        seg = xy[a : b + 1]
        # the largest residual is at least the RMS: a poor fit splits without a point check
        if ms <= limit * limit:
            dist = _distances_to(seg, np.array([cx, cy]), np.array([nx, ny]))
            if dist.max() <= limit:
                out.append((a, b))
                continue
            off_line = dist > limit
        else:
            off_line = _distances_to(seg, np.array([cx, cy]), np.array([nx, ny])) > limit
            if not off_line.any():  # (only if rounding put the RMS above every residual)
                out.append((a, b))
                continue
        # split at the point off the fitted line that is farthest from the chord: the corner of
        # an L (where the fitted line is ambiguous), or the last point of a short tail of
        # another surface at a run's end (where the chord, anchored on the tail, is misleading)
        first = seg[0]
        chord = seg[-1] - first
        rel = seg - first
        len2 = float(chord @ chord)
        if len2 > _DEGENERATE_CHORD2:
            dev = np.abs(rel[:, 0] * chord[1] - rel[:, 1] * chord[0])
        else:
            dev = np.hypot(rel[:, 0], rel[:, 1])
        dev[~off_line] = -1.0
        k = a + int(np.argmax(dev))
        if k >= b:  # only the last point is off the line: peel it off
            k = b - 1
        # the right half first on the stack so runs pop out in beam order
        stack.append((k + 1, b))
        stack.append((a, k))
    return out


def merge_collinear(
    xy: FloatArray, mom: _Moments, runs: list[tuple[int, int]], params: LineParams
) -> list[tuple[int, int]]:
    """Join neighbouring runs whose common TLS line fits all their points (step 4)."""
    runs = list(runs)
    limit = params.split_distance
    limit2 = limit * limit
    fits: dict[tuple[int, int], bool] = {}  # (a, b): whether the fit of a..b fits all points
    merged = True
    while merged and len(runs) > 1:
        merged = False
        best_i, best_ms = -1, math.inf
        for i in range(len(runs) - 1):
            a, b = runs[i][0], runs[i + 1][1]
            cx, cy, nx, ny, ms = mom.fit_floats(a, b)
            # the largest residual is at least the RMS: a poor fit needs no point check
            if ms >= best_ms or ms > limit2:
                continue
            ok = fits.get((a, b))
            if ok is None:
                dist = _distances_to(xy[a : b + 1], np.array([cx, cy]), np.array([nx, ny]))
                ok = fits[a, b] = bool(dist.max() <= limit)
            if ok:
                best_i, best_ms = i, ms
        if best_i >= 0:
            runs[best_i : best_i + 2] = [(runs[best_i][0], runs[best_i + 1][1])]
            merged = True
    return runs


def refine_breakpoints(
    xy: FloatArray, mom: _Moments, runs: list[tuple[int, int]], params: LineParams
) -> list[tuple[int, int]]:
    """Move each boundary between neighbouring runs to where both lines fit best (step 5)."""
    runs = list(runs)
    w = params.refine_window
    for i in range(len(runs) - 1):
        (s1, e1), (s2, e2) = runs[i], runs[i + 1]
        if e1 - s1 + 1 < 3 or e2 - s2 + 1 < 3:
            continue
        lo = max(s1 + 2, e1 - w + 1)  # keep at least two points on each side
        hi = min(e2 - 2, s2 + w - 1)
        if hi < lo:
            continue
        c1, n1, _ = mom.fit(s1, e1)
        c2, n2, _ = mom.fit(s2, e2)
        pts = xy[lo : hi + 1]
        d1 = (pts - c1) @ n1
        d2 = (pts - c2) @ n2
        d1 *= d1
        d2 *= d2
        # boundary j: points lo..lo+j-1 to line 1, the rest to line 2, j = 0..len
        m = len(pts)
        cost = np.zeros(m + 1)
        np.cumsum(d1, out=cost[1:])
        tail = np.zeros(m + 1)
        np.cumsum(d2[::-1], out=tail[m - 1 :: -1])
        cost += tail
        k = lo + int(np.argmin(cost))  # first point of run 2
        runs[i] = (s1, k - 1)
        runs[i + 1] = (k, e2)
    return runs


def _fit_run(
    xy: FloatArray, mom: _Moments, s: int, e: int
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """TLS line of ``xy[s..e]``: its ends projected on it, its normal away from the robot, RMS."""
    c, nrm, ms = mom.fit(s, e)
    if float(c @ nrm) < 0.0:
        nrm = -nrm
    d = np.array([nrm[1], -nrm[0]])
    start = c + float((xy[s] - c) @ d) * d
    end = c + float((xy[e] - c) @ d) * d
    return start, end, nrm, math.sqrt(ms)


def fit_segment(xy: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """TLS line of points (N >= 2, in order): (start, end) projected on it, unit normal
    pointing away from the robot (the origin), RMS orthogonal residual (m)."""
    return _fit_run(xy, _Moments(xy), 0, len(xy) - 1)


@dataclass(frozen=True, eq=False)
class ScanLines:
    """The wall lines of a scan and the points used to find them (isolated returns dropped)."""

    lines: tuple[LineSegment, ...]
    inliers: BoolArray  # (N,) over ScanPoints: False for isolated returns

    @functools.cached_property
    def _search(self) -> _LineSearch:
        """The lines as the exit search uses them (both directions share them)."""
        return _LineSearch(
            [_Geom.of(line) for line in self.lines],
            [_slope_error(line) for line in self.lines],
            _LineBounds.of(self.lines, len(self.inliers)),
        )


def segment_scan(points: ScanPoints, params: LineParams = LineParams()) -> ScanLines:
    """Wall lines of one scan by split-and-merge, with the inlier mask (module docstring)."""
    keep, clusters = _clusters(points, params)
    kept = clusters.kept
    sizes = clusters.ends - clusters.starts + 1
    big = np.flatnonzero(sizes >= params.min_points)  # clusters that may hold a line
    if len(big) == 0:
        return ScanLines((), keep)
    # column-major: numpy is faster on (N, 2) arrays whose columns are contiguous
    xy_kept = np.asfortranarray(points.xy[kept])
    cols = _moment_columns(xy_kept)  # one pass over the points for every cluster's moments
    min_points, min_length = params.min_points, params.min_length
    lines: list[LineSegment] = []
    for c_id, c0, c1 in zip(
        big.tolist(), clusters.starts[big].tolist(), clusters.ends[big].tolist(), strict=True
    ):
        xy = xy_kept[c0 : c1 + 1]
        mom = _Moments(xy, cols[c0 : c1 + 1])
        runs = split_cluster(xy, mom, 0, len(xy) - 1, params)
        runs = merge_collinear(xy, mom, runs, params)
        runs = refine_breakpoints(xy, mom, runs, params)
        for s, e in runs:
            n = e - s + 1
            if n < min_points:
                continue
            # step 6 in floats: numpy is slow on 2-vectors
            cx, cy, nx, ny, ms = mom.fit_floats(s, e)
            if cx * nx + cy * ny < 0.0:
                nx, ny = -nx, -ny  # away from the robot
            dx, dy = ny, -nx
            (xs, ys), (xe, ye) = xy[s].tolist(), xy[e].tolist()
            ts = (xs - cx) * dx + (ys - cy) * dy
            te = (xe - cx) * dx + (ye - cy) * dy
            sx, sy = cx + ts * dx, cy + ts * dy
            ex, ey = cx + te * dx, cy + te * dy
            vx, vy = ex - sx, ey - sy
            length = math.hypot(vx, vy)
            if length < min_length:
                continue
            lines.append(
                LineSegment(
                    start=np.array([sx, sy]),
                    end=np.array([ex, ey]),
                    first=int(kept[c0 + s]),
                    last=int(kept[c0 + e]),
                    n=n,
                    rms=math.sqrt(ms),
                    direction=np.array([vx / length, vy / length]),
                    normal=np.array([nx, ny]),
                    offset=sx * nx + sy * ny,
                    length=length,
                    cluster=c_id,
                )
            )
    return ScanLines(tuple(lines), keep)


def fit_lines(points: ScanPoints, params: LineParams = LineParams()) -> tuple[LineSegment, ...]:
    """Wall lines of one scan by split-and-merge, in beam order (module docstring, steps 1-6)."""
    return segment_scan(points, params).lines


# --- exits --------------------------------------------------------------------------------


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
    geoms: list[_Geom] | None = None,
) -> FloatArray:
    """The edge of line ``i`` toward the gap (its end if ``at_end``, else its start).

    Where the wall turns a corner into the next line of its cluster (a corridor wall meeting
    the jamb), the edge is the corner: the crossing of the two lines. Otherwise the true edge
    lies between the last wall point and where the next beam crosses the wall line, and the
    midpoint of the two removes the half-spacing bias. ``geoms``: the lines' ``_Geom``.
    """
    line = lines[i]
    k = i + 1 if at_end else i - 1
    neighbour = 0 <= k < len(lines) and lines[k].cluster == line.cluster
    if geoms is None:
        g = _Geom.of(line)
        h = _Geom.of(lines[k]) if neighbour else g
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


@dataclass(frozen=True, slots=True)
class _Geom:
    """A line as plain floats, for the pairwise search (numpy is slow on 2-vectors)."""

    dx: float
    dy: float
    nx: float
    ny: float
    offset: float
    sx: float
    sy: float
    ex: float
    ey: float
    length: float

    @staticmethod
    def of(line: LineSegment) -> _Geom:
        (dx, dy), (nx, ny) = line.direction.tolist(), line.normal.tolist()
        (sx, sy), (ex, ey) = line.start.tolist(), line.end.tolist()
        return _Geom(dx, dy, nx, ny, line.offset, sx, sy, ex, ey, line.length)

    def distance_to_segment(self, x: float, y: float) -> float:
        t = min(max((x - self.sx) * self.dx + (y - self.sy) * self.dy, 0.0), self.length)
        return math.hypot(x - self.sx - t * self.dx, y - self.sy - t * self.dy)


@dataclass(frozen=True)
class _LineSearch:
    geoms: list[_Geom]
    slope_errors: list[float]  # rad, ``_slope_error`` of each line
    bounds: _LineBounds


def _slope_error(line: LineSegment) -> float:
    """Standard error of a TLS line's direction, rad: RMS / (length sqrt(n / 12)).

    For n points spread evenly over the length, the slope's variance is sigma^2 / sum(t_i^2)
    with sum(t_i^2) = n length^2 / 12 about the centroid; the lateral error of the line
    extrapolated a distance d beyond its end is about d times this.
    """
    return line.rms / (line.length * math.sqrt(line.n / 12.0))


def _rejoin(
    points: ScanPoints,
    lines: tuple[LineSegment, ...],
    geoms: list[_Geom],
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


@dataclass(frozen=True)
class _LineBounds:
    """The ScanPoints positions the lines span (in beam order) and the number of points."""

    firsts: list[int]
    lasts: list[int]
    n: int

    @staticmethod
    def of(lines: tuple[LineSegment, ...], n: int) -> _LineBounds:
        return _LineBounds([ln.first for ln in lines], [ln.last for ln in lines], n)

    def locate(self, pos: int, down: bool) -> tuple[int, int]:
        """(line, edge) of position ``pos``, walking down (or up) the positions: the line
        that holds it and that line's last position in the walk; or -1 and the first
        position of the walk on a line or past the points."""
        k = bisect.bisect_right(self.firsts, pos) - 1  # the last line starting at or before
        if k >= 0 and self.lasts[k] >= pos:
            return k, self.firsts[k] if down else self.lasts[k]
        if down:
            return -1, self.lasts[k] if k >= 0 else -1
        return -1, self.firsts[k + 1] if k + 1 < len(self.firsts) else self.n


def _distance(g: _Geom, xy: FloatArray, pos: int) -> float:
    """Signed distance of point ``pos`` from the line ``g``, m."""
    x, y = xy[pos].tolist()
    return float(g.nx * x + g.ny * y - g.offset)


def _is_break(points: ScanPoints, a: int, b: int, params: LineParams) -> bool:
    """``_break_between`` for one pair of points (positions ``a``, ``b``), in floats."""
    inc = abs(points.angle_increment)
    (xa, ya), (xb, yb) = points.xy[a].tolist(), points.xy[b].tolist()
    dbeam = abs(int(points.index[b]) - int(points.index[a]))
    if dbeam * inc > params.max_missing_angle:
        return True
    factor = _breakpoint_factors(inc, params.breakpoint_angle)
    r = min(float(points.ranges[a]), float(points.ranges[b]))
    limit = min(
        r * float(factor[min(dbeam, len(factor) - 1)]) + params.breakpoint_noise, params.max_jump
    )
    dx, dy = xb - xa, yb - ya
    return dx * dx + dy * dy > limit * limit


def _rejoin_onset(
    points: ScanPoints,
    sl: ScanLines,
    bounds: _LineBounds,
    i: int,
    g: _Geom,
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
    if np.count_nonzero(sd < -params.front_margin) >= params.min_evidence_points:
        return None  # something in front of the wall inside the gap: an occluder
    on_wall = np.abs(sd) <= params.band
    if on_wall.any():
        t = (pts[on_wall] - first) @ along
        inside = (t > params.jamb_clearance) & (t < width - params.jamb_clearance)
        if np.count_nonzero(inside) >= params.min_evidence_points:
            return None  # the wall continues inside the gap: not an opening
    far = int(np.count_nonzero(sd > params.band))
    return gap_beams, far, gap_beams - len(usable)


def _exit_from(
    points: ScanPoints,
    sl: ScanLines,
    i: int,
    j: int,
    first: FloatArray,
    rejoin: _Rejoin,
    direction: ScanDirection,
    params: ExitParams,
) -> Exit | None:
    """The exit from line ``i``'s jamb ``first`` to the rejoin point on line ``j``, if any."""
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
    edge = ref.last if direction is ScanDirection.RIGHT_TO_LEFT else ref.first
    beams = (float(points.index[edge]), rejoin.beam)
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
                if shortest <= along <= longest and (
                    along * slope_error[i] <= params.max_extrapolation_error
                ):
                    ex = _exit_from(points, sl, i, j, first, rejoin, direction, params)
                break
            if ex is not None:
                found.append(ex)
                break
    if not forward:
        found.reverse()
    return tuple(found)


# --- furthest point -----------------------------------------------------------------------


def furthest_point(
    points: ScanPoints, params: FurthestPointParams = FurthestPointParams()
) -> FurthestPoint | None:
    """The centre of the farthest window of ``min_beams`` consecutive consistent beams."""
    k = params.min_beams
    n = len(points)
    if n < k:
        return None
    idx = points.index
    consecutive = (idx[k - 1 :] - idx[: n - k + 1]) == k - 1  # no invalid beam inside
    win = np.lib.stride_tricks.sliding_window_view(points.ranges, k)
    lo = win.min(axis=1)
    ok = consecutive & ((win.max(axis=1) - lo) <= params.range_tolerance)
    if not ok.any():
        return None
    w = int(np.argmax(np.where(ok, lo, -np.inf)))
    c = w + k // 2
    return FurthestPoint(
        xy=points.xy[c].copy(),
        distance=float(points.ranges[c]),
        bearing=float(points.angles[c]),
        index=c,
        window_min=float(lo[w]),
    )
