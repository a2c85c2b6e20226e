"""Navigation on the semantic map: plan a route, follow it, pass through a door.

The team's planning and drive control (``specs/mission.md``) on the localised global pose:

* ``PlanRoute`` writes ``/route``: the waypoints to a final setpoint of the phase (the point
  in front of the next door or of the room's entrance, the room centre, the parking
  approach), straight lines inside one convex room (``pico_bt.control.planning``);
* ``FollowRoute`` drives it with ``pico_bt.control.drive.drive_to_setpoint``, re-expressing each
  waypoint in the robot's frame from ``/pose`` every tick, facing where it goes;
* ``PassThroughDoor`` drives square through a door, from the point in front of it to the
  point behind it, centred on the door's jambs as it sees them (live detection of the exit
  points), and pops the door off the stack when it is the stack's.

Moves fail with a reason (``/failure``): ``SETPOINT_BLOCKED`` when they stop getting closer
(the recovery re-plans), ``POSE_LOST`` when the localiser has lost the pose (the recovery
re-localises), ``DOOR_MISSED`` when the door is not where the map has it (the recovery
re-scans it), ``NO_ROUTE`` when there is nothing to plan to.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import (
    DriveParams,
    Pose2D,
    Setpoint,
    drive_to_setpoint,
    remaining_turn_command,
)
from pico_bt.control.planning import (
    PASSAGE_AFTER,
    PASSAGE_BEFORE,
    Route,
    passage_heading,
    passage_points,
)
from pico_bt.control.velocity_filter import MAX_SEEN_BEARING
from pico_bt.core import keys
from pico_bt.core.geometry import to_child, to_parent, wrap_angle
from pico_bt.core.io import Command, FloatArray
from pico_bt.mapping.room_views import positions_to_see, seen_counts, view_point
from pico_bt.mapping.rooms import Rectangle, scan_point
from pico_bt.mapping.world_model import HALLWAY_ID, Door, WorldModel

from .base import BehaviourParams, PicoBehaviour
from .give_way import GiveWay
from .localise import PoseQuality, PoseStatus
from .motion import TimedMove
from .world import door_stack

# A wall position counts as seen once seen well in this many scans (``room_view.MIN_SIGHTINGS``).
MIN_VIEW_SIGHTINGS = 3
# m: intermediate waypoints count as passed this close.
PASS_RADIUS = 0.15
# m: the final heading is taken up within this distance of the goal; before, PICO faces
# where it drives (the laser sees ahead, and the velocity filter lets it move there).
FINAL_HEADING_RANGE = 0.6
# m: at the end of a route a goal this near that has slipped into the unseen rear (a late pose
# or a late command carried PICO past it: 0.5 m/s x 0.15 s ~ 0.07 m) is not chased by turning
# round to face it (which, with the same lag, overshot again and circled the goal until the
# stall timer failed the move: the default hospital under tick_overrun, "blocked 0.04 m
# before the end of the route to the scan point"); PICO takes up the final heading and the
# goal counts as reached if it is still out of the seen cone.
SETTLE_RADIUS = 0.1
# rad: backing through a door the drive translates toward setpoints at any bearing (the
# controller otherwise turns to keep them in the seen cone): twice round, so that it never
# turns to bring the way behind into view.
BACKWARD_BEARING = 2.0 * math.pi
# m: the carrot of a door passage runs this far ahead of PICO along the door's centre line.
DOOR_LOOKAHEAD = 0.4
# Live jamb detection (m): points within ``JAMB_BAND`` of the door's line, from
# ``JAMB_INSIDE`` inside each jamb to ``JAMB_OUTSIDE`` beyond it, are the wall beside the door;
# the jamb is the end of that wall nearest the opening.
JAMB_BAND = 0.07
JAMB_INSIDE = 0.15
JAMB_OUTSIDE = 0.4
JAMB_MIN_POINTS = 3
JAMB_MAX_SHIFT = 0.2  # m: a live centre farther than this from the map's is another door
JAMB_MAX_WIDTH_CHANGE = 0.15  # m
# A wall inside the door's span: this many points farther than ``BLOCKED_MARGIN`` from the
# jambs, on the door's line, and the door is not open where the map has it.
BLOCKED_POINTS = 5
BLOCKED_MARGIN = 0.12  # m
BLOCKED_TIME = 1.0  # s


# 1/s: stiffer than the drive controller's defaults (1.5 and 2), whose proportional tail
# takes about 1.5 s for the last 0.3 m or 0.6 rad of every move; k dt stays below 1 at
# 10 Hz and the braking curve (acceleration limits) still bounds the speed.
TRANSLATION_GAIN = 4.0
ROTATION_GAIN = 5.0


def drive_params(
    max_speed: float = 0.5, reach_m: float | None = None, reach_yaw: float | None = None
) -> DriveParams:
    """The drive controller's parameters for the hospital's moves."""
    base = DriveParams()
    return DriveParams(
        max_speed=max_speed,
        translation_gain=TRANSLATION_GAIN,
        rotation_gain=ROTATION_GAIN,
        position_tolerance=base.position_tolerance if reach_m is None else reach_m,
        yaw_tolerance=base.yaw_tolerance if reach_yaw is None else reach_yaw,
    )


def pose_tuple(pose: Pose2D) -> tuple[float, float, float]:
    return (pose.x, pose.y, pose.yaw)


class GlobalMove(TimedMove):
    """A move on the localised global pose that resumes cleanly after a pause (the pause
    is left out of its stall window: ``TimedMove.tick``).

    Blackboard (besides ``TimedMove``'s): ``/pose`` (drive.Pose2D, r), ``/pose_quality`` (r),
    ``/moved_in`` (r, for ``giving_way``).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POSE, access=Access.READ)
        self.bb.register_key(keys.POSE_QUALITY, access=Access.READ)
        self.bb.register_key(keys.MOVED_IN, access=Access.READ)

    @property
    def pose(self) -> Pose2D | None:
        pose: Pose2D | None = self._read(keys.POSE)
        return pose

    def pose_lost(self) -> bool:
        q: PoseQuality | None = self._read(keys.POSE_QUALITY)
        return q is not None and q.status is PoseStatus.LOST

    def local(self, pose: Pose2D, xy: FloatArray) -> FloatArray:
        return to_child(pose_tuple(pose), np.asarray(xy, dtype=float))

    def giving_way(self, way: GiveWay, pose: Pose2D) -> bool:
        """Give way to something that moved in and stands ahead (``give_way``, i12): True
        while it does (its command sent, the stall window restarted)."""
        cmd = way.step(
            self.now,
            pose_tuple(pose),
            self.odometry,
            self._read(keys.MOVED_IN),
            self.points,
            self.last_command,
            self.period,  # called only while stepping back: the move's period that tick
        )
        if cmd is None:
            return False
        self.stall.reset(self.now)
        self.command(cmd)
        self.feedback_message = way.message
        return True


# --- planning -----------------------------------------------------------------------------


class RouteGoal(enum.Enum):
    FRONT_OF_NEXT_DOOR = "front_of_next_door"
    FRONT_OF_ENTRANCE = "front_of_entrance"
    ROOM_CENTRE = "room_centre"
    SCAN_POINT = "scan_point"
    VIEW_POINT = "view_point"
    PARKING_APPROACH = "parking_approach"


class PlanRoute(PicoBehaviour):
    """Plan the route to a final setpoint of the phase (``to``) as waypoints in ``/route``.

    * ``front_of_next_door``: the point in front of the top door of the stack, facing it;
    * ``front_of_entrance``: the point inside the room in front of its entrance, facing out;
    * ``room_centre``: the centre of the room measured on entering (``/room_estimate``),
      facing away from the entrance;
    * ``scan_point``: the point nearest PICO from which every wall of that room is seen well
      enough to find its doors (``pico_bt.mapping.rooms.scan_point``), facing along a diagonal of the
      room so that each wall is well inside the view of one of the two scans;
    * ``view_point``: the point quickest to reach from which every wall position of that room
      not yet seen well (``/room_views``, gathered on the way) is seen well from one heading
      (``pico_bt.mapping.room_views.view_point``), with no final heading (``TurnToView``
      turns as far as needed there); the scan point when no point sees them all at once;
    * ``parking_approach``: on the hallway's centre line ``parking_approach_m`` before the
      parking wall (``/hallway``), facing it.

    Fails with ``NO_ROUTE`` when the goal is not known or not reachable in a straight line
    (not in this room).

    Blackboard: ``/world_model`` (r), ``/door_stack`` (r), ``/room_estimate`` (r),
    ``/hallway`` (r), ``/pose`` (r), ``/route`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        to: RouteGoal
        before_m: float = Field(default=PASSAGE_BEFORE, gt=0, description="in front of a door, m")
        parking_approach_m: float = Field(default=1.0, gt=0, description="from the parking wall, m")
        max_speed: float = Field(default=0.5, gt=0, le=0.5, description="m/s")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.WORLD_MODEL, keys.DOOR_STACK, keys.ROOM_ESTIMATE, keys.HALLWAY, keys.POSE):
            self.bb.register_key(key, access=Access.READ)
        if self.params.to is RouteGoal.VIEW_POINT:
            self.bb.register_key(keys.ROOM_VIEWS, access=Access.READ)
        self.bb.register_key(keys.ROUTE, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def _fail(self, message: str) -> Status:
        self.bb.set(keys.FAILURE, keys.FailureReason.NO_ROUTE)
        self.feedback_message = message
        return Status.FAILURE

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            return self._fail("no world model to plan on")
        goal = self.params.to
        here = model.current_room
        route: Route | None = None
        if goal is RouteGoal.FRONT_OF_NEXT_DOOR:
            stack = door_stack(self)
            if not stack:
                return self._fail("no door on the stack")
            door = model.door(stack[-1])
            if here not in door.rooms:
                return self._fail(f"door {door.id} does not open from room {model.room(here).name}")
            front, _ = passage_points(door, here, self.params.before_m)
            route = Route(
                ((float(front[0]), float(front[1])),),
                passage_heading(door, here),
                f"to the front of door {door.id}",
            )
        elif goal is RouteGoal.FRONT_OF_ENTRANCE:
            room = model.room(here)
            if room.entrance is None:
                return self._fail(f"{room.name} has no entrance to leave by")
            door = model.door(room.entrance)
            front, _ = passage_points(door, here, self.params.before_m)
            route = Route(
                ((float(front[0]), float(front[1])),),
                passage_heading(door, here),
                f"to the front of the entrance of {room.name}",
            )
        elif goal in (RouteGoal.ROOM_CENTRE, RouteGoal.SCAN_POINT, RouteGoal.VIEW_POINT):
            rect: Rectangle | None = self._read(keys.ROOM_ESTIMATE)
            room = model.room(here)
            pose: Pose2D | None = self._read(keys.POSE)
            if rect is None or room.entrance is None or pose is None:
                return self._fail("the room has not been measured")
            door = model.door(room.entrance)
            parent = door.other_side(here)
            yaw = passage_heading(door, parent) if parent is not None else None
            if goal is RouteGoal.ROOM_CENTRE:
                point, what = rect.centre, "centre"
            elif goal is RouteGoal.VIEW_POINT:
                point, yaw, what = self._view_point(model, rect, pose)
            else:
                point, yaw = scan_point(rect, np.array([pose.x, pose.y]))
                what = "scan point"
            route = Route(
                ((float(point[0]), float(point[1])),), yaw, f"to the {what} of {room.name}"
            )
        elif goal is RouteGoal.PARKING_APPROACH:
            hall: Rectangle | None = self._read(keys.HALLWAY)
            if hall is None:
                return self._fail("the hallway has not been measured")
            if here != HALLWAY_ID:
                return self._fail("not in the hallway")
            p = hall.from_frame(np.array([-hall.half_u + self.params.parking_approach_m, 0.0]))
            route = Route(
                ((float(p[0]), float(p[1])),),
                wrap_angle(hall.angle + math.pi),
                "to the parking approach",
            )
        assert route is not None
        route = Route(route.waypoints, route.final_yaw, route.purpose, self.params.max_speed)
        self.bb.set(keys.ROUTE, route)
        self.feedback_message = f"planned {route.purpose}: {len(route.waypoints)} waypoint(s)"
        return Status.SUCCESS

    def _view_point(
        self, model: WorldModel, rect: Rectangle, pose: Pose2D
    ) -> tuple[FloatArray, float | None, str]:
        """(point, final heading, what) of the ``view_point`` goal."""
        pos = positions_to_see(model, rect)
        views = self._read(keys.ROOM_VIEWS)
        seen = seen_counts(pos, np.zeros((0, 3)) if views is None else np.asarray(views))
        found = view_point(rect, pos.subset(seen < MIN_VIEW_SIGHTINGS), pose_tuple(pose))
        if found is None:
            point, yaw = scan_point(rect, np.array([pose.x, pose.y]))
            return point, yaw, "scan point (no single view)"
        return found[0], None, "view point"


# --- driving ------------------------------------------------------------------------------


class FollowRoute(GlobalMove):
    """Drive through the waypoints of ``/route`` on the localised pose, facing where it goes,
    taking up the route's final heading at its end. Something that moved in and stands in
    the way is given way to (``give_way``: backing off, waiting for it to pass).

    Blackboard: ``/route`` (Route, r), ``/pose`` (r), ``/pose_quality`` (r), ``/command_sent``
    (r), ``/moved_in`` (r), ``/command`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        reach_m: float = Field(default=0.04, gt=0, description="final position tolerance, m")
        reach_yaw_rad: float = Field(default=0.05, gt=0, description="final heading tolerance, rad")
        stop: bool = Field(
            default=True,
            description="stop at the end; false: hand over on the move to the next move "
            "(within handover_m and handover_yaw_rad)",
        )
        handover_m: float = Field(default=0.1, gt=0, description="m")
        handover_yaw_rad: float = Field(default=0.2, gt=0, description="rad")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.ROUTE, access=Access.READ)
        self.route: Route | None = None
        self.index = 0

    def initialise(self) -> None:
        super().initialise()
        self.route = self._read(keys.ROUTE)
        self.index = 0
        self.give_way = GiveWay()  # to something that moved in and stands in the way (i12)

    def update(self) -> Status:
        route, pose = self.route, self.pose
        if route is None:
            return self.fail(keys.FailureReason.NO_ROUTE, "no route to follow")
        if pose is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no pose")
        if self.pose_lost():
            return self.fail(keys.FailureReason.POSE_LOST, "pose lost on the way")
        if self.giving_way(self.give_way, pose):
            return Status.RUNNING
        here = np.array([pose.x, pose.y])
        wps = [np.asarray(w, dtype=float) for w in route.waypoints]
        last = len(wps) - 1
        while self.index < last and float(np.hypot(*(wps[self.index] - here))) < PASS_RADIUS:
            self.index += 1
        target = wps[self.index]
        to_target = float(np.hypot(*(target - here)))
        remaining = to_target + Route(tuple(route.waypoints[self.index :])).length_from(target)
        local = self.local(pose, target)
        if not self.params.stop and self.index == last:
            err = (
                abs(wrap_angle(route.final_yaw - pose.yaw)) if route.final_yaw is not None else 0.0
            )
            if to_target <= self.params.handover_m and err <= self.params.handover_yaw_rad:
                self.feedback_message = f"handing over at the end of the route {route.purpose}"
                return Status.SUCCESS
        ahead = wps[self.index + 1] - target if self.index < last else np.zeros(2)
        to_go = target - here
        if self.index < last and to_target > 1e-6 and float(np.hypot(*ahead)) > 1e-6:
            # Keep speed through a waypoint in proportion to how straight the route goes on.
            straight = float(to_go @ ahead) / (to_target * float(np.hypot(*ahead)))
            dist = to_target + max(0.0, straight) * (remaining - to_target)
            setpoint_xy = local / to_target * dist
            yaw = math.atan2(float(local[1]), float(local[0]))
            params = drive_params(route.max_speed)
        else:
            setpoint_xy = local
            if route.final_yaw is not None and to_target <= FINAL_HEADING_RANGE:
                yaw = wrap_angle(route.final_yaw - pose.yaw)
            elif to_target > self.params.reach_m:
                yaw = math.atan2(float(local[1]), float(local[0]))
            else:
                yaw = 0.0
            params = drive_params(route.max_speed, self.params.reach_m, self.params.reach_yaw_rad)
        if (
            self.index == last
            and self.params.stop
            and self.params.reach_m < to_target <= SETTLE_RADIUS
            and abs(math.atan2(float(local[1]), float(local[0]))) > MAX_SEEN_BEARING
        ):
            return self._settle(route, pose, to_target)
        out = drive_to_setpoint(
            Setpoint(float(setpoint_xy[0]), float(setpoint_xy[1]), yaw),
            self.last_command,
            self.period(),
            params,
        )
        if out.reached and self.index == last:
            self.halt()
            self.feedback_message = f"reached the end of the route {route.purpose}"
            return Status.SUCCESS
        if self.stalled(remaining + 0.1 * abs(out.heading_error)):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"blocked {remaining:.2f} m before the end of the route {route.purpose}",
            )
        self.command(out.command)
        self.feedback_message = (
            f"{route.purpose}: waypoint {self.index + 1}/{last + 1}, {remaining:.2f} m to go"
        )
        return Status.RUNNING

    def _settle(self, route: Route, pose: Pose2D, to_target: float) -> Status:
        """The goal is within ``SETTLE_RADIUS`` but behind PICO: turn to the final heading
        (braking any translation); reached once it is taken up."""
        err = wrap_angle(route.final_yaw - pose.yaw) if route.final_yaw is not None else 0.0
        if abs(err) <= self.params.reach_yaw_rad:
            self.halt()
            self.feedback_message = (
                f"reached the end of the route {route.purpose} "
                f"({to_target:.2f} m off, in the unseen rear)"
            )
            return Status.SUCCESS
        params = drive_params(route.max_speed, self.params.reach_m, self.params.reach_yaw_rad)
        if self.stalled(to_target + 0.1 * abs(err)):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"blocked {to_target:.2f} m before the end of the route {route.purpose}",
            )
        self.command(remaining_turn_command(err, self.last_command, self.period(), params))
        self.feedback_message = f"{route.purpose}: settling, {to_target:.2f} m behind"
        return Status.RUNNING


class DoorChoice(enum.Enum):
    NEXT = "next"  # the top of the door stack (popped once passed)
    ENTRANCE = "entrance"  # the entrance of the room PICO is in (backing out)


def live_jambs(
    xy: FloatArray, centre: FloatArray, along: FloatArray, heading: FloatArray, width: float
) -> tuple[float, float, bool] | None:
    """The door's jambs as seen now: (centre shift along the door, width, wall inside).

    ``xy`` global scan points; ``centre``, ``along`` (unit, door direction), ``heading``
    (unit, through the door) and ``width`` are the map's. None when not both jambs are seen.
    """
    d = np.asarray(xy, dtype=float) - centre
    t = d @ along
    n = d @ heading
    band = np.abs(n) < JAMB_BAND
    half = 0.5 * width
    left = band & (t > half - JAMB_INSIDE) & (t < half + JAMB_OUTSIDE)
    right = band & (t < -(half - JAMB_INSIDE)) & (t > -(half + JAMB_OUTSIDE))
    inside = band & (np.abs(t) < half - BLOCKED_MARGIN)
    blocked = int(np.count_nonzero(inside)) >= BLOCKED_POINTS
    if np.count_nonzero(left) < JAMB_MIN_POINTS or np.count_nonzero(right) < JAMB_MIN_POINTS:
        return None
    tl, tr = float(t[left].min()), float(t[right].max())
    return 0.5 * (tl + tr), tl - tr, blocked


def replace_door(model: WorldModel, door: Door) -> WorldModel:
    return model.model_copy(
        update={"doors": tuple(door if d.id == door.id else d for d in model.doors)}
    )


class PassThroughDoor(GlobalMove):
    """Drive square through a door, centred on its jambs as seen, to ``after_m`` behind it.

    ``door: next`` passes the top door of the stack and pops it; ``door: entrance`` backs out
    of the room PICO is in. The jambs are re-detected from the scan while the door is still
    ahead, and the passage line follows them (the map's door moves with them when PICO is
    through). A wall inside the door's span fails with ``DOOR_MISSED``. With ``backward``
    PICO reverses through it, facing the way it came (leaving a room it has just looked into
    from its entrance, without turning round): the door is then in the laser's unseen rear,
    so the passage line is the map's (refined on the way in) and the commands are
    ``blind_reverse`` (the velocity filter lets them into the unseen rear). Going forward,
    something that moved in and stands in the way is given way to (``give_way``).

    Blackboard: ``/world_model`` (r/w), ``/door_stack`` (r/w), ``/pose`` (r),
    ``/pose_quality`` (r), ``/points`` (r), ``/command_sent`` (r), ``/moved_in`` (r),
    ``/command`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        door: DoorChoice = DoorChoice.NEXT
        after_m: float = Field(
            default=PASSAGE_AFTER, gt=0.2, description="end this far behind the door, m"
        )
        max_speed: float = Field(default=0.5, gt=0, le=0.5, description="m/s")
        reach_m: float = Field(
            default=0.05, gt=0, description="position tolerance behind the door, m"
        )
        stop: bool = Field(
            default=True, description="stop behind the door; false: hand over on the move"
        )
        backward: bool = Field(
            default=False, description="reverse through it, facing the way PICO came"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)
        self.door: Door | None = None
        self.from_room = HALLWAY_ID
        self.problem = ""
        self.crossed: tuple[int, int] | None = None  # (door, from room) of a pass failed behind it

    def initialise(self) -> None:
        super().initialise()
        crossed, self.crossed = self.crossed, None
        self.door, self.problem = None, ""
        self.shift_sum, self.width_sum, self.seen = 0.0, 0.0, 0
        self.blocked_since: float | None = None
        self.give_way = GiveWay()  # to something that moved in and stands in the way (i12)
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.problem = "no world model"
            return
        here = model.current_room
        if self.params.door is DoorChoice.NEXT:
            stack = door_stack(self)
            if not stack:
                self.problem = "no door on the stack"
                return
            door = model.door(stack[-1])
        else:
            entrance = model.room(here).entrance
            if entrance is None:
                self.problem = f"{model.room(here).name} has no entrance"
                return
            door = model.door(entrance)
        if here not in door.rooms:
            self.problem = f"door {door.id} does not open from {model.room(here).name}"
            return
        if crossed is not None and crossed[0] == door.id and door.other_side(here) == crossed[1]:
            here = crossed[1]  # the retry of a pass that failed behind the door: on, not back
        self.door, self.from_room = door, here
        h = passage_heading(door, here)
        self.heading = np.array([math.cos(h), math.sin(h)])
        self.yaw = wrap_angle(h + math.pi) if self.params.backward else h
        p1, p2 = np.asarray(door.p1, dtype=float), np.asarray(door.p2, dtype=float)
        self.along = (p2 - p1) / max(float(np.hypot(*(p2 - p1))), 1e-9)
        self.centre = door.center
        self.width = door.width

    def fail(self, reason: keys.FailureReason, message: str) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if self.params.door is DoorChoice.NEXT and self.door is not None and model is not None:
            here = model.current_room  # the tracker has PICO behind the door already?
            if here != self.from_room and here in model.door(self.door.id).rooms:
                self.crossed = (self.door.id, self.from_room)
        return super().fail(reason, message)

    def _look(self, pose: Pose2D, s: float) -> None:
        """Refine the passage line from the jambs while the door is ahead."""
        if s > -0.1 or self.door is None or self.params.backward:
            return
        xy = to_parent(pose_tuple(pose), self.points.xy)
        seen = live_jambs(xy, self.door.center, self.along, self.heading, self.door.width)
        if seen is None:
            return
        shift, width, blocked = seen
        if blocked:
            self.blocked_since = self.now if self.blocked_since is None else self.blocked_since
        else:
            self.blocked_since = None
        if abs(shift) > JAMB_MAX_SHIFT or abs(width - self.door.width) > JAMB_MAX_WIDTH_CHANGE:
            return
        self.shift_sum += shift
        self.width_sum += width
        self.seen += 1
        self.centre = self.door.center + (self.shift_sum / self.seen) * self.along
        self.width = self.width_sum / self.seen

    def _finish(self) -> None:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        assert self.door is not None
        # the model's door now, not the one at the start: passing it may have added a room
        door = model.door(self.door.id) if model is not None else self.door
        if model is not None and self.seen >= JAMB_MIN_POINTS:
            half = 0.5 * self.width * self.along
            p1, p2 = self.centre - half, self.centre + half
            if float((p2 - p1) @ (np.asarray(door.p2) - np.asarray(door.p1))) < 0:
                p1, p2 = p2, p1
            seen = door.model_copy(
                update={"p1": (float(p1[0]), float(p1[1])), "p2": (float(p2[0]), float(p2[1]))}
            )
            self.bb.set(keys.WORLD_MODEL, replace_door(model, seen))
        if self.params.door is DoorChoice.NEXT:
            stack = door_stack(self)
            if stack and stack[-1] == door.id:
                stack.pop()
                self.bb.set(keys.DOOR_STACK, stack)

    def update(self) -> Status:
        if self.door is None:
            return self.fail(keys.FailureReason.NO_ROUTE, self.problem or "no door to pass")
        pose = self.pose
        if pose is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no pose")
        if self.pose_lost():
            return self.fail(keys.FailureReason.POSE_LOST, "pose lost in the door")
        if not self.params.backward and self.giving_way(self.give_way, pose):
            self.blocked_since = None  # what stands in the door is no wall in it
            return Status.RUNNING
        here = np.array([pose.x, pose.y])
        s = float((here - self.centre) @ self.heading)
        self._look(pose, s)
        if self.blocked_since is not None and self.now - self.blocked_since >= BLOCKED_TIME:
            return self.fail(
                keys.FailureReason.DOOR_MISSED,
                f"door {self.door.id} is not open where the map has it",
            )
        s = float((here - self.centre) @ self.heading)
        after = self.params.after_m
        remaining = max(after - s, 0.0)
        carrot = self.centre + min(s + DOOR_LOOKAHEAD, after) * self.heading
        local = self.local(pose, carrot)
        goal_local = self.local(pose, self.centre + after * self.heading)
        dist_goal = float(np.hypot(*goal_local))
        norm = float(np.hypot(*local))
        if dist_goal > DOOR_LOOKAHEAD and norm > 1e-9:
            setpoint = local / norm * dist_goal
        else:
            setpoint = goal_local
        params = drive_params(self.params.max_speed, self.params.reach_m)
        if self.params.backward:  # translate in any direction, not only in the seen cone
            params = dataclasses.replace(params, max_translation_bearing=BACKWARD_BEARING)
        out = drive_to_setpoint(
            Setpoint(float(setpoint[0]), float(setpoint[1]), wrap_angle(self.yaw - pose.yaw)),
            self.last_command,
            self.period(),
            params,
        )
        through = not self.params.stop and s >= after - 2 * self.params.reach_m
        if out.reached or through:
            if self.params.stop:
                self.halt()
            self._finish()
            self.feedback_message = f"through door {self.door.id}" + (
                f" (jambs seen {self.seen} times)" if self.seen else ""
            )
            return Status.SUCCESS
        if self.stalled(dist_goal + 0.1 * abs(out.heading_error)):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"stuck {remaining:.2f} m before the end of door {self.door.id}",
            )
        c = out.command
        self.command(Command(c.vx, c.vy, c.va, blind_reverse=True) if self.params.backward else c)
        self.feedback_message = f"through door {self.door.id}: {remaining:.2f} m to go" + (
            f", centred on jambs seen {self.seen} times" if self.seen else ""
        )
        return Status.RUNNING


class TurnInPlace(GlobalMove):
    """Turn in place by ``angle_deg`` on the localised heading (laser-corrected, so it does
    not drift with the odometry as the team's odometry turns did on the real robot).

    Blackboard: ``/pose`` (r), ``/pose_quality`` (r), ``/command_sent`` (r), ``/command`` (w),
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        angle_deg: float = Field(ge=-720, le=720, description="CCW positive, degrees")
        tolerance_rad: float = Field(default=0.04, gt=0, description="rad")

    def initialise(self) -> None:
        super().initialise()
        pose = self.pose
        self.turned = 0.0
        self.prev_yaw: float | None = pose.yaw if pose is not None else None

    def update(self) -> Status:
        pose = self.pose
        if pose is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no pose")
        if self.prev_yaw is None:
            self.prev_yaw = pose.yaw
        self.turned += wrap_angle(pose.yaw - self.prev_yaw)
        self.prev_yaw = pose.yaw
        remaining = math.radians(self.params.angle_deg) - self.turned
        params = drive_params(reach_yaw=self.params.tolerance_rad)
        cmd = remaining_turn_command(remaining, self.last_command, self.period(), params)
        if abs(remaining) <= self.params.tolerance_rad and abs(self.last_command.va) < 0.3:
            self.halt()
            self.feedback_message = f"turned {math.degrees(self.turned):.0f} deg"
            return Status.SUCCESS
        if self.stalled(abs(remaining)):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "turn not progressing")
        self.command(cmd)
        self.feedback_message = f"turning: {math.degrees(remaining):.0f} deg to go"
        return Status.RUNNING
