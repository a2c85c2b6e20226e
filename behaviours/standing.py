"""Something standing in a room (a box, a person) is not one of its walls.

The rooms are empty rectangles (``specs/mission.md``), so the room routine measures a room by
the nearest wall line ahead and on either side. A box that stepped in front of PICO as it
entered (the ``moving_object`` fault: it waits while PICO is in its way, 0.5 m off) is a
nearer line than the wall behind it: a room measured 1.7 m wide instead of 4.3 m (a
generated hospital, seed 49), or 1.2 m deep instead of 3 m (seed 43), and the gap between the
box and the wall became a door to a room that was not there. A wall is seen through only at
its doorways; the box's face is seen past along the room's side
(``pico_bt.perception.moving_view.seen_through``): such a line is left out and the room
measured by the walls beyond it. Once measured, lines lying well inside the room are not
walls either (``outside_lines``: the averaged lines of every scan, the box's included).

Nor is the edge of a covered sector a door jamb. While someone stands in front of the
laser (the ``blanked_sector`` fault: 40 deg without a return for 5 s), the scan jumps from a
wall to no return at the sector's edges, as it does at a doorway: the hallway drive and the
room routine counted doors there that were not (a generated map, seed 50, under
blanked_sector: 8 doors counted in a hallway of 5, the exploration lost among them). A door
with a jamb in or beside a covered sector (``moving_view.beside_covered``) is not taken from
that scan (``uncovered_doors``).
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.geometry import to_child, to_parent
from pico_bt.core.io import FloatArray, LaserData
from pico_bt.mapping.rooms import SAME_WALL, Rectangle, RectangleFit, fit_rectangle
from pico_bt.perception.moving_view import SEEN_THROUGH_M, beside_covered, seen_through

# a room has three walls to measure from its entrance, so at most that many faces to leave out
MAX_FACES = 3
# m: a line lying this far inside a measured room (every end) is no wall of it
INSIDE_M = 0.3
# m: a wall line seen over less than this in all (the moving_object fault's box is 0.4 m a
# side; a room's wall is 2 m or more, at most a 1.5 m doorway of it unseen) with a longer
# wall line parallel beyond it on the same side is the face of something standing in front
SHORT_FACE_M = 0.6


def _frame(xy: FloatArray, origin: FloatArray, angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray((np.asarray(xy, dtype=float).reshape(-1, 2) - origin) @ rot)


def _support(
    a: FloatArray, b: FloatArray, across: int, offset: float, sign: float
) -> tuple[FloatArray, FloatArray]:
    """Per wall line: its length when parallel to the line ``across == offset`` and on the
    same side of the viewer, else 0; and how far beyond that line it lies (for ranking)."""
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    parallel = np.abs(d[:, across]) <= 0.1 * np.maximum(length, 1e-9)
    mid = 0.5 * (a[:, across] + b[:, across]) * sign
    return np.where(parallel & (mid > 0), length, 0.0), mid - abs(offset)


def _is_face(
    a: FloatArray, b: FloatArray, uv: FloatArray, across: int, offset: float, lo: float, hi: float
) -> bool:
    """Is the wall line ``across == offset`` the face of something standing in the room?"""
    if seen_through(uv, across, offset, lo, hi) > SEEN_THROUGH_M:
        return True
    length, beyond = _support(a, b, across, offset, float(np.sign(offset)))
    on_line = np.abs(beyond) <= SAME_WALL
    farther = beyond > SAME_WALL
    if length[on_line].sum() >= SHORT_FACE_M or not farther.any():
        return False
    # a longer wall line parallel beyond it, on the same side (the wall behind the box)
    far = farther & (length > 0)
    lines_beyond, lengths = beyond[far], length[far]
    same = np.abs(lines_beyond[:, None] - lines_beyond[None, :]) <= SAME_WALL
    return bool((same @ lengths).max(initial=0.0) > length[on_line].sum() + SHORT_FACE_M)


def _standing_face(
    fit: RectangleFit, a: FloatArray, b: FloatArray, uv: FloatArray, u_door: float
) -> tuple[int, float] | None:
    """The first measured wall that is the face of something standing in the room."""
    v_lo = fit.v_min if fit.v_min is not None else -np.inf
    v_hi = fit.v_max if fit.v_max is not None else np.inf
    u_hi = fit.u_max if fit.u_max is not None else np.inf
    for across, offset, lo, hi in (
        (0, fit.u_max, v_lo, v_hi),
        (1, fit.v_min, u_door, u_hi),
        (1, fit.v_max, u_door, u_hi),
    ):
        if offset is not None and _is_face(a, b, uv, across, offset, lo, hi):
            return across, offset
    return None


def fit_past_standing(
    segments: FloatArray, viewpoint: FloatArray, angle: float, points: FloatArray, u_door: float
) -> RectangleFit:
    """``fit_rectangle`` of ``segments`` (global) around ``viewpoint``, leaving out every wall
    line that is the face of something standing in the room: seen through by the scan
    ``points`` (global) over more than a doorway, or short with a longer wall beyond it
    (module docstring); ``u_door``: the entrance wall's offset along the axis (behind)."""
    segs = np.asarray(segments, dtype=float).reshape(-1, 4)
    origin = np.asarray(viewpoint, dtype=float)
    uv = _frame(points, origin, angle)
    fit = fit_rectangle(segs, origin, angle)
    for _ in range(MAX_FACES):
        a, b = _frame(segs[:, 0:2], origin, angle), _frame(segs[:, 2:4], origin, angle)
        face = _standing_face(fit, a, b, uv, u_door)
        if face is None:
            break
        across, offset = face
        on_face = (np.abs(a[:, across] - offset) <= SAME_WALL) & (
            np.abs(b[:, across] - offset) <= SAME_WALL
        )
        segs = segs[~on_face]
        fit = fit_rectangle(segs, origin, angle)
    return fit


def outside_lines(lines: FloatArray, rect: Rectangle) -> FloatArray:
    """The wall ``lines`` (N, 4, global) of ``rect``: none lying wholly ``INSIDE_M`` inside
    it, nor a short one (under ``SHORT_FACE_M``) within it whose offset across lies
    ``INSIDE_M`` inside both walls parallel to it (the face of a box standing beside a wall:
    its end lies near that wall, its offset far from any wall it could be)."""
    s = np.asarray(lines, dtype=float).reshape(-1, 4)
    if len(s) == 0:
        return s
    inside = rect.inside(s[:, 0:2], INSIDE_M) & rect.inside(s[:, 2:4], INSIDE_M)
    a, b = rect.to_frame(s[:, 0:2]), rect.to_frame(s[:, 2:4])
    d = np.abs(b - a)
    within = rect.inside(s[:, 0:2]) & rect.inside(s[:, 2:4])
    # across: v for a line along u, u for one along v; its offset well inside both walls
    along_u = d[:, 0] >= d[:, 1]
    mid = 0.5 * (a + b)
    half = np.where(along_u, rect.half_v, rect.half_u)
    offset = np.abs(np.where(along_u, mid[:, 1], mid[:, 0]))
    face = within & (np.hypot(d[:, 0], d[:, 1]) < SHORT_FACE_M) & (offset <= half - INSIDE_M)
    return s[~(inside | face)]


# points: this many scan points lying ``INSIDE_M`` inside the measured room are something
# standing in it (the moving_object fault's 0.4 m box: 100 at 1 m, 25 at 4 m; the rooms are
# empty, ``specs/mission.md``, and a stray return between a jamb and what lies behind it lies
# beyond the room's wall)
STANDING_POINTS = 10


def standing_inside(xy: FloatArray, rect: Rectangle | None) -> bool:
    """Do the scan points ``xy`` (global) show something standing ``INSIDE_M`` inside
    ``rect`` (a box or a person in the room, hiding what lies behind it)?"""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if rect is None or len(pts) < STANDING_POINTS:
        return False
    return int(np.count_nonzero(rect.inside(pts, INSIDE_M))) >= STANDING_POINTS


def uncovered_doors(
    doors: list[tuple[FloatArray, FloatArray]],
    pose: tuple[float, float, float],
    scan: LaserData | None,
) -> list[tuple[FloatArray, FloatArray]]:
    """The ``doors`` (jamb pairs, global) of ``scan`` seen from ``pose`` with neither jamb in
    or beside a covered sector of it."""
    if scan is None or not doors:
        return doors
    local = to_child(pose, np.array([p for d in doors for p in d], dtype=float).reshape(-1, 2))
    bearings = np.arctan2(local[:, 1], local[:, 0])
    bad: np.ndarray = np.any(beside_covered(bearings, scan).reshape(-1, 2), axis=1)
    return [d for d, b in zip(doors, bad.tolist(), strict=True) if not b]


def moved_places(
    moved: FloatArray | None,
    odom: tuple[float, float, float] | None,
    pose: tuple[float, float, float],
) -> FloatArray:
    """The places of ``moved`` (``/moved_in``: x, y in the odometry frame, when) in the global
    frame, ``odom`` and ``pose`` being PICO's now in each (none without odometry)."""
    if moved is None or odom is None or len(moved) == 0:
        return np.zeros((0, 2))
    return to_parent(pose, to_child(odom, np.asarray(moved, dtype=float)[:, 0:2]))


# m: a sighting is something that moved in when places where something moved in lately lie
# within this beyond its half extent of its centre (a 0.4 m box's faces as they stepped in
# lie within its half diagonal, 0.28 m, of its centre once it stands) ...
MOVED_NEAR_M = 0.1
# ... this many of them, each still holding a return of the scan now within ``MOVED_NEAR_M``
# (what moved in stands there still): the trail of a box that crossed beside the object and
# went on holds none (a generated hospital, seed 5321, under moving_object: the box's trail
# 0.25 m from the object's centre 3 s before PICO looked, the object taken for the box, "no
# object in view")
MOVED_HERE_PLACES = 10


def moved_here(
    centres: FloatArray,
    extents: FloatArray,
    moved: FloatArray | None,
    odom: tuple[float, float, float] | None,
    pose: tuple[float, float, float],
    points: FloatArray,
) -> np.ndarray:
    """Which things seen at ``centres`` (K, 2, global) ``extents`` (K,) m across are something
    that moved in lately: ``MOVED_HERE_PLACES`` places of ``moved`` (``/moved_in``: x, y in
    the odometry frame, when) within ``MOVED_NEAR_M`` beyond half its extent, each with a
    point of the scan now, ``points`` (N, 2, global), within ``MOVED_NEAR_M``; ``odom`` and
    ``pose``: PICO's now in the odometry and the global frame."""
    c = np.asarray(centres, dtype=float).reshape(-1, 2)
    out = np.zeros(len(c), dtype=bool)
    xy = moved_places(moved, odom, pose)
    q = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(xy) == 0 or len(c) == 0 or len(q) == 0:
        return out
    held = np.hypot(xy[:, None, 0] - q[None, :, 0], xy[:, None, 1] - q[None, :, 1]).min(axis=1)
    xy = xy[held <= MOVED_NEAR_M]  # places that still hold what moved in
    if len(xy) == 0:
        return out
    d = np.hypot(xy[None, :, 0] - c[:, None, 0], xy[None, :, 1] - c[:, None, 1])
    near = d <= (0.5 * np.asarray(extents, dtype=float) + MOVED_NEAR_M)[:, None]
    return np.asarray(np.count_nonzero(near, axis=1) >= MOVED_HERE_PLACES)


# s: a place where something moved in this lately is something moving in view now (the box
# moves 0.3 m/s: a second ago it was 0.3 m off)
MOVING_NOW_S = 1.0


def moving_in(
    moved: FloatArray | None,
    odom: tuple[float, float, float] | None,
    pose: tuple[float, float, float],
    rect: Rectangle,
    now: float,
) -> bool:
    """Is something moving in ``rect`` now: ``STANDING_POINTS`` places of ``moved``
    (``/moved_in``) from the last ``MOVING_NOW_S`` inside it (a box crossing the room, hiding
    what lies behind it)?"""
    if moved is None or len(moved) == 0:
        return False
    m = np.asarray(moved, dtype=float)
    fresh = m[now - m[:, 2] <= MOVING_NOW_S]
    xy = moved_places(fresh, odom, pose)
    return len(xy) > 0 and int(np.count_nonzero(rect.inside(xy))) >= STANDING_POINTS
