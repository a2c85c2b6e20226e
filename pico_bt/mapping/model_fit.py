"""Does the door stack's world model hold what the laser saw? (the end of its exploration).

The depth-first exploration (door stack) knows the building only as the hallway and the
rooms it measured, each by its corners and the doors in its walls. When the building is
not the one it models (an arm of a T hallway taken for a room, an open bay no door was
seen into), it can run out of doors and claim the building explored while the laser has
seen walls beyond every room it knows: generated course-style building 4305 ended so with
3 of its 4 rooms (room C, a bay off the hallway's second arm, never entered: the false
success the scorer caught).

``walls_beyond_rooms`` measures the mapped walls (the localiser's map, ``/map_walls``)
lying outside every known room's extent: the box, along the building's axis, of the room's
corners, the ends of its doors and its view point, grown by ``BoxParams.margin_m``; the
hallway's measured rectangle counts as one more extent. ``ModelFit.holds`` is the verdict.

Measured on 472 world models saved by runs of earlier sittings (the default generated
family, the bundled map, emc2018 runs and the course style): every success on
the default family and the bundled map has 0.00 m of wall beyond its rooms even with a
0.2 m margin; every false success (generated 8011: 0.72 m, course 4305: 8.3 m) and every
failure whose model was left incomplete (generated 72: 3.8 m, 8002: 5.9 m) has more than
0.6 m. Two course runs that succeeded (4304: 6.6 m) also read beyond: their bays' walls
lie outside every room the door stack measured (the scorer matched the rooms by their
doors); handing those over costs time, not a room.

``rooms_counted_twice`` is the other way the model goes wrong while the exploration is still
on: a room measured twice (entered again through a loop's second door), its two extents
overlapping by most of the smaller one (``WatchDoorStack`` hands over then).

Pure numpy, global frame, metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pico_bt.core.geometry import to_child
from pico_bt.core.io import FloatArray
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import WorldModel


@dataclass(frozen=True)
class BoxParams:
    """How a room's extent is drawn and how much wall beyond it is too much."""

    # m: a room's extent grows by this on every side (its corners are seen to a few cm, its
    # walls are 0.05-0.1 m thick on the course's rasters, the localiser's lines lie on
    # their near faces; 0.2 m already kept every default success at 0.00 m)
    margin_m: float = 0.3
    # m: walls are sampled every this along their length (a tenth of the smallest door)
    step_m: float = 0.05
    # m: more wall than this beyond every room means a room the model does not hold (the
    # least seen on a false success was 0.72 m; a stray line piece of clutter is shorter)
    max_beyond_m: float = 0.3


@dataclass(frozen=True)
class ModelFit:
    """How much mapped wall lies beyond every known room, and where the most of it is."""

    beyond_m: float  # m of wall outside every extent
    walls: int  # mapped wall segments looked at
    rooms: int  # extents drawn (rooms with a corner, a door or a view; the hallway's too)
    where: tuple[float, float] | None  # the midpoint of the wall most beyond (global, m)
    params: BoxParams

    @property
    def holds(self) -> bool:
        return self.beyond_m <= self.params.max_beyond_m


def room_extents(
    model: WorldModel, axis: float, hallway: Rectangle | None, margin_m: float
) -> list[tuple[FloatArray, FloatArray]]:
    """``(low, high)`` corners, in the frame rotated by ``axis``, of every room's extent
    (module docstring), ``margin_m`` grown."""
    frame = (0.0, 0.0, axis)  # the building's axis along x
    doors = {d.id: d for d in model.doors}
    boxes: list[tuple[FloatArray, FloatArray]] = []
    for room in model.rooms:
        pts: list[tuple[float, float]] = [(c.x, c.y) for c in room.corners]
        for i in room.doors:
            if i in doors:
                pts += [(doors[i].p1[0], doors[i].p1[1]), (doors[i].p2[0], doors[i].p2[1])]
        if room.view is not None:
            pts.append(room.view)
        if not pts:
            continue
        p = to_child(frame, np.asarray(pts, dtype=float))
        boxes.append((p.min(axis=0) - margin_m, p.max(axis=0) + margin_m))
    if hallway is not None:
        p = to_child(frame, np.asarray(hallway.corners(), dtype=float))
        boxes.append((p.min(axis=0) - margin_m, p.max(axis=0) + margin_m))
    return boxes


def walls_beyond_rooms(
    model: WorldModel,
    walls: FloatArray,
    hallway: Rectangle | None = None,
    params: BoxParams | None = None,
) -> ModelFit:
    """The mapped ``walls`` ((N, 4) x1, y1, x2, y2, global m) outside every room's extent."""
    params = params or BoxParams()
    axis = hallway.angle if hallway is not None else model.axis
    walls = np.asarray(walls, dtype=float).reshape(-1, 4)
    boxes = room_extents(model, axis, hallway, params.margin_m)
    if len(walls) == 0:
        return ModelFit(0.0, 0, len(boxes), None, params)
    a, b = walls[:, 0:2], walls[:, 2:4]
    length = np.hypot(*(b - a).T)
    n = np.maximum(np.ceil(length / params.step_m).astype(int), 1)
    seg = np.repeat(np.arange(len(walls)), n)
    # sample k of n at (k + 0.5) / n along its wall
    k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    t = (k + 0.5) / n[seg]
    pts = a[seg] + t[:, None] * (b - a)[seg]
    local = to_child((0.0, 0.0, axis), pts)
    inside = np.zeros(len(pts), dtype=bool)
    for low, high in boxes:
        inside |= np.all((local >= low) & (local <= high), axis=1)
    per_wall = np.bincount(seg[~inside], minlength=len(walls)) * (length / n)
    beyond = float(per_wall.sum())
    where = None
    if beyond > 0.0:
        i = int(np.argmax(per_wall))
        mid = (a[i] + b[i]) / 2.0
        where = (float(mid[0]), float(mid[1]))
    return ModelFit(beyond, len(walls), len(boxes), where, params)


@dataclass(frozen=True)
class RoomTwice:
    """The pair of rooms sharing the most floor: how much of the smaller one's extent lies
    in the other's (0..1), and their names."""

    share: float
    room: str  # the larger (or the later, when equal) room
    other: str


def rooms_counted_twice(model: WorldModel, axis: float) -> RoomTwice | None:
    """The two rooms of ``model`` whose extents (``room_extents``, not grown: the box of the
    room's measured corners only) overlap most, as the share of the smaller one's area; None
    with fewer than two measured rooms.

    A depth-first exploration that takes a door into a room it has explored already (a
    loop: the second door of a room, a room entered from two sides) measures that room a
    second time as a new one, or a new room around it and its neighbour: the two extents
    then overlap by most of the smaller one (generated course building 4402: room I holds
    99 % of E and 94 % of C at 180 s). Rooms side by side overlap only where their corners
    are measured a few cm past their shared wall (the same building: at most 11 %).
    """
    frame = (0.0, 0.0, axis)
    boxes: list[tuple[str, FloatArray, FloatArray]] = []
    for room in model.rooms:
        if room.kind != "room" or len(room.corners) < 3:
            continue
        p = to_child(frame, np.asarray([(c.x, c.y) for c in room.corners], dtype=float))
        boxes.append((room.name, p.min(axis=0), p.max(axis=0)))
    best: RoomTwice | None = None
    for i, (name_a, low_a, high_a) in enumerate(boxes):
        for name_b, low_b, high_b in boxes[:i]:
            inter = float(
                np.prod(np.clip(np.minimum(high_a, high_b) - np.maximum(low_a, low_b), 0.0, None))
            )
            small = min(float(np.prod(high_a - low_a)), float(np.prod(high_b - low_b)))
            if small <= 0.0:
                continue
            share = inter / small
            if best is None or share > best.share:
                best = RoomTwice(share, name_a, name_b)
    return best
