"""A way around what stands between the robot and a nearby goal, on the points it sees.

The team drove straight at each setpoint; in a room with cabinets and small blocks the
straight line to the exit's mouth can run into one, and the velocity filter then stops the
robot in front of it. ``plan_detour`` first checks the straight way (``straight_is_clear``:
no obstacle point within ``clearance`` of the segment, or within ``goal_clearance`` over
its last ``goal_zone`` metres, where the goal may lie between a corridor's jambs). Only when
it is blocked does it plan, the grid way of the navigation stacks (Nav2's costmap and
Dijkstra planner, in miniature):

1. an occupancy grid of ``resolution`` around the robot and the goal, the obstacle points
   marked (the current scan, and recent scans carried along by odometry);
2. the clearance of every cell from the Euclidean distance transform (scipy's
   ``distance_transform_edt``); cells closer than ``hard_clearance`` to an obstacle are
   closed, and a cell's cost grows as its clearance falls below ``clearance``;
3. Dijkstra's algorithm (scipy's ``csgraph.dijkstra``) over the 8-connected free cells from
   the robot's cell, and the path back from the goal's (its cell, or the nearest reachable
   one within ``goal_slack``);
4. the carrot: the farthest point of the path, at most ``lookahead`` ahead, that the robot
   reaches in a straight line keeping the clearance the path keeps (line of sight on the
   grid), so cutting the path's corners never brings it closer to anything.

Pure: points and parameters in, a ``Detour`` out. Robot frame (x forward, y left), metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from pico_bt.core.geometry import closest_on_segments
from pico_bt.core.io import ROBOT_RADIUS, FloatArray

_MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass(frozen=True)
class DetourParams:
    """How wide a berth to give obstacles and how the grid is laid (m)."""

    # the team's 0.15 m from walls beyond the robot's radius, plus the laser's noise
    clearance: float = ROBOT_RADIUS + 0.15 + 0.02
    # the disc itself plus the noise: closer than this a cell is closed
    hard_clearance: float = ROBOT_RADIUS + 0.03
    # over the last metres before the goal only the disc must fit (a corridor's mouth)
    goal_zone: float = 0.6
    goal_clearance: float = ROBOT_RADIUS + 0.02
    resolution: float = 0.05  # m per cell: a tenth of the narrowest passage
    margin: float = 1.2  # m of grid around the robot and the goal
    lookahead: float = 1.0  # m, the farthest carrot along the path
    goal_slack: float = 0.3  # m, a blocked goal cell may be replaced by a free one this near
    cost_weight: float = 4.0  # extra cost per metre in a cell with no clearance to spare


@dataclass(frozen=True)
class Detour:
    """A planned way around: the carrot to drive to now, the path and its length (m)."""

    waypoint: FloatArray  # (2,), robot frame
    path: FloatArray  # (K, 2), robot frame, from the robot to the goal
    length: float  # m


# m: ``straight_is_clear`` keeps the points up to this far beyond its box too: a distance
# measured to the segment differs from the true one by rounding only (~1e-15 m at 10 m)
NEAR_SLACK = 1e-6


def _segment_distances(pts: FloatArray, goal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(distance of each point to the segment origin..goal, its position along it in m)."""
    ell = float(np.hypot(*goal))
    if ell < 1e-9:
        return np.hypot(pts[:, 0], pts[:, 1]), np.zeros(len(pts))
    d, t = closest_on_segments(pts, np.array([0.0, 0.0, goal[0], goal[1]]))
    return d[:, 0], t[:, 0] * ell


def straight_is_clear(obstacles: FloatArray, goal: FloatArray, params: DetourParams) -> bool:
    """Whether the robot can drive the straight segment to ``goal`` keeping its clearance."""
    if len(obstacles) == 0:
        return True
    # Only a point within the larger clearance of the segment can fail the test: the points
    # outside the segment's box widened by that much (and NEAR_SLACK) pass it, and are left
    # out before the distances are measured (speed only: the same points decide; issue 13).
    reach = max(params.clearance, params.goal_clearance) + NEAR_SLACK
    lo_x, hi_x = min(0.0, float(goal[0])) - reach, max(0.0, float(goal[0])) + reach
    lo_y, hi_y = min(0.0, float(goal[1])) - reach, max(0.0, float(goal[1])) + reach
    x, y = obstacles[:, 0], obstacles[:, 1]
    outside = (x < lo_x) | (x > hi_x) | (y < lo_y) | (y > hi_y)  # (NaN stays in)
    obstacles = obstacles[~outside]
    if len(obstacles) == 0:
        return True
    d, t = _segment_distances(obstacles, goal)
    ell = float(np.hypot(*goal))
    need = np.where(t >= ell - params.goal_zone, params.goal_clearance, params.clearance)
    # what is already this close when the move starts is the safety layer's, not the way's
    start = np.hypot(obstacles[:, 0], obstacles[:, 1]) < params.clearance
    return bool(np.all((d >= need) | (start & (t <= 0.0))))


def _graph(cost: FloatArray, res: float) -> sparse.csr_matrix:
    rows, cols = cost.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in _MOVES:
        r0, r1 = max(0, -dr), min(rows, rows - dr)
        c0, c1 = max(0, -dc), min(cols, cols - dc)
        a = cost[r0:r1, c0:c1]
        b = cost[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        ok = np.isfinite(a) & np.isfinite(b)
        step = res * math.hypot(dr, dc)
        src.append(idx[r0:r1, c0:c1][ok])
        dst.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        w.append(step * 0.5 * (a[ok] + b[ok]))
    n = rows * cols
    return sparse.csr_matrix(
        (np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )


def plan_detour(
    obstacles: FloatArray, goal: FloatArray, params: DetourParams = DetourParams()
) -> Detour | None:
    """A way to ``goal`` around the ``obstacles`` (robot frame, ``(N, 2)`` points), or None
    when the straight way is clear (``straight_is_clear``) or no way is found."""
    obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    goal = np.asarray(goal, dtype=float)
    if straight_is_clear(obstacles, goal, params):
        return None
    res = params.resolution
    lo = np.minimum(0.0, goal) - params.margin
    hi = np.maximum(0.0, goal) + params.margin
    shape = (int(math.ceil((hi[1] - lo[1]) / res)) + 1, int(math.ceil((hi[0] - lo[0]) / res)) + 1)
    rows, cols = shape  # row = y index, col = x index

    def cell(p: FloatArray) -> tuple[int, int]:
        return int(round((p[1] - lo[1]) / res)), int(round((p[0] - lo[0]) / res))

    occupied = np.zeros(shape, dtype=bool)
    inside = (obstacles >= lo) & (obstacles <= hi)
    pts = obstacles[inside.all(axis=1)]
    r = np.clip(np.round((pts[:, 1] - lo[1]) / res).astype(int), 0, rows - 1)
    c = np.clip(np.round((pts[:, 0] - lo[0]) / res).astype(int), 0, cols - 1)
    occupied[r, c] = True
    # half a cell: an obstacle point may lie anywhere in its cell
    clear = np.asarray(ndimage.distance_transform_edt(~occupied), dtype=float) * res - res / 2
    spare = np.clip((params.clearance - clear) / (params.clearance - params.hard_clearance), 0, 1)
    cost = 1.0 + params.cost_weight * spare
    cost[clear < params.hard_clearance] = np.inf
    start = cell(np.zeros(2))
    cost[start] = 1.0  # the robot stands where it stands
    graph = _graph(cost, res)
    dist, pred = dijkstra(graph, indices=start[0] * cols + start[1], return_predecessors=True)
    dist = dist.reshape(shape)
    gr, gc = cell(goal)
    gr, gc = min(max(gr, 0), rows - 1), min(max(gc, 0), cols - 1)
    if not math.isfinite(dist[gr, gc]):
        yy, xx = np.mgrid[0:rows, 0:cols]
        near = np.hypot(yy - gr, xx - gc) * res <= params.goal_slack
        reach = np.where(near & np.isfinite(dist), dist, np.inf)
        if not np.isfinite(reach).any():
            return None
        best = np.unravel_index(int(np.argmin(reach)), shape)
        gr, gc = int(best[0]), int(best[1])
    node = int(gr) * cols + int(gc)
    chain = []
    while node >= 0:
        chain.append(node)
        node = int(pred[node])
    chain.reverse()
    ij = np.array([(n // cols, n % cols) for n in chain])
    path = np.column_stack([lo[0] + ij[:, 1] * res, lo[1] + ij[:, 0] * res])
    path[-1] = goal if (int(gr), int(gc)) == cell(goal) else path[-1]
    steps = np.hypot(*np.diff(np.vstack([np.zeros(2), path]), axis=0).T)
    length = float(steps.sum())
    carrot = path[-1]
    along = np.cumsum(steps)
    on_path = clear[ij[:, 0], ij[:, 1]]
    for k in np.flatnonzero(along <= params.lookahead)[::-1]:
        # the straight line to the carrot keeps at least the clearance the path keeps there
        need = min(params.clearance, float(on_path[1 : k + 1].min(initial=np.inf))) - res
        if _line_of_sight(clear, start, (int(ij[k, 0]), int(ij[k, 1])), need):
            carrot = path[k]
            break
    else:
        carrot = path[min(1, len(path) - 1)]
    return Detour(np.asarray(carrot, dtype=float), path, length)


def _line_of_sight(clear: FloatArray, a: tuple[int, int], b: tuple[int, int], need: float) -> bool:
    """Every cell on the straight line a..b has at least ``need`` clearance."""
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1])) + 1
    rr = np.round(np.linspace(a[0], b[0], n)).astype(int)
    cc = np.round(np.linspace(a[1], b[1], n)).astype(int)
    vals = clear[rr, cc]
    vals[0] = need  # the robot's own cell
    return bool((vals >= need).all())
