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
  there the floor runs on along both arms (an arm is 4 m long or more).

Pure numpy / scipy; one grid window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pico_bt.mapping.occupancy import FREE
from pico_bt.mapping.regions import (
    HALLWAY_MAX_WIDTH,
    MIN_ROOM_AREA,
    MIN_ROOM_SIDE,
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


def floor_in_no_room(
    seg: Segmentation,
    state: np.ndarray,
    keep: set[int],
    axis: float = 0.0,
    hallway_width: float = 0.0,
) -> list[UnclaimedFloor]:
    """Free floor the grid shows that no room holds (module docstring), one piece each;
    ``keep``, the ids of the regions kept as rooms and hallway; ``hallway_width`` (m), as
    measured (``room_in_hallway``)."""
    res = seg.frame.resolution
    r0, c0 = seg.window.rows.start, seg.window.cols.start
    hall = seg.labels == 1
    out = []
    far = ndimage.distance_transform_edt(hall) * res > ROOM_IN_HALLWAY
    if far.any():
        r, c = np.nonzero(far)
        xy = seg.frame.centre(r[:1] + r0, c[:1] + c0)[0]
        out.append(
            UnclaimedFloor(float(xy[0]), float(xy[1]), float(far.sum() * res * res), IN_NO_ROOM)
        )
    wide, cell = room_in_hallway(seg, axis, hallway_width)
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
