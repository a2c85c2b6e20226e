"""Moves on the occupancy grid and the recoveries of the grid exploration.

* ``PlanPathTo`` plans on the grid (``pico_bt.control.grid_paths``) to the parking approach
  or the next room to search, around everything phase 1 saw;
* ``BackOffOnGrid`` (a recovery) steps away from the nearest thing seen, when wedged;
* ``ForgiveFrontiers`` (a recovery) gives the frontiers given up one more chance.
"""

from __future__ import annotations

import enum
import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D, Setpoint, drive_to_setpoint
from pico_bt.control.grid_paths import CostField, GridPlannerParams, waypoints
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.mapping.occupancy import FREE
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.views import hidden_view
from pico_bt.mapping.world_model import WorldModel

from .base import BehaviourParams, PicoBehaviour
from .frontiers import OccupancyMap, _grid_and_field, remembered_cells
from .motion import TimedMove


class PathGoal(enum.Enum):
    PARKING_APPROACH = "parking_approach"
    NEXT_SEARCH_ROOM = "next_search_room"  # take the next room of /search_rooms
    SEARCH_ROOM = "search_room"  # the room being searched again (re-planning)
    ANOTHER_VIEW = "another_view"  # where the room being searched shows what was hidden
    UNCLAIMED_FLOOR = "unclaimed_floor"  # floor no room holds (SegmentRooms' recovery)


class PlanPathTo(PicoBehaviour):
    """Plan on the grid to a goal of the phase (``to``) and write it as ``/route``:

    * ``parking_approach``: on the hallway's centre line ``parking_approach_m`` before the
      parking wall (``/hallway``), facing it;
    * ``next_search_room``: the next room of ``/search_rooms`` (popped), to the point well
      inside it (``Room.view``); it becomes ``/search_room``;
    * ``search_room``: ``/search_room`` again (re-planning on the way there);
    * ``another_view``: the reachable point inside ``/search_room`` that sees most of its
      floor hidden from where PICO stands (behind clutter: ``pico_bt.mapping.views``); fails
      with ``OBJECT_NOT_FOUND`` when nothing of the room is hidden from here;
    * ``unclaimed_floor``: ``/unclaimed_floor``, the floor the segmentation left in no room
      (to look at it again), from as near as PICO can get (``LOOK_REACH_M``).

    Fails with ``NO_ROUTE`` when the goal is unknown or unreachable.

    Blackboard: ``/pose``, ``/occupancy``, ``/hallway``, ``/world_model``,
    ``/unclaimed_floor`` (r);
    ``/search_rooms`` (r/w); ``/route``, ``/search_room``, ``/failure`` (w).
    """

    class Params(BehaviourParams):
        to: PathGoal
        parking_approach_m: float = Field(default=1.0, gt=0, description="from the parking wall, m")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.POSE, keys.OCCUPANCY, keys.HALLWAY, keys.WORLD_MODEL):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.UNCLAIMED_FLOOR, access=Access.READ)
        for key in (keys.SEARCH_ROOMS, keys.ROUTE, keys.SEARCH_ROOM, keys.FAILURE):
            self.bb.register_key(key, access=Access.WRITE)

    def _fail(self, message: str) -> Status:
        self.bb.set(keys.FAILURE, keys.FailureReason.NO_ROUTE)
        self.feedback_message = message
        return Status.FAILURE

    def _another_view(self, field: CostField | None) -> tuple[np.ndarray, str] | Status:
        """The goal for ``another_view`` (class docstring), or the failure."""
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        current = self._read(keys.SEARCH_ROOM)
        if model is None or current is None:
            return self._fail("no room is being searched")
        if field is None:
            return self._fail("no drivable cell near PICO")
        room = model.room(int(current))
        if len(room.corners) < 3:
            return self._fail(f"the walls of {room.name} are not known")
        rect = Rectangle.from_corners(np.array([[c.x, c.y] for c in room.corners]))
        grid: OccupancyMap = self._read(keys.OCCUPANCY)
        sub = grid.states()[field.window.rows, field.window.cols]
        h, w = sub.shape
        rr, cc = np.mgrid[0:h, 0:w]
        inside = rect.inside(field.world(rr.ravel(), cc.ravel()), ROBOT_RADIUS).reshape(h, w)
        views = inside & field.drivable & np.isfinite(field.cost)
        views &= field.clearance >= VIEW_CLEARANCE
        best = hidden_view(
            sub, np.argwhere(inside & (sub == FREE)), np.argwhere(views), np.array(field.start)
        )
        if best is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.OBJECT_NOT_FOUND)
            self.feedback_message = f"nothing of {room.name} is hidden from here"
            return Status.FAILURE
        goal = field.world(np.array([best[0]]), np.array([best[1]]))[0]
        return goal, f"another view of room {room.name}"

    def update(self) -> Status:
        pose: Pose2D | None = self._read(keys.POSE)
        if pose is None or self._read(keys.OCCUPANCY) is None:
            return self._fail("no pose or grid")
        yaw: float | None = None
        planned: tuple[OccupancyMap, np.ndarray, CostField | None] | None = None
        if self.params.to is PathGoal.ANOTHER_VIEW:
            planned = _grid_and_field(self, pose)
            view = self._another_view(planned[2])
            if isinstance(view, Status):
                return view
            goal, what = view
        elif self.params.to is PathGoal.PARKING_APPROACH:
            hall: Rectangle | None = self._read(keys.HALLWAY)
            if hall is None:
                return self._fail("the hallway has not been measured")
            goal = hall.from_frame(np.array([-hall.half_u + self.params.parking_approach_m, 0.0]))
            yaw = wrap_angle(hall.angle + math.pi)
            what = "the parking approach"
        elif self.params.to is PathGoal.UNCLAIMED_FLOOR:
            floor = self._read(keys.UNCLAIMED_FLOOR)
            if floor is None:
                return self._fail("no floor left in no room")
            goal = np.asarray(floor, dtype=float)
            what = "the floor no room holds"
        else:
            model: WorldModel | None = self._read(keys.WORLD_MODEL)
            rooms = list(self._read(keys.SEARCH_ROOMS) or [])
            current = self._read(keys.SEARCH_ROOM)
            if self.params.to is PathGoal.SEARCH_ROOM and current is not None and model is not None:
                target = int(current)
            elif model is None or not rooms:
                self.bb.set(keys.FAILURE, keys.FailureReason.OBJECT_NOT_FOUND)
                self.feedback_message = "no room left to search"
                return Status.FAILURE
            else:
                target = rooms.pop(0)
                self.bb.set(keys.SEARCH_ROOMS, rooms)
            room = model.room(target)
            if room.view is None:
                return self._fail(f"{room.name} has no known inside")
            goal = np.asarray(room.view, dtype=float)
            self.bb.set(keys.SEARCH_ROOM, target)
            what = f"room {room.name}"
        grid, st, field = planned if planned is not None else _grid_and_field(self, pose)
        if field is None:
            return self._fail("no drivable cell near PICO")
        cell = field.cell_of(goal)
        if cell is None:
            return self._fail(f"{what} is off the grid")
        # the drivable cell nearest the goal that can be reached
        ok = np.isfinite(field.cost)
        comfortable = ok & (field.clearance >= GridPlannerParams().min_clearance)
        if comfortable.any():  # a goal where the planner is comfortable, not in a tight door
            ok = comfortable
        cand = np.argwhere(ok)
        if len(cand) == 0:
            return self._fail(f"nowhere to go from here to {what}")
        d = np.hypot(cand[:, 0] - cell[0], cand[:, 1] - cell[1])
        k = int(np.argmin(d))
        reach = LOOK_REACH_M if self.params.to is PathGoal.UNCLAIMED_FLOOR else 1.0
        if d[k] * grid.frame.resolution > reach:
            return self._fail(f"{what} cannot be reached")
        wps = waypoints(field, (int(cand[k, 0]), int(cand[k, 1])))
        if len(wps) == 0:
            wps = field.world(np.array([cand[k, 0]]), np.array([cand[k, 1]]))
        self.bb.set(
            keys.ROUTE, Route(tuple((float(x), float(y)) for x, y in wps), yaw, f"to {what}")
        )
        self.feedback_message = f"planned to {what}: {len(wps)} waypoint(s)"
        return Status.SUCCESS


# m: floor no room holds is looked at from as near as the grid lets PICO go, this near at
# most (its doorway may not be drawn yet: seen from a hallway beside it, 1.2 m wide at least,
# through a door 0.5 m or more into the room, the laser sees its floor well from there)
LOOK_REACH_M = 2.5
# m: a view point keeps this clear of walls and clutter (the safety distance beyond the disc)
VIEW_CLEARANCE = ROBOT_RADIUS + 0.15
# m: backed off once this close to the distance asked (the drive slows in its last cm)
BACKED_OFF_M = 0.05


# rad: the directions BackOffOnGrid may step in, robot frame: the laser's front half (sideways at
# most: never backwards blind), every 10 degrees
BACK_OFF_BEARINGS = np.radians(np.arange(-90.0, 91.0, 10.0))
# m: occupied grid cells this near count for BackOffOnGrid's step (the grid remembers what the
# laser no longer sees: the blind rear)
BACK_OFF_REACH = 1.0


def swept_clearance(obstacles: FloatArray, direction: FloatArray, length: float) -> float:
    """The smallest clearance (m, beyond the disc) to ``obstacles`` (robot frame ``(N, 2)``)
    on a straight step of ``length`` m along the unit ``direction``; points the step moves
    away from (behind it) do not count."""
    if len(obstacles) == 0:
        return math.inf
    along = obstacles @ direction
    ahead = along > 0.0
    if not ahead.any():
        return math.inf
    p, t = obstacles[ahead], along[ahead]
    lateral = np.abs(p[:, 0] * direction[1] - p[:, 1] * direction[0])
    past = np.hypot(*(p - length * direction).T)
    d = np.where(t <= length, lateral, past)
    return float(d.min()) - ROBOT_RADIUS


def back_off_direction(
    obstacles: FloatArray, nearest: FloatArray, length: float, banned: FloatArray
) -> FloatArray | None:
    """The unit direction (robot frame) of ``BACK_OFF_BEARINGS`` whose straight step of
    ``length`` m keeps the most clearance from ``obstacles`` (robot frame), to the
    centimetre; of equally clear ones the nearest to straight away from ``nearest`` (the
    nearest point seen). Bearings where ``banned`` (bool per bearing) holds are not taken;
    None when every one is."""
    dirs = np.column_stack([np.cos(BACK_OFF_BEARINGS), np.sin(BACK_OFF_BEARINGS)])
    if banned.all():
        return None
    away = -nearest / max(float(np.hypot(*nearest)), 1e-9)
    clear = np.array([swept_clearance(obstacles, u, length) for u in dirs])
    clear = np.where(banned, -np.inf, np.minimum(clear, 1.0))
    best = np.floor(clear * 100.0) >= np.floor(clear.max() * 100.0)
    k = int(np.argmax(np.where(best, dirs @ away, -np.inf)))
    return np.asarray(dirs[k])


class BackOffOnGrid(TimedMove):
    """Step ``distance_m`` out of where PICO is wedged (a recovery): in the direction of the
    laser's front half (never backwards blind) whose straight step keeps the most clearance
    from what the laser sees and from the occupied cells of ``/occupancy`` near ``/pose``
    (what was seen before, the blind rear included); of equally clear ones the nearest to
    straight away from the nearest thing. Without a grid, the scan alone decides.

    A step that stands (``stall_s`` s of its own ticks without getting 2 cm on, the pauses
    while the safety layer has the base left out: ``TimedMove.tick``) is given up for the
    next clearest direction, from where PICO is then, at least ``spread_deg`` from every
    one tried; the back-off fails ``setpoint_blocked`` after ``directions`` of them, or once
    it has run ``budget_s`` s in all, pauses included (the mission guard's referee counts
    them too: after the standing watch's 15 s, two back-offs in a row still end well
    before its 30 s).

    Blackboard: ``/points``, ``/odometry``, ``/command_sent``, ``/pose``, ``/occupancy`` (r);
    ``/command``, ``/failure`` (w).
    """

    class Params(BehaviourParams):
        distance_m: float = Field(default=0.3, gt=0, le=1.0)
        directions: int = Field(
            default=3, ge=1, le=10, description="directions tried, clearest first, before failing"
        )
        spread_deg: float = Field(
            default=45.0,
            ge=0.0,
            le=180.0,
            description="deg: a direction tried next lies this far from every one tried",
        )
        stall_s: float = Field(
            default=1.5,
            gt=0.0,
            description="s of the back-off's own ticks without getting on: the next direction",
        )
        budget_s: float = Field(
            default=7.0, gt=0.0, description="s the whole back-off may take, pauses included"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.POSE, keys.OCCUPANCY):
            self.bb.register_key(key, access=Access.READ)

    def _remembered(self) -> FloatArray:
        """Occupied cells of the grid within ``BACK_OFF_REACH``, robot frame."""
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        pose: Pose2D | None = self._read(keys.POSE)
        if grid is None or pose is None:
            return np.zeros((0, 2))
        return remembered_cells(grid, pose, BACK_OFF_REACH)

    def initialise(self) -> None:
        super().initialise()
        self.began = self.now
        self.tried: list[float] = []  # the directions tried, odometry frame (rad)
        self.start = self.odometry
        self.direction: np.ndarray | None = None
        self.stall.window_s = self.params.stall_s
        self._choose()

    def _choose(self) -> bool:
        """Take the clearest direction not within ``spread_deg`` of one tried, from where
        PICO is now (``start``, the stall window restarted); False when none is left."""
        odom, pts = self.odometry, self.points
        if odom is None or not len(pts):
            return False
        d = np.hypot(pts.xy[:, 0], pts.xy[:, 1])
        near = pts.xy[int(np.argmin(d))]
        obstacles = np.vstack([pts.xy, self._remembered()])
        bearings = odom.a + BACK_OFF_BEARINGS
        banned = np.zeros(len(bearings), dtype=bool)
        spread = math.radians(self.params.spread_deg)
        for a in self.tried:
            off = np.abs(np.arctan2(np.sin(bearings - a), np.cos(bearings - a)))
            banned |= off < spread - 1e-9
        direction = back_off_direction(obstacles, near, self.params.distance_m, banned)
        if direction is None:
            return False
        self.start, self.direction = odom, direction
        self.tried.append(odom.a + math.atan2(float(direction[1]), float(direction[0])))
        self.stall.reset(self.now)
        return True

    def update(self) -> Status:
        odom = self.odometry
        if odom is None or self.start is None or self.direction is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "nothing to back off from")
        moved = math.hypot(odom.x - self.start.x, odom.y - self.start.y)
        remaining = self.params.distance_m - moved
        if remaining <= BACKED_OFF_M:
            self.halt()
            self.feedback_message = f"backed off {moved:.2f} m"
            return Status.SUCCESS
        n = len(self.tried)
        if self.now - self.began > self.params.budget_s:
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"cannot back off: {n} direction(s) tried in {self.params.budget_s:.0f} s",
            )
        if self.stalled(remaining):
            if n >= self.params.directions or not self._choose():
                return self.fail(
                    keys.FailureReason.SETPOINT_BLOCKED,
                    f"cannot back off: {n} direction(s) tried",
                )
            return self.update()  # the next direction, from here
        a = self.start.a
        c, s = math.cos(odom.a - a), math.sin(odom.a - a)
        dx, dy = self.direction * remaining
        local = Setpoint(c * dx + s * dy, -s * dx + c * dy, 0.0)
        out = drive_to_setpoint(local, self.last_command, self.period())
        self.command(out.command)
        tries = f" (direction {n} of {self.params.directions})" if n > 1 else ""
        self.feedback_message = f"backing off: {remaining:.2f} m to go{tries}"
        return Status.RUNNING


class ForgiveFrontiers(PicoBehaviour):
    """Give the given-up frontiers one more chance (a recovery before the final check).

    Blackboard: ``/given_up`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.GIVEN_UP, access=Access.WRITE)

    def update(self) -> Status:
        n = len(self._read(keys.GIVEN_UP) or [])
        self.bb.set(keys.GIVEN_UP, [])
        self.feedback_message = f"{n} given-up frontier(s) to try again"
        return Status.SUCCESS
