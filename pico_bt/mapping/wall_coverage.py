"""Which stretches of a hallway's walls are known to hold no door not counted yet.

A hallway's doors are plain openings 0.5-1.5 m wide in its side walls (or its end wall). A
stretch of wall seen as wall points no more than ``2 * half_gap`` apart cannot hide one; a
stretch covered by a counted door is explained.

A wall point counts only when its neighbours in beam order agree: both lie on the same wall
line, each within ``neighbour_gap`` of it. A real laser's *mixed return* (a beam at a depth
jump reads a range between the two surfaces) seen through a doorway at a grazing angle lies
on the wall's line inside the opening; but its neighbours are the wall before the opening
and what the next beam sees beyond it: off the line (the room) or on it past the far jamb,
at least a door's width (0.5 m) from the near one. A chain of agreeing points across the
opening needs at least three points in it (``0.5 / neighbour_gap > 3``), and only the two
beams beside a jump can be mixed, so mixed returns alone can never make an opening seen. Driving the corridor, PICO may stop once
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

BoolArray = npt.NDArray[np.bool_]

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
# is one scan's, a wall is there in every scan.
MIN_SCANS = 2
# m: a wall point counts only with both its neighbours in beam order on the same wall line
# within this distance: less than a third of the narrowest door (0.5 m), so the two mixed
# returns a depth jump can make cannot bridge an opening (module docstring). Far down a
# hallway, where the wall's points are further apart, the wall is counted as PICO comes nearer.
NEIGHBOUR_GAP = 0.15
# m: an opening that begins where the drive set off, no longer than the widest door (1.5 m)
# with the half gaps beside it, is left to the drive back: its near jamb is behind PICO's
# field of view from the start on (a door beside and behind the start is never counted
# driving away from it), and driving back toward the start PICO faces it and counts it.
BESIDE_START = 1.5 + 2 * HALF_GAP
# m: the localised pose drifts from the hallway measured at the start (the generated map of
# seed 8011: both side walls seen 0.15 m to the right of their lines, 1 degree turned, 15 m down
# the hallway, beyond WALL_TOL and DOOR_ON_WALL: its last door never counted, its walls never
# seen). How far the walls are seen beside their lines is read from the side-wall points
# this close to a line (a room's wall behind a door lies 1 m or more beyond it) ...
OFFSET_BAND = 0.3
# ... at most this far behind and ahead of PICO along the hallway (dense points, and the
# drift's turn makes little of the offset over 4 m) ...
OFFSET_BEHIND = 1.0
OFFSET_AHEAD = 3.0
# ... needing this many of them (one side wall's 3 m ahead holds hundreds) ...
OFFSET_MIN_POINTS = 20
# ... and is taken only beyond this (m): laser noise and the hallway's fit are centimetres,
# within WALL_TOL, and where the pose has not drifted the lines are kept as measured.
OFFSET_DEADBAND = 0.05


@dataclass(frozen=True)
class WallCoverageParams:
    cell: float = CELL
    half_gap: float = HALF_GAP
    wall_tol: float = WALL_TOL
    door_tol: float = DOOR_TOL
    corner: float = CORNER
    min_scans: int = MIN_SCANS
    neighbour_gap: float = NEIGHBOUR_GAP
    beside_start: float = BESIDE_START
    offset_band: float = OFFSET_BAND
    offset_behind: float = OFFSET_BEHIND
    offset_ahead: float = OFFSET_AHEAD
    offset_min_points: int = OFFSET_MIN_POINTS
    offset_deadband: float = OFFSET_DEADBAND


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


def lateral_offset(
    along: FloatArray, v: FloatArray, robot_u: float, half_v: float, params: WallCoverageParams
) -> float:
    """How far (m, along ``v``) a scan sees the hallway's side walls beside their measured
    lines at ``v = +-half_v``: the median offset of the side-wall points near PICO, 0 when
    there are too few or it is within ``offset_deadband``."""
    band = min(params.offset_band, 0.5 * half_v)
    near = (along > robot_u - params.offset_behind) & (along < robot_u + params.offset_ahead)
    off = v - np.where(v < 0.0, -half_v, half_v)
    pick = near & (np.abs(off) < band)
    if np.count_nonzero(pick) < params.offset_min_points:
        return 0.0
    dv = float(np.median(off[pick]))
    return dv if abs(dv) > params.offset_deadband else 0.0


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
        """One scan's points (``along``, ``v``) in beam order; ``end``: the end wall's
        ``along``. Only points whose neighbours agree count (``agreeing``)."""
        h, tol = self.p.half_gap, self.p.wall_tol
        for side, wall_v in enumerate((-self.half_v, self.half_v)):
            a = along[self.agreeing(along, v, np.abs(v - wall_v) < tol)]
            _mark(self.sides[side], self.lo, self.p.cell, a - h, a + h)
        if end is not None:
            on = (np.abs(along - end) < tol) & (np.abs(v) <= self.half_v + tol)
            w = v[self.agreeing(along, v, on)]
            _mark(self.end, self.end_lo, self.p.cell, w - h, w + h)

    def agreeing(self, along: FloatArray, v: FloatArray, on: npt.NDArray[np.bool_]) -> BoolArray:
        """The points ``on`` a wall line whose two neighbours in beam order are on it too,
        each within ``neighbour_gap``: a mixed return beside a doorway has one neighbour
        off the line or across the opening."""
        ok = np.zeros(len(on), dtype=bool)
        if len(on) < 3:
            return ok
        near = np.hypot(np.diff(along), np.diff(v)) <= self.p.neighbour_gap
        link = near & on[:-1] & on[1:]  # point k and k + 1 agree
        ok[1:-1] = on[1:-1] & link[:-1] & link[1:]
        return ok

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

    def unseen(self, start: float, end: float, *, leave_start: bool = True) -> float:
        """Metres of wall not known to be door-free from ``start`` to the end wall at ``end``
        (both side walls, then the end wall); 0 when driving on would show nothing new. With
        ``leave_start`` an unseen stretch of a side wall that begins at ``start`` and is at
        most ``beside_start`` long is not counted: it is left to the drive back
        (``BESIDE_START``)."""
        c, k = self.p.cell, self.p.corner
        i0 = max(int(np.floor((start - self.lo) / c)), 0)
        i1 = min(int(np.floor((end - k - self.lo) / c)), self.sides.shape[1])
        m = self.p.min_scans
        sides = 0
        for cells in self.sides[:, i0:i1] < m:
            lead = int(np.argmin(cells)) if not cells.all() else len(cells)
            if leave_start and lead * c <= self.p.beside_start:  # where the drive set off
                cells = cells[lead:]
            sides += int(np.count_nonzero(cells))
        j0 = int(np.ceil(k / c))
        j1 = len(self.end) - j0
        ends = int(np.count_nonzero(self.end[j0:j1] < m)) if j1 > j0 else 0
        return (sides + ends) * c
