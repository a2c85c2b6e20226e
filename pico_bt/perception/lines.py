"""Wall lines of one laser scan by split-and-merge.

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

Frames: the robot frame (x forward, y left), metres and radians, beam order = increasing
angle (right to left).
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import (
    IntArray,
    ScanPoints,
)

BoolArray = npt.NDArray[np.bool_]


# Below this squared chord length (m^2) a chord has no direction; distances are measured to its start.
DEGENERATE_CHORD2 = 1e-12


# Two passes of the run-by-run test: dropping one stray beam can expose its neighbour.
_ISOLATION_PASSES = 2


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


@functools.lru_cache(maxsize=8)
def breakpoint_factors(increment: float, lam: float) -> FloatArray:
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


def break_between(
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
    factor = breakpoint_factors(inc, params.breakpoint_angle)
    limit = np.minimum(r_a, r_b)
    limit *= factor[np.minimum(dbeam, len(factor) - 1)]
    limit += params.breakpoint_noise
    np.minimum(limit, params.max_jump, out=limit)
    limit *= limit
    out = step2 > limit
    out |= dbeam * inc > params.max_missing_angle
    return out


def breaks(
    xy: FloatArray, ranges: FloatArray, beam: IntArray, increment: float, params: LineParams
) -> BoolArray:
    """``out[i]`` is True when points ``i`` and ``i + 1`` belong to different clusters."""
    if len(xy) < 2:
        return np.zeros(0, dtype=bool)
    return break_between(xy[:-1], xy[1:], ranges[:-1], ranges[1:], np.diff(beam), increment, params)


@dataclass(frozen=True, eq=False)
class BeamRuns:
    """The kept points cut at breakpoints: ``kept[starts[i]..ends[i]]`` is run ``i``."""

    kept: IntArray  # ScanPoints indices of the kept points
    starts: IntArray
    ends: IntArray  # inclusive

    @property
    def sizes(self) -> IntArray:
        return np.asarray(self.ends - self.starts + 1)


def beam_runs(kept: IntArray, brk: BoolArray) -> BeamRuns:
    """The kept points (ScanPoints indices) cut where ``brk`` (between neighbours) is set."""
    if len(kept) == 0:
        z = np.zeros(0, dtype=np.int64)
        return BeamRuns(kept, z, z)
    cut = brk.nonzero()[0]
    starts = np.empty(len(cut) + 1, dtype=np.int64)
    starts[0] = 0
    np.add(cut, 1, out=starts[1:])
    ends = np.empty(len(cut) + 1, dtype=np.int64)
    ends[:-1] = cut
    ends[-1] = len(kept) - 1
    return BeamRuns(kept, starts, ends)


def _rebreak(
    points: ScanPoints, kept: IntArray, survivors: IntArray, brk: BoolArray, params: LineParams
) -> BoolArray:
    """``breaks`` of the kept points after some were dropped, from ``brk`` before: the
    ``survivors`` (positions in the old kept sequence) that were neighbours keep theirs."""
    if len(kept) < 2:
        return np.zeros(0, dtype=bool)
    adjacent = np.diff(survivors) == 1
    out = np.empty(len(kept) - 1, dtype=bool)
    out[adjacent] = brk[survivors[:-1][adjacent]]
    bridged = (~adjacent).nonzero()[0]  # pairs that had dropped points between them
    a, b = kept[bridged], kept[bridged + 1]
    out[bridged] = break_between(
        points.xy[a],
        points.xy[b],
        points.ranges[a],
        points.ranges[b],
        points.index[b] - points.index[a],
        points.angle_increment,
        params,
    )
    return out


def _stray_runs(points: ScanPoints, runs: BeamRuns, params: LineParams) -> BoolArray:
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
    joins = ~break_between(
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


def scan_clusters(points: ScanPoints, params: LineParams) -> tuple[BoolArray, BeamRuns]:
    """The inlier mask and the clusters of the inliers (steps 1 and 2)."""
    keep = np.ones(len(points), dtype=bool)
    kept = np.arange(len(points))
    brk = breaks(points.xy, points.ranges, points.index, points.angle_increment, params)
    runs = beam_runs(kept, brk)
    for _ in range(_ISOLATION_PASSES):
        stray = _stray_runs(points, runs, params)
        if not stray.any():
            break
        drop = np.repeat(stray, runs.sizes)  # over the kept points
        keep[kept[drop]] = False
        survivors = (~drop).nonzero()[0]
        kept = kept[survivors]
        brk = _rebreak(points, kept, survivors, brk, params)
        runs = beam_runs(kept, brk)
    return keep, runs


def reject_isolated_returns(points: ScanPoints, params: LineParams = LineParams()) -> BoolArray:
    """Mask of the points that are not isolated returns (module docstring, step 1).

    Two passes: the second of two stray beams in a row is only isolated once the first is
    gone (and a stray beam next to a jamb is removed without taking the jamb with it).
    """
    return scan_clusters(points, params)[0]


def split_into_clusters(points: ScanPoints, params: LineParams = LineParams()) -> list[IntArray]:
    """The inliers cut into clusters at breakpoints: a list of ScanPoints index arrays."""
    _, runs = scan_clusters(points, params)
    return _cluster_list(runs)


def _cluster_list(runs: BeamRuns) -> list[IntArray]:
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
        if len2 > DEGENERATE_CHORD2:
            dev = np.abs(rel[:, 0] * chord[1] - rel[:, 1] * chord[0])
        else:
            dev = np.hypot(rel[:, 0], rel[:, 1])
        dev[~off_line] = -1.0
        k = a + int(dev.argmax())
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
        k = lo + int(cost.argmin())  # first point of run 2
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
    def _search(self) -> LineSearch:
        """The lines as the exit search uses them (both directions share them)."""
        return LineSearch(
            [LineGeometry.of(line) for line in self.lines],
            [slope_error(line) for line in self.lines],
            LineBounds.of(self.lines, len(self.inliers)),
        )


def segment_scan(points: ScanPoints, params: LineParams = LineParams()) -> ScanLines:
    """Wall lines of one scan by split-and-merge, with the inlier mask (module docstring)."""
    keep, clusters = scan_clusters(points, params)
    kept = clusters.kept
    sizes = clusters.ends - clusters.starts + 1
    big = (sizes >= params.min_points).nonzero()[0]  # clusters that may hold a line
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


@dataclass(frozen=True, slots=True)
class LineGeometry:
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
    def of(line: LineSegment) -> LineGeometry:
        (dx, dy), (nx, ny) = line.direction.tolist(), line.normal.tolist()
        (sx, sy), (ex, ey) = line.start.tolist(), line.end.tolist()
        return LineGeometry(dx, dy, nx, ny, line.offset, sx, sy, ex, ey, line.length)

    def distance_to_segment(self, x: float, y: float) -> float:
        t = min(max((x - self.sx) * self.dx + (y - self.sy) * self.dy, 0.0), self.length)
        return math.hypot(x - self.sx - t * self.dx, y - self.sy - t * self.dy)


@dataclass(frozen=True)
class LineSearch:
    geoms: list[LineGeometry]
    slope_errors: list[float]  # rad, ``slope_error`` of each line
    bounds: LineBounds


def slope_error(line: LineSegment) -> float:
    """Standard error of a TLS line's direction, rad: RMS / (length sqrt(n / 12)).

    For n points spread evenly over the length, the slope's variance is sigma^2 / sum(t_i^2)
    with sum(t_i^2) = n length^2 / 12 about the centroid; the lateral error of the line
    extrapolated a distance d beyond its end is about d times this.
    """
    return line.rms / (line.length * math.sqrt(line.n / 12.0))


@dataclass(frozen=True)
class LineBounds:
    """The ScanPoints positions the lines span (in beam order) and the number of points."""

    firsts: list[int]
    lasts: list[int]
    n: int

    @staticmethod
    def of(lines: tuple[LineSegment, ...], n: int) -> LineBounds:
        return LineBounds([ln.first for ln in lines], [ln.last for ln in lines], n)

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
