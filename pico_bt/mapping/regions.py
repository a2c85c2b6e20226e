"""Rooms, bays and doorways from the occupancy grid and the wall lines: the building's graph.

A doorway is where a wall stops and goes on again a little farther (a door's jambs), or
where a wall stops and the next wall across its line lies a little farther (a bay's open
side, the mouth of a hallway's arm). So every mapped wall line that runs along the
building's axes (``axis``, within ``AXIS_TOLERANCE``; slanted clutter never cuts), taken
only where the grid holds it as wall (``wall_pieces``: a line the localiser merged over an
opening, or fitted past its wall's end, would hide the opening), is followed past each of
its ends over free cells: when an occupied cell lies ahead within
``CUT_RANGE`` (and not right at the end: that is a corner), the stretch to it is a *cut*
(``pico_bt.mapping.wall_cuts``).
The free cells less the cuts fall apart into regions (4-connected, a passage narrower than
PICO joining none: ``LEAK_CELLS``); a cut between two
regions is their doorway. Then, from the region holding the start:

* a region as wide as a hallway (``HALLWAY_MIN_WIDTH`` to ``HALLWAY_MAX_WIDTH``) beside the
  hallway is more hallway (it joins it) when it *goes on along* the hallway piece it touches
  (not longer across the piece's direction, for a square piece the direction of the piece
  the hallway came into it from (the building's axis at the start), and
  across that direction the same band: the hallway's far end past clutter that narrowed it, where the cut is only the
  passage beside the clutter), or when the cut
  spans most of its narrow side and it is no bay: about square (the square where arms meet),
  through a cut across the hallway piece (the hallway goes on: an L's corner), or as long
  as an arm (``ARM_MIN_LENGTH``, an L's or T's arm) with the cut across its
  narrow side, its mouth (a door on its long side is a way into a strip of a room that a
  cabinet's front cut off); the same of its floor within ``NEAR_CUT`` of the cut (the rest
  of a hallway no cut parted further on, an L with clutter in its corner). A bay as narrow as a
  hallway (its 1.5 m open side across its narrow side) is 1.8 m deep or more and shorter
  than an arm: a room;
* two rooms joined through a cut wider than a door (``MAX_DOOR``) that spans both from
  side to side (less a cabinet at each end, ``CABINET_DEPTH``) are one room: only a bay is
  open that wide, and only to the hallway, so the cut crosses one room between two
  cabinets' fronts;
* a sliver (narrower than ``MIN_ROOM_SIDE`` or smaller than ``MIN_ROOM_AREA``: the strip
  behind a cabinet, a doorway's thickness) joins its largest neighbour;
* the rest are rooms (bays among them), each once, however many doorways it has; the graph
  may have loops, and a room's depth is the fewest doorways from the hallway.

Pure numpy / scipy; global frame, metres.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pico_bt.core.io import FloatArray
from pico_bt.mapping.occupancy import FREE, GridFrame, Window
from pico_bt.mapping.wall_axis import wall_axis
from pico_bt.mapping.wall_cuts import Cut, find_cuts

HALLWAY_MAX_WIDTH = 1.62  # m: a hallway is at most 1.5 m wide (the EMC 2019 one 1.6 m) ...
HALLWAY_MIN_WIDTH = 0.9  # m ... and more than a sliver (the strip beside a cabinet, a door)
ARM_CUT_SHARE = 0.75  # a cut this share of a narrow region's width is its mouth
# m: an arm of an L or T is 4 m long or more; a bay at most 3 m deep: longer is an arm
ARM_MIN_LENGTH = 3.3
# m: a region's long side at most this much over its short side is square (where arms meet;
# a bay as narrow as a hallway is 1.8 m deep or more, 0.2 m over the widest hallway)
SQUARE_SLACK = 0.15
# a region goes on along a hallway piece when their bands across overlap by this share of
# its own width (the hallway's walls run on; a bay's side walls stand across them)
BAND_SHARE = 0.8
BOX_TRIM = 0.01  # of a region's cells at each end along an axis: outliers for its extent
ELONGATED = 1.5  # a hallway piece has a long direction when its long side is this x its short
MIN_ROOM_SIDE = 0.8  # m
# m: the course's rooms are at most 5 m long (the bundled large map's; the course family's
# 4.5 m); a room's region may reach into its doorways and their jambs' notches
ROOM_MAX_SIDE = 6.0
MIN_ROOM_AREA = 1.2  # m^2
# m: doors are 0.5-1.3 m wide (the course's, the EMC 2019 map's); only a bay's open side to
# the hallway is wider
MAX_DOOR = 1.4
CABINET_DEPTH = 0.65  # m: a cabinet stands at most 0.6 m out from its wall
MIN_BESIDE_CELLS = 3
# cells: a passage narrower than twice this plus one (0.25 m) joins no two regions
LEAK_CELLS = 2  # cells of a region beside a cut for the cut to join it
# cells (0.2 m): parallel cuts this near each other are one doorway through a thick wall
# (4 px at 0.025 m/px and the jambs' notches: seen 0.17 m)
THICK_DOOR_CELLS = 4
# a sliver touching one neighbour along this many times the cut it shares with its largest
# is a piece of that one (generated course 6214 under emc2018: a 0.3 m strip a cabinet's
# front parted from room E, beside E along 1.4 m of cut, took the larger room G it touched
# at the end of their door's cut; G's box then held E's floor, no one room)
SLIVER_TOUCH = 2
SLIVER_CELLS = 2 * LEAK_CELLS + 2  # cells: cuts side by side this near leave no region: one door
# m: a region's floor this near a cut is what it looks like there: a hallway whose far part
# no cut parted (an L's corner with clutter leaning into it) is hallway-wide near the cut,
# though its box is an L's; a room or bay is wider than a hallway this near (2 m or more
# deep: at least this)
NEAR_CUT = 2.0


@dataclass(frozen=True)
class Region:
    """A room, bay or the hallway: its id, cells' bounding box in the axis frame (4 global
    corners), area (m^2) and a point inside it (the cell farthest from its walls)."""

    id: int
    kind: str  # "hallway" or "room"
    corners: tuple[tuple[float, float], ...]
    area: float
    inside: tuple[float, float]
    depth: int


@dataclass(frozen=True)
class Doorway:
    """A cut joining two regions (ids)."""

    p1: tuple[float, float]
    p2: tuple[float, float]
    rooms: tuple[int, int]


@dataclass(frozen=True, eq=False)
class Segmentation:
    regions: tuple[Region, ...]
    doorways: tuple[Doorway, ...]
    labels: np.ndarray  # (h, w) region id + 1 per window cell, 0: none
    window: Window
    frame: GridFrame
    # rad: the building's axis the regions were found along (``wall_axis``; None: the one
    # given)
    axis: float | None = None

    def region_at(self, xy: FloatArray) -> int | None:
        r, c = self.frame.cells(np.asarray(xy, dtype=float).reshape(1, 2))
        rr, cc = int(r[0]) - self.window.rows.start, int(c[0]) - self.window.cols.start
        h, w = self.labels.shape
        if not (0 <= rr < h and 0 <= cc < w):
            return None
        # the cell or, on a cut or wall, the nearest labelled one within 0.3 m
        k = int(math.ceil(0.3 / self.frame.resolution))
        patch = self.labels[max(rr - k, 0) : rr + k + 1, max(cc - k, 0) : cc + k + 1]
        if self.labels[rr, cc]:
            return int(self.labels[rr, cc]) - 1
        vals = patch[patch > 0]
        return int(np.bincount(vals).argmax()) - 1 if len(vals) else None


def _draw_cuts(
    shape: tuple[int, int], frame: GridFrame, window: Window, cuts: list[Cut]
) -> np.ndarray:
    mask = np.zeros(shape, dtype=bool)
    res = frame.resolution
    for cut in cuts:
        a, b = np.asarray(cut.p1), np.asarray(cut.p2)
        n = max(int(math.ceil(cut.length / (res / 4))), 1)
        pts = a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)
        r, c = frame.cells(pts)
        r, c = r - window.rows.start, c - window.cols.start
        ok = (r >= 0) & (r < shape[0]) & (c >= 0) & (c < shape[1])
        mask[r[ok], c[ok]] = True
    return mask


def _alongside(mask: np.ndarray, frame: GridFrame, window: Window, cut: Cut) -> np.ndarray:
    """The cells of ``mask`` whose foot on ``cut``'s line lies within it (not the ring's cap
    past its end: a jamb's cut there touched the room behind, generated 5019 C and D)."""
    rr, cc = np.nonzero(mask)
    xy = frame.centre(rr + window.rows.start, cc + window.cols.start)
    a, b = np.asarray(cut.p1), np.asarray(cut.p2)
    u = (b - a) / max(cut.length, 1e-9)
    t = (xy - a) @ u
    out = np.zeros_like(mask)
    keep = (t >= 0.0) & (t <= cut.length)
    out[rr[keep], cc[keep]] = True
    return out


def _frame_extent(cells_xy: FloatArray, axis: float) -> tuple[FloatArray, float, float]:
    """(4 global corners, short side, long side) of points' bounding box along ``axis``."""
    c, s = math.cos(axis), math.sin(axis)
    u = cells_xy @ np.array([c, s])
    v = cells_xy @ np.array([-s, c])
    u0, u1, v0, v1 = float(u.min()), float(u.max()), float(v.min()), float(v.max())
    corners = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])
    g = corners[:, 0:1] * np.array([c, s]) + corners[:, 1:2] * np.array([-s, c])
    sides = sorted((u1 - u0, v1 - v0))
    return g, sides[0], sides[1]


def _axis_box(cells_xy: FloatArray, axis: float) -> tuple[float, float, float, float]:
    """(u0, u1, v0, v1): points' extent in the building's axis frame, less the
    ``BOX_TRIM`` share of them at each end (a cell or two in a doorway or a wall's notch
    does not make a region wider)."""
    c, s = math.cos(axis), math.sin(axis)
    u = cells_xy @ np.array([c, s])
    v = cells_xy @ np.array([-s, c])
    q = (100 * BOX_TRIM, 100 * (1 - BOX_TRIM))
    (u0, u1), (v0, v1) = np.percentile(u, q), np.percentile(v, q)
    return float(u0), float(u1), float(v0), float(v1)


def _cut_direction(cut: Cut, axis: float) -> int:
    """0: the cut runs along the building's axis (u), 1: across it (v)."""
    d = np.subtract(cut.p2, cut.p1)
    c, s = math.cos(axis), math.sin(axis)
    return int(abs(d[0] * c + d[1] * s) < abs(-d[0] * s + d[1] * c))


def _across_one_room(
    a: tuple[float, float, float, float],
    b: tuple[float, float, float, float],
    cut: Cut,
    axis: float,
) -> bool:
    """Whether ``cut``, wider than a door, crosses one room from side to side (between two
    cabinets' fronts): both regions (axis boxes) as wide along it as the cut and at most a
    cabinet at each end (not a bay's open side, whose hallway side runs on past it)."""
    if cut.length <= MAX_DOOR:
        return False
    lo, hi = (0, 1) if _cut_direction(cut, axis) == 0 else (2, 3)
    reach = cut.length + 2 * CABINET_DEPTH
    return a[hi] - a[lo] <= reach and b[hi] - b[lo] <= reach


def _direction(box: tuple[float, float, float, float]) -> int | None:
    """The way a hallway piece (axis box) runs, 0: along u, 1: along v: a long piece along
    its long side, a slice (thinner than any hallway, a hallway's width the other way)
    across its thin side; None for a square one."""
    sides = (box[1] - box[0], box[3] - box[2])
    thin, wide = int(sides[1] < sides[0]), int(sides[1] >= sides[0])
    if sides[thin] < HALLWAY_MIN_WIDTH and HALLWAY_MIN_WIDTH <= sides[wide] <= HALLWAY_MAX_WIDTH:
        return thin
    if sides[wide] >= ELONGATED * sides[thin]:
        return wide
    return None


def _more_hallway(
    here: tuple[float, float, float, float],
    there: tuple[float, float, float, float],
    cut: Cut,
    axis: float,
    heading: int = 0,
    goes_on: bool = True,
    opening: float | None = None,
) -> bool:
    """Whether region ``there`` (axis box), beside hallway piece ``here`` through ``cut``,
    is more hallway (module docstring); ``heading``, the way a square ``here`` runs (0:
    along u, 1: along v); ``goes_on``, whether ``there`` opens on elsewhere as wide as a
    hallway (``_goes_on``): a square where arms meet does, a square bay does not;
    ``opening`` (m), the opening's length along ``cut`` (``_opening``; None: the cut's)."""
    sides = (there[1] - there[0], there[3] - there[2])
    short, long_ = min(sides), max(sides)
    # a square piece (between two cuts across the hallway) goes the way the hallway came
    # into it (``heading``: across the cut that joined it, the building's axis at the start)
    direction = _direction(here)
    h_long = heading if direction is None else direction
    t_long = _direction(there)
    if t_long is None or h_long == t_long:
        # the band across the piece's direction: v for a piece along u, u for one along v;
        # as wide as a hallway across it, however short along it (a slice between two cuts)
        lo, hi = (0, 1) if h_long == 1 else (2, 3)
        width = there[hi] - there[lo]
        overlap = min(here[hi], there[hi]) - max(here[lo], there[lo])
        if HALLWAY_MIN_WIDTH <= width <= HALLWAY_MAX_WIDTH and overlap >= BAND_SHARE * width:
            return True
    if not HALLWAY_MIN_WIDTH <= short <= HALLWAY_MAX_WIDTH:
        return False
    if long_ > ROOM_MAX_SIDE and _cut_direction(cut, axis) != int(sides[1] > sides[0]):
        # longer than any room and as narrow as a hallway, entered across its narrow side:
        # an arm, however clutter in its mouth shortened the cut (generated course 10711
        # under emc2018: an obstacle leaning into the L's corner left 0.65 m of the second
        # arm's 1.17 m mouth; the arm, 6.6 m long, a room too long for one)
        return True
    if direction is None and t_long is not None and t_long != h_long and long_ >= ARM_MIN_LENGTH:
        # a square piece (where arms meet) turns into an arm on its own band, through a
        # cut across the arm's narrow side: the mouth however clutter in it shortened the
        # cut (generated course 6077, 6098: an obstacle leaning into an L's corner, the
        # cut 0.73 m of the arm's 0.97 m; the arm counted as a room, too long for one)
        lo, hi = (0, 1) if t_long == 1 else (2, 3)
        overlap = min(here[hi], there[hi]) - max(here[lo], there[lo])
        if overlap >= BAND_SHARE * short and _cut_direction(cut, axis) != t_long:
            return True
    if (cut.length if opening is None else opening) < ARM_CUT_SHARE * short:
        return False
    if long_ <= short + SQUARE_SLACK:
        # the square where arms meet, the hallway going on out of it across another side;
        # a square bay (its floor 1.61 m across, within a hallway's width) opens only to
        # the hallway, its other ways doors (generated course 9595: bay E, 1.8 x 1.8 m,
        # merged into the hallway, a false success, 7 of 8 rooms)
        return goes_on
    cut_dir = _cut_direction(cut, axis)
    if cut_dir != h_long:
        return True  # the cut crosses the hallway piece: the hallway goes on (an L's corner)
    # an arm's mouth lies across its narrow side; a cut along its long side is a door into
    # a strip of a room (cut off from the rest of it by a cabinet's front)
    return long_ >= ARM_MIN_LENGTH and cut_dir != int(sides[1] > sides[0])


def _displaced(
    here: tuple[float, float, float, float], there: tuple[float, float, float, float]
) -> int:
    """The way region ``there`` (axis box) lies from hallway piece ``here`` (0: along u, 1:
    along v): the axis their boxes do not overlap on (or overlap least), the way the hallway
    goes on into ``there``: a square piece runs that way (``_more_hallway``'s ``heading``).
    Not the way ``here`` runs: a T's branch leaves the main arm's side, and its square first
    piece runs across the arm (generated course 10511: the branch's first 1.5 m, cut off at
    its mouth and by the cut off bay B's side wall, taken along the main arm; the rest of the
    branch beyond it, 1.4 x 2 m, was then no hallway going on and merged with B, the piece
    left floor off the hallway's side). Nor across the cut that joined it: a region beside
    the piece along the arm touches a bay's open side cut along the arm too (3608)."""
    gap_u = max(there[0] - here[1], here[0] - there[1])
    gap_v = max(there[2] - here[3], here[2] - there[3])
    return 0 if gap_u > gap_v else 1


def _opening(a: int, b: int, cut: Cut, joins: list[tuple[int, int, Cut]], res: float) -> float:
    """The length (m) of the opening between regions ``a`` and ``b`` along ``cut``'s line:
    the union of the cuts joining them on that line (their ends within a sliver of it), so
    a cut that clutter leaning into it split is its pieces together, and an opening traced
    from both its jambs is counted once (generated course 9714 under emc2018: the cut
    across the main arm's end into an L's corner split 0.4 + 0.63 m by a slanted line in
    the corner, each piece under ``ARM_CUT_SHARE`` of the arm's 1.35 m; the corner and arm
    a room too long for one)."""
    p1 = np.asarray(cut.p1)
    u = np.subtract(cut.p2, p1) / max(cut.length, 1e-9)
    spans = []
    for x, y, other in joins:
        if {x, y} != {a, b}:
            continue
        ends = [np.subtract(p, p1) for p in (other.p1, other.p2)]
        if max(abs(float(u[0] * d[1] - u[1] * d[0])) for d in ends) > (SLIVER_CELLS + 0.5) * res:
            continue
        spans.append(sorted(float(d @ u) for d in ends))
    total, reach = 0.0, -math.inf
    for lo, hi in sorted(spans):
        total += max(hi - max(lo, reach), 0.0)
        reach = max(reach, hi)
    return total


def _goes_on(k: int, entry: Cut, joins: list[tuple[int, int, Cut]], short: float) -> bool:
    """Whether region ``k`` (``short``, m, its box's short side), entered through
    ``entry``, is joined to another region through a cut ``ARM_CUT_SHARE`` of its width or
    more across another of its sides (its midpoint half that width or more from
    ``entry``'s: not the same opening traced from its other jamb): the hallway goes on out
    of it (module docstring)."""
    mid = np.add(entry.p1, entry.p2) / 2
    return any(
        k in (a, b)
        and cut is not entry
        and cut.length >= ARM_CUT_SHARE * short
        and math.dist(np.add(cut.p1, cut.p2) / 2, mid) >= short / 2
        for a, b, cut in joins
    )


def _run_box(
    k: int,
    joins: list[tuple[int, int, Cut]],
    boxes: dict[int, tuple[float, float, float, float]],
    axis: float,
    skip: int,
    heading: int,
) -> tuple[float, float, float, float]:
    """The axis box of narrow region ``k`` and the pieces it goes on into: through a cut
    across its narrow side (most of its width) into a region of the same band across its
    direction, and on from there; an arm cut into pieces by bays' and rooms' side walls is
    as long as the arm (a narrow bay ends at its back wall). Regions whose root is ``skip``
    (the hallway) are not followed. A square ``k`` runs the way ``heading`` says (0: along
    u, 1: along v; across the cut it is entered through)."""
    box = boxes[k]
    direction = _direction(box)
    d = heading if direction is None else direction
    lo, hi = (2, 3) if d == 0 else (0, 1)
    width = box[hi] - box[lo]
    if not HALLWAY_MIN_WIDTH <= width <= HALLWAY_MAX_WIDTH:
        return box
    run, seen, todo = list(box), {k}, [k]
    while todo:
        here = todo.pop()
        for a, b, cut in joins:
            if here not in (a, b):
                continue
            other = b if a == here else a
            o = boxes[other]
            if other in seen or other == skip or _cut_direction(cut, axis) == d:
                continue
            o_width = o[hi] - o[lo]
            overlap = min(box[hi], o[hi]) - max(box[lo], o[lo])
            if (
                HALLWAY_MIN_WIDTH <= o_width <= HALLWAY_MAX_WIDTH
                and overlap >= BAND_SHARE * max(width, o_width)
                and cut.length >= ARM_CUT_SHARE * width
            ):
                seen.add(other)
                todo.append(other)
                run = [min(run[0], o[0]), max(run[1], o[1]), min(run[2], o[2]), max(run[3], o[3])]
    return (run[0], run[1], run[2], run[3])


def _near_box(pts: FloatArray, cut: Cut, axis: float) -> tuple[float, float, float, float] | None:
    """The axis box (``_axis_box``) of a region's points ``pts`` within ``NEAR_CUT`` of
    ``cut``, None when none are."""
    a, b = np.asarray(cut.p1), np.asarray(cut.p2)
    d = b - a
    t = np.clip(((pts - a) @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
    near = np.hypot(*(pts - (a + t[:, None] * d)).T) <= NEAR_CUT
    return _axis_box(pts[near], axis) if near.any() else None


def _side_by_side(a: Cut, b: Cut) -> bool:
    """``b`` runs beside ``a`` over half the shorter's length (not on from its end)."""
    n = max(a.length, 1e-9)
    u = np.subtract(a.p2, a.p1) / n
    t = sorted(float(np.dot(np.subtract(p, a.p1), u)) for p in (b.p1, b.p2))
    return min(t[1], n) - max(t[0], 0.0) > 0.5 * min(n, b.length)


def _in_line(a: Cut, b: Cut, res: float) -> bool:
    """``b`` lies on ``a``'s line (within a cell): the next opening traced along the same
    wall line (a bay beside a bay, a wall across the hallway's side between their open
    sides), not a face of the same doorway (generated course 3438: bays C and E, no stub
    between them, joined as one room through their two cuts 0.05 m apart)."""
    n = max(a.length, 1e-9)
    u = np.subtract(a.p2, a.p1) / n
    off = [abs(float(u[0] * (p[1] - a.p1[1]) - u[1] * (p[0] - a.p1[0]))) for p in (b.p1, b.p2)]
    return max(off) <= res


def _segment_gap(a: Cut, b: Cut) -> float:
    """The least distance (m) between two cuts (segments that do not cross)."""
    best = math.inf
    for p, (q1, q2) in (
        (a.p1, (b.p1, b.p2)),
        (a.p2, (b.p1, b.p2)),
        (b.p1, (a.p1, a.p2)),
        (b.p2, (a.p1, a.p2)),
    ):
        d = np.subtract(q2, q1)
        t = float(np.clip(np.dot(np.subtract(p, q1), d) / max(float(d @ d), 1e-12), 0.0, 1.0))
        best = min(best, float(math.dist(p, np.add(q1, t * d))))
    return best


def _label_without_leaks(free: np.ndarray) -> tuple[np.ndarray, int]:
    """4-connected regions of ``free`` that a passage narrower than PICO could pass
    (``LEAK_CELLS`` each side: a cell or two of a wall the laser never hit, a cut's end a
    cell off its wall) does not join: the regions of ``free`` less ``LEAK_CELLS`` at its
    edges, every other free cell then given the region nearest to it."""
    core = ndimage.binary_erosion(free, iterations=LEAK_CELLS)
    labels, n = ndimage.label(core)
    if n == 0:
        return ndimage.label(free)
    _, (ri, ci) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    out = np.where(free, labels[ri, ci], 0)
    return out, n


def segment(
    state: np.ndarray,
    frame: GridFrame,
    window: Window,
    walls: FloatArray,
    axis: float,
    start_xy: FloatArray,
    hallway_sides: Sequence[float] = (),
) -> Segmentation:
    """The hallway, the rooms and their doorways (module docstring); ``hallway_sides``, the
    measured hallway's side walls (``wall_cuts.find_cuts``), offsets across ``axis``. The
    regions are found along the axis the mapped walls run (``wall_axis``: the map may lie
    a few degrees off the axis measured at the start), kept in ``Segmentation.axis``."""
    res = frame.resolution
    sides_axis, axis = axis, wall_axis(walls, axis)
    cuts = find_cuts(state, frame, walls, axis, hallway_sides, sides_axis)
    sub = state[window.rows, window.cols]
    cut_mask = _draw_cuts(sub.shape, frame, window, cuts)
    labels, n = _label_without_leaks((sub == FREE) & ~cut_mask)
    if n == 0:
        return Segmentation((), (), labels, window, frame, axis)
    cell_area = res * res
    areas = np.bincount(labels.ravel(), minlength=n + 1) * cell_area
    rr, cc = np.nonzero(labels)
    xy = frame.centre(rr + window.rows.start, cc + window.cols.start)
    lab = labels[rr, cc]
    order = np.argsort(lab, kind="stable")
    bounds = np.searchsorted(lab[order], np.arange(1, n + 2))
    extents: dict[int, tuple[FloatArray, float, float]] = {}
    boxes: dict[int, tuple[float, float, float, float]] = {}
    for k in range(1, n + 1):
        pts = xy[order[bounds[k - 1] : bounds[k]]]
        extents[k] = _frame_extent(pts, axis) if len(pts) else (np.zeros((4, 2)), 0.0, 0.0)
        boxes[k] = _axis_box(pts, axis) if len(pts) else (0.0, 0.0, 0.0, 0.0)
    # which regions each cut joins: the labels beside its cells, and beside the parallel
    # cuts just beside it (a thick wall's doorway is cut from each face of its jambs: cuts
    # side by side, each with one room beside it)
    joins: list[tuple[int, int, Cut]] = []
    # (a, b): the most cells of region a beside one cut joining it to b (how much b touches
    # it; the cuts traced from both jambs of a door lie on one another)
    touch: dict[tuple[int, int], int] = {}
    # a cut's line is known to half a cell (drawn on the cells): two 6 cells apart on the
    # grid are 0.3013 m apart on their lines (generated course 9553: two cuts across an L's
    # arm's mouth, the strip between them a sliver, the arm never more hallway)
    reach, sliver = (THICK_DOOR_CELLS + 0.5) * res, (SLIVER_CELLS + 0.5) * res
    for cut in cuts:
        m = _draw_cuts(sub.shape, frame, window, [cut])
        parallel = [
            c2
            for c2 in cuts
            if c2 is not cut
            and _cut_direction(c2, axis) == _cut_direction(cut, axis)
            and _segment_gap(cut, c2) <= (sliver if _side_by_side(cut, c2) else reach)
            and (_side_by_side(cut, c2) or not _in_line(cut, c2, res))
        ]
        if parallel:
            k = SLIVER_CELLS if any(_side_by_side(cut, c2) for c2 in parallel) else THICK_DOOR_CELLS
            near = ndimage.binary_dilation(m, iterations=k)
            m |= near & _draw_cuts(sub.shape, frame, window, parallel)
        ring = ndimage.binary_dilation(m, iterations=2) & ~cut_mask
        ring &= _alongside(ring, frame, window, cut)
        vals = labels[ring]
        vals = vals[vals > 0]
        if len(vals) == 0:
            continue
        counts = np.bincount(vals)
        # every region beside the cut (where cuts cross, as where a hallway's arms meet,
        # a cut has more than two): each pair is joined through it
        beside = [int(t) for t in np.flatnonzero(counts >= MIN_BESIDE_CELLS)]
        for i, a in enumerate(beside):
            for b in beside[i + 1 :]:
                joins.append((a, b, cut))
                for x, y in ((a, b), (b, a)):
                    touch[(x, y)] = max(touch.get((x, y), 0), int(counts[x]))
    # union-find merges
    parent = list(range(n + 1))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    def union(a: int, b: int) -> None:
        parent[find(a)] = find(b)

    r0, c0 = frame.cells(np.asarray(start_xy, dtype=float).reshape(1, 2))
    sr, sc = int(r0[0]) - window.rows.start, int(c0[0]) - window.cols.start
    start_label = int(labels[sr, sc]) if 0 <= sr < sub.shape[0] and 0 <= sc < sub.shape[1] else 0
    if start_label == 0 and n:
        # the start on a cut (or a wall's cell): the region of the labelled cell nearest it
        lr, lc = np.nonzero(labels)
        k = int(np.argmin((lr - sr) ** 2 + (lc - sc) ** 2))
        start_label = int(labels[lr[k], lc[k]])

    # more hallway: narrow regions through a cut across most of their width, from the start
    # (by their box, the arm they go on into, or their floor near the cut: module docstring)
    def points(k: int) -> FloatArray:
        return xy[order[bounds[k - 1] : bounds[k]]]

    # the way each hallway piece runs if square (its box says nothing): the way it lies
    # from the piece the hallway came into it from (``_displaced``; generated course 3801:
    # a square piece of a T's arm, taken along the building's axis, took the 1.6 m deep
    # room opening off the arm's side for the hallway going on: a false success, 7 of 8
    # rooms); the start's, the axis
    heading = {start_label: 0}

    def run_from(k: int, here: int, cut: Cut) -> tuple[float, float, float, float]:
        # an arm's square first piece (cut off at its mouth) runs on across the mouth
        return _run_box(k, joins, boxes, axis, here, 1 - _cut_direction(cut, axis))

    changed = True
    while changed:
        changed = False
        for a, b, cut in joins:
            for here, there in ((a, b), (b, a)):
                if find(here) != find(start_label) or find(there) == find(start_label):
                    continue
                near = _near_box(points(there), cut, axis)
                h = heading.get(here, 0)
                t = boxes[there]
                on = _goes_on(there, cut, joins, min(t[1] - t[0], t[3] - t[2]))
                wide = _opening(here, there, cut, joins, res)
                run = run_from(there, here, cut)
                if (
                    _more_hallway(boxes[here], t, cut, axis, h, on, wide)
                    or _more_hallway(boxes[here], run, cut, axis, h, on, wide)
                    or (
                        near is not None
                        and _more_hallway(boxes[here], near, cut, axis, h, on, wide)
                    )
                ):
                    union(there, start_label)
                    heading[there] = _displaced(boxes[here], t)
                    changed = True
    # an opening wider than any door between two rooms is no doorway: a bay opens only to
    # the hallway; it is a cut across one room (between two cabinets' fronts, a cabinet and
    # a jamb), so the two sides are one room
    for a, b, cut in joins:
        hall = find(start_label)
        if find(a) != hall and find(b) != hall and _across_one_room(boxes[a], boxes[b], cut, axis):
            union(a, b)
    # slivers join their largest neighbour; one already joined to a room (through a cut
    # across one room) is part of that room, not a sliver to take it elsewhere
    group_area: dict[int, float] = {}
    for k in range(1, n + 1):
        group_area[find(k)] = group_area.get(find(k), 0.0) + float(areas[k])
    for k in range(1, n + 1):
        _, short, _ = extents[k]
        if find(k) == find(start_label) or (short >= MIN_ROOM_SIDE and areas[k] >= MIN_ROOM_AREA):
            continue
        if group_area[find(k)] > areas[k] and group_area[find(k)] >= MIN_ROOM_AREA:
            continue
        best, best_area = None, -1.0
        for a, b, _ in joins:
            if k in (a, b):
                other = b if a == k else a
                if find(other) != find(k) and areas[other] > best_area:
                    best, best_area = other, float(areas[other])
        if best is not None:
            # ... or the one it touches along SLIVER_TOUCH times as much cut or more: the
            # room a cabinet's front parted it from, not a larger one across a door's end
            most = max(
                (o for (x, o) in touch if x == k and find(o) != find(k)),
                key=lambda o: (touch[(k, o)], float(areas[o])),
            )
            if touch[(k, most)] >= SLIVER_TOUCH * touch.get((k, best), 0):
                best = most
            union(k, best)
    roots = sorted({find(k) for k in range(1, n + 1)}, key=lambda k: (k != find(start_label), k))
    # regions: the hallway first (id 0), then the rooms big enough
    merged_area: dict[int, float] = {}
    for k in range(1, n + 1):
        merged_area[find(k)] = merged_area.get(find(k), 0.0) + float(areas[k])
    ids: dict[int, int] = {}
    for root in roots:
        if root == find(start_label) or merged_area[root] >= MIN_ROOM_AREA:
            ids[root] = len(ids)
    out_labels = np.zeros_like(labels)
    region_of = np.zeros(n + 1, dtype=np.int64)
    for k in range(1, n + 1):
        region_of[k] = ids.get(find(k), -1) + 1
    out_labels = region_of[labels]
    out_labels[labels == 0] = 0
    doorways: list[Doorway] = []
    seen: set[tuple[int, int]] = set()
    for a, b, cut in sorted(joins, key=lambda j: -j[2].length):
        ia, ib = ids.get(find(a)), ids.get(find(b))
        if ia is None or ib is None or ia == ib:
            continue
        key = (min(ia, ib), max(ia, ib))
        if key in seen:
            continue
        seen.add(key)
        doorways.append(Doorway(cut.p1, cut.p2, key))
    depth = {0: 0}
    queue = deque([0])
    while queue:
        k = queue.popleft()
        for d in doorways:
            if k in d.rooms:
                other = d.rooms[1] if d.rooms[0] == k else d.rooms[0]
                if other not in depth:
                    depth[other] = depth[k] + 1
                    queue.append(other)
    dist = ndimage.distance_transform_edt(out_labels > 0)
    regions = []
    for _root, rid in sorted(ids.items(), key=lambda kv: kv[1]):
        mask = out_labels == rid + 1
        mr, mc = np.nonzero(mask)
        pts = frame.centre(mr + window.rows.start, mc + window.cols.start)
        corners, _, _ = _frame_extent(pts, axis)
        k = int(np.argmax(np.where(mask, dist, -1)))
        br, bc = (int(v) for v in np.unravel_index(k, mask.shape))
        inside = frame.centre(br + window.rows.start, bc + window.cols.start)[0]
        regions.append(
            Region(
                rid,
                "hallway" if rid == 0 else "room",
                tuple((float(x), float(y)) for x, y in corners),
                float(mask.sum() * cell_area),
                (float(inside[0]), float(inside[1])),
                depth.get(rid, -1),
            )
        )
    return Segmentation(tuple(regions), tuple(doorways), out_labels, window, frame, axis)
