"""Finding the object in a known room: laser points unreasonably close for the room's walls.

The search phase (``specs/mission.md``, phase 2): the room's walls are known from phase 1, so
a laser point that lies well inside the room (``INSET`` or more from its walls) and away from
every mapped wall cannot be a wall: it is something new. The object is a *compact* cluster of
such points (consecutive in beam order, neighbours closer than ``CLUSTER_GAP``, at least
``MIN_POINTS`` of them, no wider than ``MAX_EXTENT`` and no narrower than ``MIN_EXTENT``
however its ends lie hidden, going on into no other point nor past the edge of the view: not
the end of a wall or of clutter) that persists: ``ObjectTracker`` keeps
the clusters seen in several scans at about the same place. With ``known`` (the points on
what the exploration saw occupied: clutter, cabinets), a cluster with any known point is
that clutter, its side not seen before included (the back of an arc seen only from the
front), never the object: the object stands at least 0.35 m from clutter (the course
family's rule), three times ``CLUSTER_GAP``, so its points never join a clutter's. Points seen through a door lie
outside the room and never count; stray single returns are too few to make a cluster.

Once seen, the object is driven up to straight (``standing_point``); when clutter stands
between, ``approach_cell`` picks where on the grid to go first: the reachable cell nearest by
path, a little more than the object's width and the safety distance from it, from which the
straight drive to it is clear.

Pure functions and a small tracker; global frame, metres.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.mapping.localisation import WallIndex, nearest_walls
from pico_bt.mapping.rooms import Rectangle

# m: a point this far inside the room's rectangle is off its walls (wall estimates are good to
# a few centimetres; the object keeps 0.5 m from every wall).
INSET = 0.15
# m: a point this close to a mapped wall is that wall.
WALL_DISTANCE = 0.1
# m: consecutive points of one object are closer than this (beam spacing at 5 m is 2 cm).
CLUSTER_GAP = 0.12
MIN_POINTS = 4  # a cluster of fewer points is noise
# m: wider is not a compact object (kept wide: the search spec gives the object no size, and
# the object of a map not seen here may be larger than the 0.3 m ones of the maps here)
MAX_EXTENT = 1.0
# m: the object is about 0.3 m across (a box or a bin; the search spec gives no size, the
# missions' maps all do), and any whole view of it spans a face of the box or a chord of the
# bin: 0.27 m or more from 0.35 m away (PICO's radius and the safety distance), less a beam
# spacing (2 cm at 5 m) at each end and the range noise; a cluster that could be no wider than
# this, its ends seen against what lies behind, is not the object (a course map, seed 3724,
# the grid tree: a 0.13 m piece of an obstacle's side not seen in phase 1 was taken for it)
MIN_EXTENT = 0.2
# m: sightings this close in two scans are the same object.
SAME_OBJECT = 0.3
# m: a point this much nearer the robot than its neighbours in beam order is a stray return
# (the realistic laser's spurious short reading; range noise is 0.01 m, and along a face seen
# at 0.004 rad a beam the range changes by millimetres), never the object's nearest point
# (a generated map, seed 33, under moving_object: one beam 0.11 m short amid the object's
# points was taken for its face, and PICO stopped 0.31 m from it, 0.3 m being next to it).
STRAY_M = 0.05
# m: a single beam this much nearer than both its neighbours is a stray return dropped before
# clustering (``CLUSTER_GAP``: nearer by less, it stays in its neighbours' cluster, and only
# ``STRAY_M`` keeps it from being the nearest point); one read 1.5 m short amid the object's
# points cut it in two, the halves' centres 0.15 m apart (a generated map, seed 47,
# under moving_object: the still object taken for something walking, the search failed)
STRAY_GAP_M = CLUSTER_GAP


@dataclass(frozen=True)
class ObjectSighting:
    """One cluster in one scan: centroid, the point nearest the robot, size (m), points."""

    centre: tuple[float, float]
    nearest: tuple[float, float]
    extent: float
    points: int


def object_sightings(
    xy: FloatArray,
    robot_xy: FloatArray,
    room: Rectangle,
    walls: WallIndex | None = None,
    *,
    inset: float = INSET,
    wall_distance: float = WALL_DISTANCE,
    gap: float = CLUSTER_GAP,
    min_points: int = MIN_POINTS,
    max_extent: float = MAX_EXTENT,
    min_extent: float = MIN_EXTENT,
    known: np.ndarray | None = None,
    drop_strays: bool = False,
) -> list[ObjectSighting]:
    """Compact clusters of scan points (global, beam order) well inside ``room``, none with
    a point in ``known`` (``(N,)`` bool, the points on clutter seen before; module docstring);
    with ``drop_strays``, stray returns (``stray_returns``) are left out first, so none cuts
    an object in two. A cluster is no wider than ``max_extent``, and could be at least
    ``min_extent`` wide: its points' span and what may hide beyond its ends
    (``_hidden_beyond_ends``: a view cut short by something nearer is not judged narrow), and
    does not run to the edge of the view."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return []
    on_known = np.zeros(len(pts), dtype=bool) if known is None else np.asarray(known, dtype=bool)
    if on_known.shape != (len(pts),):
        raise ValueError(f"known needs one flag per point ({len(pts)}), not {on_known.shape}")
    robot = np.asarray(robot_xy, dtype=float)
    if drop_strays:
        stray = stray_returns(np.hypot(*(pts - robot).T))
        pts, on_known = pts[~stray], on_known[~stray]
    keep = room.inside(pts, inset)
    if walls is not None and len(walls) and keep.any():
        near = nearest_walls(walls, pts[keep], reach=wall_distance)
        sub = np.flatnonzero(keep)
        keep[sub[near.segment >= 0]] = False
    if np.count_nonzero(keep) < min_points:
        return []
    # clusters over all the points in beam order: one that goes on into a point of a wall,
    # of clutter seen before or outside the room is part of that (the object stands 0.35 m
    # or more from everything, ``CLUSTER_GAP`` three times over, so its points join none)
    jumps = np.hypot(*(np.diff(pts, axis=0)).T) > gap
    starts = np.concatenate([[0], np.flatnonzero(jumps) + 1])
    ends = np.concatenate([np.flatnonzero(jumps) + 1, [len(pts)]])
    out: list[ObjectSighting] = []
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        c = pts[s:e]
        if len(c) < min_points:
            continue
        if not keep[s:e].all() or on_known[s:e].any():
            continue  # a wall, clutter seen before (its continuation too), or outside
        extent = float(np.hypot(*(c.max(axis=0) - c.min(axis=0))))
        hidden = _hidden_beyond_ends(pts, robot, s, e)
        if hidden is None or extent > max_extent or extent + hidden < min_extent:
            continue  # its end not in view, too wide, or too narrow however it ends
        k = nearest_index(np.hypot(*(c - robot).T))
        m = c.mean(axis=0)
        out.append(
            ObjectSighting(
                (float(m[0]), float(m[1])), (float(c[k, 0]), float(c[k, 1])), extent, len(c)
            )
        )
    return out


def _hidden_beyond_ends(pts: FloatArray, robot: FloatArray, s: int, e: int) -> float | None:
    """How much wider (m) than its points the cluster ``pts[s:e]`` (beam order) may be: at each
    end, the width the angle to the next point spans at the end's range when that point lies
    behind it (the background: the thing ends in between), infinite when it is nearer
    (something in front hides the rest: a partial view, not judged narrow). None when the
    cluster runs to the edge of the view: where it ends is not seen, it may go on into a
    wall or clutter (a course map, seed 3724: the object taken for that, its 0.1-0.2 m seen
    while PICO turned, the rest of that side known clutter)."""
    if s == 0 or e == len(pts):
        return None
    d = np.hypot(*(pts - robot).T)
    bearing = np.arctan2(pts[:, 1] - robot[1], pts[:, 0] - robot[0])
    hidden = 0.0
    for end, beyond in ((s, s - 1), (e - 1, e)):
        if d[beyond] <= d[end]:
            return math.inf
        turn = abs(math.remainder(float(bearing[beyond] - bearing[end]), math.tau))
        hidden += turn * float(d[end])
    return hidden


def stray_returns(d: FloatArray, stray: float = STRAY_GAP_M) -> np.ndarray:
    """Which of ``d`` (ranges of points in beam order) are stray returns: one beam nearer than
    both its neighbours by more than ``stray`` (a real surface that near spans many beams)."""
    out = _nearer_than_neighbours(d, stray)
    out[[0, -1] if len(out) else []] = False  # an end has one neighbour: not known alone
    return out


def _nearer_than_neighbours(d: FloatArray, by: float) -> np.ndarray:
    """Which of ``d`` (beam order) are nearer than each of their neighbours by more than
    ``by`` (an end is compared with its one neighbour)."""
    d = np.asarray(d, dtype=float)
    prev = np.concatenate([[np.inf], d[:-1]])
    nxt = np.concatenate([d[1:], [np.inf]])
    return np.asarray((d < prev - by) & (d < nxt - by))


def nearest_index(d: FloatArray, stray: float = STRAY_M) -> int:
    """The index of the smallest of ``d`` (distances of a cluster's points, beam order) that
    is not a stray return: nearer than each of its neighbours by more than ``stray``."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return 0
    alone = _nearer_than_neighbours(d, stray)
    if alone.all():
        return int(np.argmin(d))
    return int(np.argmin(np.where(alone, np.inf, d)))


@dataclass(frozen=True)
class ObjectEstimate:
    """The object: centroid of its points (m), the latest nearest point, size, scans seen."""

    centre: tuple[float, float]
    nearest: tuple[float, float]
    extent: float
    seen: int


@dataclass
class _ObjectTrack:
    centres: list[FloatArray] = field(default_factory=list)
    nearest: FloatArray = field(default_factory=lambda: np.zeros(2))
    extent: float = 0.0
    scans: set[int] = field(default_factory=set)
    last_points: int = 0  # points behind the newest centre (its scan's sightings in this track)

    @property
    def centre(self) -> FloatArray:
        return np.asarray(np.mean(self.centres, axis=0))


class ObjectTracker:
    """Object sightings over scans; an object is confirmed once seen in ``min_scans`` scans."""

    def __init__(self, same: float = SAME_OBJECT) -> None:
        self.same = same
        self.tracks: list[_ObjectTrack] = []

    def add(self, sightings: list[ObjectSighting], scan: int) -> None:
        """Add one scan's sightings; those of it that fall into one track (an object cut in
        pieces) make one centre there, weighted by their points."""
        for s in sightings:
            c = np.asarray(s.centre)
            best = min(
                self.tracks,
                key=lambda t: float(np.hypot(*(t.centre - c))),
                default=None,
            )
            if best is None or float(np.hypot(*(best.centre - c))) > self.same:
                best = _ObjectTrack()
                self.tracks.append(best)
            if scan in best.scans and best.centres:
                n = best.last_points
                best.centres[-1] = (best.centres[-1] * n + c * s.points) / (n + s.points)
                best.last_points = n + s.points
            else:
                best.centres.append(c)
                best.last_points = s.points
            best.nearest = np.asarray(s.nearest, dtype=float)
            best.extent = max(best.extent, s.extent)
            best.scans.add(scan)

    def best(
        self, min_scans: int, skip: Callable[[list[FloatArray]], bool] | None = None
    ) -> ObjectEstimate | None:
        """The most often seen object with at least ``min_scans`` sightings, or None; with
        ``skip``, none whose centres (one a scan, oldest first) it is true of (walking)."""
        ok = [t for t in self.tracks if len(t.scans) >= min_scans]
        if skip is not None:
            ok = [t for t in ok if not skip(t.centres)]
        if not ok:
            return None
        t = max(ok, key=lambda t: len(t.scans))
        c = t.centre
        return ObjectEstimate(
            (float(c[0]), float(c[1])),
            (float(t.nearest[0]), float(t.nearest[1])),
            t.extent,
            len(t.scans),
        )


def standing_point(
    nearest: FloatArray, robot_xy: FloatArray, distance: float
) -> tuple[FloatArray, float]:
    """Where to stand ``distance`` m from the object's nearest point, on the line from the
    robot to it, and the heading facing the object (rad)."""
    p = np.asarray(nearest, dtype=float)
    r = np.asarray(robot_xy, dtype=float)
    d = p - r
    n = float(np.hypot(*d))
    u = d / n if n > 1e-9 else np.array([1.0, 0.0])
    return p - distance * u, math.atan2(float(u[1]), float(u[0]))


# m beyond the disc, from the object's centre seen (the centroid of its near face's points):
# the approach's cell is this far at least (its far side, 0.3 m across, and the safety
# distance, so that the cell is clear of it from whichever side) ...
APPROACH_NEAR_M = 0.45
# ... and this far at most (a straight drive that short is seldom cut by clutter).
APPROACH_FAR_M = 1.1
# m beyond the disc: the straight drive from the approach's cell keeps this clear of what
# the grid holds, the object aside, where such a cell is reached (the grid's clearance is
# good to half a cell's diagonal, 0.035 m: a course map, seed 9657, a cell 0.03 m clear on
# the grid, the drive up passed the end of an arc 0.028 m off) ...
APPROACH_LINE_CLEARANCE_M = 0.12
# ... else this (the safety layer keeps the drive off what it passes)
APPROACH_TIGHT_LINE_CLEARANCE_M = 0.03
# m: occupied cells this near the object's centre seen are the object itself (its far side
# from the first view lies about its width, 0.3 m, behind)
OBJECT_CELLS_M = 0.35


def approach_cell(
    cost: FloatArray,
    clearance: FloatArray,
    occupied: np.ndarray,
    target: tuple[float, float],
    resolution: float,
    *,
    min_clearance: float,
    radius: float,
    near: float = APPROACH_NEAR_M,
    far: float = APPROACH_FAR_M,
    line_clearance: float = APPROACH_LINE_CLEARANCE_M,
    object_cells: float = OBJECT_CELLS_M,
) -> tuple[int, int] | None:
    """The cell (row, col) of a grid window to drive to before the straight drive up to the
    object at ``target`` (window cell coordinates, fractional): of the cells reached
    (``cost`` finite: path costs from PICO) with ``clearance`` (m to the nearest occupied or
    unknown cell) ``min_clearance`` or more, ``radius`` (PICO's disc) + ``near`` to
    ``radius`` + ``far`` from the target, the one of least cost from which the straight
    line to the target keeps ``radius`` + ``line_clearance`` clear until ``radius`` + ``near``
    from it and crosses no ``occupied`` cell but the object's own (``object_cells`` from the
    target). None when there is none."""
    cost = np.asarray(cost, dtype=float)
    h, w = cost.shape
    tr, tc = float(target[0]), float(target[1])
    rr, cc = np.mgrid[0:h, 0:w]
    d = np.hypot(rr - tr, cc - tc) * resolution
    ok = np.isfinite(cost) & (np.asarray(clearance) >= min_clearance)
    ok &= (d >= radius + near) & (d <= radius + far)
    cand = np.argwhere(ok)
    if len(cand) == 0:
        return None
    cand = cand[np.argsort(cost[ok], kind="stable")]  # argwhere and cost[ok]: the same order
    span = (radius + far) / resolution
    t = np.linspace(0.0, 1.0, int(math.ceil(span * 2)) + 1)
    a = cand.astype(float)[:, None, :]
    b = np.array([tr, tc])[None, None, :]
    line = a + t[None, :, None] * (b - a)  # (K, n, 2)
    left = (1.0 - t)[None, :] * d[cand[:, 0], cand[:, 1]][:, None]  # m to the target
    r = np.clip(np.rint(line[..., 0]).astype(np.int64), 0, h - 1)
    c = np.clip(np.rint(line[..., 1]).astype(np.int64), 0, w - 1)
    clear = (np.asarray(clearance)[r, c] >= radius + line_clearance) | (left < radius + near)
    free = ~np.asarray(occupied, dtype=bool)[r, c] | (left <= object_cells)
    good = np.flatnonzero((clear & free).all(axis=1))
    if len(good) == 0:
        return None
    k = int(good[0])
    return int(cand[k, 0]), int(cand[k, 1])
