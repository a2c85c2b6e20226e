"""The nearest wall segment of many points at once: what the localiser's matching asks most.

``build_wall_index`` prepares global wall segments ``(M, 4)`` once (the localiser rebuilds it
only when the mapped walls change); ``nearest_walls`` then finds, for each query point, the
segment at the least distance, the closest point on it and the normal along which a
residual is measured.

Two ways, chosen by the number of point x segment pairs (as before this module existed):

* up to ``BRUTE_FORCE_PAIRS``: exact, every segment considered. A *candidate grid* makes it
  cheap without changing a single bit: the plane around the walls is cut into square cells
  and each cell keeps the segments that can be nearest to some point inside it (those whose
  distance from the cell centre is within ``2 rho`` of the least one, ``rho`` the cell's
  half diagonal: for a point ``p`` within ``rho`` of the centre ``c``, the triangle
  inequality gives ``d_s(c) <= d_s(p) + rho <= d_min(p) + rho <= d_min(c) + 2 rho`` for its
  nearest segment ``s``, ties included). The candidates of a cell are kept in ascending
  segment order and their distances are computed by the same element-wise arithmetic as the
  full comparison, so ``argmin`` returns the same segment (the lowest-numbered of equally
  near ones) with the same foot point and distance, bit for bit. Points outside the grid
  are compared with every segment.
* beyond it: a k-d tree over points sampled along the walls proposes ``CANDIDATES``
  segments per point (large maps; approximate where samples mislead, as before).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from pico_bt.core.io import FloatArray

BRUTE_FORCE_PAIRS = 60_000  # point x segment pairs up to which all distances are computed
SAMPLE_SPACING = 0.05  # m, spacing of the wall samples in the k-d tree
CANDIDATES = 4  # nearest wall samples whose segments are checked exactly

GRID_CELL = 0.25  # m, side of a candidate-grid cell: a few candidates each in a room
GRID_MARGIN = 1.0  # m, the grid reaches this far beyond the walls (scan points near them)
GRID_MAX_PAIRS = 1_000_000  # cells x segments computed at build: cells grow beyond it
GRID_SLACK = 1e-6  # m, added to a cell's bound: rounding never drops a nearest segment


@dataclass(frozen=True, eq=False)
class CandidateGrid:
    """Per square cell, the segments that can be nearest to a point inside it."""

    x0: float  # m, the grid's lower-left corner
    y0: float
    cell: float  # m, side of a cell
    nx: int
    ny: int
    candidates: np.ndarray  # (nx * ny, K) int64 segment numbers, ascending, -1 padded
    count: np.ndarray  # (nx * ny,) int64 candidates of each cell


@dataclass(frozen=True, eq=False)
class WallIndex:
    """Wall segments with a k-d tree over points sampled along them (for large maps) and a
    candidate grid (exact, for the rest)."""

    walls: FloatArray  # (M, 4), m
    tree: cKDTree | None  # over samples; None when there are no walls
    sample_segment: np.ndarray  # (S,) segment of each sample
    grid: CandidateGrid | None = None  # None: every segment is compared

    def __len__(self) -> int:
        return len(self.walls)


def _foot_parameters(
    qx: FloatArray, qy: FloatArray, w: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Foot-point parameter t in [0, 1] and squared distance of points to segments.

    ``qx, qy`` broadcast against the segment arrays ``w[..., k]`` (e.g. (N, 1) against (M,),
    or (N, K) against (N, K)); plain element-wise arithmetic, no temporaries of shape (..., 2).
    """
    ax, ay = w[..., 0], w[..., 1]
    dx, dy = w[..., 2] - ax, w[..., 3] - ay
    len2 = dx * dx + dy * dy
    t = ((qx - ax) * dx + (qy - ay) * dy) / np.where(len2 > 0.0, len2, 1.0)
    np.clip(t, 0.0, 1.0, out=t)
    ex = qx - (ax + t * dx)
    ey = qy - (ay + t * dy)
    return t, ex * ex + ey * ey


def _candidate_grid(w: FloatArray) -> CandidateGrid | None:
    ends = np.vstack([w[:, 0:2], w[:, 2:4]])
    if not np.all(np.isfinite(ends)):
        return None
    lo = ends.min(axis=0) - GRID_MARGIN
    hi = ends.max(axis=0) + GRID_MARGIN
    span = hi - lo
    cell = max(GRID_CELL, math.sqrt(float(span[0] * span[1]) * len(w) / GRID_MAX_PAIRS))
    nx, ny = (int(v) for v in np.ceil(span / cell))
    cx = lo[0] + (np.arange(nx) + 0.5) * cell
    cy = lo[1] + (np.arange(ny) + 0.5) * cell
    gx, gy = np.meshgrid(cx, cy, indexing="ij")  # cell (i, j) is row i * ny + j
    _, d2 = _foot_parameters(gx.reshape(-1, 1), gy.reshape(-1, 1), w)  # (C, M)
    d = np.sqrt(d2)
    bound = d.min(axis=1) + 2.0 * (cell * math.sqrt(0.5)) + GRID_SLACK
    keep = d <= bound[:, None]
    count = keep.sum(axis=1)
    k = int(count.max())
    order = np.argsort(~keep, axis=1, kind="stable")[:, :k]  # kept ones first, ascending
    cand = np.where(np.take_along_axis(keep, order, axis=1), order, -1).astype(np.int64)
    return CandidateGrid(float(lo[0]), float(lo[1]), cell, nx, ny, cand, count.astype(np.int64))


def build_wall_index(walls: FloatArray, spacing: float = SAMPLE_SPACING) -> WallIndex:
    """Index ``walls`` for nearest-segment queries."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    if len(w) == 0:
        return WallIndex(w, None, np.zeros(0, dtype=np.int64))
    length = np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1])
    n = np.maximum(2, np.ceil(length / spacing).astype(np.int64) + 1)
    seg = np.repeat(np.arange(len(w)), n)
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    t = (np.arange(len(seg)) - start[seg]) / (n[seg] - 1)
    pts = w[seg, 0:2] + t[:, None] * (w[seg, 2:4] - w[seg, 0:2])
    return WallIndex(w, cKDTree(pts), seg, _candidate_grid(w))


@dataclass(frozen=True, eq=False)
class Correspondences:
    """For each query point: its nearest segment, the closest point there and the normal."""

    segment: np.ndarray  # (N,) int, -1 where none within reach
    closest: FloatArray  # (N, 2)
    normal: FloatArray  # (N, 2) unit vector along which the residual is measured
    distance: FloatArray  # (N,), m, inf where none


def _every_segment(q: FloatArray, w: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """(segment, t, squared distance) of each point's nearest segment, all compared."""
    rows = np.arange(len(q))
    t_all, d2_all = _foot_parameters(q[:, 0:1], q[:, 1:2], w)  # (N, M)
    seg = np.argmin(d2_all, axis=1)
    return seg, t_all[rows, seg], d2_all[rows, seg]


def _grid_candidates(
    q: FloatArray, w: FloatArray, g: CandidateGrid
) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """As ``_every_segment``, bit for bit, comparing only each point's cell's candidates."""
    fx = (q[:, 0] - g.x0) / g.cell
    fy = (q[:, 1] - g.y0) / g.cell
    inside = (fx >= 0.0) & (fx < g.nx) & (fy >= 0.0) & (fy < g.ny)
    if not inside.all():
        seg = np.zeros(len(q), dtype=np.int64)
        t = np.zeros(len(q))
        d2 = np.zeros(len(q))
        out = ~inside
        seg[out], t[out], d2[out] = _every_segment(q[out], w)
        if inside.any():
            seg[inside], t[inside], d2[inside] = _grid_candidates(q[inside], w, g)
        return seg, t, d2
    cells = fx.astype(np.int64) * g.ny + fy.astype(np.int64)
    cand = g.candidates[cells, : int(g.count[cells].max())]  # (N, K)
    valid = cand >= 0
    cand = np.where(valid, cand, 0)
    t_all, d2_all = _foot_parameters(q[:, 0:1], q[:, 1:2], w[cand])  # (N, K)
    d2_all = np.where(valid, d2_all, np.inf)
    rows = np.arange(len(q))
    k = np.argmin(d2_all, axis=1)
    return cand[rows, k], t_all[rows, k], d2_all[rows, k]


def nearest_walls(index: WallIndex, q: FloatArray, reach: float = np.inf) -> Correspondences:
    """Nearest wall segment of each point of ``q`` (N, 2), within ``reach`` m."""
    n = len(q)
    w = index.walls
    none = Correspondences(np.full(n, -1), np.zeros((n, 2)), np.zeros((n, 2)), np.full(n, np.inf))
    if n == 0 or len(w) == 0:
        return none
    rows = np.arange(n)
    if index.tree is None or n * len(w) <= BRUTE_FORCE_PAIRS:
        if index.grid is not None:
            seg, t, d2 = _grid_candidates(q, w, index.grid)
        else:
            seg, t, d2 = _every_segment(q, w)
    else:
        qx, qy = q[:, 0:1], q[:, 1:2]
        upper = reach + SAMPLE_SPACING if np.isfinite(reach) else np.inf
        _, idx = index.tree.query(q, k=CANDIDATES, distance_upper_bound=upper)
        valid = idx < len(index.sample_segment)
        cand = np.where(
            valid, index.sample_segment[np.minimum(idx, len(index.sample_segment) - 1)], 0
        )
        t_all, d2_all = _foot_parameters(qx, qy, w[cand])  # (N, K)
        d2_all = np.where(valid, d2_all, np.inf)
        k = np.argmin(d2_all, axis=1)
        seg, t, d2 = cand[rows, k], t_all[rows, k], d2_all[rows, k]
    dist = np.sqrt(d2)
    seg = np.where(np.isfinite(dist) & (dist <= reach), seg, -1)
    dist = np.where(seg >= 0, dist, np.inf)
    ws = w[np.maximum(seg, 0)]
    d = ws[:, 2:4] - ws[:, 0:2]
    closest = ws[:, 0:2] + t[:, None] * d
    # Residual direction: the wall's normal where the foot point is inside the segment,
    # the direction to the end point beyond it (point-to-point there).
    line_n = (
        np.column_stack([-d[:, 1], d[:, 0]])
        / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    )
    to_q = q - closest
    lq = np.hypot(to_q[:, 0], to_q[:, 1])
    use_dir = ((t <= 0.0) | (t >= 1.0)) & (lq > 1e-6)
    normal = np.where(use_dir[:, None], to_q / np.maximum(lq, 1e-12)[:, None], line_n)
    return Correspondences(seg, closest, normal, dist)
