"""An occupancy grid of the building from the laser, and its frontiers.

Method: the log-odds occupancy grid (Moravec and Elfes 1985; Thrun, Burgard and Fox,
*Probabilistic Robotics*, ch. 9, inverse sensor model): every cell a beam passes through
before its end point is *missed* (log-odds down by ``miss``), the end point's cell is *hit*
(up by ``hit``), clamped to ``+-clamp``. A cell is free below ``free_below``, occupied above
``occupied_above``, unknown in between (never seen is 0). Beams are traced by sampling them
every cell length (all beams at once); free space is carved only ``carve_range`` metres
along a beam, which keeps the cost bounded and leaves far space for a nearer look.

Frontiers (Yamauchi, "A frontier-based approach for autonomous exploration", CIRA 1997):
free cells with an unknown 4-neighbour, grouped 8-connected; a group smaller than
``min_frontier_cells`` is noise (a beam's gap, a pocket behind clutter).

Unlike the world model's wall lines, the grid keeps *everything* the laser saw: walls,
cabinets and the unmapped obstacles the robot must drive around. Pure numpy / scipy
functions; ``integrate_scan`` updates the log-odds array in place (the caller owns it: a
copy of a million cells per scan would cost more than the update).
"""

from __future__ import annotations

import base64
import math
import zlib
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pico_bt.core.io import FloatArray

UNKNOWN, FREE, OCCUPIED = 0, 1, 2  # cell states (``states``)
# cells (1 m^2 at 0.05 m): an enclosed pocket of unknown this small is no room left unseen
MAX_POCKET_CELLS = 400
# m: unknown this near an occupied cell lies in or just beyond a wall (a grazing beam carves
# cells in a wall's outer row free, and the unknown beside them is the wall's far side) ...
WALL_GAP_M = 0.15
# ... and a frontier group with fewer cells than this beside unknown farther from every
# occupied cell opens onto no floor (the middle of a 0.5 m opening is 0.25 m from its sides)
MIN_OPEN_CELLS = 2


@dataclass(frozen=True)
class OccupancyParams:
    resolution: float = 0.05  # m per cell: a quarter of the robot's radius
    # m, the grid's extent around the start: the robot starts facing down the hallway
    # (+x), so the grid reaches farther ahead than behind.
    x_range: tuple[float, float] = (-12.0, 40.0)
    y_range: tuple[float, float] = (-26.0, 26.0)
    hit: float = 0.85  # log-odds added at a beam's end point
    miss: float = 0.4  # log-odds removed along it
    clamp: float = 4.0  # |log-odds| at most (a wall seen 5 times is sure)
    free_below: float = -0.3  # one miss makes a cell free ...
    occupied_above: float = 0.5  # ... one hit occupied
    carve_range: float = 5.0  # m along a beam that free space is carved
    beam_step: int = 2  # every this many beams carve (0.008 rad: 4 cm apart at 5 m)
    min_frontier_cells: int = 6  # 0.3 m of frontier
    footprint: float = 0.2  # m, the robot's disc: free where it stands


@dataclass(frozen=True, eq=False)
class GridFrame:
    """Where the grid lies: cell (row, col) has its centre at origin + (col, row) * res."""

    origin: tuple[float, float]  # m, centre of cell (0, 0)
    resolution: float
    shape: tuple[int, int]  # rows (y), cols (x)

    def cells(self, xy: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) of global points ``(N, 2)``; may lie outside the grid."""
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        c = np.floor((p[:, 0] - self.origin[0]) / self.resolution + 0.5).astype(np.int64)
        r = np.floor((p[:, 1] - self.origin[1]) / self.resolution + 0.5).astype(np.int64)
        return r, c

    def inside(self, r: np.ndarray, c: np.ndarray) -> np.ndarray:
        return np.asarray((r >= 0) & (r < self.shape[0]) & (c >= 0) & (c < self.shape[1]))

    def centre(self, r: int | np.ndarray, c: int | np.ndarray) -> FloatArray:
        return np.column_stack(
            [
                self.origin[0] + np.asarray(c, dtype=float) * self.resolution,
                self.origin[1] + np.asarray(r, dtype=float) * self.resolution,
            ]
        )


def new_grid(params: OccupancyParams = OccupancyParams()) -> tuple[GridFrame, np.ndarray]:
    """An all-unknown grid (frame, float32 log-odds) around the start."""
    res = params.resolution
    cols = int(round((params.x_range[1] - params.x_range[0]) / res)) + 1
    rows = int(round((params.y_range[1] - params.y_range[0]) / res)) + 1
    frame = GridFrame((params.x_range[0], params.y_range[0]), res, (rows, cols))
    return frame, np.zeros((rows, cols), dtype=np.float32)


def integrate_scan(
    logodds: np.ndarray,
    frame: GridFrame,
    pose: tuple[float, float, float],
    xy: FloatArray,
    params: OccupancyParams = OccupancyParams(),
) -> None:
    """Update ``logodds`` (in place) with one scan: robot-frame points ``(N, 2)`` in beam
    order seen from global ``pose``."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return
    x, y, a = pose
    c, s = math.cos(a), math.sin(a)
    gx = x + c * pts[:, 0] - s * pts[:, 1]
    gy = y + s * pts[:, 0] + c * pts[:, 1]
    res = frame.resolution
    # free space: samples along every beam_step-th beam, up to one cell before its end
    carve = pts[:: params.beam_step]
    rng_ = np.hypot(carve[:, 0], carve[:, 1])
    length = np.minimum(rng_ - res, params.carve_range)
    n = np.maximum(np.floor(length / res).astype(np.int64), 0)
    if n.sum() > 0:
        beam = np.repeat(np.arange(len(carve)), n)
        start = np.concatenate([[0], np.cumsum(n)[:-1]])
        k = np.arange(len(beam)) - np.repeat(start, n)
        t = (k * res + 0.5 * res) / np.maximum(rng_[beam], 1e-9)
        ex = gx[:: params.beam_step][beam]
        ey = gy[:: params.beam_step][beam]
        r, cc = frame.cells(np.column_stack([x + t * (ex - x), y + t * (ey - y)]))
        ok = frame.inside(r, cc)
        # (a cell under several samples is assigned the same value: no unique() needed)
        flat = r[ok] * frame.shape[1] + cc[ok]
        view = logodds.reshape(-1)
        view[flat] = np.maximum(view[flat] - params.miss, -params.clamp)
    r, cc = frame.cells(np.column_stack([gx, gy]))
    ok = frame.inside(r, cc)
    flat = r[ok] * frame.shape[1] + cc[ok]
    view = logodds.reshape(-1)
    view[flat] = np.minimum(view[flat] + params.hit, params.clamp)
    # the robot's own disc is free (the laser does not see behind it, but it stands there)
    k = int(math.ceil(params.footprint / res))
    r0, c0 = frame.cells(np.array([[x, y]]))
    dr, dc = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
    disc = (dr**2 + dc**2) * res * res <= params.footprint**2
    rr, cc2 = r0[0] + dr[disc], c0[0] + dc[disc]
    ok = frame.inside(rr, cc2)
    cells = logodds[rr[ok], cc2[ok]]
    logodds[rr[ok], cc2[ok]] = np.minimum(cells, params.free_below - params.miss)


def states(logodds: np.ndarray, params: OccupancyParams = OccupancyParams()) -> np.ndarray:
    """UNKNOWN / FREE / OCCUPIED per cell (uint8)."""
    out = np.zeros(logodds.shape, dtype=np.uint8)
    out[logodds < params.free_below] = FREE
    out[logodds > params.occupied_above] = OCCUPIED
    return out


@dataclass(frozen=True, eq=False)
class Window:
    """A crop of the grid around what is known (for the planners): rows and cols slices."""

    rows: slice
    cols: slice

    def to_full(self, r: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(r) + self.rows.start, np.asarray(c) + self.cols.start


def known_window(state: np.ndarray, margin: int = 10) -> Window:
    """The rows and columns holding every known cell, plus ``margin`` cells."""
    known = state != UNKNOWN
    rows = np.flatnonzero(known.any(axis=1))
    cols = np.flatnonzero(known.any(axis=0))
    if len(rows) == 0:
        return Window(slice(0, state.shape[0]), slice(0, state.shape[1]))
    return Window(
        slice(max(int(rows[0]) - margin, 0), min(int(rows[-1]) + margin + 1, state.shape[0])),
        slice(max(int(cols[0]) - margin, 0), min(int(cols[-1]) + margin + 1, state.shape[1])),
    )


def frontier_cells(state: np.ndarray, min_cells: int) -> tuple[np.ndarray, int]:
    """(labels of the frontier groups, how many): free cells beside unknown ones, grouped
    8-connected; groups under ``min_cells`` dropped (label 0)."""
    unknown = state == UNKNOWN
    # small pockets of unknown enclosed by what is known (inside clutter, a cabinet, a thick
    # wall, the slot behind a cabinet) are no frontier: the unknown worth seeing is a room
    # beyond a door, and that reaches the unknown outside the building
    pockets, n_pockets = ndimage.label(unknown)
    if n_pockets:
        sizes = np.bincount(pockets.ravel(), minlength=n_pockets + 1)
        edge = np.unique(np.concatenate([pockets[0], pockets[-1], pockets[:, 0], pockets[:, -1]]))
        small = sizes <= MAX_POCKET_CELLS
        small[edge] = False
        small[0] = False
        unknown = unknown & ~small[pockets]
    near = np.zeros_like(unknown)
    near[1:, :] |= unknown[:-1, :]
    near[:-1, :] |= unknown[1:, :]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    frontier = (state == FREE) & near
    labels, n = ndimage.label(frontier, structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        return labels, 0
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    small = sizes < min_cells
    small[0] = True
    labels[small[labels]] = 0
    keep = np.flatnonzero(~small)
    remap = np.zeros(n + 1, dtype=labels.dtype)
    remap[keep] = np.arange(1, len(keep) + 1)
    return remap[labels], len(keep)


def frontier_cells_at(st: np.ndarray, r: np.ndarray, c: np.ndarray) -> int:
    """How many of the cells (r, c) are still frontier (free beside unknown)."""
    h, w = st.shape
    free = st[r, c] == FREE
    near = np.zeros(len(r), dtype=bool)
    for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        rr, cc = np.clip(r + dr, 0, h - 1), np.clip(c + dc, 0, w - 1)
        near |= st[rr, cc] == UNKNOWN
    return int(np.count_nonzero(free & near))


def wall_gap_groups(
    state: np.ndarray,
    labels: np.ndarray,
    resolution: float,
    gap: float = WALL_GAP_M,
    min_open: int = MIN_OPEN_CELLS,
) -> np.ndarray:
    """The labels of the frontier groups (``labels`` from ``frontier_cells`` on ``state``)
    that open onto no floor: fewer than ``min_open`` of their cells have an unknown
    4-neighbour more than ``gap`` m from every occupied cell. The laser grazing a wall
    carves cells of its outer row free, beside the unknown behind the wall: a frontier
    along the wall that no view clears from the floor (course-style generated maps 8400,
    8403: one such along a long wall was driven to last, 35 s and the way back). (Taking
    as pockets, too, the shadows behind clutter that only a crack joins to the unknown
    outside left walls too little seen for the segmentation downstream: map 8400 failed.)"""
    if not labels.any():
        return np.zeros(0, dtype=labels.dtype)
    clear = ndimage.distance_transform_edt(state != OCCUPIED) * resolution
    far = (state == UNKNOWN) & (clear > gap)
    beside = np.zeros_like(far)
    beside[1:, :] |= far[:-1, :]
    beside[:-1, :] |= far[1:, :]
    beside[:, 1:] |= far[:, :-1]
    beside[:, :-1] |= far[:, 1:]
    n = int(labels.max())
    opening = np.bincount(labels[beside & (labels > 0)], minlength=n + 1)
    present = np.bincount(labels.ravel(), minlength=n + 1) > 0
    out = np.flatnonzero(present & (opening < min_open))
    return out[out > 0]


# --- persistence ----------------------------------------------------------------------


def encode_states(state: np.ndarray) -> str:
    """Cell states as text (zlib-compressed bytes in base64) for the world-model file."""
    return base64.b64encode(
        zlib.compress(np.ascontiguousarray(state, np.uint8).tobytes(), 6)
    ).decode("ascii")


def decode_states(text: str, shape: tuple[int, int]) -> np.ndarray:
    raw = zlib.decompress(base64.b64decode(text.encode("ascii")))
    return np.frombuffer(raw, dtype=np.uint8).reshape(shape).copy()
