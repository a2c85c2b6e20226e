"""Search behaviours (phase 2): the room with the most doors from the start, the object in it.

* ``PlanObjectSearch``: the rooms to search are the deepest ones (every tied room);
* ``PlanDoorStackToRoom``: the route to the next of them, as a stack of doors to pass;
* ``FindObject``: stand still and look for points unreasonably close for the room's known
  walls (``pico_bt.mapping.object_search``), persistent over several scans;
* ``StandNextToObject``: drive up to the object until its clearance is the safety distance,
  facing it, re-detecting it on the way;
* ``ConfirmObject``: from next to it, the object seen again in several scans before it is
  reported found; else the candidate is given up and the search goes on;
* ``PlanPathToObject``: when clutter stands between PICO and the object seen, the path on the
  grid around it, to where the straight drive up to the object is clear.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Setpoint, drive_to_setpoint, remaining_turn_command
from pico_bt.control.grid_paths import GridPlannerParams, waypoints
from pico_bt.control.planning import Route, route_to_room
from pico_bt.core import keys
from pico_bt.core.geometry import to_child, to_parent, wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, LaserData
from pico_bt.mapping.localisation import WallIndex, build_wall_index
from pico_bt.mapping.object_search import (
    APPROACH_LINE_CLEARANCE_M,
    APPROACH_TIGHT_LINE_CLEARANCE_M,
    ObjectEstimate,
    ObjectTracker,
    approach_cell,
    object_sightings,
    standing_point,
)
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import WorldModel, deepest_rooms
from pico_bt.perception.moving_view import COVERED_WAIT_S, view_covered

from .base import BehaviourParams, PicoBehaviour
from .frontiers import _grid_and_field
from .navigation import GlobalMove, drive_params, pose_tuple
from .standing import moved_here, moving_in

SCAN_PERIOD = 0.1  # s
SCAN_WAIT_FACTOR = 3.0
# m: while approaching, a sighting this close to the estimate is the object.
TRACK_DISTANCE = 0.4
# m a sighting: the object stands still: its newest sighting lies at most this far (times the
# sightings between) from the one two before it, one centre a scan; something walking through
# at 0.3 m/s moves 0.03 m a scan (a generated map under moving_object, seed 3: a crossing box
# 0.6 m ahead taken for the object, 3.6 m from it), 0.2 m/s 0.02 m; a still object's centre
# jitters by up to about 0.012 m scan to scan as its edge beams come and go (seed 47 under
# moving_object: 0.0114 m between the two newest, when they alone were compared within
# 0.01 m, and the object was never taken); the first may be off by 0.2 m (seen partly, or
# as PICO stopped), and the next sightings settle it
STILL_OBJECT_M = 0.015
# m: standing next to the object, the clearance is at least this (the safety distance) ...
MIN_CLEARANCE = 0.15
# ... facing it within this (rad).
FACING_TOLERANCE = 0.15
# m: a point this close to a cell phase 1 saw occupied is that clutter, its sides not seen
# then included, never the object: the object stands 0.35 m or more from obstacles and
# 0.45 m from walls (the course family's rule; the bundled and generated maps keep it 0.45 m
# or more from walls), which leaves 0.15 m for the cells (0.05 m) and the pose's drift
# between the phases. At 0.1 m, a course hospital (seed 10721, emc2018): the hook of an
# obstacle phase 1 saw only the outer side of, 0.11 m from a cell it saw occupied, was taken
# for the object; PICO said it found it 13.2 m from it.
KNOWN_CLUTTER_M = 0.2
# m: a sighting this near a candidate given up (``ConfirmObject``) is that candidate again
GIVEN_UP_M = 0.3
# rad: ConfirmObject first turns to face a candidate more than this off the heading (next to
# it, 0.3 m off, a 0.3 m object spans some 0.9 rad: so it lies well inside the 2 rad view),
# to within ``FACE_TOLERANCE_RAD``
FACE_OBJECT_RAD = 1.0
FACE_TOLERANCE_RAD = 0.1
# StandNextToObject: no closer by this (m) for this long (s, pauses included) ...
STAND_PROGRESS_M = 0.03
STAND_PATIENCE_S = 6.0
# ... and this near the object (m, clearance): next to it, as near as it gets (the
# challenge's "next to it" is within 0.3 m)
AS_NEAR_AS_IT_GETS_M = 0.27


def room_rectangle(model: WorldModel, room_id: int) -> Rectangle | None:
    """The rectangle through a room's mapped corners (None with fewer than three)."""
    room = model.room(room_id)
    if len(room.corners) < 3:
        return None
    return Rectangle.from_corners(np.array([[c.x, c.y] for c in room.corners]))


def _doors_to(model: WorldModel, room_id: int) -> int:
    """Doors from the room PICO is in to ``room_id`` (many when no way is known)."""
    try:
        return len(route_to_room(model, room_id))
    except ValueError:
        return 1000


def walking(centres: list[Any]) -> bool:
    """A track's centres (one a scan, oldest first) show it walking: the newest lies more than
    ``STILL_OBJECT_M`` a sighting from the one two before (or the one before, with two)."""
    if len(centres) < 2:
        return False
    back = min(2, len(centres) - 1)
    return math.dist(centres[-1], centres[-1 - back]) > STILL_OBJECT_M * back


class PlanObjectSearch(PicoBehaviour):
    """The rooms to search: those with the most doors from the start (all the tied ones),
    nearest first.

    With ``all_rooms`` the other rooms follow, deepest first (where to look next when the
    object is not where the rule says).

    Blackboard: ``/world_model`` (r), ``/search_rooms`` (list[int], w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        all_rooms: bool = False

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.SEARCH_ROOMS, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no world model"
            return Status.FAILURE
        rooms = [r for r in deepest_rooms(model) if r.kind == "room"]
        if not rooms:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_ROUTE)
            self.feedback_message = "the world model has no room"
            return Status.FAILURE
        rooms.sort(key=lambda r: (_doors_to(model, r.id), r.id))
        if self.params.all_rooms:  # then the others, deepest first: the next candidates
            rest = [r for r in model.rooms if r.kind == "room" and r not in rooms]
            rooms += sorted(rest, key=lambda r: (-r.depth, r.id))
        self.bb.set(keys.SEARCH_ROOMS, [r.id for r in rooms])
        names = ", ".join(r.name for r in rooms)
        self.feedback_message = f"search {names} ({rooms[0].depth} doors from the start)"
        return Status.SUCCESS


class PlanDoorStackToRoom(PicoBehaviour):
    """Take the next room to search and plan the route to it as a stack of doors.

    Fails with ``OBJECT_NOT_FOUND`` when no room is left to search.

    Blackboard: ``/world_model`` (r), ``/search_rooms`` (r/w), ``/door_stack`` (w),
    ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.SEARCH_ROOMS, access=Access.WRITE)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        rooms = list(self._read(keys.SEARCH_ROOMS) or [])
        if model is None or not rooms:
            self.bb.set(keys.FAILURE, keys.FailureReason.OBJECT_NOT_FOUND)
            self.feedback_message = "no room left to search"
            return Status.FAILURE
        target = rooms.pop(0)
        try:
            doors = route_to_room(model, target)
        except ValueError:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_ROUTE)
            self.feedback_message = f"no known route to room {model.room(target).name}"
            self.bb.set(keys.SEARCH_ROOMS, rooms)
            return Status.FAILURE
        self.bb.set(keys.SEARCH_ROOMS, rooms)
        self.bb.set(keys.DOOR_STACK, [d.id for d in reversed(doors)])
        self.feedback_message = (
            f"to {model.room(target).name} through doors {[d.id for d in doors]}"
        )
        return Status.SUCCESS


class _ObjectLooker(GlobalMove):
    """Shared: the room's rectangle and walls, and the object's sightings in a scan."""

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.MAP_WALLS, access=Access.READ)
        self.bb.register_key(keys.KNOWN_OCCUPANCY, access=Access.READ)
        self.bb.register_key(keys.SEARCH_ROOM, access=Access.READ)
        self.bb.register_key(keys.MOVED_IN, access=Access.READ)
        self.bb.register_key(keys.GIVEN_UP_OBJECTS, access=Access.READ)
        self._walls_of: Any = None
        self._index: WallIndex | None = None
        self._known_of: Any = None
        self._known: np.ndarray | None = None

    def searched_room(self, model: WorldModel) -> int:
        """The room being searched (``/search_room``), else the room PICO is in."""
        target = self._read(keys.SEARCH_ROOM)
        return int(target) if target is not None else model.current_room

    def _seen_before(self, xy: np.ndarray) -> np.ndarray:
        """Which global points lie on (or beside) what phase 1 saw occupied: clutter, not the
        object (it appeared after parking)."""
        grid = self._read(keys.KNOWN_OCCUPANCY)
        if grid is None or len(xy) == 0:
            return np.zeros(len(xy), dtype=bool)
        if self._known_of is not grid:
            from scipy import ndimage

            res = grid.frame.resolution
            self._known = ndimage.distance_transform_edt(grid.states() != 2) * res
            self._known = self._known <= KNOWN_CLUTTER_M
            self._known_of = grid
        assert self._known is not None
        r, c = grid.frame.cells(xy)
        ok = grid.frame.inside(r, c)
        out = np.zeros(len(xy), dtype=bool)
        out[ok] = self._known[r[ok], c[ok]]
        return out

    def walls(self) -> WallIndex | None:
        walls = self._read(keys.MAP_WALLS)
        if walls is None:
            return None
        if self._walls_of is not walls:
            self._index = build_wall_index(walls)
            self._walls_of = walls
        return self._index

    def sightings(self, rect: Rectangle, drop_strays: bool = False) -> list[Any]:
        pose = self.pose
        if pose is None:
            return []
        xy = to_parent(pose_tuple(pose), self.points.xy)
        found = object_sightings(
            xy,
            np.array([pose.x, pose.y]),
            rect,
            self.walls(),
            known=self._seen_before(xy),
            drop_strays=drop_strays,
        )
        # nothing that moved in lately is the object (a box crossing, waiting for PICO: i12)
        odom = self.odometry
        moved = moved_here(
            np.array([s.centre for s in found]).reshape(-1, 2),
            np.array([s.extent for s in found]),
            self._read(keys.MOVED_IN),
            (odom.x, odom.y, odom.a) if odom is not None else None,
            pose_tuple(pose),
            xy,  # what moved in and still stands there, not the trail of what went on
        )
        # nor is a candidate given up before (seen, then not again from next to it)
        gone = np.asarray(self._read(keys.GIVEN_UP_OBJECTS) or [], dtype=float).reshape(-1, 2)
        return [
            s
            for s, m in zip(found, moved.tolist(), strict=True)
            if not m and not (np.hypot(*(gone - s.centre).T) <= GIVEN_UP_M).any()
        ]


class FindObject(_ObjectLooker):
    """Stand still and look for the object in the room PICO is in, over ``scans`` scans.

    Succeeds with ``/object`` once a compact cluster well inside the room, standing still
    (``STILL_OBJECT_M``), was seen in ``min_scans`` of them; else fails with
    ``OBJECT_NOT_FOUND``. While a sector of the view sees nothing (``view_covered``) its scans
    do not count and the look waits, up to ``COVERED_WAIT_S`` in all, and so while something
    moves in the room (``/moved_in``: it may hide the object). Nothing that moved in lately
    (a box that crossed PICO's way, then stood) is the object.

    Blackboard: ``/points``, ``/pose``, ``/world_model``, ``/map_walls``, ``/command_sent``,
    ``/laser``, ``/moved_in`` (r); ``/object`` (ObjectEstimate, w); ``/command``, ``/failure``
    (w).
    """

    class Params(BehaviourParams):
        scans: int = Field(default=5, ge=1)
        min_scans: int = Field(default=3, ge=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.OBJECT, access=Access.WRITE)
        self.bb.register_key(keys.LASER, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        self.tracker = ObjectTracker()
        self.count = 0
        self.last_scan: float | None = None
        self.started = self.now
        self.covered_s = 0.0  # waited for a covered view to clear (i12)

    def _moving_in(self, rect: Rectangle, now: float) -> bool:
        """Something moved in lately in the room (``/moved_in``, ``standing.moving_in``)."""
        pose, odom = self.pose, self.odometry
        if pose is None:
            return False
        return moving_in(
            self._read(keys.MOVED_IN),
            (odom.x, odom.y, odom.a) if odom is not None else None,
            pose_tuple(pose),
            rect,
            now,
        )

    def update(self) -> Status:
        self.halt()
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            return self.fail(keys.FailureReason.NO_WORLD_MODEL, "no world model")
        room = model.room(self.searched_room(model))
        rect = room_rectangle(model, room.id)
        if rect is None:
            return self.fail(
                keys.FailureReason.OBJECT_NOT_FOUND, f"the walls of {room.name} are not known"
            )
        points = self.points
        if len(points) and points.timestamp != self.last_scan:
            laser: LaserData | None = self._read(keys.LASER)
            covered = laser is not None and view_covered(laser)
            moving = not covered and self._moving_in(rect, points.timestamp)  # (i12)
            if (covered or moving) and self.covered_s < COVERED_WAIT_S:
                # the view is covered, or something moves in the room (it may hide the
                # object): this scan does not count, and the look waits
                wait = points.timestamp - self.last_scan if self.last_scan is not None else 0.0
                self.covered_s += min(max(wait, 0.0), 1.0)
                self.last_scan = points.timestamp
                self.started = min(self.now, self.started + min(max(wait, 0.0), 1.0))
                what = "the view is covered" if covered else "something moves in view"
                self.feedback_message = f"looking in {room.name}: {what}, waiting"
                return Status.RUNNING
            self.last_scan = points.timestamp
            # no stray return may cut the object in two: the halves would look like walking
            self.tracker.add(self.sightings(rect, drop_strays=True), self.count)
            self.count += 1
        n = self.params.scans
        # the most often seen of the still ones: a box walking through, seen as often, is not
        found = self.tracker.best(min(self.params.min_scans, n), skip=walking)
        if found is not None and self.count >= self.params.min_scans:
            self.bb.set(keys.OBJECT, found)
            pose = self.pose
            dist = math.dist(found.nearest, (pose.x, pose.y)) if pose is not None else math.nan
            self.feedback_message = (
                f"object in {room.name}, {dist:.2f} m away, {found.extent:.2f} m across"
            )
            return Status.SUCCESS
        if self.count >= n or self.now - self.started > SCAN_WAIT_FACTOR * n * SCAN_PERIOD + 1.0:
            return self.fail(
                keys.FailureReason.OBJECT_NOT_FOUND, f"no object in view in {room.name}"
            )
        self.feedback_message = f"looking for the object in {room.name}: scan {self.count}/{n}"
        return Status.RUNNING


class StandNextToObject(_ObjectLooker):
    """Drive up to the object until its clearance is ``clearance_m``, facing it.

    Blackboard: ``/points``, ``/pose``, ``/pose_quality``, ``/world_model``, ``/map_walls``,
    ``/command_sent``, ``/moved_in`` (r); ``/object`` (r/w); ``/command``, ``/failure`` (w).
    """

    class Params(BehaviourParams):
        clearance_m: float = Field(
            default=0.2,
            gt=0.15,
            description="m between footprint and object (the velocity filter stops at 0.15)",
        )
        max_speed: float = Field(default=0.3, gt=0, le=0.5, description="m/s")
        reach_m: float = Field(default=0.03, gt=0, description="m")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.OBJECT, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        self.last_scan: float | None = None
        self.best_left = math.inf
        self.best_at = self.now

    def update(self) -> Status:
        obj: ObjectEstimate | None = self._read(keys.OBJECT)
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose = self.pose
        if obj is None or pose is None or model is None:
            return self.fail(keys.FailureReason.OBJECT_NOT_FOUND, "no object to go to")
        points = self.points
        rect = room_rectangle(model, self.searched_room(model))
        if rect is not None and len(points) and points.timestamp != self.last_scan:
            self.last_scan = points.timestamp
            near = [
                s for s in self.sightings(rect) if math.dist(s.centre, obj.centre) <= TRACK_DISTANCE
            ]
            if near:
                s = near[0]
                obj = ObjectEstimate(s.centre, s.nearest, max(obj.extent, s.extent), obj.seen + 1)
                self.bb.set(keys.OBJECT, obj)
        here = np.array([pose.x, pose.y])
        goal, face = standing_point(
            np.asarray(obj.nearest), here, ROBOT_RADIUS + self.params.clearance_m
        )
        local = to_child(pose_tuple(pose), goal)
        out = drive_to_setpoint(
            Setpoint(float(local[0]), float(local[1]), wrap_angle(face - pose.yaw)),
            self.last_command,
            self.period(),
            drive_params(self.params.max_speed, self.params.reach_m, 0.1),
        )
        clearance = math.dist(obj.nearest, (pose.x, pose.y)) - ROBOT_RADIUS
        # next to it: the clearance in the band (a little nearer is fine, PICO cannot back off
        # blind when the nearest point seen moves closer at the end), facing the object
        near_enough = MIN_CLEARANCE <= clearance <= self.params.clearance_m + self.params.reach_m
        facing = abs(wrap_angle(face - pose.yaw)) <= FACING_TOLERANCE
        if out.reached or (near_enough and facing):
            self.halt()
            self.feedback_message = f"next to the object: {clearance:.2f} m clearance"
            return Status.SUCCESS
        left = out.distance + 0.1 * abs(out.heading_error)
        if left < self.best_left - STAND_PROGRESS_M:
            self.best_left, self.best_at = left, self.now
        # no closer for a while, the safety layer's pauses included (they keep the stall
        # timer of a move from running): as near as it gets, or blocked
        if self.stalled(left) or self.now - self.best_at > STAND_PATIENCE_S:
            # nearer than the safety distance and unable to back off (wedged between the
            # object and a wall or clutter: course hospital 4214 under emc2018, 0.05 m from
            # each) is next to it too: failing sent PICO on to the other rooms
            if 0.0 < clearance <= AS_NEAR_AS_IT_GETS_M:
                self.halt()
                self.feedback_message = f"as near the object as it gets: {clearance:.2f} m"
                return Status.SUCCESS
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED, f"blocked {out.distance:.2f} m from the object"
            )
        self.command(out.command)
        self.feedback_message = (
            f"to the object: {out.distance:.2f} m to go, clearance {clearance:.2f} m"
        )
        return Status.RUNNING


class ConfirmObject(_ObjectLooker):
    """See the object again from next to it before it is reported found.

    PICO stands (it drove up to ``/object``), first turns to face the candidate when it lies
    more than ``FACE_OBJECT_RAD`` off the heading (a course hospital, seed 11694: the real
    object at +103 deg, its cluster running to the view's last beam, was not seen again and
    given up), and looks over ``scans`` scans: the object is
    confirmed once a sighting (``FindObject``'s rules: compact, well inside the room, off the
    walls and the clutter phase 1 saw, not moved in) within ``TRACK_DISTANCE`` of the
    candidate's centre, its nearest point at most ``near_m`` beyond PICO's disc, was seen in
    ``min_scans`` of them. While a sector of the view sees nothing (``view_covered``) its
    scans do not count and the look waits, up to ``COVERED_WAIT_S``. Else the candidate is
    given up: its centre goes onto ``/given_up_objects`` (no look takes a sighting there
    again), ``/object`` is cleared and the node fails with ``OBJECT_NOT_FOUND``, so the search
    goes on. (A course hospital, seed 10721 under emc2018: a piece of an obstacle's hook,
    seen from 2.6 m with the rest of it hidden, was taken for the object; from next to it
    the hook ran on into the clutter phase 1 had seen, it was never seen again, and PICO said
    it found the object 13.2 m from it.)

    Blackboard: ``/points``, ``/pose``, ``/world_model``, ``/map_walls``, ``/laser``,
    ``/moved_in`` (r); ``/object``, ``/given_up_objects`` (r/w); ``/command``, ``/failure``
    (w).
    """

    class Params(BehaviourParams):
        scans: int = Field(default=5, ge=1)
        min_scans: int = Field(default=3, ge=1)
        near_m: float = Field(
            default=0.45, gt=0, description="m: the object seen this near the disc at most"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.OBJECT, access=Access.WRITE)
        self.bb.register_key(keys.GIVEN_UP_OBJECTS, access=Access.WRITE)
        self.bb.register_key(keys.LASER, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        self.count = 0
        self.seen = 0
        self.last_scan: float | None = None
        self.started = self.now
        self.covered_s = 0.0
        self.faced = False  # turned to face the candidate, or it was in view
        self.turning = False

    def _face(self, obj: ObjectEstimate, pose: Any) -> bool:
        """Turn to face the candidate when it lies more than ``FACE_OBJECT_RAD`` off the heading
        (once, until within ``FACE_TOLERANCE_RAD``, or the turn stalls): True while turning."""
        if self.faced:
            return False
        bearing = wrap_angle(math.atan2(obj.centre[1] - pose.y, obj.centre[0] - pose.x) - pose.yaw)
        if not self.turning and abs(bearing) <= FACE_OBJECT_RAD:
            self.faced = True
            return False
        done = abs(bearing) <= FACE_TOLERANCE_RAD and abs(self.last_command.va) < 0.3
        if done or self.stalled(abs(bearing)):  # a stalled turn: look from where it stands
            self.faced = True
            self.halt()
            return False
        self.turning = True
        params = drive_params(reach_yaw=FACE_TOLERANCE_RAD)
        self.command(remaining_turn_command(bearing, self.last_command, self.period(), params))
        self.feedback_message = (
            f"confirming the object: turning to face it, {math.degrees(bearing):.0f} deg to go"
        )
        return True

    def _give_up(self, obj: ObjectEstimate, why: str) -> Status:
        gone = list(self._read(keys.GIVEN_UP_OBJECTS) or [])
        gone.append((float(obj.centre[0]), float(obj.centre[1])))
        self.bb.set(keys.GIVEN_UP_OBJECTS, gone)
        self.bb.set(keys.OBJECT, None)
        return self.fail(
            keys.FailureReason.OBJECT_NOT_FOUND,
            f"{why}: the candidate at ({obj.centre[0]:.2f}, {obj.centre[1]:.2f}) given up",
        )

    def update(self) -> Status:
        self.halt()
        obj: ObjectEstimate | None = self._read(keys.OBJECT)
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose = self.pose
        if obj is None or model is None or pose is None:
            return self.fail(keys.FailureReason.OBJECT_NOT_FOUND, "no object to confirm")
        rect = room_rectangle(model, self.searched_room(model))
        if rect is None:
            return self._give_up(obj, "the walls of the room are not known")
        points = self.points
        if self._face(obj, pose):
            self.last_scan = points.timestamp if len(points) else self.last_scan
            self.started = self.now  # the look's time starts once it faces the candidate
            return Status.RUNNING
        if len(points) and points.timestamp != self.last_scan:
            laser: LaserData | None = self._read(keys.LASER)
            if laser is not None and view_covered(laser) and self.covered_s < COVERED_WAIT_S:
                wait = points.timestamp - self.last_scan if self.last_scan is not None else 0.0
                self.covered_s += min(max(wait, 0.0), 1.0)
                self.last_scan = points.timestamp
                self.started = min(self.now, self.started + min(max(wait, 0.0), 1.0))
                self.feedback_message = "confirming the object: the view is covered, waiting"
                return Status.RUNNING
            self.last_scan = points.timestamp
            here = (pose.x, pose.y)
            near = [
                s
                for s in self.sightings(rect, drop_strays=True)
                if math.dist(s.centre, obj.centre) <= TRACK_DISTANCE
                and math.dist(s.nearest, here) - ROBOT_RADIUS <= self.params.near_m
            ]
            self.count += 1
            if near:
                self.seen += 1
                centre = obj.centre
                s = min(near, key=lambda s: math.dist(s.centre, centre))
                obj = ObjectEstimate(s.centre, s.nearest, max(obj.extent, s.extent), obj.seen + 1)
                self.bb.set(keys.OBJECT, obj)
        need = min(self.params.min_scans, self.params.scans)
        if self.seen >= need:
            clearance = math.dist(obj.nearest, (pose.x, pose.y)) - ROBOT_RADIUS
            self.feedback_message = (
                f"object confirmed: seen in {self.seen} of {self.count} scans, "
                f"{clearance:.2f} m clearance"
            )
            return Status.SUCCESS
        n = self.params.scans
        timed_out = self.now - self.started > SCAN_WAIT_FACTOR * n * SCAN_PERIOD + 1.0
        if self.count - self.seen > n - need or timed_out:
            return self._give_up(obj, f"not seen again from next to it ({self.seen}/{self.count})")
        self.feedback_message = f"confirming the object: seen in {self.seen} of {self.count} scans"
        return Status.RUNNING


class PlanPathToObject(PicoBehaviour):
    """Plan on the grid to where the straight drive up to the object seen (``/object``) is
    clear (``object_search.approach_cell``: around the clutter that stood in the way, the
    nearest such place by path; the drive up keeping ``APPROACH_LINE_CLEARANCE_M`` beyond
    the disc, else ``APPROACH_TIGHT_LINE_CLEARANCE_M``), facing the object, and write it as
    ``/route``.

    Fails with ``NO_ROUTE`` when there is no object, no grid, or no such place is reached.

    Blackboard: ``/pose``, ``/occupancy``, ``/object`` (r); ``/route``, ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.POSE, keys.OCCUPANCY, keys.OBJECT):
            self.bb.register_key(key, access=Access.READ)
        for key in (keys.ROUTE, keys.FAILURE):
            self.bb.register_key(key, access=Access.WRITE)

    def _fail(self, message: str) -> Status:
        self.bb.set(keys.FAILURE, keys.FailureReason.NO_ROUTE)
        self.feedback_message = message
        return Status.FAILURE

    def update(self) -> Status:
        pose = self._read(keys.POSE)
        obj: ObjectEstimate | None = self._read(keys.OBJECT)
        if pose is None or obj is None or self._read(keys.OCCUPANCY) is None:
            return self._fail("no pose, object or grid")
        _, _, field = _grid_and_field(self, pose)
        if field is None:
            return self._fail("no drivable cell near PICO")
        target = field.cell_of(np.asarray(obj.centre))
        if target is None:
            return self._fail("the object is off the grid")
        goal = None
        for margin in (APPROACH_LINE_CLEARANCE_M, APPROACH_TIGHT_LINE_CLEARANCE_M):
            goal = approach_cell(
                field.cost,
                field.clearance,
                field.occupied,
                target,
                field.frame.resolution,
                min_clearance=GridPlannerParams().min_clearance,
                radius=ROBOT_RADIUS,
                line_clearance=margin,
            )
            if goal is not None:
                break
        if goal is None:
            return self._fail("no clear way up to the object is reached")
        wps = waypoints(field, goal)
        if len(wps) == 0:
            wps = field.world(np.array([goal[0]]), np.array([goal[1]]))
        end = wps[-1]
        yaw = math.atan2(obj.centre[1] - end[1], obj.centre[0] - end[0])
        self.bb.set(
            keys.ROUTE,
            Route(tuple((float(x), float(y)) for x, y in wps), yaw, "up to the object"),
        )
        self.feedback_message = (
            f"planned up to the object: {len(wps)} waypoint(s), "
            f"{math.dist(end, obj.centre):.2f} m from it"
        )
        return Status.SUCCESS
