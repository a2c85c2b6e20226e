"""World-model behaviours: start, save and load the semantic map; questions about it; the door stack.

The world model (``pico_bt.mapping.world_model.WorldModel``) lives on the blackboard at
``/world_model``; the mission writes it to JSON (``pico_bt.mapping.persistence``, atomic) every time
PICO is back in the hallway and at the end of each phase, and phase 2 loads it back. The
door stack (``/door_stack``, door ids, top last) drives the depth-first exploration.
"""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Any

import numpy as np
from py_trees.common import Access, Status

from pico_bt.control.drive import Pose2D
from pico_bt.control.planning import doors_to_explore, push_order
from pico_bt.core import keys
from pico_bt.core.problems import InputError
from pico_bt.mapping.partitions import parted_model_rooms
from pico_bt.mapping.persistence import load_world_model, save_world_model
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import HALLWAY_ID, WorldModel, new_world_model, with_walls
from pico_bt.mapping.world_model import Pose2D as ModelPose

from .base import BehaviourParams, PicoBehaviour


def door_stack(behaviour: PicoBehaviour) -> list[int]:
    return list(behaviour._read(keys.DOOR_STACK) or [])


class StartWorldModel(PicoBehaviour):
    """Start an empty world model (only the hallway, PICO at the origin) and an empty map.

    Blackboard: ``/world_model`` (w), ``/door_stack`` (w), ``/unreachable_doors`` (w),
    ``/map_walls`` (w), ``/mapping`` (w: True).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (
            keys.WORLD_MODEL,
            keys.DOOR_STACK,
            keys.UNREACHABLE_DOORS,
            keys.MAP_WALLS,
            keys.MAPPING,
        ):
            self.bb.register_key(key, access=Access.WRITE)

    def update(self) -> Status:
        self.bb.set(keys.WORLD_MODEL, new_world_model())
        self.bb.set(keys.DOOR_STACK, [])
        self.bb.set(keys.UNREACHABLE_DOORS, [])
        if self._read(keys.MAP_WALLS) is None:
            self.bb.set(keys.MAP_WALLS, np.zeros((0, 4)))
        self.bb.set(keys.MAPPING, True)
        self.feedback_message = "world model started: the hallway, PICO at the origin"
        return Status.SUCCESS


class SaveWorldModel(PicoBehaviour):
    """Write the world model, with the mapped walls, to its JSON file (atomically).

    Without a file to write to (``/world_model_out`` unset) it succeeds and says so.
    Fails with ``NO_WORLD_MODEL`` when there is no model or the file cannot be written.

    Blackboard: ``/world_model`` (r), ``/map_walls`` (r), ``/world_model_out`` (str, r),
    ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.WORLD_MODEL, keys.MAP_WALLS, keys.WORLD_MODEL_OUT):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.saves = 0

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no world model to save"
            return Status.FAILURE
        path = self._read(keys.WORLD_MODEL_OUT)
        if not path:
            self.feedback_message = "no world-model file to write to: not saved"
            return Status.SUCCESS
        try:
            save_world_model(with_walls(model, self._read(keys.MAP_WALLS)), Path(path))
        except OSError as exc:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = f"cannot write {path}: {exc}"
            return Status.FAILURE
        self.saves += 1
        rooms = sum(1 for r in model.rooms if r.kind == "room")
        self.feedback_message = f"saved {rooms} rooms, {len(model.doors)} doors to {path}"
        return Status.SUCCESS


class LoadWorldModel(PicoBehaviour):
    """Load the saved world model (phase 2) and localise against its walls from now on.

    Reads ``/world_model_file`` (``--world-model``), else ``/world_model_out`` (what phase 1
    of this run wrote). Stops the mapping, gives the saved walls to the localiser and asks it
    to match from the current pose, the saved pose and the origin (the second program starts
    where the first parked, or where it started).

    Blackboard: ``/world_model_file`` (r), ``/world_model_out`` (r), ``/pose`` (r),
    ``/world_model`` (w), ``/map_walls`` (w), ``/mapping`` (w), ``/pose_reset`` (w),
    ``/occupancy`` and ``/known_occupancy`` (w: the saved grid, when the model has one),
    ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.WORLD_MODEL_FILE, keys.WORLD_MODEL_OUT, keys.POSE):
            self.bb.register_key(key, access=Access.READ)
        for key in (keys.WORLD_MODEL, keys.MAP_WALLS, keys.MAPPING, keys.POSE_RESET, keys.FAILURE):
            self.bb.register_key(key, access=Access.WRITE)
        self.bb.register_key(keys.OCCUPANCY, access=Access.WRITE)
        self.bb.register_key(keys.KNOWN_OCCUPANCY, access=Access.WRITE)

    def update(self) -> Status:
        path = self._read(keys.WORLD_MODEL_FILE) or self._read(keys.WORLD_MODEL_OUT)
        if not path:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no world-model file given"
            return Status.FAILURE
        try:
            model = load_world_model(Path(path))
        except InputError as exc:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = f"cannot load the world model: {exc.problems[0]}"
            return Status.FAILURE
        pose: Pose2D | None = self._read(keys.POSE)
        saved = model.pose
        candidates = [(saved.x, saved.y, saved.yaw), (0.0, 0.0, 0.0)]
        if pose is not None:
            candidates.insert(0, (pose.x, pose.y, pose.yaw))
            here = ModelPose(x=pose.x, y=pose.y, yaw=pose.yaw)
            # PICO is where it is now, not where it was when the file was written
            model = model.model_copy(update={"pose": here, "current_room": room_at(model, here.xy)})
        walls = np.asarray(model.walls, dtype=float).reshape(-1, 4)
        if model.occupancy is not None:
            from .frontiers import known_grid_from

            # plan on what phase 1 saw (clutter included); the object search compares
            # against it (what was there before parking is not the object)
            self.bb.set(keys.OCCUPANCY, known_grid_from(model))
            self.bb.set(keys.KNOWN_OCCUPANCY, known_grid_from(model))
        self.bb.set(keys.WORLD_MODEL, model)
        self.bb.set(keys.MAP_WALLS, walls)
        self.bb.set(keys.MAPPING, False)
        self.bb.set(keys.POSE_RESET, candidates)
        rooms = sum(1 for r in model.rooms if r.kind == "room")
        self.feedback_message = (
            f"loaded {rooms} rooms, {len(model.doors)} doors, {len(walls)} walls from {path}"
        )
        return Status.SUCCESS


def room_at(model: WorldModel, xy: np.ndarray) -> int:
    """The room whose mapped corners enclose ``xy`` (the smallest if nested), else the hallway."""
    best, best_area = HALLWAY_ID, np.inf
    for r in model.rooms:
        if len(r.corners) < 3:
            continue
        rect = Rectangle.from_corners(np.array([[c.x, c.y] for c in r.corners]))
        area = rect.size[0] * rect.size[1]
        if rect.contains(xy) and area < best_area:
            best, best_area = r.id, area
    return best


class _ModelQuestion(PicoBehaviour):
    KIND = "condition"

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.DOOR_STACK, access=Access.READ)

    @property
    def model(self) -> WorldModel | None:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        return model


class _ModelEndCheck(_ModelQuestion):
    """An end check on the world model: fails with ``NO_WORLD_MODEL`` when there is none,
    else asks ``check`` (which writes ``/failure`` itself when it fails)."""

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self) -> Status:
        m = self.model
        if m is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no world model"
            return Status.FAILURE
        return self.check(m)

    def check(self, m: WorldModel) -> Status:
        raise NotImplementedError


class IsInHallway(_ModelQuestion):
    """Is PICO in the hallway (by the world model)?

    Blackboard: ``/world_model`` (r).
    """

    def update(self) -> Status:
        m = self.model
        if m is None:
            self.feedback_message = "no world model"
            return Status.FAILURE
        if m.current_room == HALLWAY_ID:
            self.feedback_message = "in the hallway"
            return Status.SUCCESS
        self.feedback_message = f"in room {m.room(m.current_room).name}"
        return Status.FAILURE


class IsDoorStackEmpty(_ModelQuestion):
    """Is the door stack empty (no door left to visit or pass)?

    Blackboard: ``/door_stack`` (list[int], r).
    """

    def update(self) -> Status:
        stack = door_stack(self)
        if not stack:
            self.feedback_message = "door stack empty"
            return Status.SUCCESS
        self.feedback_message = f"{len(stack)} door(s) on the stack, next {stack[-1]}"
        return Status.FAILURE


class IsInRoomOfNextDoor(_ModelQuestion):
    """Is PICO in the room the next door (top of the stack) opens from?

    Blackboard: ``/world_model`` (r), ``/door_stack`` (r).
    """

    def update(self) -> Status:
        m, stack = self.model, door_stack(self)
        if m is None or not stack:
            self.feedback_message = "no world model or no door on the stack"
            return Status.FAILURE
        door = m.door(stack[-1])
        again = revisited_room(m, door.id)
        if again is not None:  # back into a room given up: from the room it was entered from
            opens_from = door.other_side(again)
            if m.current_room == opens_from:
                self.feedback_message = f"door {door.id} opens from here into {m.room(again).name}"
                return Status.SUCCESS
            where = m.room(opens_from).name if opens_from is not None else "no room"
            self.feedback_message = f"door {door.id} into {m.room(again).name} is in {where}"
            return Status.FAILURE
        if m.current_room in door.rooms:
            self.feedback_message = f"door {door.id} opens from here"
            return Status.SUCCESS
        self.feedback_message = f"door {door.id} is in room {m.room(door.rooms[0]).name}, not here"
        return Status.FAILURE


def revisited_room(model: WorldModel, door_id: int) -> int | None:
    """The room entered through door ``door_id`` but not explored (a room given up, whose
    entrance ``RevisitRoomLast`` put back on the stack), else None."""
    for r in model.rooms:
        if r.kind == "room" and r.entrance == door_id and not r.explored:
            return r.id
    return None


def rooms_given_up(model: WorldModel) -> list[str]:
    """The names of the rooms PICO entered but did not explore."""
    return [r.name for r in model.rooms if r.kind == "room" and not r.explored]


class NearestTo(enum.Enum):
    POSE = "pose"  # where PICO is
    # the centre of the hallway's end wall: the hallway's doors are then visited from the far
    # end back toward the start, wherever the corridor drive stopped (the shortest tour along
    # a line that ends at the start; nearest to a pose halfway down it would zig-zag)
    HALLWAY_END = "hallway_end"


class PushRoomDoors(PicoBehaviour):
    """Push the doors of the room PICO is in whose far side is unknown (nearest to
    ``nearest_to`` on top).

    Doors already on the stack or found unreachable are not pushed again, so no room is
    explored twice.

    Blackboard: ``/world_model`` (r), ``/pose`` (r), ``/hallway`` (r), ``/unreachable_doors``
    (r), ``/door_stack`` (r/w).
    """

    class Params(BehaviourParams):
        nearest_to: NearestTo = NearestTo.POSE

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.WORLD_MODEL, keys.POSE, keys.HALLWAY, keys.UNREACHABLE_DOORS):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.feedback_message = "no world model"
            return Status.FAILURE
        stack = door_stack(self)
        skip = set(stack) | set(self._read(keys.UNREACHABLE_DOORS) or [])
        pose: Pose2D | None = self._read(keys.POSE)
        here = np.array([pose.x, pose.y]) if pose is not None else model.pose.xy
        hall: Rectangle | None = self._read(keys.HALLWAY)
        if self.params.nearest_to is NearestTo.HALLWAY_END and hall is not None:
            here = hall.from_frame(np.array([hall.half_u, 0.0]))
        new = push_order(doors_to_explore(model, model.current_room, skip), here)
        self.bb.set(keys.DOOR_STACK, stack + new)
        room = model.room(model.current_room)
        self.feedback_message = f"pushed {len(new)} door(s) of {room.name}; stack {stack + new}"
        return Status.SUCCESS


class DropNextDoor(PicoBehaviour):
    """Give up the next door: pop it and remember it as unreachable (a recovery).

    Blackboard: ``/door_stack`` (r/w), ``/unreachable_doors`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)
        self.bb.register_key(keys.UNREACHABLE_DOORS, access=Access.WRITE)

    def update(self) -> Status:
        stack = door_stack(self)
        if not stack:
            self.feedback_message = "no door to drop"
            return Status.FAILURE
        door = stack.pop()
        dropped = list(self._read(keys.UNREACHABLE_DOORS) or []) + [door]
        self.bb.set(keys.DOOR_STACK, stack)
        self.bb.set(keys.UNREACHABLE_DOORS, dropped)
        self.feedback_message = f"dropped door {door} as unreachable"
        return Status.SUCCESS


class RevisitRoomLast(PicoBehaviour):
    """Give up the room PICO is in for now (its exploration failed: a box in view, a wall not
    seen): its entrance goes to the bottom of the door stack, so PICO comes back into it
    after every other door, once. A room given up a second time stays unexplored, and
    ``AreAllRoomsExplored`` names it at the end (never silently dropped).

    Fails when PICO is in no room, or the room was given up before.

    Blackboard: ``/world_model`` (r), ``/door_stack`` (r/w), ``/rooms_revisited`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)
        self.bb.register_key(keys.ROOMS_REVISITED, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.feedback_message = "no world model"
            return Status.FAILURE
        room = model.room(model.current_room)
        if room.kind != "room" or room.explored or room.entrance is None:
            self.feedback_message = f"in {room.kind} {room.name}: no room to come back to"
            return Status.FAILURE
        revisited = list(self._read(keys.ROOMS_REVISITED) or [])
        if room.id in revisited:
            self.feedback_message = f"{room.name} given up a second time: left unexplored"
            return Status.FAILURE
        stack = [room.entrance] + [d for d in door_stack(self) if d != room.entrance]
        self.bb.set(keys.DOOR_STACK, stack)
        self.bb.set(keys.ROOMS_REVISITED, revisited + [room.id])
        self.feedback_message = (
            f"{room.name} given up for now: door {room.entrance} again after the others; "
            f"stack {stack}"
        )
        return Status.SUCCESS


class AreAllRoomsExplored(_ModelEndCheck):
    """Is every room PICO entered explored? Fails with ``ROOMS_UNSEEN`` naming the rooms
    entered but given up (their exploration failed twice), so a mission that gave a room up
    does not claim success.

    Blackboard: ``/world_model`` (r), ``/failure`` (w).
    """

    def check(self, m: WorldModel) -> Status:
        given_up = rooms_given_up(m)
        if given_up:
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            self.feedback_message = (
                f"room(s) {', '.join(given_up)} entered but not explored: given up"
            )
            return Status.FAILURE
        rooms = sum(1 for r in m.rooms if r.kind == "room")
        self.feedback_message = f"every room entered explored ({rooms})"
        return Status.SUCCESS


class IsEveryRoomOneRoom(_ModelEndCheck):
    """Is every explored room of the world model one room? Fails with ``ROOMS_UNSEEN``
    naming the rooms a wall they hold parts in two (``pico_bt.mapping.partitions``: two
    rooms side by side through a doorway the segmentation did not cut, counted as one, the
    other never told apart), so a mission with a room it never told apart does not claim
    success. Reads the model's own grid and walls (saved with it).

    Blackboard: ``/world_model`` (r), ``/failure`` (w).
    """

    def check(self, m: WorldModel) -> Status:
        parted = parted_model_rooms(m)
        if parted:
            names = {r.id: r.name for r in m.rooms}
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            self.feedback_message = "; ".join(
                f"room {names.get(p.room, p.room)} parted by a wall at ({p.x:.1f}, {p.y:.1f}) "
                f"across {100 * p.covered:.0f} % of it (doorway {p.gap:.1f} m): two rooms as one"
                for p in parted
            )
            return Status.FAILURE
        rooms = sum(1 for r in m.rooms if r.kind == "room")
        self.feedback_message = f"every room one room ({rooms})"
        return Status.SUCCESS
