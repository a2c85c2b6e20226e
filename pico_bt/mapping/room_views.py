"""Which places of a room's walls have been seen well, and where to look from next.

The room routine that gathers while moving (issue 13) replaces "stand, 10 scans, half turn,
10 scans" by: every scan from a known pose counts, and PICO looks only where it has not
seen well enough yet. A *wall position* is a place in a wall of the room's rectangle where a
door could be centred (``DOOR_FROM_CORNER`` from its corners, every ``SCAN_WALL_STEP``).
A view (x, y, yaw) sees a position well when it is inside the field of view (with the
margin of ``FIELD_OF_VIEW``), within ``SCAN_RANGE`` and within ``SCAN_INCIDENCE`` of the
wall's normal: the same test ``pico_bt.mapping.rooms.scan_point`` plans the 2018 routine's
two scans with, here applied to every scan actually taken. The room has no clutter in the
rooms this is for (the convex rectangles of ``specs/mission.md``), so no occlusion is tested.

* ``wall_positions``: the positions of a rectangle's walls with their inward normals,
  optionally without the wall a door lies in (the entrance wall: see ``wall_positions``);
* ``positions_to_see``: those of the room PICO is in, but its entrance wall's;
* ``seen_counts``: in how many of the given views each position was seen well;
* ``view_turn``: the smallest turn that brings a set of points into the field of view;
* ``view_point``: where to look from so that the positions still to see are all seen well
  from one heading, the quickest to reach and turn to (drive at ``MAX_TRANSLATION``, turn at
  ``MAX_ROTATION``), or None when no point inside the room does.

Pure numpy functions, global frame, metres and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import MAX_ROTATION, MAX_TRANSLATION, FloatArray
from pico_bt.mapping.rooms import (
    DOOR_FROM_CORNER,
    FIELD_OF_VIEW,
    SCAN_GRID,
    SCAN_INCIDENCE,
    SCAN_INSET,
    SCAN_RANGE,
    SCAN_WALL_STEP,
    Rectangle,
)
from pico_bt.mapping.world_model import WorldModel

# m: the wall a point lies within this of is that point's wall (a door's centre lies on it).
ON_WALL = 0.3
# s: time charged per radian of a turn when choosing a view point (MAX_ROTATION, and the
# slower start and stop of a turn in place: a measured 180 degree turn takes about 2.9 s).
TURN_S_PER_RAD = 2.9 / math.pi
assert TURN_S_PER_RAD >= 1.0 / MAX_ROTATION


@dataclass(frozen=True, eq=False)
class WallPositions:
    """Places where a door could be centred in a room's walls (global frame)."""

    xy: FloatArray  # (M, 2), m
    normal: FloatArray  # (M, 2), unit, pointing into the room
    wall: np.ndarray  # (M,) int: 0 +u end, 1 -u end, 2 +v side, 3 -v side

    def __len__(self) -> int:
        return len(self.xy)

    def subset(self, mask: np.ndarray) -> WallPositions:
        return WallPositions(self.xy[mask], self.normal[mask], self.wall[mask])


_WALLS = ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))  # (axis, side) in the room frame


def wall_of(rect: Rectangle, point: FloatArray) -> int | None:
    """The index (as in ``WallPositions.wall``) of the wall ``point`` lies on, or None."""
    u, v = rect.to_frame(np.asarray(point, dtype=float))
    for k, (axis, side) in enumerate(_WALLS):
        half, other = (rect.half_u, rect.half_v) if axis == 0 else (rect.half_v, rect.half_u)
        along, across = (u, v) if axis == 0 else (v, u)
        if abs(along - side * half) <= ON_WALL and abs(across) <= other + ON_WALL:
            return k
    return None


def wall_positions(rect: Rectangle, skip_wall: int | None = None) -> WallPositions:
    """The wall positions of ``rect`` (module docstring), without wall ``skip_wall``.

    The room routine leaves out the wall it entered through: that wall was seen from the room
    (or hallway) on its other side, whose own routine searched it, and a door in it opens
    into that room (rooms are entered by one door and their rooms behind them are attached to
    their other walls, ``specs/mission.md``); from inside, it lies behind PICO and would cost
    a half turn.
    """
    xy, normal, wall = [], [], []
    for k, (axis, side) in enumerate(_WALLS):
        if k == skip_wall:
            continue
        half, other = (rect.half_u, rect.half_v) if axis == 0 else (rect.half_v, rect.half_u)
        span = other - DOOR_FROM_CORNER
        if span < 0:
            continue
        pos = np.arange(-span, span + 1e-9, SCAN_WALL_STEP)
        uv = np.zeros((len(pos), 2))
        uv[:, axis] = side * half
        uv[:, 1 - axis] = pos
        inward = np.zeros(2)
        inward[axis] = -side
        xy.append(rect.from_frame(uv).reshape(-1, 2))
        normal.append(np.tile(inward[0] * rect.axis + inward[1] * rect.normal, (len(pos), 1)))
        wall.append(np.full(len(pos), k))
    if not xy:
        return WallPositions(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, dtype=int))
    return WallPositions(np.vstack(xy), np.vstack(normal), np.concatenate(wall))


def entrance_wall(model: WorldModel | None, rect: Rectangle) -> int | None:
    """The wall of ``rect`` its room's entrance lies in (None: no entrance known)."""
    if model is None:
        return None
    room = model.room(model.current_room)
    if room.entrance is None:
        return None
    return wall_of(rect, model.door(room.entrance).center)


def positions_to_see(model: WorldModel | None, rect: Rectangle) -> WallPositions:
    """The wall positions of the room PICO is in (measured as ``rect``) but those of the
    wall it was entered through (``wall_positions``)."""
    return wall_positions(rect, skip_wall=entrance_wall(model, rect))


def well_placed(pos: WallPositions, xy: FloatArray) -> np.ndarray:
    """(N, M): positions within range and incidence of the points ``xy`` (N, 2)."""
    d = np.asarray(xy, dtype=float).reshape(-1, 1, 2) - pos.xy[None, :, :]  # wall -> viewer
    dist = np.hypot(d[..., 0], d[..., 1])
    depth = np.einsum("nmk,mk->nm", d, pos.normal)
    return (depth > 0) & (depth >= dist * math.cos(SCAN_INCIDENCE)) & (dist <= SCAN_RANGE)


def _bearings(pos_xy: FloatArray, xy: FloatArray) -> FloatArray:
    """(N, M) global bearings (rad) from the points ``xy`` (N, 2) to ``pos_xy`` (M, 2)."""
    d = pos_xy[None, :, :] - np.asarray(xy, dtype=float).reshape(-1, 1, 2)
    return np.asarray(np.arctan2(d[..., 1], d[..., 0]))


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray((a + math.pi) % (2.0 * math.pi) - math.pi)


def seen_counts(pos: WallPositions, views: FloatArray) -> np.ndarray:
    """(M,) int: in how many of ``views`` (N, 3: x, y, yaw) each position was seen well."""
    v = np.asarray(views, dtype=float).reshape(-1, 3)
    if len(v) == 0 or len(pos) == 0:
        return np.zeros(len(pos), dtype=int)
    ok = well_placed(pos, v[:, 0:2])
    off = _wrap(_bearings(pos.xy, v[:, 0:2]) - v[:, 2:3])
    return np.asarray(np.count_nonzero(ok & (np.abs(off) <= FIELD_OF_VIEW), axis=0))


def _arc(bearings: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per row of ``bearings`` (C, K): the start and width (rad) of the smallest arc holding
    them all (counter-clockwise from the start)."""
    b = np.sort(np.mod(bearings, 2.0 * math.pi), axis=1)
    gaps = np.diff(np.hstack([b, b[:, :1] + 2.0 * math.pi]), axis=1)  # gap after each one
    k = np.argmax(gaps, axis=1)
    rows = np.arange(len(b))
    start = b[rows, (k + 1) % b.shape[1]]
    return start, 2.0 * math.pi - gaps[rows, k]


def _nearest_heading(
    start: FloatArray, width: FloatArray, yaw: FloatArray, margin: float = 0.0
) -> FloatArray:
    """The signed turn (rad) from ``yaw`` to the nearest heading that holds the arc
    (``start``, ``width``) ``margin`` inside the field of view; NaN where it is too wide."""
    fov = FIELD_OF_VIEW - margin
    lo = start + width - fov  # headings [lo, hi] see the whole arc
    hi = start + fov
    # the turn to the interval [lo, hi] around the circle: 0 inside it, else to its nearer end
    to_lo, to_hi = _wrap(lo - yaw), _wrap(hi - yaw)
    inside = np.mod(yaw - lo, 2.0 * math.pi) <= hi - lo
    turn = np.where(np.abs(to_lo) <= np.abs(to_hi), to_lo, to_hi)
    turn = np.where(inside, 0.0, turn)
    return np.where(hi >= lo, turn, np.nan)


def view_turn(
    points: FloatArray, pose: tuple[float, float, float], margin: float = 0.0
) -> float | None:
    """The smallest signed turn (rad, CCW positive) after which every one of ``points``
    (K, 2) lies ``margin`` (rad) inside the field of view from ``pose``; 0 when they already
    do or there are none; None when they span more than that."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return 0.0
    start, width = _arc(_bearings(pts, np.array(pose[0:2])))
    turn = float(_nearest_heading(start, width, np.array([pose[2]]), margin)[0])
    return None if math.isnan(turn) else turn


def view_point(
    rect: Rectangle, pos: WallPositions, pose: tuple[float, float, float]
) -> tuple[FloatArray, float] | None:
    """The point inside ``rect`` (PICO's own, or ``SCAN_INSET`` off its walls) and the heading there from
    which every one of ``pos`` is seen well at once, reached quickest from ``pose``: driving
    straight at ``MAX_TRANSLATION``, arriving along the drive (or as ``pose`` faces, when it
    stays), then turning to the nearest such heading. None when no point qualifies."""
    hu, hv = rect.half_u - SCAN_INSET, rect.half_v - SCAN_INSET
    here = np.array(pose[0:2], dtype=float)
    if hu <= 0 or hv <= 0:
        return None
    us = np.arange(-hu, hu + 1e-9, SCAN_GRID)
    vs = np.arange(-hv, hv + 1e-9, SCAN_GRID)
    cu, cv = np.meshgrid(us, vs)
    cand = rect.from_frame(np.column_stack([cu.ravel(), cv.ravel()])).reshape(-1, 2)
    # PICO's own spot first (it stands there safely, however near a wall): no drive when it
    # already qualifies
    cand = np.vstack([here, cand]) if rect.contains(here) else cand
    if len(pos) == 0:
        return here, float(pose[2])
    ok = well_placed(pos, cand).all(axis=1)
    if not ok.any():
        return None
    cand = cand[ok]
    drive = cand - here
    dist = np.hypot(drive[:, 0], drive[:, 1])
    arrive = np.where(dist > 1e-6, np.arctan2(drive[:, 1], drive[:, 0]), pose[2])
    start, width = _arc(_bearings(pos.xy, cand))
    turn = _nearest_heading(start, width, arrive)
    first_turn = np.abs(_wrap(arrive - pose[2])) * (dist > 1e-6)
    cost = dist / MAX_TRANSLATION + (first_turn + np.abs(turn)) * TURN_S_PER_RAD
    cost = np.where(np.isnan(turn), np.inf, cost)
    k = int(np.argmin(cost))
    if not math.isfinite(float(cost[k])):
        return None
    return np.asarray(cand[k]), float(_wrap(np.asarray(arrive[k] + turn[k])))
