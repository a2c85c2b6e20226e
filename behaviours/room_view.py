"""The room routine that gathers while moving (issue 13): the default hospital's room routine.

The 2018 routine (``trees/hospital/explore_room_2018.yaml``) drives to a scan point, stands
for 10 scans, turns about 180 degrees and stands for 10 more. This one counts every scan:

* ``GatherFeatures`` runs beside the moves of the room routine (in a ``Parallel``): each new
  scan from a known pose (the localiser's, not lost) adds its doors, placed in the world
  frame, to a ``DoorTracker`` (a door counts once seen in ``min_sightings`` scans, as in the
  corridor), its wall lines to those the room is fitted from, and its pose to the views of
  the room (``/room_views``); it publishes ``/features`` as ``AverageFeatures`` does, so
  ``AddRoomToWorldModel`` takes either;
* ``PlanRoute`` to ``view_point`` (``behaviours/navigation.py``) picks, by visibility, the
  point from which the wall positions not yet seen well are all seen at once, quickest to
  reach (``pico_bt.mapping.room_views.view_point``): often where PICO already is;
* ``TurnToView`` turns only as far as the field of view needs to see what is left, and
  stands until it has been seen in ``min_sightings`` scans: no turn at all when the room is
  already in view;
* ``IsAtEntranceFacingIn``: is PICO still just inside the entrance, on its centre line,
  facing in? Then it backs out the way it came (``PassThroughDoor`` with ``backward``,
  ``trees/hospital/exit_to_previous_room.yaml``) instead of turning round to drive out.

The wall PICO entered through is not searched (``pico_bt.mapping.room_views.wall_positions``):
it was searched from the other side.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D, remaining_turn_command
from pico_bt.control.planning import passage_heading
from pico_bt.core import keys
from pico_bt.core.geometry import to_parent
from pico_bt.core.io import FloatArray
from pico_bt.core.scan import ScanPoints
from pico_bt.mapping.room_views import positions_to_see, seen_counts, view_turn, well_placed
from pico_bt.mapping.rooms import AveragedFeatures, DoorTracker, Rectangle
from pico_bt.mapping.world_model import WorldModel
from pico_bt.perception.lines import ScanLines
from pico_bt.perception.moving_view import CoveredWait, EpisodeWait, scan_stale

from .base import BehaviourParams, PicoBehaviour
from .exploration import line_segments, scan_doors
from .localise import PoseQuality, PoseStatus, TimedLines, scan_lines_for
from .navigation import MIN_VIEW_SIGHTINGS, GlobalMove, drive_params, pose_tuple
from .standing import standing_inside, uncovered_doors

# A door counts once seen in this many scans (as in the corridor, ``CORRIDOR_MIN_SIGHTINGS``),
# and a wall position once seen well in as many.
MIN_SIGHTINGS = MIN_VIEW_SIGHTINGS
# m: wall lines are gathered from scans taken at least this far inside the room's rectangle
# (in the doorway the entrance's jambs and the room behind PICO would join the fit).
LINES_INSIDE = 0.2
# rad: a turn of at most this is done (the heading controller's tolerance).
TURN_TOLERANCE = 0.05
# rad: a turn brings what is left this far inside the edge of the field of view (so that a
# turn stopped within its tolerance has it in view).
VIEW_MARGIN = 2 * TURN_TOLERANCE
# rad/s: standing still means turning slower than this (the scans are then counted).
STILL_TURN = 0.3
# rad: a look turns at most this far in all (a full turn and a margin): what is left unseen
# after it cannot be seen from here.
MAX_LOOK_TURN = 2.0 * math.pi + 0.5
# s: and stands at most this long for the last scans (a late or lost scan is not fatal).
MAX_STAND = 2.0


def room_views(value: Any) -> FloatArray:
    """``/room_views`` as an (N, 3) array (no views: none)."""
    if value is None:
        return np.zeros((0, 3))
    return np.asarray(value, dtype=float).reshape(-1, 3)


class GatherFeatures(PicoBehaviour):
    """Gather the doors and wall lines of every scan from a known pose, while the room
    routine moves (it commands nothing, and stays RUNNING: put it in a ``Parallel`` beside
    the moves, which end it). A covered scan, or one with something standing in the room
    (``standing.standing_inside``), is no view of the room.

    Blackboard: ``/points``, ``/pose``, ``/pose_quality``, ``/scan_lines``, ``/room_estimate``
    (r); ``/features`` (AveragedFeatures), ``/room_views`` ((N, 3) poses) (w).
    """

    class Params(BehaviourParams):
        min_sightings: int = Field(default=MIN_SIGHTINGS, ge=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (
            keys.POINTS,
            keys.POSE,
            keys.POSE_QUALITY,
            keys.SCAN_LINES,
            keys.ROOM_ESTIMATE,
            keys.LASER,
        ):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.FEATURES, access=Access.WRITE)
        self.bb.register_key(keys.ROOM_VIEWS, access=Access.WRITE)

    def initialise(self) -> None:
        self.tracker = DoorTracker()
        self.segments: list[FloatArray] = []
        self.views: list[tuple[float, float, float]] = []
        self.last_scan: float | None = None
        self.covered = CoveredWait()  # a covered scan is no view of what it hides (i12)
        self.standing = EpisodeWait()  # nor one with something standing in the room (i12)
        self.bb.set(keys.ROOM_VIEWS, np.zeros((0, 3)))

    def update(self) -> Status:
        points: ScanPoints | None = self._read(keys.POINTS)
        pose: Pose2D | None = self._read(keys.POSE)
        quality: PoseQuality | None = self._read(keys.POSE_QUALITY)
        lost = quality is not None and quality.status is PoseStatus.LOST
        if (
            points is None
            or pose is None
            or lost
            or not len(points)
            or points.timestamp == self.last_scan
        ):
            self.feedback_message = f"gathered {len(self.views)} scan(s)"
            return Status.RUNNING
        self.last_scan = points.timestamp
        published: TimedLines | None = self._read(keys.SCAN_LINES)
        lines: ScanLines = scan_lines_for(points, published)
        n = len(self.views)
        laser = self._read(keys.LASER)  # no jamb at a covered sector's edge (i12)
        for a, b in uncovered_doors(scan_doors(points, lines, pose), pose_tuple(pose), laser):
            self.tracker.add(a, b, n)
        rect: Rectangle | None = self._read(keys.ROOM_ESTIMATE)
        if rect is None or rect.contains(np.array([pose.x, pose.y]), LINES_INSIDE):
            self.segments.append(line_segments(lines, pose, 0.2))
        covered = self.covered.waiting(self._read(keys.LASER), self.now)
        inside = standing_inside(to_parent(pose_tuple(pose), points.xy), rect)
        if not self.standing.waiting_while(inside, self.now) and not covered:
            self.views.append(pose_tuple(pose))
        self._publish(pose)
        return Status.RUNNING

    def _publish(self, pose: Pose2D) -> None:
        doors = tuple(self.tracker.doors(self.params.min_sightings))
        lines = np.vstack(self.segments) if self.segments else np.zeros((0, 4))
        views = np.asarray(self.views, dtype=float).reshape(-1, 3)
        self.bb.set(keys.FEATURES, AveragedFeatures(doors, lines, len(views), pose_tuple(pose)))
        self.bb.set(keys.ROOM_VIEWS, views)
        self.feedback_message = (
            f"gathered {len(views)} scan(s): {len(doors)} door(s), {len(lines)} lines"
        )


class TurnToView(GlobalMove):
    """Turn only as far as the field of view needs to see the room's walls not yet seen
    well (``/room_views``, from ``GatherFeatures``), and stand until they have been seen in
    ``min_sightings`` scans; succeeds at once when the room is already in view. The stand
    waits while the view is covered, something stands in the room or the laser is silent
    (``scan_stale``), up to ``COVERED_WAIT_S`` an episode.

    Wall positions that cannot be seen well from here (too far or too oblique) are left out:
    the view point was chosen so that there are none. After a full turn, what is still
    unseen is named in the feedback and the look ends (``MAX_LOOK_TURN``, ``MAX_STAND``).

    Blackboard: ``/pose``, ``/pose_quality``, ``/command_sent``, ``/room_estimate``,
    ``/room_views``, ``/world_model``, ``/laser``, ``/laser_age`` (r); ``/command``,
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        min_sightings: int = Field(default=MIN_SIGHTINGS, ge=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (
            keys.ROOM_ESTIMATE,
            keys.ROOM_VIEWS,
            keys.WORLD_MODEL,
            keys.LASER,
            keys.LASER_AGE,
        ):
            self.bb.register_key(key, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        pose = self.pose
        self.turned = 0.0
        self.prev_yaw: float | None = pose.yaw if pose is not None else None
        self.still_since: float | None = None
        self.covered = CoveredWait()  # standing, a covered view is waited out (i12)
        self.standing = EpisodeWait()  # and something standing in the room (i12)
        self.silent = EpisodeWait()  # and a silent laser: no view at all (i12)

    def update(self) -> Status:
        pose = self.pose
        rect: Rectangle | None = self._read(keys.ROOM_ESTIMATE)
        if pose is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no pose")
        if rect is None:
            return self.fail(keys.FailureReason.ROOM_NOT_MEASURED, "the room has not been measured")
        if self.prev_yaw is None:
            self.prev_yaw = pose.yaw
        self.turned += abs(math.remainder(pose.yaw - self.prev_yaw, 2.0 * math.pi))
        self.prev_yaw = pose.yaw
        pos = positions_to_see(self._read(keys.WORLD_MODEL), rect)
        here = pose_tuple(pose)
        reachable = well_placed(pos, np.array([here[0:2]]))[0]
        counts = seen_counts(pos, room_views(self._read(keys.ROOM_VIEWS)))
        left = reachable & (counts < self.params.min_sightings)
        if not left.any():
            return self._done(f"room in view: turned {math.degrees(self.turned):.0f} deg")
        turn = view_turn(pos.xy[left], here, VIEW_MARGIN)
        if turn is None:  # more than one view holds: bring the nearest of them in first
            turns = [view_turn(p[None, :], here, VIEW_MARGIN) for p in pos.xy[left]]
            turn = min((t for t in turns if t is not None), key=abs, default=0.0)
        if self.turned > MAX_LOOK_TURN:
            return self._done(f"{int(left.sum())} wall position(s) unseen after a full turn")
        if abs(turn) <= TURN_TOLERANCE and abs(self.last_command.va) < STILL_TURN:
            self.halt()
            inside = standing_inside(to_parent(here, self.points.xy), rect)
            if (
                self.still_since is None
                or self.covered.waiting(self._read(keys.LASER), self.now)
                or self.standing.waiting_while(inside, self.now)
                or self.silent.waiting_while(scan_stale(self._read(keys.LASER_AGE)), self.now)
            ):
                self.still_since = self.now
            if self.now - self.still_since > MAX_STAND:
                return self._done(f"{int(left.sum())} wall position(s) seen too few times")
            self.feedback_message = f"standing: {int(left.sum())} wall position(s) to see"
            return Status.RUNNING
        self.still_since = None
        params = drive_params(reach_yaw=TURN_TOLERANCE)
        self.command(remaining_turn_command(turn, self.last_command, self.period(), params))
        self.feedback_message = (
            f"turning {math.degrees(turn):.0f} deg to see {int(left.sum())} wall position(s)"
        )
        return Status.RUNNING

    def _done(self, message: str) -> Status:
        self.halt()
        self.feedback_message = message
        return Status.SUCCESS


class IsAtEntranceFacingIn(PicoBehaviour):
    """Is PICO just inside the entrance of the room it is in (at most ``within_m`` past the
    door's line), on the door's centre line (``off_line_m``) and facing into the room
    (``off_yaw_rad``)? Then the way it came in is clear behind it.

    Blackboard: ``/world_model`` (r), ``/pose`` (r).
    """

    KIND = "condition"

    class Params(BehaviourParams):
        within_m: float = Field(default=0.8, gt=0, description="past the door's line, m")
        off_line_m: float = Field(
            default=0.06, gt=0, description="off the door's centre line at most, m"
        )
        off_yaw_rad: float = Field(default=0.35, gt=0, description="off facing in at most, rad")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.POSE, access=Access.READ)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose: Pose2D | None = self._read(keys.POSE)
        if model is None or pose is None:
            self.feedback_message = "no world model or pose"
            return Status.FAILURE
        room = model.room(model.current_room)
        parent = None
        if room.entrance is not None:
            parent = model.door(room.entrance).other_side(room.id)
        if room.entrance is None or parent is None:
            self.feedback_message = f"{room.name} has no entrance from a known room"
            return Status.FAILURE
        door = model.door(room.entrance)
        inward = passage_heading(door, parent)
        normal = np.array([math.cos(inward), math.sin(inward)])
        d = np.array([pose.x, pose.y]) - door.center
        depth = float(d @ normal)
        off_line = abs(float(d @ np.array([-normal[1], normal[0]])))
        off_yaw = abs(math.remainder(pose.yaw - inward, 2.0 * math.pi))
        p = self.params
        ok = 0.0 < depth <= p.within_m and off_line <= p.off_line_m and off_yaw <= p.off_yaw_rad
        self.feedback_message = (
            f"{depth:.2f} m inside door {door.id}, {off_line:.2f} m off its line, "
            f"{math.degrees(off_yaw):.0f} deg off facing in"
        )
        return Status.SUCCESS if ok else Status.FAILURE
