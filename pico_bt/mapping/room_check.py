"""Is every room the grid shows a room of the segmentation? (no success with a room unseen)

Whatever the cuts and merges of ``pico_bt.mapping.regions`` did, a room seen but not told
apart shows on the grid as one of:

* free floor no kept region holds that a room's narrowest side would fit in (a disc of
  ``MIN_ROOM_SIDE``): a room whose doorway was not found (the cuts themselves, a cell thick,
  a doorway's thickness and the slivers that joined no room never hold such a disc);
* hallway floor farther than ``ROOM_IN_HALLWAY`` from anything but hallway (a room 2 m or
  more across merged into the hallway: its doorway was not cut);
* hallway floor as wide as a room both ways along the building's axes
  (``ROOM_RUN_MIN``..``ROOM_RUN_MAX`` across its narrower way, over ``MIN_ROOM_AREA``): a
  hallway is at most ``HALLWAY_MAX_WIDTH`` across one of them, except where arms meet, and
  there the floor runs on along both arms (an arm is 4 m long or more);
* hallway floor off the side of the hallway measured at the start (``OFF_SIDE_MARGIN``
  past its side walls), a piece of it (joined across the hallway's own cuts) shorter
  across those walls than an arm (``ARM_MIN_LENGTH``) and a room's side or more both ways,
  over ``MIN_ROOM_AREA``: off its sides the hallway's floor is only its other arms, 4 m
  long or more; a bay merged into it, as narrow as a hallway, is at most 3 m deep.

And a room the segmentation holds may be no one room (``rooms_not_one``), two spaces
joined where no cut parted them (a bay at an arm's end merged into the arm, an L-shaped
hallway cut off from the start and counted as a room, two rooms through a door not cut):
its centre, the one the world model gives, may lie in neither. A room is a rectangle along
the building's axes, its cabinets and clutter inside it, so

* its box is at most ``ROOM_MAX_SIDE`` long;
* no other room's or the hallway's floor lies well inside its box (``OVERLAP_AREA``),
  except a piece of the room itself that a cut parted from it (a cut from clutter to a
  wall): such a piece touches it across cuts along ``SPLIT_SHARE`` or more of its edge, a
  room beside it only across a door;
* its floor, with such pieces, fills ``ROOM_MIN_FILL`` of its box or more.

Pure numpy / scipy; one grid window.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pico_bt.mapping.occupancy import FREE
from pico_bt.mapping.regions import (
    ARM_MIN_LENGTH,
    BOX_TRIM,
    HALLWAY_MAX_WIDTH,
    MIN_ROOM_AREA,
    MIN_ROOM_SIDE,
    ROOM_MAX_SIDE,
    Segmentation,
)

# m: hallway floor this far from anything but hallway is a room's floor: a hallway is at
# most 1.6 m wide (0.8 m), where four arms meet 1.06 m from the corners (0.8 m x sqrt 2 less
# the corners' cells; seen at most 0.75 m on course grids)
ROOM_IN_HALLWAY = 1.0
# m: the hallway's floor is at most this wide across one axis (the widest hallway and a
# jamb's notch or two) ...
ROOM_RUN_MIN = HALLWAY_MAX_WIDTH + 0.15
# ... and where it is wider both ways, as where arms meet, runs on along an arm: at least
# an arm's 4 m (less its notches) and a hallway's width
ROOM_RUN_MAX = 4.0


@dataclass(frozen=True)
class UnclaimedFloor:
    """A piece of floor the grid shows that no room holds: ``x``, ``y`` (m, world) a point
    of it well inside (where PICO would go to look at it again), its area (m^2) and what it
    is (``where``: ``in no room`` or ``in the hallway, as wide as a room``)."""

    x: float
    y: float
    area_m2: float
    where: str


IN_NO_ROOM = "in no room"
WIDE_HALLWAY = "in the hallway, as wide as a room"
OFF_SIDE = "in the hallway, off its side as a bay"
# m: the hallway's floor past its side walls measured at the start: a jamb's notch, a
# wall's thickness, the building's axis a few degrees off 6 m along the hallway (0.3 m)
OFF_SIDE_MARGIN = 0.3
# cells: the hallway's pieces, parted by cuts across it (a cell thick; parallel cuts of a
# thick wall's doorway 4 cells apart), are one floor across this many cells of free floor
# no region holds
CUT_CLOSING = 3
NOT_ONE_ROOM = "in another room's box: no one room"
TOO_LONG = "too long for one room"
TOO_EMPTY = "filling too little of its box for one room"

# m: a room's box less this at each side (a wall's thickness, a jamb's notch, the building's
# axis a degree off over 5 m) holds none of its neighbours' floor
OVERLAP_MARGIN = 0.3
# m^2: other floor this large inside a room's box makes it no one room (half the least room;
# a doorway's thickness, a cell or two off a cut, is a few hundredths)
OVERLAP_AREA = MIN_ROOM_AREA / 2
# a piece touching the room across cuts along this share of its ring or more is a piece of
# it (generated course 3327: cuts from a triangle to the walls parted room E's corner, 0.18
# of its ring); a room touches a neighbour only across its door: at most 1.3 m of the
# least room's 10 m edge, 0.13 (seen 0.07: generated 3313, 0.93 m of 13 m)
SPLIT_SHARE = 0.15
# cells: a cut is a cell thick (free on the grid), so a piece grown this far over free
# cells reaches the room beyond it; a wall, occupied, however thin, stops it
RING_CELLS = 3
# m^2: other floor in a room's box this large may be a piece of it (a cut from clutter to a
# wall parted it); smaller, a doorway's thickness or a cell or two off a cut, is nothing
PIECE_AREA = 0.1
# a room's floor (its pieces a cut parted with it) fills this share of its box or more:
# cabinets and clutter take a little of a rectangle (seen 0.72 at the least on the
# sitting's course runs, 3327's room E less a corner and a triangle; 0.92 and more on
# most); two rooms through a door not cut, side by side and offset, fill 0.57 (3326's B
# and E, 3458's D and its neighbour: "5 of 6", "4 of 5 rooms found")
ROOM_MIN_FILL = 0.65


def _runs(mask: np.ndarray) -> np.ndarray:
    """Per cell of ``mask`` the length (cells) of its run of True along its row (0 off it)."""
    h, w = mask.shape
    padded = np.zeros((h, w + 1), dtype=bool)
    padded[:, :w] = mask
    flat = padded.ravel()
    starts = flat & ~np.concatenate([[False], flat[:-1]])
    ids = np.cumsum(starts)
    lengths = np.bincount(ids[flat], minlength=int(ids[-1]) + 1 if len(ids) else 1)
    out = np.where(flat, lengths[ids], 0)
    return out.reshape(h, w + 1)[:, :w]


def _rotated(mask: np.ndarray, angle: float) -> np.ndarray:
    """``mask`` turned by ``angle`` (rad, counter-clockwise in the world), nearest cell, grown
    to fit. A grid's rows run along +y, so the world turns the other way from
    ``ndimage.rotate``'s angle (counter-clockwise as drawn with row 0 at the top): turned by
    +angle, a hallway along 21 deg lay at 42 deg, 2 m across both ways, and the bundled
    large map (PICO 21 deg off its hallway) failed every run, seeds 10-14 at e80a6fe."""
    deg = -math.degrees(angle)
    return ndimage.rotate(mask.astype(np.uint8), deg, order=0, reshape=True) > 0


def _rotated_index(shape: tuple[int, int], angle: float) -> np.ndarray:
    """Per cell of a grid of ``shape`` turned as ``_rotated`` turns it, the flat index (+1)
    of the cell it was taken from (0 outside the grid): nearest cell, the same sampling and
    the same sense of turning."""
    index = np.arange(1, shape[0] * shape[1] + 1, dtype=np.int64).reshape(shape)
    return ndimage.rotate(index, -math.degrees(angle), order=0, reshape=True)


def room_in_hallway(
    seg: Segmentation, axis: float, hallway_width: float = 0.0
) -> tuple[float, tuple[int, int] | None]:
    """The area (m^2) of hallway floor as wide as a room both ways along the building's
    axes (module docstring), and a cell of it (row, column in ``seg.labels``) the farthest
    from its edge (None when there is none); a hallway measured wider than
    ``HALLWAY_MAX_WIDTH`` (``hallway_width``, m: the EMC 2019 heightmap's is 1.96 m) raises
    ``ROOM_RUN_MIN`` by as much (its own floor is no room)."""
    res = seg.frame.resolution
    run_min = ROOM_RUN_MIN + max(hallway_width - HALLWAY_MAX_WIDTH, 0.0)
    hall = _rotated(seg.labels == 1, -axis)
    if not hall.any():
        return 0.0, None
    across = np.minimum(_runs(hall), _runs(hall.T).T) * res
    wide = hall & (across >= run_min) & (across <= ROOM_RUN_MAX)
    if not wide.any():
        return 0.0, None
    labels, n = ndimage.label(wide)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:] * res * res
    largest = labels == int(np.argmax(sizes)) + 1
    source = _rotated_index(seg.labels.shape, -axis)
    depth = ndimage.distance_transform_edt(largest)
    depth[~largest | (source == 0)] = -1.0
    cell: tuple[int, int] | None = None
    if depth.max() >= 0:
        flat = int(source.ravel()[int(np.argmax(depth))]) - 1
        cell = (flat // seg.labels.shape[1], flat % seg.labels.shape[1])
    return float(sizes.max()), cell


def off_the_hallway(
    seg: Segmentation, state: np.ndarray, axis: float, sides: Sequence[float]
) -> list[UnclaimedFloor]:
    """The pieces of hallway floor off the sides of the hallway measured at the start
    (``sides``: its side walls' offsets across ``axis``, m; none, nothing) that are no arm
    of it (module docstring): one each, at its cell farthest from its edges.
    ``state``: the whole grid's cell states."""
    if len(sides) != 2:
        return []
    res = seg.frame.resolution
    r0, c0 = seg.window.rows.start, seg.window.cols.start
    free = state[seg.window.rows, seg.window.cols] == FREE
    hall = seg.labels == 1
    closed = ndimage.binary_closing(hall, structure=np.ones((3, 3)), iterations=CUT_CLOSING)
    hall |= closed & free & (seg.labels == 0)
    rr, cc = np.nonzero(hall)
    xy = seg.frame.centre(rr + r0, cc + c0)
    u = xy @ np.array([math.cos(axis), math.sin(axis)])
    v = xy @ np.array([-math.sin(axis), math.cos(axis)])
    lo, hi = min(sides) - OFF_SIDE_MARGIN, max(sides) + OFF_SIDE_MARGIN
    off = (v < lo) | (v > hi)
    mask = np.zeros(hall.shape, dtype=bool)
    mask[rr[off], cc[off]] = True
    labels, n = ndimage.label(mask, structure=np.ones((3, 3)))
    piece_of = labels[rr, cc]
    q = (100 * BOX_TRIM, 100 * (1 - BOX_TRIM))
    depth = ndimage.distance_transform_edt(mask)[rr, cc]
    out = []
    for k in range(1, n + 1):
        own = piece_of == k
        area = float(np.count_nonzero(own)) * res * res
        if area < MIN_ROOM_AREA:
            continue
        (u0, u1), (v0, v1) = np.percentile(u[own], q), np.percentile(v[own], q)
        if min(u1 - u0, v1 - v0) < MIN_ROOM_SIDE or v1 - v0 >= ARM_MIN_LENGTH:
            continue
        far = np.flatnonzero(own)[int(np.argmax(depth[own]))]
        out.append(UnclaimedFloor(float(xy[far, 0]), float(xy[far, 1]), area, OFF_SIDE))
    return out


def floor_in_no_room(
    seg: Segmentation,
    state: np.ndarray,
    keep: set[int],
    axis: float = 0.0,
    hallway_width: float = 0.0,
    hallway_sides: Sequence[float] = (),
) -> list[UnclaimedFloor]:
    """Free floor the grid shows that no room holds (module docstring), one piece each;
    ``keep``, the ids of the regions kept as rooms and hallway; ``hallway_width`` (m), as
    measured (``room_in_hallway``); ``hallway_sides``, its side walls' offsets across
    ``axis``, the hallway's as measured (``off_the_hallway``). The hallway's floor is
    measured along the axis the regions were found along (``Segmentation.axis``; None:
    ``axis``)."""
    res = seg.frame.resolution
    r0, c0 = seg.window.rows.start, seg.window.cols.start
    hall = seg.labels == 1
    out = off_the_hallway(seg, state, axis, hallway_sides)
    far = ndimage.distance_transform_edt(hall) * res > ROOM_IN_HALLWAY
    if far.any():
        r, c = np.nonzero(far)
        xy = seg.frame.centre(r[:1] + r0, c[:1] + c0)[0]
        out.append(
            UnclaimedFloor(float(xy[0]), float(xy[1]), float(far.sum() * res * res), IN_NO_ROOM)
        )
    wide, cell = room_in_hallway(seg, axis if seg.axis is None else seg.axis, hallway_width)
    if wide >= MIN_ROOM_AREA and not far.any():
        xy = (
            seg.frame.centre(np.array([cell[0] + r0]), np.array([cell[1] + c0]))[0]
            if cell is not None
            else np.array([math.nan, math.nan])
        )
        out.append(UnclaimedFloor(float(xy[0]), float(xy[1]), wide, WIDE_HALLWAY))
    sub = state[seg.window.rows, seg.window.cols]
    kept = np.isin(seg.labels, [k + 1 for k in keep]) if keep else np.zeros(sub.shape, bool)
    rest = (sub == FREE) & ~kept
    # the disc's centre: a cell at least MIN_ROOM_SIDE / 2 from anything not in ``rest``
    deep = ndimage.distance_transform_edt(rest) * res >= MIN_ROOM_SIDE / 2
    if not deep.any():
        return out
    labels, _ = ndimage.label(rest, structure=np.ones((3, 3)))
    for k in np.unique(labels[deep]):
        mask = labels == k
        r, c = np.nonzero(mask & deep)
        xy = seg.frame.centre(r[:1] + r0, c[:1] + c0)[0]
        out.append(
            UnclaimedFloor(float(xy[0]), float(xy[1]), float(mask.sum() * res * res), IN_NO_ROOM)
        )
    return out


def rooms_not_one(
    seg: Segmentation, state: np.ndarray, axis: float, keep: set[int]
) -> list[UnclaimedFloor]:
    """The rooms of ``seg`` (ids in ``keep``, the hallway aside) that are no one room
    (module docstring): longer than ``ROOM_MAX_SIDE``, with ``OVERLAP_AREA`` or more of
    another kept region's floor inside their box along the building's axes (less
    ``OVERLAP_MARGIN`` each side; the box less ``BOX_TRIM`` of their cells at each end)
    that is no piece of them, or filling less than ``ROOM_MIN_FILL`` of the box; one each,
    at the room's point farthest from its walls (where PICO would look again), ``area_m2``
    the other floor's (``NOT_ONE_ROOM``) or the room's own (``TOO_LONG``, ``TOO_EMPTY``).
    ``state``: the whole grid's cell states."""
    res = seg.frame.resolution
    rr, cc = np.nonzero(seg.labels)
    if len(rr) == 0:
        return []
    xy = seg.frame.centre(rr + seg.window.rows.start, cc + seg.window.cols.start)
    u = xy @ np.array([math.cos(axis), math.sin(axis)])
    v = xy @ np.array([-math.sin(axis), math.cos(axis)])
    lab = seg.labels[rr, cc] - 1
    kept = np.isin(lab, sorted(keep))
    q = (100 * BOX_TRIM, 100 * (1 - BOX_TRIM))
    out = []
    for region in seg.regions:
        if region.kind == "hallway" or region.id not in keep:
            continue
        own = lab == region.id
        (u0, u1), (v0, v1) = np.percentile(u[own], q), np.percentile(v[own], q)
        x, y = region.inside
        if max(u1 - u0, v1 - v0) > ROOM_MAX_SIDE:
            out.append(UnclaimedFloor(float(x), float(y), region.area, TOO_LONG))
            continue
        inside = (
            (u > u0 + OVERLAP_MARGIN)
            & (u < u1 - OVERLAP_MARGIN)
            & (v > v0 + OVERLAP_MARGIN)
            & (v < v1 - OVERLAP_MARGIN)
        )
        in_box = (u >= u0) & (u <= u1) & (v >= v0) & (v <= v1)
        counts = np.bincount(lab[inside & kept & ~own], minlength=len(seg.regions))
        boxed = np.bincount(lab[in_box & kept & ~own], minlength=len(seg.regions))
        free = state[seg.window.rows, seg.window.cols] == FREE
        merged, floor = 0.0, float(np.count_nonzero(own))
        for k in np.flatnonzero(boxed * res * res >= PIECE_AREA):
            if _piece_of(seg.labels, free, region.id, int(k)):
                floor += float(boxed[k])  # the room's own floor, parted by a cut
            elif counts[k] * res * res >= OVERLAP_AREA:
                merged = max(merged, float(counts[k]) * res * res)
        fill = floor * res * res / max((u1 - u0) * (v1 - v0), res * res)
        if merged > 0.0:
            out.append(UnclaimedFloor(float(x), float(y), merged, NOT_ONE_ROOM))
        elif fill < ROOM_MIN_FILL:
            out.append(UnclaimedFloor(float(x), float(y), region.area, TOO_EMPTY))
    return out


def _piece_of(labels: np.ndarray, free: np.ndarray, room: int, other: int) -> bool:
    """Whether region ``other`` touches region ``room`` across free cells (a cut, a door:
    no wall) along ``SPLIT_SHARE`` or more of its ring ``RING_CELLS`` wide, a piece of it
    a cut parted (module docstring); ``labels`` region id + 1 per cell, ``free`` the
    grid's free cells (the cuts among them), both one window."""
    piece = labels == other + 1
    ring = ndimage.binary_dilation(piece, iterations=RING_CELLS) & ~piece
    n = int(np.count_nonzero(ring))
    reached = piece
    for _ in range(RING_CELLS):
        reached = ndimage.binary_dilation(reached) & free
    return n > 0 and bool(np.count_nonzero(reached & (labels == room + 1)) >= SPLIT_SHARE * n)
