"""Paths on the occupancy grid: around everything the laser saw, through doors and bays.

The robot's centre may be where the clearance to every occupied *or unknown* cell is at
least ``min_clearance`` (the disc plus a margin: the configuration space of a disc, as in
``pico_bt.control.paths``), or, at ``tight_weight`` times the cost, at least
``tight_clearance`` (the narrowest door the rules allow, 0.5 m, measures less than
``min_clearance`` at its middle on a 5 cm grid); unknown space is not driven into. The shortest path is
Dijkstra's algorithm over the 8-connected grid of those cells (``scipy.sparse.csgraph``),
with each step's length weighted up where the clearance is below ``preferred_clearance``,
so paths keep to the middle of doors and passages and away from clutter. The path is
then shortened to waypoints by line of sight (a straight stretch is kept while every cell
under it is as clear as the path it replaces, up to ``preferred_clearance``).

Pure functions on a window of the grid (``pico_bt.mapping.occupancy``); metres, global frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.mapping.occupancy import FREE, OCCUPIED, GridFrame, Window

_STEPS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


@dataclass(frozen=True)
class GridPlannerParams:
    # m: the disc (0.2 m) and 0.035 m of margin: a 0.6 m passage leaves 0.3 m at its middle
    min_clearance: float = ROBOT_RADIUS + 0.035
    # m: below this clearance a step costs more (the safety distance beyond the disc) ...
    preferred_clearance: float = ROBOT_RADIUS + 0.35
    # ... up to (1 + this) times its length at min_clearance
    clearance_weight: float = 4.0
    # m: a start this far from a drivable cell is still planned from (the nearest one)
    snap_distance: float = 0.5
    # m: cells less clear than min_clearance but this clear are drivable at tight_weight
    # times the cost: a 0.5 m door (the rules' narrowest) measures 0.21-0.25 m at its middle
    # on the grid (occupied cells stand up to half a cell's diagonal, 3.5 cm, inside the
    # opening, and a grid turned to the walls notches its jambs; bundled hospital_small,
    # 17 deg off: 0.22 m), and the disc is 0.2 m
    tight_clearance: float = ROBOT_RADIUS
    # ... so that a path takes a tight passage only when no comfortable one is near: about
    # 0.3 m of a 0.5 m door then costs as much as a 10 m detour
    tight_weight: float = 10.0


@dataclass(frozen=True, eq=False)
class CostField:
    """Dijkstra from the robot over one grid window."""

    frame: GridFrame
    window: Window
    clearance: FloatArray  # (h, w) m to the nearest occupied or unknown cell
    drivable: np.ndarray  # (h, w) bool
    cost: FloatArray  # (h, w) path cost from the start (inf where unreachable)
    previous: np.ndarray  # (h, w) int: flat index of the previous cell (-1: none)
    start: tuple[int, int]  # window (row, col) the search began at

    def world(self, r: np.ndarray, c: np.ndarray) -> FloatArray:
        rr, cc = self.window.to_full(r, c)
        return self.frame.centre(rr, cc)

    def cell_of(self, xy: FloatArray) -> tuple[int, int] | None:
        r, c = self.frame.cells(np.asarray(xy, dtype=float).reshape(1, 2))
        r0, c0 = int(r[0]) - self.window.rows.start, int(c[0]) - self.window.cols.start
        h, w = self.cost.shape
        return (r0, c0) if 0 <= r0 < h and 0 <= c0 < w else None


def clearance_of(state: np.ndarray, resolution: float) -> FloatArray:
    """Distance (m) from each cell to the nearest occupied or unknown cell."""
    blocked = state != FREE
    return np.asarray(ndimage.distance_transform_edt(~blocked) * resolution)


def cost_field(
    state: np.ndarray,
    frame: GridFrame,
    window: Window,
    start_xy: FloatArray,
    params: GridPlannerParams = GridPlannerParams(),
) -> CostField | None:
    """Path costs from ``start_xy`` over the window (None when no drivable cell is near)."""
    sub = state[window.rows, window.cols]
    res = frame.resolution
    clear = clearance_of(sub, res)
    drivable = (sub == FREE) & (clear >= min(params.tight_clearance, params.min_clearance))
    h, w = sub.shape
    r, c = frame.cells(np.asarray(start_xy, dtype=float).reshape(1, 2))
    r0, c0 = int(r[0]) - window.rows.start, int(c[0]) - window.cols.start
    cand = np.argwhere(drivable)
    if len(cand) == 0:
        return None
    d = np.hypot(cand[:, 0] - r0, cand[:, 1] - c0) * res
    k = int(np.argmin(d))
    if d[k] > params.snap_distance:
        return None
    sr, sc = int(cand[k, 0]), int(cand[k, 1])
    index = np.full((h, w), -1, dtype=np.int64)
    index[drivable] = np.arange(int(drivable.sum()))
    pref = params.preferred_clearance
    penalty = 1.0 + params.clearance_weight * np.clip((pref - clear) / pref, 0.0, 1.0)
    penalty = np.where(clear < params.min_clearance, params.tight_weight * penalty, penalty)
    src, dst, wt = [], [], []
    for dr, dc in _STEPS:
        a = drivable[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)]
        b = drivable[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)]
        ok = a & b
        ia = index[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)][ok]
        ib = index[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)][ok]
        pa = penalty[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)][ok]
        pb = penalty[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)][ok]
        src.append(ia)
        dst.append(ib)
        wt.append(res * math.hypot(dr, dc) * 0.5 * (pa + pb))
    n = int(drivable.sum())
    graph = sparse.csr_matrix(
        (np.concatenate(wt), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )
    dist, pred = dijkstra(graph, indices=int(index[sr, sc]), return_predecessors=True)
    cost = np.full((h, w), np.inf)
    cost[drivable] = dist
    cells = np.argwhere(drivable)
    flat_of = cells[:, 0] * w + cells[:, 1]
    previous = np.full((h, w), -1, dtype=np.int64)
    has = pred >= 0
    previous[drivable] = np.where(has, flat_of[np.maximum(pred, 0)], -1)
    return CostField(frame, window, clear, drivable, cost, previous, (sr, sc))


def path_to(field: CostField, goal: tuple[int, int]) -> list[tuple[int, int]]:
    """Window cells from the start to ``goal`` (empty when unreachable)."""
    if not np.isfinite(field.cost[goal]):
        return []
    w = field.cost.shape[1]
    out = [goal]
    cur = goal[0] * w + goal[1]
    start = field.start[0] * w + field.start[1]
    while cur != start:
        cur = int(field.previous.reshape(-1)[cur])
        if cur < 0:
            return []
        out.append((cur // w, cur % w))
    return out[::-1]


def _line_cells(a: tuple[int, int], b: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1])) * 2 + 1
    t = np.linspace(0.0, 1.0, n)
    r = np.rint(a[0] + t * (b[0] - a[0])).astype(np.int64)
    c = np.rint(a[1] + t * (b[1] - a[1])).astype(np.int64)
    return r, c


def simplify(
    field: CostField, cells: list[tuple[int, int]], params: GridPlannerParams = GridPlannerParams()
) -> list[tuple[int, int]]:
    """Waypoint cells along ``cells`` by line of sight, never less clear than the path."""
    if len(cells) <= 2:
        return cells
    clear = field.clearance
    out = [cells[0]]
    i = 0
    while i < len(cells) - 1:
        j = i + 1
        need = min(clear[cells[i + 1]], params.preferred_clearance)
        k = i + 2
        while k < len(cells):
            need = min(need, clear[cells[k]], params.preferred_clearance)
            r, c = _line_cells(cells[i], cells[k])
            if not field.drivable[r, c].all() or clear[r, c].min() < need - 1e-9:
                break
            j = k
            k += 1
        out.append(cells[j])
        i = j
    return out


def waypoints(
    field: CostField, goal: tuple[int, int], params: GridPlannerParams = GridPlannerParams()
) -> FloatArray:
    """The simplified path to ``goal`` as global waypoints ``(K, 2)`` (the start excluded)."""
    cells = simplify(field, path_to(field, goal), params)
    if len(cells) < 2:
        return (
            np.zeros((0, 2))
            if not cells
            else field.world(np.array([cells[0][0]]), np.array([cells[0][1]]))
        )
    rc = np.asarray(cells[1:])
    return field.world(rc[:, 0], rc[:, 1])


def _near_occupied(
    state: np.ndarray, frame: GridFrame, points: FloatArray, clearance: float
) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """Samples along a polyline of global ``points`` (one per cell), and for each whether an
    occupied cell lies closer than ``clearance`` to it on its left, and on its right (or
    on the line: both)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        none = np.zeros(len(pts), dtype=bool)
        return pts, none, none
    res = frame.resolution
    seg, heading = [], []
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(int(math.ceil(float(np.hypot(*(b - a))) / res)), 1)
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        seg.append(a + t * (b - a))
        u = (b - a) / max(float(np.hypot(*(b - a))), 1e-9)
        heading.append(np.repeat(u[None, :], n + 1, axis=0))
    samples, along = np.vstack(seg), np.vstack(heading)
    reach = int(math.ceil(clearance / res))
    r, c = frame.cells(samples)
    occ = state == OCCUPIED
    offs = np.arange(-reach, reach + 1)
    dr, dc = np.meshgrid(offs, offs, indexing="ij")
    disc = (dr**2 + dc**2) * res * res < clearance**2
    dr, dc = dr[disc], dc[disc]
    rr = r[:, None] + dr[None, :]
    cc = c[:, None] + dc[None, :]
    ok = frame.inside(rr.ravel(), cc.ravel()).reshape(rr.shape)
    hit = np.zeros(rr.shape, dtype=bool)
    hit[ok] = occ[rr[ok], cc[ok]]
    # the side of each offset (x along columns, y along rows): the cross product's sign
    cross = along[:, 0:1] * dr[None, :] - along[:, 1:2] * dc[None, :]
    left = (hit & (cross >= 0.0)).any(axis=1)
    right = (hit & (cross <= 0.0)).any(axis=1)
    return samples, left, right


def path_blocked(
    state: np.ndarray,
    frame: GridFrame,
    points: FloatArray,
    min_clearance: float,
) -> bool:
    """Whether a polyline of global ``points`` now runs closer than ``min_clearance`` to an
    occupied cell (clutter seen since it was planned)."""
    _, left, right = _near_occupied(state, frame, points, min_clearance)
    return bool((left | right).any())


def narrow_points(
    state: np.ndarray, frame: GridFrame, points: FloatArray, half_width: float
) -> FloatArray:
    """The samples of a polyline of global ``points`` with an occupied cell closer than
    ``half_width`` on *both* sides (a narrow opening, not a wall beside the way), ``(K, 2)``."""
    samples, left, right = _near_occupied(state, frame, points, half_width)
    return np.asarray(samples[left & right]).reshape(-1, 2)
