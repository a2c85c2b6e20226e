"""Is a room of the world model parted by a wall it holds? (no success with a room unseen)

A room of the world model is a rectangle along the building's axes (its corners). Two rooms
side by side, joined through a doorway the segmentation did not cut, come out as one such
rectangle with the wall between them inside it: a straight wall along one of the axes,
well inside the box (a room's least depth, ``MIN_PART``, from either side), running from one
side wall to the other and broken only by doorways (gaps of at most ``GAP_MAX``). Its
centre, the one the world model gives, lies in one of the two at most: the other is a room
never told apart. Clutter does not look so: free-standing pieces are shorter than a room
and seldom along the axes, and cabinets stand against one wall, not across the room.

The walls a room holds are taken from what PICO mapped: the occupancy grid's occupied cells
and the wall segments of the line map (a thin wall seen edge-on may be in one and not the
other: generated course 12597's D and F, their wall in the line map only).

Pure numpy; all lengths in metres, in the world model's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.mapping.occupancy import OCCUPIED, decode_states
from pico_bt.mapping.world_model import WorldModel

# m: the parting wall lies this far or more from either side of the box (each part as deep
# as a room's narrowest side, regions.MIN_ROOM_SIDE 0.8 m, and a wall's thickness)
MIN_PART = 1.0
# m: a doorway in the parting wall is at most this wide (the course's widest doors, 2.5 m)
GAP_MAX = 2.6
# m: the wall reaches within this of both side walls of the box (a jamb's notch, the box's
# trimmed extent, the axis a degree off)
END_M = 0.45
# m: points this near a side of the box are that side's own wall, not a parting one
SIDE_M = 0.15
# m: the wall at each side wall is this long at least (a side wall's cells, a cell or two
# across, or a stray cell are not)
END_PIECE_M = 0.25
# the parting wall covers this share of the room's width or more (generated course 12597:
# 0.43, the doorway 1.3 m of 2.85 m)
COVER_SHARE = 0.35
BAND_M = 0.15  # m: a straight wall's points lie within a band this wide across it
BIN_M = 0.05  # m: binning along and across the wall
STEP_M = 0.05  # m: a wall segment's points, this far apart


@dataclass(frozen=True)
class Parting:
    """A wall parting room ``room`` (its id) in two: its middle ``x``, ``y`` (m, world),
    ``along`` (True: the wall runs along the building's axis), ``covered`` its share of the
    room's width, ``gap`` its widest doorway (m)."""

    room: int
    x: float
    y: float
    along: bool
    covered: float
    gap: float


def wall_points(walls: FloatArray, step: float = STEP_M) -> FloatArray:
    """Points along wall segments ``(N, 4)`` (x1, y1, x2, y2), ``step`` apart, ends included."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    out = [np.zeros((0, 2))]
    for x1, y1, x2, y2 in w:
        n = max(int(math.ceil(math.hypot(x2 - x1, y2 - y1) / step)), 1)
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        out.append(np.array([x1, y1]) + t * np.array([x2 - x1, y2 - y1]))
    return np.vstack(out)


def _to_axes(xy: FloatArray, axis: float) -> FloatArray:
    """Points ``(N, 2)`` as (along, across) the building's axis ``axis`` (rad)."""
    c, s = math.cos(axis), math.sin(axis)
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([p[:, 0] * c + p[:, 1] * s, -p[:, 0] * s + p[:, 1] * c])


def _from_axes(u: float, v: float, axis: float) -> tuple[float, float]:
    c, s = math.cos(axis), math.sin(axis)
    return u * c - v * s, u * s + v * c


def _parting(
    st: FloatArray, s0: float, s1: float, t0: float, t1: float
) -> tuple[float, float, float] | None:
    """The parting wall among points ``st`` ``(N, 2)`` (s along a candidate wall, t across
    it) of the box ``[s0, s1] x [t0, t1]``: (t, covered share, widest gap) of the best one,
    None when there is none (module docstring)."""
    width = s1 - s0
    if t1 - t0 < 2 * MIN_PART or width <= 2 * END_M:
        return None
    s, t = st[:, 0], st[:, 1]
    keep = (
        (s > s0 + SIDE_M)
        & (s < s1 - SIDE_M)
        & (t > t0 + MIN_PART - BAND_M)
        & (t < t1 - MIN_PART + BAND_M)
    )
    if not keep.any():
        return None
    n_s = int(math.ceil(width / BIN_M))
    n_t = int(math.ceil((t1 - t0) / BIN_M))
    occ = np.zeros((n_t, n_s), dtype=bool)
    si = np.clip(((s[keep] - s0) / BIN_M).astype(int), 0, n_s - 1)
    ti = np.clip(((t[keep] - t0) / BIN_M).astype(int), 0, n_t - 1)
    occ[ti, si] = True
    k_band = max(int(round(BAND_M / BIN_M)), 1)
    lo = int(math.floor(MIN_PART / BIN_M))
    hi = n_t - lo - k_band
    best: tuple[float, float, float] | None = None
    centres = s0 + (np.arange(n_s) + 0.5) * BIN_M
    end_bins = max(int(round(END_PIECE_M / BIN_M)), 1)
    for k in range(lo, hi + 1):
        band: np.ndarray = np.asarray(occ[k : k + k_band].any(axis=0))
        cols = np.flatnonzero(band)
        if len(cols) < 2:
            continue
        share = len(cols) * BIN_M / width
        if share < COVER_SHARE:
            continue
        if centres[cols[0]] > s0 + END_M or centres[cols[-1]] < s1 - END_M:
            continue
        # a piece of wall at each end, END_PIECE_M long (one bin missed allowed)
        first, last = int(cols[0]), int(cols[-1])
        if np.count_nonzero(band[first : first + end_bins + 1]) < end_bins:
            continue
        if np.count_nonzero(band[max(last - end_bins, 0) : last + 1]) < end_bins:
            continue
        gap = float(np.diff(centres[cols]).max() - BIN_M) if len(cols) > 1 else 0.0
        if gap > GAP_MAX:
            continue
        if best is None or share > best[1]:
            best = (t0 + (k + k_band / 2) * BIN_M, share, gap)
    return best


def parted_rooms(
    rooms: list[tuple[int, FloatArray]],
    axis: float,
    occupied: FloatArray,
    walls: FloatArray,
) -> list[Parting]:
    """The rooms parted by a wall they hold (module docstring): ``rooms`` (id, corners
    ``(K, 2)``, m, world), the building's ``axis`` (rad), the grid's ``occupied`` cell
    centres ``(N, 2)`` and the line map's ``walls`` ``(M, 4)``; one each (the wall covering
    the most of the room's width)."""
    pts = np.vstack([np.asarray(occupied, dtype=float).reshape(-1, 2), wall_points(walls)])
    uv = _to_axes(pts, axis)
    out = []
    for rid, corners in rooms:
        c = _to_axes(corners, axis)
        u0, v0 = c.min(axis=0)
        u1, v1 = c.max(axis=0)
        box = (uv[:, 0] >= u0 - SIDE_M) & (uv[:, 0] <= u1 + SIDE_M)
        box &= (uv[:, 1] >= v0 - SIDE_M) & (uv[:, 1] <= v1 + SIDE_M)
        p = uv[box]
        found: list[tuple[float, float, float, bool]] = []
        # a wall along the axis (t = across), then one across it (t = along)
        along = _parting(p, u0, u1, v0, v1)
        if along is not None:
            found.append((*along, True))
        across = _parting(p[:, ::-1], v0, v1, u0, u1)
        if across is not None:
            found.append((*across, False))
        if not found:
            continue
        t, share, gap, is_along = max(found, key=lambda f: f[1])
        u, v = ((u0 + u1) / 2, t) if is_along else (t, (v0 + v1) / 2)
        x, y = _from_axes(u, v, axis)
        out.append(Parting(rid, x, y, is_along, share, gap))
    return out


def parted_model_rooms(model: WorldModel) -> list[Parting]:
    """The explored rooms of ``model`` parted by a wall they hold (``parted_rooms``), from
    its own grid (the one its rooms were cut from; none, the line map alone) and walls."""
    occupied = np.zeros((0, 2))
    g = model.occupancy
    if g is not None:
        r, c = np.nonzero(decode_states(g.cells, (g.rows, g.cols)) == OCCUPIED)
        occupied = np.column_stack([g.origin[0] + c * g.resolution, g.origin[1] + r * g.resolution])
    rooms = [
        (r.id, np.array([[k.x, k.y] for k in r.corners]))
        for r in model.rooms
        if r.kind == "room" and r.explored and len(r.corners) >= 3
    ]
    walls = np.asarray(model.walls, dtype=float).reshape(-1, 4)
    return parted_rooms(rooms, model.axis, occupied, walls)
