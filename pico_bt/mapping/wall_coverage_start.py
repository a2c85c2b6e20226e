"""Whether the hallway's side walls beside and behind the start are known to hold no door.

A door whose opening lies from just behind to just beside the start is missed both ways
along the hallway: the corridor drive sets off with its near jamb in the laser's unseen rear
(in view a few scans, too few to count it), and the drive back stops 0.5 m before the
parking wall with its far jamb behind (often still turning from the last room's door as it
passes). ``BesideStart`` gathers, over every drive of the corridor (both ways), which
stretches of both side walls from the parking wall to ``beside_start`` past the start were
seen as wall or are a counted door (``pico_bt.mapping.wall_coverage``, the same rules as the
corridor drive's early stop); only when some of it was not does PICO need to stand there and
look along the hallway.

Coordinates are the frame of the hallway as measured at the start (its rectangle's centre
and axis, kept here: the rectangle is re-measured later), the parking wall at ``-half_u``.
Pure numpy, plain data.
"""

from __future__ import annotations

import copy

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.wall_coverage import WallCoverage, WallCoverageParams


class BesideStart:
    """The side walls from the parking wall of ``frame`` to ``beside_start`` past
    ``start_u`` (the start's ``u`` in ``frame``), seen over the drives of the corridor."""

    def __init__(
        self, frame: Rectangle, start_u: float, params: WallCoverageParams | None = None
    ) -> None:
        self.frame = frame
        self.p = params or WallCoverageParams()
        self.back = -frame.half_u  # the parking wall, u
        self.end = start_u + self.p.beside_start
        self.walls = WallCoverage(self.back, self.end, frame.half_v, self.p)

    def copy(self) -> BesideStart:
        return copy.deepcopy(self)

    def add_scan(self, xy: FloatArray, dv: float = 0.0) -> bool:
        """One scan's points (global, in beam order); ``dv``: how far the hallway's walls are
        seen beside their measured lines in this scan (``wall_coverage.lateral_offset``).
        True when what is known changed (a cell's count below ``min_scans`` grew)."""
        uv = self.frame.to_frame(xy)
        before = np.minimum(self.walls.sides, self.p.min_scans)
        self.walls.add_points(uv[:, 0], uv[:, 1] - dv, None)
        np.minimum(self.walls.sides, self.p.min_scans, out=self.walls.sides)
        return not np.array_equal(before, self.walls.sides)

    def add_door(self, p1: FloatArray, p2: FloatArray, dv: float = 0.0) -> None:
        """A counted door's jambs (global): its opening is explained."""
        uv = self.frame.to_frame(np.array([p1, p2], dtype=float))
        self.walls.add_door(uv[:, 0], uv[:, 1] - dv, None)
        np.minimum(self.walls.sides, self.p.min_scans, out=self.walls.sides)

    def set_back(self, wall: FloatArray) -> None:
        """The parking wall as the drive back measured it (a point on it, global): it was
        assumed 1 m behind the start, the farthest the rules allow, until seen."""
        u = float(self.frame.to_frame(np.asarray(wall, dtype=float))[0])
        self.back = min(max(u, self.walls.lo), self.end)

    def unseen(self) -> float:
        """Metres of the two side walls' stretch not known to be door-free (the last
        ``corner`` before the parking wall is not asked for: its points are the corner's)."""
        c = self.p.cell
        i0 = int(np.ceil((self.back + self.p.corner - self.walls.lo) / c - 1e-9))
        return float(np.count_nonzero(self.walls.sides[:, i0:] < self.p.min_scans)) * c
