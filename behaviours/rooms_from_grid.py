"""The world model's rooms, bays and doorways from the occupancy grid (end of exploring)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status

from pico_bt.control.drive import Pose2D
from pico_bt.core import keys
from pico_bt.mapping.occupancy import frontier_cells, known_window
from pico_bt.mapping.regions import segment
from pico_bt.mapping.room_check import floor_in_no_room, rooms_not_one
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import Corner, Door, Room, WorldModel, _room_name

from .base import PicoBehaviour
from .frontiers import STRICT_MIN_CELLS, OccupancyMap

# m: floor no room holds this near a point already looked at from as near as PICO got is
# the same floor: the look changed nothing there (a room's piece keeps its first cell to a
# cell or two; pieces of different rooms lie a room's side, 1.8 m or more, apart)
LOOKED_AGAIN_M = 0.5


class SegmentRooms(PicoBehaviour):
    """Put the rooms, bays and doorways found on the grid into the world model.

    The hallway (the region holding the start, with the arms of an L or T) and every room
    and bay once, with its doorways (``pico_bt.mapping.regions``); a room is explored when
    no frontier is left in it; its corners are its floor's bounding box along the
    building's axis, its ``view`` the point farthest from its walls. The grid goes into the
    model (saved with it, for phase 2). It fails (``rooms_unseen``), claiming nothing, when
    the grid shows floor no room holds (``room_check.floor_in_no_room``: the largest
    piece's point goes to ``/unclaimed_floor``, for the recovery that looks at it again;
    None when this node already sent PICO within ``LOOKED_AGAIN_M`` of it: a look that
    changed nothing is not repeated), a room that is no one room (``room_check.rooms_not_one``:
    too long for a room, or another room's floor inside its box; its point farthest from
    its walls goes there, to look again) or a room with a frontier left in it (its ``view``
    goes there).

    Blackboard: ``/occupancy``, ``/map_walls``, ``/hallway``, ``/pose`` (r);
    ``/world_model`` (r/w); ``/failure``, ``/unclaimed_floor`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.OCCUPANCY, keys.MAP_WALLS, keys.HALLWAY, keys.POSE):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.bb.register_key(keys.UNCLAIMED_FLOOR, access=Access.WRITE)
        # the points sent to ``/unclaimed_floor`` so far this run (the recovery looked there)
        self.looked: list[tuple[float, float]] = []

    def _look_at(self, point: tuple[float, float] | None) -> str:
        """Write ``point`` to ``/unclaimed_floor`` unless already looked at (class
        docstring); what was done, for the feedback."""
        if point is None:
            self.bb.set(keys.UNCLAIMED_FLOOR, None)
            return ""
        seen = any(math.dist(point, p) < LOOKED_AGAIN_M for p in self.looked)
        self.bb.set(keys.UNCLAIMED_FLOOR, None if seen else point)
        if seen:
            return "; looked at already"
        self.looked.append(point)
        return ""

    def update(self) -> Status:
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose: Pose2D | None = self._read(keys.POSE)
        if grid is None or model is None or pose is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no grid, world model or pose"
            return Status.FAILURE
        hall: Rectangle | None = self._read(keys.HALLWAY)
        axis = hall.angle if hall is not None else 0.0
        walls = self._read(keys.MAP_WALLS)
        walls = np.zeros((0, 4)) if walls is None else np.asarray(walls, dtype=float)
        st = grid.states()
        window = known_window(st, margin=2)
        sides: tuple[float, ...] = ()
        if hall is not None:
            # the hallway's side walls, offsets across the axis (regions.segment)
            across = -math.sin(axis) * hall.cx + math.cos(axis) * hall.cy
            sides = (across - hall.half_v, across + hall.half_v)
        seg = segment(st, grid.frame, window, walls, axis, np.zeros(2), sides)
        labels, _ = frontier_cells(st[window.rows, window.cols], STRICT_MIN_CELLS)
        rooms, doors = [], []
        # a region no doorway joins to the hallway is not a room PICO can go to (its way in
        # was not seen): left out, so the room graph stays connected
        joined = {r.id for r in seg.regions if r.depth >= 0}
        doorways = [d for d in seg.doorways if set(d.rooms) <= joined]
        regions = [r for r in seg.regions if r.id in joined]
        # no success with a room unseen, whatever the cuts did: floor a room would fit in
        # that no room holds (a room seen but its doorway not found, or merged into the
        # hallway) fails the phase
        width = 2.0 * hall.half_v if hall is not None else 0.0
        left_out = floor_in_no_room(seg, st, joined, axis, width, sides)
        if left_out:
            piece = max(left_out, key=lambda p: p.area_m2)
            found = math.isfinite(piece.x) and math.isfinite(piece.y)
            again = self._look_at((piece.x, piece.y) if found else None)
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            at = f" at ({piece.x:.1f}, {piece.y:.1f})" if found else ""
            self.feedback_message = (
                f"{len(left_out)} piece(s) of floor in no room, the largest "
                f"{piece.area_m2:.1f} m^2 {piece.where}{at}: a room not told apart{again}"
            )
            return Status.FAILURE
        # no success with two spaces counted as one room: its centre, the world model's,
        # may lie in neither
        # along the axis the walls run (``regions.segment``)
        merged = rooms_not_one(seg, st, axis if seg.axis is None else seg.axis, joined)
        if merged:
            piece = max(merged, key=lambda p: p.area_m2)
            again = self._look_at((piece.x, piece.y))
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            self.feedback_message = (
                f"{len(merged)} region(s) no one room, the largest at ({piece.x:.1f}, "
                f"{piece.y:.1f}): {piece.area_m2:.1f} m^2 {piece.where}{again}"
            )
            return Status.FAILURE
        for d_id, d in enumerate(doorways):
            a, b = np.asarray(d.p1), np.asarray(d.p2)
            t = (b - a) / max(float(np.hypot(*(b - a))), 1e-9)
            n = np.array([-t[1], t[0]])
            inner = {r.id: r for r in regions}
            side0 = np.asarray(inner[d.rooms[0]].inside)
            if float(n @ (side0 - (a + b) / 2)) < 0:
                n = -n
            doors.append(
                Door(
                    id=d_id,
                    p1=(float(a[0]), float(a[1])),
                    p2=(float(b[0]), float(b[1])),
                    rooms=d.rooms,
                    normal=(float(n[0]), float(n[1])),
                )
            )
        n_rooms = 0
        by_id = {r.id: r for r in regions}
        for r in regions:
            mask = seg.labels == r.id + 1
            unseen = int(np.count_nonzero(mask & (labels > 0)))
            door_ids = tuple(i for i, d in enumerate(doorways) if r.id in d.rooms)
            parent = None
            entrance = None
            for i in door_ids:
                other = doors[i].other_side(r.id)
                if other is not None and by_id[other].depth == r.depth - 1:
                    parent, entrance = other, i
                    break
            name = "hallway" if r.kind == "hallway" else _room_name(n_rooms)
            n_rooms += r.kind == "room"
            rooms.append(
                Room(
                    id=r.id,
                    name=name,
                    kind="hallway" if r.kind == "hallway" else "room",
                    parent=parent,
                    entrance=entrance,
                    depth=max(r.depth, 0),
                    doors=door_ids,
                    corners=tuple(Corner(x=x, y=y) for x, y in r.corners),
                    explored=unseen == 0,
                    view=r.inside,
                )
            )
        if not rooms:
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOM_NOT_MEASURED)
            self.feedback_message = "nothing segmented"
            return Status.FAILURE
        unseen_rooms = [r.name for r in rooms if not r.explored]
        if unseen_rooms:
            first = next(r for r in rooms if not r.explored)
            again = self._look_at(first.view)
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            self.feedback_message = f"room(s) {', '.join(unseen_rooms)} not seen whole{again}"
            return Status.FAILURE
        here = seg.region_at(np.array([pose.x, pose.y]))
        if here not in joined:
            here = 0
        model = model.model_copy(
            update={
                "rooms": tuple(rooms),
                "doors": tuple(doors),
                "current_room": here if here is not None else 0,
                "axis": axis,
                "occupancy": grid.snapshot(),
            }
        )
        self.bb.set(keys.WORLD_MODEL, model)
        bays = ", ".join(f"{r.name} ({r.depth})" for r in rooms if r.kind == "room")
        self.feedback_message = f"{n_rooms} room(s) and bay(s) by doors from the hallway: {bays}"
        return Status.SUCCESS
