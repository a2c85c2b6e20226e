"""Driving the hallway counting its doors (phase 1): ``ExploreCorridor``.

After the team's plan (``specs/mission.md``, challenge 2): drive along the hallway's centre
line toward one of its ends, counting the doors in its walls as they go by (a door counts
once seen in several scans, ``pico_bt.mapping.rooms.DoorTracker``), then put them and the
hallway's corners in the world model. With ``stop_when_seen`` the drive stops as soon as
nothing is left to see up to the end (``pico_bt.mapping.wall_coverage``). With
``walls_as_seen`` the side walls are read where each scan sees them: the localised pose
drifts from the hallway measured at the start (the generated map of seed 8011: 0.15 m and a
degree 15 m down), and the walls and doors seen drift off the lines by as much. With
``watch_beside_start`` the drives gather what they saw of the walls beside and behind the
start (``pico_bt.mapping.wall_coverage_start``) for ``IsBesideStartSeen``.
"""

from __future__ import annotations

import enum
import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D, Setpoint, drive_to_setpoint
from pico_bt.core import keys
from pico_bt.core.geometry import to_child, to_parent, wrap_angle
from pico_bt.core.scan import supported_mask
from pico_bt.mapping.rooms import (
    AveragedDoor,
    AveragedFeatures,
    DoorTracker,
    Rectangle,
    doors_on_rectangle,
)
from pico_bt.mapping.wall_coverage import WallCoverage, WallCoverageParams, lateral_offset
from pico_bt.mapping.wall_coverage_start import BesideStart
from pico_bt.mapping.world_model import HALLWAY_ID, WorldModel, mark_explored
from pico_bt.perception.moving_view import CoveredWait, SteadyDistance, looked_at, view_covered

from .base import BehaviourParams
from .exploration import UNKNOWN_END, _Reader, add_corners, add_doors, scan_doors
from .navigation import drive_params, pose_tuple
from .standing import uncovered_doors

# m: the end wall is read from the points this close to the hallway's centre line ...
END_BAND = 0.3
# ... needing this many of them.
END_MIN_POINTS = 8
# A door is counted in the corridor once seen in this many scans while driving past ...
CORRIDOR_MIN_SIGHTINGS = 3
# ... looking for doors in every this many scans (at 0.5 m/s, one every 0.1 m).
DOOR_SCAN_EVERY = 2
COVERAGE = WallCoverageParams()
# Scans standing at the nearer stop (``drive_on_m``) before giving up on a wall still unseen:
# a stretch counts as seen in 2 scans (``wall_coverage.MIN_SCANS``); the rest is margin for
# the scans taken while the drive was still settling.
DRIVE_ON_SCANS = 5
# Scans standing to look at a stretch passed blind (``_look_there``): a door counts once seen
# in ``CORRIDOR_MIN_SIGHTINGS`` of the scans looked at for doors (every ``DOOR_SCAN_EVERY``),
# with two to spare.
LOOK_SCANS = CORRIDOR_MIN_SIGHTINGS * DOOR_SCAN_EVERY + 2
LOOK_YAW_TOL = 0.1  # rad: turned to the stretch passed blind within this


class CorridorEnd(enum.Enum):
    END = "end"  # away from the start, to the hallway's far end
    START = "start"  # back to the parking wall


class ExploreCorridor(_Reader):
    """Drive along the hallway's centre line toward one of its ends (``toward``), counting the
    doors in its walls, until ``stop_m`` before the wall there; with ``stop_when_seen``
    already where every stretch of both side walls, from where the drive began to the end,
    and the end wall itself, has been seen as wall (points whose neighbours agree: no mixed
    returns) or is a counted door (``pico_bt.mapping.wall_coverage``): nothing new lies ahead.
    With ``drive_on_m`` too, reaching ``stop_m`` with wall still unseen (beyond the stretch
    beside the start, with ``watch_beside_start``: the look there is its) it drives on to
    ``drive_on_m`` before the end wall; a stretch still unseen after a few scans standing there
    (a covered view waited out first, up to 8 s) fails ``walls_unseen``, and so does every
    start after (no retry claims a success). Where the drive looked at a stretch still unseen
    through a covered sector (someone in front of the laser) before, it first turns to face
    that stretch and looks again, ``LOOK_SCANS`` scans (``_look_there``).

    A door counts once seen in ``min_sightings`` scans; at the end the doors not known yet
    (with those of ``/features`` in the hallway's walls), the hallway's corners and the
    measured end go into the world model and ``/hallway``, and the hallway is explored.
    Driving back to the start this way PICO faces the parking wall and sees the doors beside
    and behind the start, which it could not see when it set off.

    Blackboard: ``/points``, ``/pose``, ``/pose_quality``, ``/scan_lines``, ``/features``,
    ``/command_sent`` (r); ``/hallway`` (r/w), ``/world_model`` (r/w); ``/command``,
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        toward: CorridorEnd = CorridorEnd.END
        stop_m: float = Field(
            default=0.6, gt=0.3, description="stop (centre) this far before the end wall, m"
        )
        lookahead_m: float = Field(
            default=0.8, gt=0, description="setpoint ahead on the centre line, m"
        )
        min_sightings: int = Field(default=CORRIDOR_MIN_SIGHTINGS, ge=1)
        stop_when_seen: bool = Field(
            default=False,
            description="stop (handing over on the move) once the walls up to the end and the "
            "end wall are seen as wall or counted doors; stop_m stays the farthest",
        )
        watch_beside_start: bool = Field(
            default=False,
            description="gather in /beside_start which stretches of the side walls from the "
            "parking wall to 1.8 m past the start were seen as wall or counted doors (the "
            "drive toward the end starts it, the drive back adds to it)",
        )
        walls_as_seen: bool = Field(
            default=False,
            description="read the side walls where each scan sees them, moved across from "
            "the hallway's lines by the localised pose's drift since the hallway was measured "
            "(beyond 5 cm), for the doors in them, the wall coverage and /beside_start",
        )
        drive_on_m: float | None = Field(
            default=None,
            gt=0.3,
            description="with stop_when_seen: at stop_m with wall still unseen, drive on to "
            "this far before the end wall; still unseen there (a few scans standing), fail "
            "walls_unseen, then at once whenever started again: no success with wall unseen",
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.READ)
        self.bb.register_key(keys.HALLWAY, access=Access.WRITE)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.LASER, access=Access.READ)
        if self.params.watch_beside_start:
            self.bb.register_key(keys.BESIDE_START, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        self.hall: Rectangle | None = self._read(keys.HALLWAY)
        self.tracker = DoorTracker()
        self.scan = 0
        self.last_scan: float | None = None
        self.end_u: float | None = None
        self.start_u: float | None = None
        self.coverage: WallCoverage | None = None
        if self.hall is not None and self.params.stop_when_seen:
            h = self.hall
            self.coverage = WallCoverage(-h.half_u - 1.0, h.half_u + UNKNOWN_END, h.half_v)
        self.end_steady = SteadyDistance()  # a box crossing ahead is not the end
        self.beside: BesideStart | None = None
        # m: how far this scan sees the side walls beside the hallway's lines (pose drift)
        self.dv = 0.0
        if self.params.watch_beside_start:
            known: BesideStart | None = self._read(keys.BESIDE_START)
            self.beside = known.copy() if known is not None else None
        self.driving_on = False  # drive_on_m: the farthest stop reached with wall unseen
        self.stood_from: int | None = None  # the scan the nearer stop was reached at
        self.covered = CoveredWait()  # standing there, a covered view is waited out
        # drive_on_m: the side walls' cells (as ``coverage.sides``) ever looked at blind ...
        self.blind: np.ndarray | None = None
        if self.coverage is not None and self.params.drive_on_m is not None:
            self.blind = np.zeros(self.coverage.sides.shape, dtype=bool)
        self.look_at: np.ndarray | None = None  # ... the one looked at again (global) ...
        self.look_turned = False  # ... once turned to face it

    @property
    def sign(self) -> float:
        """+1 driving toward the far end (+u), -1 back toward the start."""
        return 1.0 if self.params.toward is CorridorEnd.END else -1.0

    def _observe(self, pose: Pose2D, hall: Rectangle, robot_u: float) -> None:
        """``robot_u`` and ``end_u`` are along the direction of travel (``sign`` u)."""
        points = self.points
        if len(points) == 0 or points.timestamp == self.last_scan:
            return
        self.last_scan = points.timestamp
        xy = to_parent(pose_tuple(pose), points.xy)
        uv = hall.to_frame(xy)
        along = self.sign * uv[:, 0]
        if self.params.walls_as_seen:
            self.dv = lateral_offset(along, uv[:, 1], robot_u, hall.half_v, COVERAGE)
        v = uv[:, 1] - self.dv  # across the hallway as the walls are seen from here
        band = min(END_BAND, max(hall.half_v - 0.25, 0.1))
        # supported points only: a stray short return is one beam, the end wall many
        ahead = (np.abs(v) < band) & (along > robot_u + 0.3) & supported_mask(points)
        if np.count_nonzero(ahead) >= END_MIN_POINTS:
            end, first = float(np.percentile(along[ahead], 10)), self.scan == 0
            self.end_u = self.end_steady.update(end, self.now, None if first else end - robot_u)
        if self.coverage is not None:
            self.coverage.add_points(along, v, self.end_u)
            self._mark_blind(pose, hall)
        if self.beside is not None and self.beside.add_scan(xy, self.dv):
            self.bb.set(keys.BESIDE_START, self.beside.copy())
        self.scan += 1
        if self.scan % DOOR_SCAN_EVERY:
            return  # a door stays in view for metres: every other scan is plenty
        seen_hall = self._as_seen(hall)
        wide = seen_hall.half_u + UNKNOWN_END
        open_hall = Rectangle(seen_hall.cx, seen_hall.cy, hall.angle, wide, hall.half_v)
        seen = scan_doors(points, self.lines(), pose)  # no jamb at a covered sector's edge:
        for a, b in uncovered_doors(seen, pose_tuple(pose), self._read(keys.LASER)):
            d = AveragedDoor((float(a[0]), float(a[1])), (float(b[0]), float(b[1])), 1, 0.0)
            on_sides = doors_on_rectangle([d], open_hall)
            end_rect = self._end_rect(seen_hall)
            on_end = end_rect is not None and doors_on_rectangle([d], end_rect)
            if on_sides or on_end:
                self.tracker.add(a, b, self.scan)

    def _mark_blind(self, pose: Pose2D, hall: Rectangle) -> None:
        """``drive_on_m``: mark the side walls' cells this scan looked at through a covered
        sector (``moving_view.looked_at``): the drive passed them blind, or saw them only
        where a door's jambs were no longer both in view (generated 5062 under
        blanked_sector: the cover lifted beside the last door, the net failed the run)."""
        laser = self._read(keys.LASER)
        if self.blind is None or self.coverage is None or laser is None:
            return
        if not view_covered(laser):
            return
        cov = self.coverage
        along = cov.lo + cov.p.cell * (np.arange(cov.sides.shape[1]) + 0.5)
        for side, wall_v in enumerate((-hall.half_v, hall.half_v)):
            uv = np.column_stack([self.sign * along, np.full(len(along), wall_v + self.dv)])
            _, blind = looked_at(laser, to_child(pose_tuple(pose), hall.from_frame(uv)))
            self.blind[side] |= blind

    def _passed_blind(self, hall: Rectangle) -> np.ndarray | None:
        """The middle (global) of the unseen cells the net asks for that were looked at
        blind (``_mark_blind``), those of the side with the most; None when there are none."""
        if self.blind is None or self.coverage is None or self.end_u is None:
            return None
        assert self.start_u is not None
        cov = self.coverage
        along = cov.lo + cov.p.cell * (np.arange(cov.sides.shape[1]) + 0.5)
        lo = self.start_u + (COVERAGE.beside_start if self.beside is not None else 0.0)
        asked = (along >= lo) & (along <= self.end_u - cov.p.corner)
        cells = self.blind & (cov.sides < cov.p.min_scans) & asked
        counts = cells.sum(axis=1)
        if counts.max() == 0:
            return None
        side = int(np.argmax(counts))
        u = float(np.median(along[cells[side]]))
        v = (hall.half_v if side else -hall.half_v) + self.dv
        return np.asarray(hall.from_frame(np.array([self.sign * u, v])), dtype=float)

    def _look_there(self, pose: Pose2D) -> Status:
        """Turn to face ``look_at`` (a stretch passed blind) and stand ``LOOK_SCANS`` scans (a
        covered view waited out first); still unseen then: ``walls_unseen``."""
        assert self.look_at is not None
        to = self.look_at - np.array([pose.x, pose.y])
        err = wrap_angle(math.atan2(float(to[1]), float(to[0])) - pose.yaw)
        if not self.look_turned and abs(err) > LOOK_YAW_TOL:
            out = drive_to_setpoint(
                Setpoint(0.0, 0.0, err), self.last_command, self.period(), drive_params(0.5)
            )
            self.command(out.command)
            self.feedback_message = f"wall unseen: turning {math.degrees(err):.0f} deg to look"
            return Status.RUNNING
        if not self.look_turned:
            self.look_turned, self.stood_from = True, self.scan
        if self.covered.waiting(self._read(keys.LASER), self.now):
            self.stood_from = self.scan
        if self.scan - (self.stood_from or 0) < LOOK_SCANS:
            self.halt()
            self.feedback_message = "wall unseen: looking at the stretch passed blind"
            return Status.RUNNING
        unseen = self._net_unseen()
        if unseen > 0:
            return self.fail(
                keys.FailureReason.WALLS_UNSEEN,
                f"{unseen:.1f} m of wall unseen, looked at again where it was passed blind",
            )
        self.look_at = None  # seen: face along the hallway and end the drive
        self.halt()
        return Status.RUNNING

    def _as_seen(self, hall: Rectangle) -> Rectangle:
        """``hall`` moved across by ``dv``: its walls where this scan sees them."""
        if self.dv == 0.0:
            return hall
        c = hall.centre + self.dv * hall.normal
        return Rectangle(float(c[0]), float(c[1]), hall.angle, hall.half_u, hall.half_v)

    def _limits(self, hall: Rectangle) -> tuple[float, float]:
        """The hallway's (u_min, u_max) with the end driven to as measured."""
        assert self.end_u is not None
        if self.sign > 0:
            return -hall.half_u, self.end_u
        return -self.end_u, hall.half_u

    def _end_rect(self, hall: Rectangle) -> Rectangle | None:
        if self.end_u is None:
            return None
        u0, u1 = self._limits(hall)
        return Rectangle.from_limits(hall.centre, hall.angle, u0, u1, -hall.half_v, hall.half_v)

    def update(self) -> Status:
        hall, pose = self.hall, self.pose
        if hall is None:
            return self.fail(
                keys.FailureReason.HALLWAY_NOT_FOUND, "the hallway has not been measured"
            )
        if pose is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no pose")
        if self.pose_lost():
            return self.fail(keys.FailureReason.POSE_LOST, "pose lost in the corridor")
        here = np.array([pose.x, pose.y])
        robot_u = self.sign * float(hall.to_frame(here)[0])
        if self.start_u is None:
            self.start_u = robot_u
            if self.params.watch_beside_start and self.beside is None and self.sign > 0:
                self.beside = BesideStart(hall, robot_u)
        unseen_before = self._read(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN
        if self.params.drive_on_m is not None and unseen_before:  # a retry claims nothing
            return self.fail(keys.FailureReason.WALLS_UNSEEN, "a wall was left unseen")
        self._observe(pose, hall, robot_u)
        if self._all_seen(hall):
            self._finish(hall)
            self.feedback_message += " (every wall up to the end seen)"
            return Status.SUCCESS  # on the move: the next move commands this tick
        if self.look_at is not None:
            return self._look_there(pose)
        stop_m = self.params.drive_on_m if self.driving_on else self.params.stop_m
        stop_u = (self.end_u - stop_m) if self.end_u is not None else robot_u + 2.0
        remaining = stop_u - robot_u
        # already at (or past) the stop: no step back, only face along the hallway there
        carrot_u = min(robot_u + self.params.lookahead_m, max(stop_u, robot_u))
        carrot = hall.from_frame(np.array([self.sign * carrot_u, 0.0]))
        local = to_child(pose_tuple(pose), carrot)
        norm = float(np.hypot(*local))
        if remaining > self.params.lookahead_m and norm > 1e-9:
            local = local / norm * remaining
        heading = hall.angle if self.sign > 0 else hall.angle + math.pi
        yaw = wrap_angle(heading - pose.yaw)
        out = drive_to_setpoint(
            Setpoint(float(local[0]), float(local[1]), yaw),
            self.last_command,
            self.period(),
            drive_params(0.5, 0.05, 0.05),
        )
        found = len(self.tracker.doors(self.params.min_sightings))
        drive_on = self.params.drive_on_m is not None and self.coverage is not None
        if self.end_u is not None and out.reached and drive_on and self._net_unseen() > 0:
            if not self.driving_on:
                self.driving_on = True  # wall unseen (_all_seen): on to the nearer stop
                self.feedback_message = f"wall unseen at {stop_m:.1f} m: driving on"
                self.command(out.command)
                return Status.RUNNING
            # the scans standing count only while the view is not covered (someone in front
            # of the laser hides the stretch as surely as a wall would): waited out, <= 8 s
            if self.stood_from is None or self.covered.waiting(self._read(keys.LASER), self.now):
                self.stood_from = self.scan
            if self.scan - self.stood_from < DRIVE_ON_SCANS:
                self.halt()
                self.feedback_message = f"wall unseen at {stop_m:.1f} m: looking"
                return Status.RUNNING
            if not self.look_turned:  # looked at blind before: face it and look again
                self.look_at = self._passed_blind(hall)
                if self.look_at is not None:
                    return self._look_there(pose)
            unseen = self._net_unseen()
            return self.fail(
                keys.FailureReason.WALLS_UNSEEN,
                f"{unseen:.1f} m of wall unseen {stop_m:.1f} m before the end wall",
            )
        if self.end_u is not None and out.reached:
            self.halt()
            self._finish(hall)
            return Status.SUCCESS
        # progress is distance driven along the hallway (the end may not be seen yet)
        if self.stalled(-robot_u + 0.1 * abs(out.heading_error)):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"blocked {remaining:.2f} m before the end of the corridor",
            )
        self.command(out.command)
        end = f"{remaining:.1f} m to the end" if self.end_u is not None else "end not seen yet"
        self.feedback_message = f"driving the corridor: {found} door(s) counted, {end}"
        return Status.RUNNING

    def _all_seen(self, hall: Rectangle) -> bool:
        """``stop_when_seen``: nothing more to see between the drive's start and the end."""
        if self.coverage is None or self.end_u is None or self.start_u is None:
            return False
        for d in self.tracker.doors(self.params.min_sightings):
            uv = hall.to_frame(np.array([d.p1, d.p2]))
            self.coverage.add_door(self.sign * uv[:, 0], uv[:, 1] - self.dv, self.end_u)
        return self._unseen() == 0.0

    def _unseen(self) -> float:
        assert self.coverage is not None and self.start_u is not None and self.end_u is not None
        return self.coverage.unseen(self.start_u, self.end_u)

    def _net_unseen(self) -> float:
        """``drive_on_m``: the wall unseen that nothing after this drive looks at. With
        ``watch_beside_start`` the side walls to ``beside_start`` past the start are the look
        from beside the start's (``IsBesideStartSeen``, after the drive back): the net asks
        only for the walls beyond (generated 8221: a door 0.1 m past the start)."""
        if self.beside is None:
            return self._unseen()
        assert self.coverage is not None and self.start_u is not None and self.end_u is not None
        beyond = self.start_u + COVERAGE.beside_start
        return self.coverage.unseen(beyond, self.end_u, leave_start=False)

    def _finish(self, hall: Rectangle) -> None:
        u0, u1 = self._limits(hall)
        hall = Rectangle.from_limits(hall.centre, hall.angle, u0, u1, -hall.half_v, hall.half_v)
        self.bb.set(keys.HALLWAY, hall)
        doors = self.tracker.doors(self.params.min_sightings)
        features: AveragedFeatures | None = self._read(keys.FEATURES)
        if features is not None:
            doors = doors_on_rectangle(features.doors, hall) + doors
        if self.beside is not None:
            for d in doors:
                self.beside.add_door(np.array(d.p1), np.array(d.p2), self.dv)
            if self.sign < 0:  # the parking wall, measured
                self.beside.set_back(hall.from_frame(np.array([u0, 0.0])))
            self.bb.set(keys.BESIDE_START, self.beside.copy())
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.feedback_message = "end of the corridor (no world model to fill)"
            return
        model, added = add_doors(model, doors)
        model = add_corners(model, hall)
        model = mark_explored(model, HALLWAY_ID)
        self.bb.set(keys.WORLD_MODEL, model)
        self.feedback_message = f"end of the corridor: {added} new door(s) counted"
