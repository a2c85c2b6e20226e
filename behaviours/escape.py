"""Escape-room behaviours, after the team's plan (``specs/mission.md``, challenge 1).

* ``IsExitVisible``: is there an exit (a 0.5-1.5 m gap between wall lines) in the scan?
  If so its estimate goes to ``/exit`` in the odometry frame.
* ``DriveToExit``: drive to a point ``offset_m`` before the exit's centre, facing out
  through it, re-detecting the exit on the way.
* ``FollowCorridor``: follow the corridor in its centre, aligned with its walls, until more
  than ``free_m`` is free on both sides (out of the corridor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import DriveParams, Setpoint, drive_to_setpoint
from pico_bt.core import keys
from pico_bt.core.geometry import Pose2, to_child, to_parent, wrap_angle
from pico_bt.core.io import FloatArray, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import Exit, ExitParams, ScanDirection, detect_exits
from pico_bt.perception.lines import LineSegment, fit_lines, segment_scan

from .base import BehaviourParams, PicoBehaviour
from .motion import TimedMove

EXIT_KEY = "/exit"


@dataclass(frozen=True, eq=False)
class ExitEstimate:
    """An exit in the odometry frame (m), with the time it was last seen (s)."""

    first: FloatArray
    second: FloatArray
    centre: FloatArray
    normal: FloatArray  # unit, out through the gap
    width: float
    seen_at: float
    sightings: int = 1


def odom_pose(odom: OdometryData) -> Pose2:
    return (odom.x, odom.y, odom.a)


def exit_in_odom(ex: Exit, odom: OdometryData, now: float) -> ExitEstimate:
    pose = odom_pose(odom)
    first, second, centre = to_parent(pose, np.vstack([ex.first, ex.second, ex.centre]))
    normal = to_parent((0.0, 0.0, odom.a), ex.normal)
    return ExitEstimate(first, second, centre, normal, ex.width, now)


def visible_exits(points: ScanPoints, params: ExitParams) -> list[Exit]:
    """Exits found searching both ways, nearest first (coincident ones kept once)."""
    scan_lines = segment_scan(points, params.lines)
    found: list[Exit] = []
    for direction in (ScanDirection.RIGHT_TO_LEFT, ScanDirection.LEFT_TO_RIGHT):
        for ex in detect_exits(points, params, scan_lines, direction=direction):
            if all(np.linalg.norm(ex.centre - f.centre) > 0.2 for f in found):
                found.append(ex)
    found.sort(key=lambda e: float(np.linalg.norm(e.centre)))
    return found


class ExitParamsModel(BehaviourParams):
    min_width_m: float = Field(default=0.5, gt=0)
    max_width_m: float = Field(default=1.5, gt=0)


def _exit_params(p: ExitParamsModel) -> ExitParams:
    return ExitParams(min_width=p.min_width_m, max_width=p.max_width_m)


class IsExitVisible(PicoBehaviour):
    """Is an exit 0.5-1.5 m wide in the current scan? On SUCCESS ``/exit`` holds it.

    Blackboard: ``/points`` (ScanPoints, r), ``/odometry`` (OdometryData, r),
    ``/exit`` (ExitEstimate, odometry frame, w).
    """

    KIND = "condition"
    Params = ExitParamsModel

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POINTS, access=Access.READ)
        self.bb.register_key(keys.ODOMETRY, access=Access.READ)
        self.bb.register_key(EXIT_KEY, access=Access.WRITE)

    def update(self) -> Status:
        points = self._read(keys.POINTS)
        odom = self._read(keys.ODOMETRY)
        if points is None or odom is None:
            self.feedback_message = "no scan or odometry yet"
            return Status.FAILURE
        exits = visible_exits(points, _exit_params(self.params))
        if not exits:
            self.feedback_message = "no exit in view"
            return Status.FAILURE
        ex = exits[0]
        self.bb.set(EXIT_KEY, exit_in_odom(ex, odom, self.now))
        self.feedback_message = (
            f"exit {ex.width:.2f} m wide at {np.linalg.norm(ex.centre):.2f} m, "
            f"{math.degrees(math.atan2(ex.centre[1], ex.centre[0])):+.0f} deg"
        )
        return Status.SUCCESS


class DriveToExit(TimedMove):
    """Drive to ``offset_m`` before the exit's centre, facing out, re-detecting on the way.

    Blackboard: ``/points`` (r), ``/odometry`` (r), ``/command_sent`` (r),
    ``/exit`` (ExitEstimate, odometry frame, r/w), ``/command`` (w), ``/failure`` (w).
    """

    class Params(ExitParamsModel):
        offset_m: float = Field(default=0.2, ge=0, description="stop this far before the centre, m")
        match_m: float = Field(
            default=0.4, gt=0, description="a re-detection this close is the same exit, m"
        )
        redetect_beyond_m: float = Field(
            default=0.5, ge=0, description="re-detect only while the exit is farther than this, m"
        )
        # The mouth point only hands over to FollowCorridor, which centres the robot itself;
        # in a 0.5 m corridor the jambs stop the last centimetres of a diagonal approach.
        reach_m: float = Field(default=0.06, gt=0, description="position tolerance, m")
        reach_yaw_rad: float = Field(default=0.06, gt=0, description="heading tolerance, rad")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(EXIT_KEY, access=Access.WRITE)

    def _redetect(self, current: ExitEstimate, odom: OdometryData) -> ExitEstimate:
        pose = odom_pose(odom)
        if float(np.linalg.norm(to_child(pose, current.centre))) < self.params.redetect_beyond_m:
            return current
        for ex in visible_exits(self.points, _exit_params(self.params)):
            seen = exit_in_odom(ex, odom, self.now)
            if float(np.linalg.norm(seen.centre - current.centre)) <= self.params.match_m:
                # running mean over the sightings: later ones are closer and count the same
                k = current.sightings
                w = 1.0 / (k + 1)
                normal = (1 - w) * current.normal + w * seen.normal
                normal /= np.linalg.norm(normal)
                return ExitEstimate(
                    (1 - w) * current.first + w * seen.first,
                    (1 - w) * current.second + w * seen.second,
                    (1 - w) * current.centre + w * seen.centre,
                    normal,
                    (1 - w) * current.width + w * seen.width,
                    self.now,
                    k + 1,
                )
        return current

    def update(self) -> Status:
        odom = self.odometry
        current: ExitEstimate | None = self._read(EXIT_KEY)
        if odom is None or current is None:
            return self.fail(keys.FailureReason.EXIT_LOST, "no exit estimate to drive to")
        current = self._redetect(current, odom)
        self.bb.set(EXIT_KEY, current)
        goal = current.centre - self.params.offset_m * current.normal
        local = to_child(odom_pose(odom), goal)
        yaw = wrap_angle(math.atan2(current.normal[1], current.normal[0]) - odom.a)
        out = drive_to_setpoint(
            Setpoint(float(local[0]), float(local[1]), yaw),
            self.last_command,
            self.period(),
            DriveParams(
                position_tolerance=self.params.reach_m, yaw_tolerance=self.params.reach_yaw_rad
            ),
        )
        if out.reached:
            self.halt()
            self.feedback_message = f"in front of the exit ({current.sightings} sightings)"
            return Status.SUCCESS
        if self.stalled(out.distance + 0.1 * abs(out.heading_error)):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "blocked on the way to the exit")
        self.command(out.command)
        self.feedback_message = (
            f"to the exit: {out.distance:.2f} m, {math.degrees(out.heading_error):+.0f} deg"
        )
        return Status.RUNNING


@dataclass(frozen=True)
class CorridorView:
    """The corridor's walls seen from the robot (robot frame)."""

    axis: float  # rad, corridor direction relative to the robot's heading
    left: float | None  # m, distance to the left wall line
    right: float | None  # m, distance to the right wall line


MAX_WALL_ANGLE = math.radians(35)  # a wall line more oblique than this is not a corridor wall
MIN_WALL_LENGTH = 0.3  # m, shorter lines are clutter
WALL_REACH = 1.0  # m, corridor walls are nearer than this sideways


def corridor_view(lines: tuple[LineSegment, ...]) -> CorridorView:
    """The nearest wall line on each side running roughly along the robot's heading."""
    best: dict[str, tuple[float, float, float]] = {}
    for ln in lines:
        d = ln.direction if ln.direction[0] >= 0 else -ln.direction
        angle = math.atan2(d[1], d[0])
        if abs(angle) > MAX_WALL_ANGLE or ln.length < MIN_WALL_LENGTH or ln.offset > WALL_REACH:
            continue
        xs = (ln.start[0], ln.end[0])
        if max(xs) < -0.3 or min(xs) > 1.5:  # not beside or just ahead of the robot
            continue
        side = "left" if ln.normal[1] > 0 else "right"
        if side not in best or ln.offset < best[side][0]:
            best[side] = (ln.offset, angle, ln.length)
    if not best:
        return CorridorView(0.0, None, None)
    weights = [v[2] for v in best.values()]
    axis = float(np.average([v[1] for v in best.values()], weights=weights))
    return CorridorView(
        axis,
        best["left"][0] if "left" in best else None,
        best["right"][0] if "right" in best else None,
    )


def side_clearance(points: ScanPoints, beside_m: float = 0.25) -> tuple[float, float]:
    """Free distance to the left and right beside the robot (|x| < beside_m), m."""
    xy = points.xy
    beside = np.abs(xy[:, 0]) < beside_m
    left = xy[beside & (xy[:, 1] > 0), 1]
    right = -xy[beside & (xy[:, 1] < 0), 1]
    return (
        float(left.min()) if len(left) else math.inf,
        float(right.min()) if len(right) else math.inf,
    )


class FollowCorridor(TimedMove):
    """Follow the corridor centred and aligned with its walls until out of it.

    Out of the corridor means more than ``free_m`` free on both sides for ``out_ticks``
    ticks, after having been inside it (walls within ``free_m`` on both sides).

    Blackboard: ``/points`` (r), ``/odometry`` (r), ``/command_sent`` (r), ``/command`` (w),
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        lookahead_m: float = Field(default=0.5, gt=0, description="setpoint distance ahead, m")
        free_m: float = Field(
            default=1.0, gt=0, description="free space on both sides that ends the corridor, m"
        )
        out_ticks: int = Field(default=3, ge=1)

    def initialise(self) -> None:
        super().initialise()
        self.width: float | None = None
        self.inside = False
        self.out_count = 0

    def update(self) -> Status:
        points = self.points
        left_free, right_free = side_clearance(points)
        free = self.params.free_m
        if left_free < free and right_free < free:
            self.inside = True
        if self.inside and left_free > free and right_free > free:
            self.out_count += 1
            if self.out_count >= self.params.out_ticks:
                self.halt()
                self.feedback_message = (
                    f"out of the corridor: {left_free:.1f} m / {right_free:.1f} m free"
                )
                return Status.SUCCESS
        else:
            self.out_count = 0

        view = corridor_view(fit_lines(points))
        if view.left is not None and view.right is not None:
            self.width = view.left + view.right
            offset = (view.left - view.right) / 2  # > 0: the centre is to the left
        elif self.width is not None and view.left is not None:
            offset = view.left - self.width / 2
        elif self.width is not None and view.right is not None:
            offset = self.width / 2 - view.right
        else:
            offset = 0.0
        c, s = math.cos(view.axis), math.sin(view.axis)
        la = self.params.lookahead_m
        target = Setpoint(la * c - offset * s, la * s + offset * c, view.axis)
        out = drive_to_setpoint(target, self.last_command, self.period())
        self.command(out.command)
        sides = f"L {view.left:.2f}" if view.left is not None else "L -"
        sides += f" R {view.right:.2f}" if view.right is not None else " R -"
        self.feedback_message = (
            f"following the corridor ({sides}, axis {math.degrees(view.axis):+.0f} deg)"
        )
        return Status.RUNNING
