"""Exploration behaviours (phase 1): measure the hallway, drive it counting its doors, explore rooms.

After the team's plan (``specs/mission.md``, challenge 2):

* ``AverageFeatures``: stand still and gather the doors and wall lines of ``scans`` scans;
  a door is kept when seen in at least half of them (``pico_bt.mapping.rooms.DoorTracker``);
* ``MeasureHallway``: the hallway's axis, side walls and parking wall from what was seen
  (a side of openings end to end by the line through their jambs);
* ``ExploreCorridor`` (``hallway_drive``): drive along the hallway's centre line to its end,
  counting the doors in its walls as they go by, then put them (and the hallway's corners)
  in the world model;
* ``MeasureRoom``: on entering a room, its rectangle from the scan (``/room_estimate``);
* ``AddRoomToWorldModel``: after the two averaged scans at the room's centre, its corners
  and the new doors in its walls go into the world model and the room is explored;
* ``RescanDoor``: the recovery of a missed door: stand still, average, move the map's door to
  where it is seen (or fail ``DOOR_MISSED``).

Doors come from ``pico_bt.perception.features`` (both search directions), placed with the localised
pose; standing still they are averaged by ``pico_bt.perception.averaging`` (the team's 5 of 10 scans),
while driving by ``pico_bt.mapping.rooms.DoorTracker`` (sightings from many viewpoints, wider gate).
Room corners are those of the fitted rectangle: a corner hidden from the scan point (behind
PICO, or beyond a door) is still known.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D
from pico_bt.core import keys
from pico_bt.core.geometry import to_child, to_parent
from pico_bt.core.io import FloatArray, LaserData
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.mapping.jamb_line import jamb_line, wall_axis
from pico_bt.mapping.rooms import (
    SAME_WALL,
    AveragedDoor,
    AveragedFeatures,
    Rectangle,
    RectangleFit,
    dominant_axis,
    doors_on_rectangle,
    fit_rectangle,
)
from pico_bt.mapping.world_model import (
    CornerSighting,
    DoorSighting,
    WorldModel,
    add_corner_sightings,
    add_door_sightings,
    mark_explored,
)
from pico_bt.perception.averaging import AveragingParams, average_features
from pico_bt.perception.features import ScanFeatures, detect_doors, extract_features, to_frame
from pico_bt.perception.lines import ScanLines
from pico_bt.perception.moving_view import (
    COVERED_WAIT_S,
    MovingViewParams,
    view_covered,
    view_moving,
)

from .base import BehaviourParams, MovingBehaviour
from .localise import TimedLines, scan_lines_for
from .navigation import DoorChoice, GlobalMove, pose_tuple, replace_door
from .standing import fit_past_standing, outside_lines
from .world import door_stack

# m: a door whose centre lies this close to a known door's is that door.
KNOWN_DOOR = 0.35
# Hallway widths and room sizes outside these (m) mean the walls were not found.
HALLWAY_WIDTH = (0.8, 3.0)
ROOM_SIZE = (1.0, 15.0)
# m: where the hallway's far end is unknown the provisional rectangle reaches this far ...
UNKNOWN_END = 30.0
# m: ... and the parking wall, behind the start, lies within 1 m (challenge rules).
UNKNOWN_BACK = 1.0
# m: stand still means the last command sent was slower than this.
STILL_SPEED = 1e-3
# Scans an average may wait for, per scan asked (a late or lost scan is not fatal).
SCAN_WAIT_FACTOR = 3.0
SCAN_PERIOD = 0.1  # s, PICO's laser at 10 Hz
# Something moving in view while averaging starts the scans over (``moving_view``), for at
# most this long: a box crossing 2 m at 0.3 m/s is through in 6.7 s.
MOVING_WAIT_S = 10.0
MOVING_VIEW = MovingViewParams()
MOVING_FIRST = MovingViewParams(min_run=2 * MOVING_VIEW.min_run)


def line_segments(lines: ScanLines, pose: Pose2D, min_length: float = 0.0) -> FloatArray:
    """The wall lines of a scan as global segments ``(K, 4)``."""
    rows = [(*ln.start, *ln.end) for ln in lines.lines if ln.length >= min_length]
    local = np.asarray(rows, dtype=float).reshape(-1, 4)
    if len(local) == 0:
        return local
    p = pose_tuple(pose)
    return np.hstack([to_parent(p, local[:, 0:2]), to_parent(p, local[:, 2:4])])


def scan_doors(
    points: ScanPoints, lines: ScanLines, pose: Pose2D
) -> list[tuple[FloatArray, FloatArray]]:
    """Doors (jamb pairs, global) of one scan, searched in both directions
    (``pico_bt.perception.features.detect_doors``)."""
    p = pose_tuple(pose)
    return [(to_parent(p, d.first), to_parent(p, d.second)) for d in detect_doors(points, lines)]


def scan_features(points: ScanPoints, lines: ScanLines, pose: Pose2D) -> ScanFeatures:
    """Corners and doors of one scan in the global frame (``pico_bt.perception.features``)."""
    return to_frame(extract_features(points, lines=lines), pose_tuple(pose))


def averaged_doors(scans: list[ScanFeatures], min_fraction: float) -> list[AveragedDoor]:
    """The doors seen in at least ``min_fraction`` of ``scans`` (``pico_bt.perception.averaging``)."""
    avg = average_features(scans, AveragingParams(scans=len(scans), min_fraction=min_fraction))
    return [
        AveragedDoor(
            (float(d.first[0]), float(d.first[1])),
            (float(d.second[0]), float(d.second[1])),
            d.seen,
            d.spread,
        )
        for d in avg.doors
    ]


def add_doors(model: WorldModel, doors: list[AveragedDoor]) -> tuple[WorldModel, int]:
    """Add the doors not yet known (by centre) to the room PICO is in; (model, how many)."""
    added = 0
    pose = (model.pose.x, model.pose.y, model.pose.yaw)
    for d in doors:
        if any(float(np.hypot(*(k.center - d.centre))) < KNOWN_DOOR for k in model.doors):
            continue
        local = to_child(pose, np.array([d.p1, d.p2]))
        n_before = len(model.doors)
        model = add_door_sightings(
            model,
            [
                DoorSighting(
                    (float(local[0, 0]), float(local[0, 1])),
                    (float(local[1, 0]), float(local[1, 1])),
                    d.spread,
                )
            ],
        )
        added += len(model.doors) - n_before
    return model, added


def add_corners(model: WorldModel, rect: Rectangle) -> WorldModel:
    pose = (model.pose.x, model.pose.y, model.pose.yaw)
    local = to_child(pose, rect.corners())
    return add_corner_sightings(model, [CornerSighting((float(x), float(y))) for x, y in local])


class _Reader(GlobalMove):
    """A move that also reads the published scan lines and the world model."""

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.SCAN_LINES, access=Access.READ)

    def lines(self) -> ScanLines:
        published: TimedLines | None = self._read(keys.SCAN_LINES)
        return scan_lines_for(self.points, published)


class AverageFeatures(_Reader):
    """Stand still and average the doors (and gather the wall lines) of ``scans`` scans.

    A door is kept when seen in at least ``min_fraction`` of the scans (the team's rule: 5 of
    10), at its average position, with its spread (``pico_bt.perception.averaging``, on the features of
    each scan placed with the localised pose). With ``append`` the result adds to the
    previous ``/features`` (the scan after turning about 180 degrees).

    Something moving in view (``pico_bt.perception.moving_view``) starts the scans over.

    Blackboard: ``/points`` (r), ``/laser`` (r), ``/pose`` (r), ``/scan_lines`` (r),
    ``/command_sent`` (r), ``/features`` (AveragedFeatures, r/w), ``/command`` (w),
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        scans: int = Field(default=10, ge=1)
        min_fraction: float = Field(default=0.5, gt=0, le=1)
        append: bool = False

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.WRITE)
        self.bb.register_key(keys.LASER, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        self.scans: list[ScanFeatures] = []
        self.segments: list[FloatArray] = []
        self.count = 0
        self.last_scan: float | None = None
        self.started = self.now
        self.began = self.now
        self.first: LaserData | None = None  # the window's first scan
        self.reference: LaserData | None = None  # its second

    def update(self) -> Status:
        self.halt()
        pose = self.pose
        sent = self.last_command
        still = max(abs(sent.vx), abs(sent.vy), abs(sent.va)) < STILL_SPEED
        points = self.points
        if pose is not None and still and len(points) and points.timestamp != self.last_scan:
            self.last_scan = points.timestamp
            if self._moving():  # start over: these scans saw something walk through
                self.scans, self.segments, self.count = [], [], 0
                self.started, self.reference = self.now, None
                self.first = self._read(keys.LASER)  # this scan starts the new window
            lines = self.lines()
            self.scans.append(scan_features(points, lines, pose))
            self.segments.append(line_segments(lines, pose, 0.2))
            self.count += 1
        n = self.params.scans
        if self.count >= n:
            self._publish(pose)
            return Status.SUCCESS
        if self.now - self.started > SCAN_WAIT_FACTOR * n * SCAN_PERIOD + 1.0:
            if self.count == 0:
                return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no scan to average")
            self._publish(pose)
            return Status.SUCCESS
        self.feedback_message = f"standing still: scan {self.count}/{n}"
        return Status.RUNNING

    def _moving(self) -> bool:
        """Something moved in view since the window's second scan, for ``MOVING_WAIT_S`` at
        most. The first scan may have been taken as the base stopped (up to 22 beams differ
        from the second in the default tree's runs): it is judged with ``MOVING_FIRST``."""
        laser: LaserData | None = self._read(keys.LASER)
        if laser is None or self.now - self.began > MOVING_WAIT_S:
            return False
        if self.count == 0:
            self.first = laser
            return False
        if self.count == 1:
            self.reference = laser
            return self.first is not None and view_moving(self.first, laser, MOVING_FIRST)
        return self.reference is not None and view_moving(self.reference, laser, MOVING_VIEW)

    def _publish(self, pose: Pose2D | None) -> None:
        doors = averaged_doors(self.scans, self.params.min_fraction)
        lines = np.vstack(self.segments) if self.segments else np.zeros((0, 4))
        previous: AveragedFeatures | None = (
            self._read(keys.FEATURES) if self.params.append else None
        )
        if previous is not None:
            doors = list(previous.doors) + doors
            lines = np.vstack([previous.lines, lines])
        view = pose_tuple(pose) if pose is not None else (0.0, 0.0, 0.0)
        self.bb.set(keys.FEATURES, AveragedFeatures(tuple(doors), lines, self.count, view))
        self.feedback_message = (
            f"averaged {self.count} scans: {len(doors)} door(s), {len(lines)} lines"
        )


class MeasureHallway(_Reader):
    """Measure the hallway: its axis (nearest PICO's heading at the start), side walls and
    parking wall.

    From the wall lines of the current scan (ahead) and of ``/features`` (looking back).
    Where they show no two side walls a hallway's width apart (a side that is openings end
    to end: its nearest line is the back wall of a bay), that side is the line through the
    near ends of what the scan shows there, its jambs and stubs (``pico_bt.mapping.jamb_line``).
    Fails with ``HALLWAY_NOT_FOUND`` when no two side walls a hallway's width apart are seen.

    Blackboard: ``/points`` (r), ``/pose`` (r), ``/scan_lines`` (r), ``/features`` (r),
    ``/hallway`` (Rectangle, w), ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.READ)
        self.bb.register_key(keys.HALLWAY, access=Access.WRITE)

    def update(self) -> Status:
        self.halt()
        pose = self.pose
        if pose is None or len(self.points) == 0:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no scan or pose")
        segs = line_segments(self.lines(), pose, 0.3)
        features: AveragedFeatures | None = self._read(keys.FEATURES)
        if features is not None:
            segs = np.vstack([segs, features.lines])
        here = np.array([pose.x, pose.y])
        axis = dominant_axis(segs, 0.0)  # PICO starts facing down the hallway: global yaw 0
        fit = fit_rectangle(segs, here, axis)
        how = ""
        if not _hallway_width(fit):
            axis, fit, how = self._through_openings(segs, pose, axis, fit)
        if not _hallway_width(fit):
            return self.fail(keys.FailureReason.HALLWAY_NOT_FOUND, "no hallway walls on both sides")
        assert fit.v_min is not None and fit.v_max is not None
        back = fit.u_min if fit.u_min is not None else -UNKNOWN_BACK
        end = fit.u_max if fit.u_max is not None else UNKNOWN_END
        hall = Rectangle.from_limits(here, axis, back, end, fit.v_min, fit.v_max)
        self.bb.set(keys.HALLWAY, hall)
        self.feedback_message = (
            f"hallway {fit.v_max - fit.v_min:.2f} m wide along {math.degrees(axis):.0f} deg, "
            f"parking wall {-back:.2f} m behind{how}"
        )
        return Status.SUCCESS

    def _through_openings(
        self, segs: FloatArray, pose: Pose2D, axis: float, fit: RectangleFit
    ) -> tuple[float, RectangleFit, str]:
        """The hallway where a side wall is openings end to end (open bays side by side):
        that side is the line through the near ends of what lies there
        (``pico_bt.mapping.jamb_line``), where it is nearer than the wall line found. The
        axis is then that of the side found as a line (one straight wall, not the mean of
        every line in view: over the 5 m a line of jambs spans a degree is 9 cm)."""
        here = np.array([pose.x, pose.y])
        found = [v for v in (fit.v_min, fit.v_max) if v is not None]
        if found:
            axis = wall_axis(segs, here, axis, min(found, key=abs), same_wall=SAME_WALL)
            fit = fit_rectangle(segs, here, axis)
        points = self.points
        xy = to_parent(pose_tuple(pose), points.xy[supported_mask(points)])
        jambs = []
        for sign, v in ((-1.0, fit.v_min), (1.0, fit.v_max)):
            line = jamb_line(xy, here, axis, sign)
            if line is not None and (v is None or sign * line.offset < sign * v - SAME_WALL):
                jambs.append(line.segment(here, axis))
        if not jambs:
            return axis, fit, ""
        refit = fit_rectangle(np.vstack([segs, *jambs]), here, axis)
        return axis, refit, f"; {len(jambs)} side(s) through the jambs of openings"


def _hallway_width(fit: RectangleFit) -> bool:
    """Both side walls found, a hallway's width apart."""
    return (
        fit.v_min is not None
        and fit.v_max is not None
        and HALLWAY_WIDTH[0] <= fit.v_max - fit.v_min <= HALLWAY_WIDTH[1]
    )


class MeasureRoom(_Reader):
    """Measure the room PICO has just entered: its rectangle from the scan (``/room_estimate``).

    The axis is the entrance's direction refined by the walls seen; the entrance wall is the
    door's line; the others are the nearest walls ahead and on both sides. Fails with
    ``ROOM_NOT_MEASURED`` when they are not all seen. While a sector of the view sees nothing
    it takes no measure, not even a room's (the sector may hide the nearer wall: what is left
    measures through a door), and stands, up to ``COVERED_WAIT_S``, measuring the next scans.

    Blackboard: ``/points``, ``/pose``, ``/scan_lines``, ``/world_model``, ``/laser`` (r);
    ``/room_estimate`` (Rectangle, w); ``/command``, ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.READ)
        self.bb.register_key(keys.ROOM_ESTIMATE, access=Access.WRITE)
        self.bb.register_key(keys.LASER, access=Access.READ)
        self.covered_since: float | None = None  # the view was covered from then on
        self.covered_last = -math.inf  # ... until then
        self.view_short = False

    def update(self) -> Status:
        laser: LaserData | None = self._read(keys.LASER)
        covered = laser is not None and view_covered(laser)
        status = self._measure(commit=not covered)
        if not covered or not self.view_short:
            self.covered_since = None
            return status
        # a covered view measures nothing, even a room: the sector may hide the nearer wall
        # and what is left measure through its door (generated 5043 under blanked_sector)
        if self.covered_since is None or self.now - self.covered_last > 1.0:
            self.covered_since = self.now  # a new episode (not the retry of a timed-out one)
        self.covered_last = self.now
        if self.now - self.covered_since > COVERED_WAIT_S:
            return status if status is Status.FAILURE else self._measure(commit=True)
        self.halt()
        self.feedback_message = f"{self.feedback_message}; the view is covered: waiting"
        return Status.RUNNING

    def _measure(self, commit: bool = True) -> Status:
        """The room measured from this scan; ``commit`` False: not written (a covered view)."""
        # An instant measurement: it commands nothing, so the move after it carries on.
        self.view_short = False  # failed for what the view shows (not for missing inputs)
        pose = self.pose
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if pose is None or model is None or len(self.points) == 0:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no scan, pose or world model")
        room = model.room(model.current_room)
        if room.entrance is None:
            return self.fail(keys.FailureReason.ROOM_NOT_MEASURED, f"{room.name} has no entrance")
        door = model.door(room.entrance)
        parent = door.other_side(room.id)
        inward = -np.asarray(door.normal) if parent == door.rooms[0] else np.asarray(door.normal)
        guess = math.atan2(float(inward[1]), float(inward[0]))
        segs = line_segments(self.lines(), pose, 0.3)
        axis = dominant_axis(segs, guess)
        here = np.array([pose.x, pose.y])
        u_door = float((door.center - here) @ np.array([math.cos(axis), math.sin(axis)]))
        xy = to_parent(pose_tuple(pose), self.points.xy)  # no box standing in it is a wall (i12)
        fit = fit_past_standing(segs, here, axis, xy, u_door)
        self.view_short = True
        if fit.u_max is None or fit.v_min is None or fit.v_max is None:
            return self.fail(
                keys.FailureReason.ROOM_NOT_MEASURED, f"not every wall of {room.name} is in view"
            )
        rect = Rectangle.from_limits(here, axis, u_door, fit.u_max, fit.v_min, fit.v_max)
        if not all(ROOM_SIZE[0] <= s <= ROOM_SIZE[1] for s in rect.size):
            return self.fail(
                keys.FailureReason.ROOM_NOT_MEASURED,
                f"implausible room size {rect.size[0]:.1f} x {rect.size[1]:.1f} m",
            )
        if commit:
            self.bb.set(keys.ROOM_ESTIMATE, rect)
        self.feedback_message = f"{room.name} measures {rect.size[0]:.2f} x {rect.size[1]:.2f} m"
        return Status.SUCCESS


class AddRoomToWorldModel(MovingBehaviour):
    """Put the explored room in the world model: its corners, the new doors in its walls.

    The room's rectangle is fitted again from the averaged scans' wall lines (``/features``,
    seen from its centre); doors lying in its walls that are not known yet are added (they
    lead to rooms still to explore); the room is marked explored.

    Blackboard: ``/features`` (r), ``/world_model`` (r/w), ``/room_estimate`` (r/w),
    ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.ROOM_ESTIMATE, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self) -> Status:
        self.halt()
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        features: AveragedFeatures | None = self._read(keys.FEATURES)
        rect: Rectangle | None = self._read(keys.ROOM_ESTIMATE)
        if model is None or features is None or rect is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOM_NOT_MEASURED)
            self.feedback_message = "no world model, features or room estimate"
            return Status.FAILURE
        view = np.array(features.viewpoint[0:2])
        axis = dominant_axis(features.lines, rect.angle)
        fit = fit_rectangle(outside_lines(features.lines, rect), view, axis)  # none inside (i12)
        if fit.complete:
            refit = fit.rectangle()
            if all(ROOM_SIZE[0] <= s <= ROOM_SIZE[1] for s in refit.size):
                rect = refit
        room = model.room(model.current_room)
        model = add_corners(model, rect)
        model, added = add_doors(model, doors_on_rectangle(features.doors, rect))
        model = mark_explored(model, room.id)
        self.bb.set(keys.WORLD_MODEL, model)
        self.bb.set(keys.ROOM_ESTIMATE, rect)
        self.feedback_message = (
            f"{room.name} explored: {rect.size[0]:.2f} x {rect.size[1]:.2f} m, {added} new door(s)"
        )
        return Status.SUCCESS


class RescanDoor(_Reader):
    """Re-scan a missed door: stand still, average ``scans`` scans, move the map's door to
    where it is seen; ``DOOR_MISSED`` when it is not seen at all.

    Blackboard: ``/points``, ``/pose``, ``/scan_lines``, ``/command_sent`` (r);
    ``/door_stack`` (r); ``/world_model`` (r/w); ``/command``, ``/failure`` (w).
    """

    class Params(BehaviourParams):
        door: DoorChoice = DoorChoice.NEXT
        scans: int = Field(default=10, ge=1)
        search_m: float = Field(
            default=0.5, gt=0, description="a door this close is the one missed, m"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.DOOR_STACK, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        self.scans: list[ScanFeatures] = []
        self.count = 0
        self.last_scan: float | None = None
        self.started = self.now

    def _door_id(self, model: WorldModel) -> int | None:
        if self.params.door is DoorChoice.NEXT:
            stack = door_stack(self)
            return stack[-1] if stack else None
        return model.room(model.current_room).entrance

    def update(self) -> Status:
        self.halt()
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose = self.pose
        door_id = self._door_id(model) if model is not None else None
        if model is None or door_id is None:
            return self.fail(keys.FailureReason.DOOR_MISSED, "no door to re-scan")
        points = self.points
        if pose is not None and len(points) and points.timestamp != self.last_scan:
            self.last_scan = points.timestamp
            self.scans.append(scan_features(points, self.lines(), pose))
            self.count += 1
        n = self.params.scans
        if self.count < n and self.now - self.started <= SCAN_WAIT_FACTOR * n * SCAN_PERIOD + 1.0:
            self.feedback_message = f"re-scanning door {door_id}: scan {self.count}/{n}"
            return Status.RUNNING
        door = model.door(door_id)
        near = [
            d
            for d in averaged_doors(self.scans, 0.5)
            if float(np.hypot(*(d.centre - door.center))) <= self.params.search_m
        ]
        if not near:
            return self.fail(
                keys.FailureReason.DOOR_MISSED, f"door {door_id} not seen where the map has it"
            )
        seen = near[0]
        p1, p2 = np.asarray(seen.p1), np.asarray(seen.p2)
        if float((p2 - p1) @ (np.asarray(door.p2) - np.asarray(door.p1))) < 0:
            p1, p2 = p2, p1
        moved = door.model_copy(
            update={"p1": (float(p1[0]), float(p1[1])), "p2": (float(p2[0]), float(p2[1]))}
        )
        self.bb.set(keys.WORLD_MODEL, replace_door(model, moved))
        self.feedback_message = f"door {door_id} re-scanned: moved {float(np.hypot(*(seen.centre - door.center))):.2f} m"
        return Status.SUCCESS
