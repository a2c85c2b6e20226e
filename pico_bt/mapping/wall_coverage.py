"""Which stretches of a hallway's walls are known to hold no door not counted yet.

A hallway's doors are plain openings 0.5-1.5 m wide in its side walls (or its end wall). A
stretch of wall seen as wall points no more than ``2 * half_gap`` apart cannot hide one; a
stretch covered by a counted door is explained. Driving the corridor, PICO may stop once
every stretch from where it is to the end wall, and the end wall itself, is one or the
other: driving on would show nothing new (``ExploreCorridor``'s ``stop_when_seen``).

Coordinates are the hallway rectangle's frame (``Rectangle.to_frame``) with ``u`` turned
along the direction of travel (``sign``); cells are ``CELL`` long. Pure numpy, plain data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray

# m: the cells the walls are split into along their length.
CELL = 0.05
# m: a wall point covers this far either side along its wall: two points farther apart than
# twice this (0.3 m) leave a gap a door (at least 0.5 m wide, the challenge rules) could be in.
HALF_GAP = 0.15
# m: a point this close to a wall's line is on that wall (laser noise and the hallway's fit
# are centimetres; a room's wall behind a door is 1 m or more further away).
WALL_TOL = 0.12
# m: a counted door this close to a wall's line is in that wall.
DOOR_TOL = 0.2
# m: the last stretch before a corner is not asked for (its points are the corner's).
CORNER = 0.1
# A cell is seen once wall points fell on it in this many scans: a stray return in a doorway
# is one scan's, a wall is there in every scan (all points count, not only those backed by
# their neighbours: far down a hallway the wall's points are 0.1-0.3 m apart).
MIN_SCANS = 2


@dataclass(frozen=True)
class WallCoverageParams:
    cell: float = CELL
    half_gap: float = HALF_GAP
    wall_tol: float = WALL_TOL
    door_tol: float = DOOR_TOL
    corner: float = CORNER
    min_scans: int = MIN_SCANS


def _mark(
    seen: npt.NDArray[np.int32], lo: float, cell: float, a: FloatArray, b: FloatArray, n_: int = 1
) -> None:
    """Add ``n_`` to the cells of ``seen`` (cell 0 starts at ``lo``) overlapping any
    ``[a_i, b_i]`` (once per call however many overlap)."""
    n = len(seen)
    if n == 0 or len(a) == 0:
        return
    i0 = np.clip(np.floor((a - lo) / cell).astype(int), 0, n)
    i1 = np.clip(np.ceil((b - lo) / cell).astype(int), 0, n)
    keep = i1 > i0
    diff = np.zeros(n + 1, dtype=int)
    np.add.at(diff, i0[keep], 1)
    np.add.at(diff, i1[keep], -1)
    seen += n_ * (np.cumsum(diff[:n]) > 0)


class WallCoverage:
    """The side walls at ``v = -half_v`` and ``+half_v`` over ``along`` in ``[lo, hi]``, and
    the end wall across ``v`` in ``[-half_v, half_v]`` at ``end`` (known later)."""

    def __init__(
        self, lo: float, hi: float, half_v: float, params: WallCoverageParams | None = None
    ) -> None:
        self.p = params or WallCoverageParams()
        self.lo, self.half_v = lo, half_v
        n = max(int(np.ceil((hi - lo) / self.p.cell)), 1)
        # scans that saw each cell; 0: the wall at v = -half_v, 1: at v = +half_v
        self.sides = np.zeros((2, n), dtype=np.int32)
        self.end_lo = -half_v
        self.end = np.zeros(max(int(np.ceil(2 * half_v / self.p.cell)), 1), dtype=np.int32)

    def add_points(self, along: FloatArray, v: FloatArray, end: float | None) -> None:
        """One scan's points (``along``, ``v``); ``end``: the end wall's ``along``."""
        h, tol = self.p.half_gap, self.p.wall_tol
        for side, wall_v in enumerate((-self.half_v, self.half_v)):
            a = along[np.abs(v - wall_v) < tol]
            _mark(self.sides[side], self.lo, self.p.cell, a - h, a + h)
        if end is not None:
            on = (np.abs(along - end) < tol) & (np.abs(v) <= self.half_v + tol)
            _mark(self.end, self.end_lo, self.p.cell, v[on] - h, v[on] + h)

    def add_door(self, along: FloatArray, v: FloatArray, end: float | None) -> None:
        """A counted door's two jambs (``along``, ``v`` each of 2): its opening is explained."""
        h, tol = self.p.half_gap, self.p.door_tol
        for side, wall_v in enumerate((-self.half_v, self.half_v)):
            if np.all(np.abs(v - wall_v) < tol):
                lo, hi = float(along.min()) - h, float(along.max()) + h
                self._explain(self.sides[side], self.lo, lo, hi)
        if end is not None and np.all(np.abs(along - end) < tol):
            lo, hi = float(v.min()) - h, float(v.max()) + h
            self._explain(self.end, self.end_lo, lo, hi)

    def _explain(self, cells: npt.NDArray[np.int32], lo: float, a: float, b: float) -> None:
        _mark(cells, lo, self.p.cell, np.array([a]), np.array([b]), self.p.min_scans)

    def unseen(self, start: float, end: float) -> float:
        """Metres of wall not known to be door-free from ``start`` to the end wall at ``end``
        (both side walls, then the end wall); 0 when driving on would show nothing new."""
        c, k = self.p.cell, self.p.corner
        i0 = max(int(np.floor((start - self.lo) / c)), 0)
        i1 = min(int(np.floor((end - k - self.lo) / c)), self.sides.shape[1])
        m = self.p.min_scans
        sides = int(np.count_nonzero(self.sides[:, i0:i1] < m)) if i1 > i0 else 0
        j0 = int(np.ceil(k / c))
        j1 = len(self.end) - j0
        ends = int(np.count_nonzero(self.end[j0:j1] < m)) if j1 > j0 else 0
        return (sides + ends) * c
