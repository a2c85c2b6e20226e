"""Rooms and the hallway as rectangles, and door sightings gathered over many scans.

The challenge's rooms and hallway are convex rectangles (``specs/mission.md``, challenge 2),
so a room is known once its four walls are: this module fits them from wall lines and keeps
the doors that lie on them. Pure functions and small value objects, global frame, metres
and radians.

* ``dominant_axis``: the walls of a rectangular room are parallel or perpendicular, so their
  directions agree modulo 90 degrees. The axis is the length-weighted circular mean of the
  segment directions taken four times (the standard trick for an angle defined modulo
  ``2 pi / 4``: average the unit vectors of ``4 theta``, then divide the angle by four).
* ``fit_rectangle``: seen from a point inside a convex room, each of its walls is the
  *nearest* wall line in its direction; lines seen through a door lie beyond it. The fit
  works in the frame of the axis at the viewpoint: the nearest long line parallel to the
  axis on the left and on the right give the side walls, then the nearest perpendicular
  lines ahead and behind that lie between them give the end walls; each is the
  length-weighted mean of the lines within ``SAME_WALL`` of the nearest one.
* ``DoorTracker``: door sightings (global) from many scans, clustered by their centre; a
  door is kept when it was seen in at least ``min_count`` scans, with its average jambs and
  their spread. Standing still over 10 scans with ``min_count = 5`` this is the team's
  feature averaging; while driving it gathers every sighting of a door as it goes by.
* ``doors_on_rectangle``: the averaged doors that lie in a wall of a rectangle (a door of
  that room), not beyond it (a door of another room, seen through an opening).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pico_bt.core.frozen import frozen_array
from pico_bt.core.io import FloatArray

# Wall lines shorter than this are clutter or a jamb's face, not a wall of the room (m).
MIN_WALL_LENGTH = 0.3
# Lines within this angle of the axis (or of its normal) count as parallel (or perpendicular).
PARALLEL_TOLERANCE = math.radians(8.0)
# Lines within this distance (m) of the nearest one in a direction are the same wall.
SAME_WALL = 0.08
# A wall is at least this far (m) from the viewpoint: the robot's own disc is 0.2 m.
MIN_WALL_DISTANCE = 0.25
# Two sightings whose centres lie this close (m) are the same door ...
DOOR_MATCH = 0.3
# ... when their widths differ by less than this (m).
DOOR_WIDTH_MATCH = 0.3
# A door lies in a wall of a rectangle when its centre is within this of the wall (m) ...
DOOR_ON_WALL = 0.15
# ... and its span within this angle of the wall's direction.
DOOR_ON_WALL_ANGLE = math.radians(15.0)


def wrap(a: float) -> float:
    """``a`` wrapped to [-pi, pi), rad."""
    return float((a + math.pi) % (2.0 * math.pi) - math.pi)


def _as_segments(segments: FloatArray) -> FloatArray:
    return np.asarray(segments, dtype=float).reshape(-1, 4)


def segment_lengths(segments: FloatArray) -> FloatArray:
    s = _as_segments(segments)
    return np.asarray(np.hypot(s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]))


# --- rectangles ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Rectangle:
    """A rectangle in the global frame: centre, axis direction and half sizes (m, rad).

    Its frame has ``u`` along ``angle`` and ``v`` to the left of it, origin at the centre.
    """

    cx: float
    cy: float
    angle: float
    half_u: float
    half_v: float

    @property
    def centre(self) -> FloatArray:
        return np.array([self.cx, self.cy])

    @property
    def axis(self) -> FloatArray:
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def normal(self) -> FloatArray:
        return np.array([-math.sin(self.angle), math.cos(self.angle)])

    def to_frame(self, pts: FloatArray) -> FloatArray:
        """Global points ``(N, 2)`` or ``(2,)`` as ``(u, v)`` from the centre."""
        d = np.asarray(pts, dtype=float) - self.centre
        return np.stack([d @ self.axis, d @ self.normal], axis=-1)

    def from_frame(self, uv: FloatArray) -> FloatArray:
        q = np.asarray(uv, dtype=float)
        return np.asarray(self.centre + q[..., 0:1] * self.axis + q[..., 1:2] * self.normal)

    def corners(self) -> FloatArray:
        """The four corners ``(4, 2)``, counter-clockwise from (-u, -v)."""
        hu, hv = self.half_u, self.half_v
        return self.from_frame(np.array([[-hu, -hv], [hu, -hv], [hu, hv], [-hu, hv]]))

    def sides(self) -> FloatArray:
        """The four walls as segments ``(4, 4)``: -v side, +u end, +v side, -u end."""
        c = self.corners()
        return np.hstack([c, np.roll(c, -1, axis=0)])

    def inside(self, pts: FloatArray, margin: float = 0.0) -> np.ndarray:
        """Mask of points at least ``margin`` inside the rectangle (negative: outside by)."""
        uv = np.atleast_2d(self.to_frame(pts))
        return np.asarray(
            (np.abs(uv[:, 0]) <= self.half_u - margin) & (np.abs(uv[:, 1]) <= self.half_v - margin)
        )

    def contains(self, p: FloatArray, margin: float = 0.0) -> bool:
        return bool(self.inside(np.asarray(p, dtype=float).reshape(1, 2), margin)[0])

    @property
    def size(self) -> tuple[float, float]:
        return 2.0 * self.half_u, 2.0 * self.half_v

    @staticmethod
    def from_limits(
        origin: FloatArray, angle: float, u0: float, u1: float, v0: float, v1: float
    ) -> Rectangle:
        """The rectangle ``[u0, u1] x [v0, v1]`` in the frame at ``origin`` along ``angle``."""
        c, s = math.cos(angle), math.sin(angle)
        um, vm = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
        o = np.asarray(origin, dtype=float)
        centre = o + um * np.array([c, s]) + vm * np.array([-s, c])
        return Rectangle(
            float(centre[0]), float(centre[1]), wrap(angle), 0.5 * (u1 - u0), 0.5 * (v1 - v0)
        )

    @staticmethod
    def from_corners(corners: FloatArray) -> Rectangle:
        """The rectangle through (about) four corners; the axis is their dominant direction."""
        c = np.asarray(corners, dtype=float).reshape(-1, 2)
        if len(c) < 3:
            raise ValueError("a rectangle needs at least three corners")
        centre = c.mean(axis=0)
        # order around the centre, then the edges give the directions
        order = np.argsort(np.arctan2(c[:, 1] - centre[1], c[:, 0] - centre[0]))
        ring = c[order]
        edges = np.hstack([ring, np.roll(ring, -1, axis=0)])
        angle = dominant_axis(edges, 0.0, min_length=0.0)
        axis = np.array([math.cos(angle), math.sin(angle)])
        normal = np.array([-axis[1], axis[0]])
        u = (c - centre) @ axis
        v = (c - centre) @ normal
        return Rectangle.from_limits(
            centre, angle, float(u.min()), float(u.max()), float(v.min()), float(v.max())
        )


# --- fitting ------------------------------------------------------------------------------


def dominant_axis(segments: FloatArray, guess: float, min_length: float = MIN_WALL_LENGTH) -> float:
    """The walls' common direction modulo 90 degrees, nearest to ``guess`` (rad).

    Length-weighted circular mean of ``4 theta`` (module docstring). ``guess`` is returned
    when no segment is long enough.
    """
    s = _as_segments(segments)
    length = segment_lengths(s)
    keep = length >= min_length
    if not keep.any():
        return wrap(guess)
    theta = np.arctan2(s[keep, 3] - s[keep, 1], s[keep, 2] - s[keep, 0])
    w = length[keep]
    z = np.sum(w * np.exp(4j * (theta - guess)))
    if abs(z) < 1e-9:
        return wrap(guess)
    return wrap(guess + float(np.angle(z)) / 4.0)


@dataclass(frozen=True)
class RectangleFit:
    """The walls found around a viewpoint, in its axis frame (``u`` along ``angle``), m.

    A side not seen is ``None``. ``rectangle`` needs all four.
    """

    origin: tuple[float, float]
    angle: float
    u_min: float | None  # the wall behind (u < 0)
    u_max: float | None  # the wall ahead
    v_min: float | None  # the wall on the right
    v_max: float | None  # the wall on the left

    @property
    def complete(self) -> bool:
        return None not in (self.u_min, self.u_max, self.v_min, self.v_max)

    def rectangle(self) -> Rectangle:
        if not self.complete:
            raise ValueError("not every wall of the room was found")
        assert self.u_min is not None and self.u_max is not None
        assert self.v_min is not None and self.v_max is not None
        return Rectangle.from_limits(
            np.asarray(self.origin), self.angle, self.u_min, self.u_max, self.v_min, self.v_max
        )


def _nearest_wall(
    offsets: FloatArray, lengths: FloatArray, sign: float, min_distance: float, same: float
) -> float | None:
    """Length-weighted offset of the nearest wall on one side (``sign`` +1 or -1)."""
    d = sign * offsets
    ok = d >= min_distance
    if not ok.any():
        return None
    nearest = float(d[ok].min())
    group = ok & (d <= nearest + same)
    return float(sign * np.average(d[group], weights=lengths[group]))


def fit_rectangle(
    segments: FloatArray,
    viewpoint: FloatArray,
    angle: float,
    *,
    min_length: float = MIN_WALL_LENGTH,
    tolerance: float = PARALLEL_TOLERANCE,
    same_wall: float = SAME_WALL,
    min_distance: float = MIN_WALL_DISTANCE,
) -> RectangleFit:
    """The four walls around ``viewpoint`` among global wall ``segments`` (module docstring)."""
    s = _as_segments(segments)
    origin = np.asarray(viewpoint, dtype=float)
    c, sn = math.cos(angle), math.sin(angle)
    rot = np.array([[c, sn], [-sn, c]])  # global -> frame
    a = (s[:, 0:2] - origin) @ rot.T
    b = (s[:, 2:4] - origin) @ rot.T
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    long_enough = length >= min_length
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_u = np.abs(d[:, 0]) / np.where(length > 0, length, 1.0)
    along_u = long_enough & (cos_u >= math.cos(tolerance))  # parallel to the axis
    along_v = long_enough & (cos_u <= math.sin(tolerance))  # perpendicular to it
    v_of = 0.5 * (a[:, 1] + b[:, 1])
    u_of = 0.5 * (a[:, 0] + b[:, 0])
    u_lo, u_hi = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    v_lo, v_hi = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])

    def sides(mask: np.ndarray) -> tuple[float | None, float | None]:
        return (
            _nearest_wall(v_of[mask], length[mask], -1.0, min_distance, same_wall),
            _nearest_wall(v_of[mask], length[mask], 1.0, min_distance, same_wall),
        )

    def ends(mask: np.ndarray) -> tuple[float | None, float | None]:
        return (
            _nearest_wall(u_of[mask], length[mask], -1.0, min_distance, same_wall),
            _nearest_wall(u_of[mask], length[mask], 1.0, min_distance, same_wall),
        )

    v_min, v_max = sides(along_u)
    # End walls must lie between the side walls (not a wall of a room seen through a door).
    lo = (v_min if v_min is not None else -np.inf) + same_wall
    hi = (v_max if v_max is not None else np.inf) - same_wall
    u_min, u_max = ends(along_v & (v_hi > lo) & (v_lo < hi))
    # Side walls, again, between the end walls.
    lo = (u_min if u_min is not None else -np.inf) + same_wall
    hi = (u_max if u_max is not None else np.inf) - same_wall
    v_min2, v_max2 = sides(along_u & (u_hi > lo) & (u_lo < hi))
    return RectangleFit(
        (float(origin[0]), float(origin[1])),
        wrap(angle),
        u_min,
        u_max,
        v_min2 if v_min2 is not None else v_min,
        v_max2 if v_max2 is not None else v_max,
    )


# --- doors over many scans ----------------------------------------------------------------


@dataclass(frozen=True)
class AveragedDoor:
    """A door seen in ``count`` scans: average jambs (global, m) and their RMS spread (m)."""

    p1: tuple[float, float]
    p2: tuple[float, float]
    count: int
    spread: float

    @property
    def centre(self) -> FloatArray:
        return 0.5 * (np.asarray(self.p1) + np.asarray(self.p2))

    @property
    def width(self) -> float:
        return float(math.dist(self.p1, self.p2))

    @property
    def direction(self) -> FloatArray:
        d = np.asarray(self.p2) - np.asarray(self.p1)
        return np.asarray(d / max(float(np.hypot(*d)), 1e-12))


@dataclass
class _Track:
    p1: list[FloatArray] = field(default_factory=list)
    p2: list[FloatArray] = field(default_factory=list)
    scans: set[int] = field(default_factory=set)

    @property
    def centre(self) -> FloatArray:
        return np.asarray(0.5 * (np.mean(self.p1, axis=0) + np.mean(self.p2, axis=0)))

    @property
    def width(self) -> float:
        return float(np.hypot(*(np.mean(self.p2, axis=0) - np.mean(self.p1, axis=0))))


class DoorTracker:
    """Door sightings over many scans, clustered by centre (module docstring)."""

    def __init__(self, match: float = DOOR_MATCH, width_match: float = DOOR_WIDTH_MATCH) -> None:
        self.match = match
        self.width_match = width_match
        self.tracks: list[_Track] = []

    def add(self, p1: FloatArray, p2: FloatArray, scan: int) -> None:
        """One sighting (jambs in the global frame) from scan number ``scan``."""
        a, b = np.asarray(p1, dtype=float), np.asarray(p2, dtype=float)
        centre, width = 0.5 * (a + b), float(np.hypot(*(b - a)))
        best, best_d = None, math.inf
        for t in self.tracks:
            d = float(np.hypot(*(t.centre - centre)))
            if d <= self.match and abs(t.width - width) <= self.width_match and d < best_d:
                best, best_d = t, d
        if best is None:
            best = _Track()
            self.tracks.append(best)
        elif float(np.hypot(*(np.mean(best.p1, axis=0) - a))) > float(
            np.hypot(*(np.mean(best.p1, axis=0) - b))
        ):
            a, b = b, a  # keep the jambs in the track's order
        best.p1.append(a)
        best.p2.append(b)
        best.scans.add(scan)

    def doors(self, min_count: int = 1) -> list[AveragedDoor]:
        """The doors seen in at least ``min_count`` scans, most often seen first."""
        out: list[AveragedDoor] = []
        for t in self.tracks:
            if len(t.scans) < min_count:
                continue
            p1, p2 = np.asarray(t.p1), np.asarray(t.p2)
            m1, m2 = p1.mean(axis=0), p2.mean(axis=0)
            dev = np.concatenate([np.hypot(*(p1 - m1).T), np.hypot(*(p2 - m2).T)])
            out.append(
                AveragedDoor(
                    (float(m1[0]), float(m1[1])),
                    (float(m2[0]), float(m2[1])),
                    len(t.scans),
                    float(np.sqrt(np.mean(dev**2))),
                )
            )
        out.sort(key=lambda d: -d.count)
        return out

    def __len__(self) -> int:
        return len(self.tracks)


@dataclass(frozen=True, eq=False)
class AveragedFeatures:
    """What standing still over a number of scans gave: averaged doors and all wall lines
    (read-only: ``frozen_array``, so the value cannot change in place)."""

    doors: tuple[AveragedDoor, ...]
    lines: FloatArray  # (K, 4) global wall lines of every scan, m
    scans: int
    viewpoint: tuple[float, float, float]  # where the robot stood (global x, y, yaw)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lines", frozen_array(self.lines))


def doors_on_rectangle(
    doors: list[AveragedDoor] | tuple[AveragedDoor, ...],
    rect: Rectangle,
    tolerance: float = DOOR_ON_WALL,
    angle_tolerance: float = DOOR_ON_WALL_ANGLE,
) -> list[AveragedDoor]:
    """The doors lying in a wall of ``rect`` (centre within ``tolerance`` of the wall line,
    span along it within ``angle_tolerance``, and between its corners)."""
    out = []
    for d in doors:
        u, v = rect.to_frame(d.centre)
        du, dv = d.direction @ rect.axis, d.direction @ rect.normal
        on_side = abs(abs(v) - rect.half_v) <= tolerance and abs(u) <= rect.half_u
        on_end = abs(abs(u) - rect.half_u) <= tolerance and abs(v) <= rect.half_v
        along_u = abs(dv) <= math.sin(angle_tolerance)
        along_v = abs(du) <= math.sin(angle_tolerance)
        if (on_side and along_u) or (on_end and along_v):
            out.append(d)
    return out


# --- where to scan a room from ---------------------------------------------------------

# m: a door's centre lies at least this far from a room's corner (a jamb wall of 0.3 m beside
# a door at least 0.6 m wide): the wall positions a door could be centred at.
DOOR_FROM_CORNER = 0.6
# rad: doors are detected up to 75 degrees off their normal; plan for 65 (a margin for noise).
SCAN_INCIDENCE = math.radians(65.0)
SCAN_RANGE = 6.0  # m: beyond this the jambs are too sparse to average well
SCAN_INSET = 0.45  # m: the scan point keeps the robot (0.2 m) and the safety distance off the walls
SCAN_GRID = 0.1  # m, candidate spacing
SCAN_WALL_STEP = 0.1  # m, spacing of the wall positions checked
# rad: PICO's laser sees +-2 rad; a wall must lie this far inside the edge to be in view
# (a door is found only with both jambs and some wall beyond each).
FIELD_OF_VIEW = 2.0 - math.radians(6.0)
# rad: the two scans face the room's diagonals, so that each wall is seen within 45 degrees
# of the middle of one scan, never at the edge of both (facing along an axis, a door close
# beside PICO straddles the edge of both scans' views).
DIAGONAL = math.pi / 4


def scan_headings(rect: Rectangle, sign: float = 1.0) -> tuple[float, float]:
    """The headings (rad) of the two scans: into the room along a diagonal, then turned
    about 180 degrees. ``sign`` picks the diagonal (+1: toward +v)."""
    first = wrap(rect.angle + sign * DIAGONAL)
    return first, wrap(first + math.pi)


def _walls_in_view(
    cand: FloatArray, rect: Rectangle, headings: tuple[float, float], sign: float
) -> np.ndarray:
    """Mask of candidates (room frame) from which each wall lies, corner to corner, inside
    the field of view of the scan facing it."""
    ok = np.ones(len(cand), dtype=bool)
    # wall (axis, side) -> the scan that faces it: the first faces +u and (sign) v
    for axis, side in ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)):
        first = side > 0 if axis == 0 else side == sign
        heading = (headings[0] if first else headings[1]) - rect.angle  # room frame
        half = rect.half_u if axis == 0 else rect.half_v
        other = rect.half_v if axis == 0 else rect.half_u
        pos = np.arange(-other, other + 1e-9, SCAN_WALL_STEP)
        wall = np.zeros((len(pos), 2))
        wall[:, axis] = side * half
        wall[:, 1 - axis] = pos
        d = wall[None, :, :] - cand[:, None, :]
        bearing = (np.arctan2(d[:, :, 1], d[:, :, 0]) - heading + math.pi) % (2 * math.pi) - math.pi
        ok &= (np.abs(bearing) <= FIELD_OF_VIEW).all(axis=1)
    return ok


def scan_point(rect: Rectangle, entry: FloatArray) -> tuple[FloatArray, float]:
    """Where to scan the room from, and the heading of the first scan (rad).

    The point nearest ``entry`` from which every place a door could be in the room's walls is
    seen within ``SCAN_INCIDENCE`` of its normal and ``SCAN_RANGE``, and every wall lies in
    the field of view of one of the two scans (``scan_headings``, either diagonal); the
    room's centre when no point qualifies. Turning about 180 degrees there, every door of the
    room is detectable; nearer the entrance it saves the drive to the centre and back.
    """
    hu, hv = rect.half_u - SCAN_INSET, rect.half_v - SCAN_INSET
    if hu <= 0 or hv <= 0:
        return rect.centre, scan_headings(rect)[0]
    us = np.arange(-hu, hu + 1e-9, SCAN_GRID)
    vs = np.arange(-hv, hv + 1e-9, SCAN_GRID)
    cu, cv = np.meshgrid(us, vs)
    cand = np.column_stack([cu.ravel(), cv.ravel()])  # room frame
    seen = np.ones(len(cand), dtype=bool)
    for axis in (0, 1):
        half = rect.half_u if axis == 0 else rect.half_v
        other = rect.half_v if axis == 0 else rect.half_u
        span = other - DOOR_FROM_CORNER
        if span < 0:
            continue
        pos = np.arange(-span, span + 1e-9, SCAN_WALL_STEP)
        for side in (-1.0, 1.0):
            wall = np.zeros((len(pos), 2))
            wall[:, axis] = side * half
            wall[:, 1 - axis] = pos
            d = cand[:, None, :] - wall[None, :, :]  # from the wall position to the candidate
            depth = -side * d[:, :, axis]  # along the wall's inward normal
            dist = np.hypot(d[:, :, 0], d[:, :, 1])
            ok = (depth > 0) & (depth >= dist * math.cos(SCAN_INCIDENCE)) & (dist <= SCAN_RANGE)
            seen &= ok.all(axis=1)
    e = rect.to_frame(np.asarray(entry, dtype=float))
    best: tuple[float, FloatArray, float] | None = None
    for sign in (1.0, -1.0):
        headings = scan_headings(rect, sign)
        ok = seen & _walls_in_view(cand, rect, headings, sign)
        if not ok.any():
            continue
        good = cand[ok]
        k = int(np.argmin(np.hypot(*(good - e).T)))
        gap = float(np.hypot(*(good[k] - e)))
        if best is None or gap < best[0]:
            best = (gap, np.asarray(good[k]), headings[0])
    if best is None:
        return rect.centre, scan_headings(rect)[0]
    return np.asarray(rect.from_frame(best[1])), best[2]
