"""A world's obstacles as numpy geometry: labelled segments and circles, and clearance.

Walls are split where they run along ``annotations.parking_wall`` (within
``PARKING_TOLERANCE_M`` of it and parallel to it), so that touching the parking wall - which
the hospital mission does on purpose - is told apart from a collision. A raster draws the
parking wall a few pixels thick with bumps on its face: every piece of its outline lies
within the tolerance of the line, the short steps across it included, and is the parking
wall too. The same labelled
pieces back the physics shapes, the clearance measurements and the contact records.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.worlds.maps import MapObject, WorldMap, polygon_segments

# m: a wall piece within this of the parking wall is the parking wall: a raster's face lies
# up to half a 4-pixel wall (0.05 m at 0.025 m/px) off the annotated line, a stub drawn on it
# sticks out up to three pixels (0.075 m: ``RasterStyle.stubs``), and a pixel's rounding
# (0.025 m); what stands further out (a cabinet, a box) is not the wall
PARKING_TOLERANCE_M = 0.15
PARKING_END_M = 0.05  # m: ... and past its ends along it by at most this
PARKING_PARALLEL_RAD = 0.05  # ... if it is parallel to it within this angle
_MIN_PIECE_M = 1e-9  # drop split pieces shorter than this


@dataclass(frozen=True)
class Piece:
    """One labelled obstacle element: a wall or polygon edge segment, or a circle."""

    kind: str  # "wall" | "object"
    name: str  # "" for walls, the object's name otherwise
    segment: tuple[float, float, float, float] | None  # x1, y1, x2, y2 (m); None for circles
    circle: tuple[float, float, float] | None  # cx, cy, r (m); None for segments
    parking: bool = False

    @property
    def label(self) -> str:
        return (
            "parking_wall"
            if self.parking
            else (self.kind if not self.name else f"{self.kind}:{self.name}")
        )


def split_along_parking_wall(
    segments: FloatArray, parking_wall: tuple[tuple[float, float], tuple[float, float]] | None
) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Wall segments cut where they run along the parking wall, and the parking mask."""
    segs = np.asarray(segments, dtype=float).reshape(-1, 4)
    if parking_wall is None or len(segs) == 0:
        return segs, np.zeros(len(segs), dtype=bool)
    p0 = np.asarray(parking_wall[0], dtype=float)
    p1 = np.asarray(parking_wall[1], dtype=float)
    length = float(np.hypot(*(p1 - p0)))
    if length == 0.0:
        return segs, np.zeros(len(segs), dtype=bool)
    u = (p1 - p0) / length
    nrm = np.array([-u[1], u[0]])
    out: list[tuple[float, float, float, float]] = []
    flags: list[bool] = []
    sin_tol = math.sin(PARKING_PARALLEL_RAD)
    for seg in segs:
        a, b = seg[0:2], seg[2:4]
        e = b - a
        seg_len = float(np.hypot(*e))
        off_a, off_b = float((a - p0) @ nrm), float((b - p0) @ nrm)
        parallel = seg_len > 0 and abs(float(e @ nrm)) <= sin_tol * seg_len
        near = max(abs(off_a), abs(off_b)) <= PARKING_TOLERANCE_M
        if near and not parallel:
            # a step across the drawn face (a bump's side), wholly in the band
            mid = float(((a + b) / 2 - p0) @ u)
            out.append(tuple(seg.tolist()))
            flags.append(-PARKING_END_M <= mid <= length + PARKING_END_M)
            continue
        if not (parallel and near):
            out.append(tuple(seg.tolist()))
            flags.append(False)
            continue
        # Cut at the parameters where the projection leaves [-tol, L + tol].
        sa, sb = float((a - p0) @ u), float((b - p0) @ u)
        lo, hi = -PARKING_END_M, length + PARKING_END_M
        cuts = sorted(
            {0.0, 1.0}
            | {(s - sa) / (sb - sa) for s in (lo, hi) if sb != sa and 0 < (s - sa) / (sb - sa) < 1}
        )
        for t0, t1 in zip(cuts[:-1], cuts[1:], strict=True):
            q0, q1 = a + t0 * e, a + t1 * e
            if float(np.hypot(*(q1 - q0))) < _MIN_PIECE_M:
                continue
            mid = float(((q0 + q1) / 2 - p0) @ u)
            out.append((float(q0[0]), float(q0[1]), float(q1[0]), float(q1[1])))
            flags.append(lo <= mid <= hi)
    return np.asarray(out, dtype=float).reshape(-1, 4), np.asarray(flags, dtype=bool)


class Obstacles:
    """The labelled pieces present in the world now, with vectorised clearance."""

    def __init__(self, world_map: WorldMap) -> None:
        walls, parking = split_along_parking_wall(
            world_map.walls, world_map.annotations.parking_wall
        )
        self.pieces: list[Piece] = [
            Piece("wall", "", tuple(s.tolist()), None, bool(p))
            for s, p in zip(walls, parking, strict=True)
        ]
        self._hidden = [o for o in world_map.objects if o.appears != "always"]
        for obj in world_map.objects:
            if obj.appears == "always":
                self.pieces.extend(object_pieces(obj))
        self._rebuild()

    @property
    def has_hidden(self) -> bool:
        return bool(self._hidden)

    def reveal_hidden(self) -> list[Piece]:
        """Add the objects that appear only later; returns the new pieces."""
        new = [p for obj in self._hidden for p in object_pieces(obj)]
        self._hidden = []
        self.pieces.extend(new)
        self._rebuild()
        return new

    def add_pieces(self, pieces: list[Piece]) -> None:
        """Add pieces (a closed door, an object stepping in)."""
        self.pieces.extend(pieces)
        self._rebuild()

    def remove_object(self, name: str) -> None:
        """Take the pieces of object ``name`` out of the world (an object that left)."""
        self.pieces = [p for p in self.pieces if not (p.kind == "object" and p.name == name)]
        self._rebuild()

    def translate_object(self, name: str, pieces: list[Piece], dx: float, dy: float) -> None:
        """Put object ``name`` at its ``pieces`` moved by (dx, dy) m (a moving object)."""
        kept = [p for p in self.pieces if not (p.kind == "object" and p.name == name)]
        self.pieces = kept + [translated(p, dx, dy) for p in pieces]
        self._rebuild()

    def _rebuild(self) -> None:
        seg_idx = [i for i, p in enumerate(self.pieces) if p.segment is not None]
        cir_idx = [i for i, p in enumerate(self.pieces) if p.circle is not None]
        self._seg_piece = np.asarray(seg_idx, dtype=int)
        self._cir_piece = np.asarray(cir_idx, dtype=int)
        segs = np.asarray([self.pieces[i].segment for i in seg_idx], dtype=float).reshape(-1, 4)
        self.segments = segs
        self.circles = np.asarray([self.pieces[i].circle for i in cir_idx], dtype=float).reshape(
            -1, 3
        )
        self._a = segs[:, 0:2]
        self._d = segs[:, 2:4] - segs[:, 0:2]
        len2 = np.einsum("ij,ij->i", self._d, self._d)
        self._inv_len2 = np.where(len2 > 0, 1.0 / np.where(len2 > 0, len2, 1.0), 0.0)
        flags = np.asarray([p.parking for p in self.pieces], dtype=bool)
        self.parking_mask = flags
        self._seg_parking = flags[self._seg_piece] if len(seg_idx) else np.zeros(0, dtype=bool)

    def laser_segments(self) -> FloatArray:
        """All segments the laser sees (walls and polygon edges), ``(M, 4)``."""
        return self.segments

    def piece_distances(self, points: FloatArray) -> FloatArray:
        """Distance from each point ``(P, 2)`` to each piece's boundary, ``(P, n_pieces)``, m.

        Circles count their outside boundary: negative inside.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.empty((len(pts), len(self.pieces)))
        if len(self._seg_piece):
            rel = pts[:, None, :] - self._a[None, :, :]
            t = np.clip(np.einsum("pmk,mk->pm", rel, self._d) * self._inv_len2, 0.0, 1.0)
            gap = rel - t[:, :, None] * self._d[None, :, :]
            out[:, self._seg_piece] = np.hypot(gap[..., 0], gap[..., 1])
        if len(self._cir_piece):
            c = self.circles
            out[:, self._cir_piece] = (
                np.hypot(pts[:, 0:1] - c[None, :, 0], pts[:, 1:2] - c[None, :, 1]) - c[None, :, 2]
            )
        return out

    def clearances(
        self, points: FloatArray, radius: float = ROBOT_RADIUS
    ) -> tuple[FloatArray, FloatArray]:
        """Per point: clearance of a disc to the nearest non-parking piece, and to the parking
        wall (``inf`` where there is none), m; negative when overlapping."""
        d = self.piece_distances(points) - radius
        n = len(d)
        inf = np.full(n, np.inf)
        park = self.parking_mask
        other = d[:, ~park].min(axis=1) if (~park).any() else inf
        parking = d[:, park].min(axis=1) if park.any() else inf
        return np.asarray(other), np.asarray(parking)


def object_pieces(obj: MapObject) -> list[Piece]:
    if obj.polygon is not None:
        return [
            Piece("object", obj.name, tuple(s.tolist()), None)
            for s in polygon_segments(obj.polygon)
        ]
    assert obj.circle is not None
    cx, cy = obj.circle.center
    return [Piece("object", obj.name, None, (float(cx), float(cy), float(obj.circle.radius)))]


def translated(piece: Piece, dx: float, dy: float) -> Piece:
    """``piece`` moved by (dx, dy) m."""
    if piece.segment is not None:
        x1, y1, x2, y2 = piece.segment
        return Piece(piece.kind, piece.name, (x1 + dx, y1 + dy, x2 + dx, y2 + dy), None)
    assert piece.circle is not None
    cx, cy, r = piece.circle
    return Piece(piece.kind, piece.name, None, (cx + dx, cy + dy, r))
