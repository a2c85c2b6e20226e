"""Parking backwards against the parking wall (end of phase 1).

The team's plan (``specs/mission.md``): at the start, face the parking wall, drive to about
0.3 m before it, turn around, then drive backwards until the control effort rises without
movement (the back touches the wall), stop and say "I am parked!".

* ``ApproachWall`` drives straight at the wall ahead, square to it, until its clearance (from
  the laser beams straight ahead) is ``clearance_m``;
* ``ReverseUntilContact`` reverses blind (``Command(blind_reverse=True)``: the laser does not
  see behind) and slowly, until the effort along x stays above ``effort_threshold`` while the
  odometry shows no movement.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import DriveParams, Setpoint, drive_to_setpoint
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS, Command, ControlEffort, LaserData, OdometryData
from pico_bt.perception.lines import fit_lines

from .base import BehaviourParams
from .motion import TimedMove

AHEAD_HALF_ANGLE = 0.1  # rad: beams this close to straight ahead read the wall's distance
AHEAD_MIN_BEAMS = 5
# rad: a wall line must cross straight ahead within this angle of square to count.
SQUARE_TOLERANCE = math.radians(30.0)
# m/s: odometry slower than this is "no movement".
STILL_SPEED = 0.02
# Slipping wheels make odometry move while the base is stalled, so the laser also tells "no
# movement": the ranges ahead (within this angle) change by less than SCAN_STILL_M from one scan
# to the next, as a median (reversing at 0.15 m/s moves them 0.015 m per 10 Hz scan; the median
# of some 250 beams of 0.005 m noise moves about 0.0005 m).
SCAN_STILL_HALF_ANGLE = 0.5  # rad
SCAN_STILL_M = 0.003  # m per scan
# s: with nothing seen straight ahead (no returns: a hand or a person in front of the laser,
# the blanked_sector fault) the approach stands and waits this long for the view before it
# calls the wall not found; with the wall gone for good it still fails, only later.
VIEW_WAIT_S = 8.0


class ApproachWall(TimedMove):
    """Drive at the wall ahead, square to it, until its clearance is ``clearance_m``.

    Fails with ``WALL_NOT_FOUND`` when no wall lies ahead within ``max_distance_m``.

    Blackboard: ``/points`` (r), ``/command_sent`` (r), ``/command`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        clearance_m: float = Field(default=0.3, gt=0.15, description="clearance to stop at, m")
        max_distance_m: float = Field(
            default=2.5, gt=0, description="the wall is nearer than this, m"
        )
        max_speed: float = Field(default=0.25, gt=0, le=0.5, description="m/s")
        tolerance_m: float = Field(default=0.02, gt=0, description="m")

    def initialise(self) -> None:
        super().initialise()
        self.unseen_since: float | None = None

    def update(self) -> Status:
        pts = self.points
        ahead = np.abs(pts.angles) < AHEAD_HALF_ANGLE if len(pts) else np.zeros(0, dtype=bool)
        if np.count_nonzero(ahead) < AHEAD_MIN_BEAMS:
            if self.unseen_since is None:
                self.unseen_since = self.now
            if self.now - self.unseen_since >= VIEW_WAIT_S:
                return self.fail(keys.FailureReason.WALL_NOT_FOUND, "no wall straight ahead")
            self.halt()
            self.stall.since = self.now  # waiting is not stalling
            self.feedback_message = (
                f"nothing seen straight ahead: waiting for the view "
                f"({self.now - self.unseen_since:.1f} of {VIEW_WAIT_S:.0f} s)"
            )
            return Status.RUNNING
        self.unseen_since = None
        distance = float(np.median(pts.xy[ahead, 0]))
        if distance > self.params.max_distance_m:
            return self.fail(
                keys.FailureReason.WALL_NOT_FOUND, f"the wall ahead is {distance:.2f} m away"
            )
        gap = distance - ROBOT_RADIUS - self.params.clearance_m
        yaw = 0.0
        for ln in fit_lines(pts):
            if ln.start[0] > 0 and ln.end[0] > 0 and ln.start[1] * ln.end[1] < 0:
                tilt = math.atan2(float(ln.normal[1]), float(ln.normal[0]))
                if abs(tilt) < SQUARE_TOLERANCE:
                    yaw = tilt
                break
        if abs(gap) <= self.params.tolerance_m or gap < 0.0:
            self.halt()
            self.feedback_message = f"{distance - ROBOT_RADIUS:.2f} m before the wall"
            return Status.SUCCESS
        out = drive_to_setpoint(
            Setpoint(gap, 0.0, yaw),
            self.last_command,
            self.period(),
            DriveParams(
                max_speed=self.params.max_speed, position_tolerance=self.params.tolerance_m
            ),
        )
        if self.stalled(gap):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "not getting closer to the wall")
        self.command(out.command)
        self.feedback_message = f"approaching the wall: {gap:.2f} m to go"
        return Status.RUNNING


class ReverseUntilContact(TimedMove):
    """Reverse blind and slowly until the effort rises without movement (touching the wall).

    Succeeds once ``|effort.x|`` has stayed above ``effort_threshold`` with the odometry or the
    scan ahead still (slipping wheels move the odometry of a stalled base) for ``settle_s``; fails with ``PARKING_FAILED`` after reversing ``max_distance_m``, or when
    it neither moves nor pushes for the stall time (held back by something else).

    Blackboard: ``/odometry`` (r), ``/effort`` (ControlEffort, r), ``/laser`` (r),
    ``/command_sent`` (r), ``/command`` (w, ``blind_reverse``), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        speed: float = Field(
            default=0.15, gt=0, le=0.2, description="reversing speed near the wall, m/s"
        )
        fast_speed: float = Field(
            default=0.25, gt=0, le=0.3, description="reversing speed at first, m/s"
        )
        slow_after_m: float = Field(
            default=0.2,
            ge=0,
            description="reverse fast for this far (turned 0.3 m before the wall), m",
        )
        effort_threshold: float = Field(default=0.3, gt=0, le=1, description="|effort x| of a push")
        settle_s: float = Field(default=0.2, ge=0, description="s the push must last")
        max_distance_m: float = Field(default=0.8, gt=0, description="m reversed before giving up")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.EFFORT, access=Access.READ)
        self.bb.register_key(keys.LASER, access=Access.READ)

    def initialise(self) -> None:
        super().initialise()
        self.start: OdometryData | None = self.odometry
        self.prev: OdometryData | None = self.odometry
        self.pushing_since: float | None = None
        self.prev_scan: LaserData | None = self._read(keys.LASER)
        self.scan_still = False

    def _scan_is_still(self) -> bool:
        """Did the ranges ahead stay put since the last scan (see ``SCAN_STILL_M``)?"""
        scan: LaserData | None = self._read(keys.LASER)
        if scan is None or scan is self.prev_scan:
            return self.scan_still  # no new scan: the last verdict stands
        prev, self.prev_scan = self.prev_scan, scan
        if prev is None or len(prev.ranges) != len(scan.ranges):
            self.scan_still = False
            return False
        ahead = np.abs(scan.angles) < SCAN_STILL_HALF_ANGLE
        both = ahead & scan.valid & prev.valid
        if not both.any():
            self.scan_still = False
            return False
        change = float(np.median(scan.ranges[both] - prev.ranges[both]))
        self.scan_still = abs(change) < SCAN_STILL_M
        return self.scan_still

    def update(self) -> Status:
        odom = self.odometry
        effort: ControlEffort | None = self._read(keys.EFFORT)
        if odom is None or self.start is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        dt = self.period()
        prev = self.prev if self.prev is not None else odom
        speed = math.hypot(odom.x - prev.x, odom.y - prev.y) / dt
        self.prev = odom
        reversed_m = math.hypot(odom.x - self.start.x, odom.y - self.start.y)
        push = effort is not None and abs(effort.x) >= self.params.effort_threshold
        scan_still = self._scan_is_still()
        if push and (speed < STILL_SPEED or scan_still):
            self.pushing_since = self.now if self.pushing_since is None else self.pushing_since
            if self.now - self.pushing_since >= self.params.settle_s:
                self.halt()
                self.feedback_message = (
                    f"touching the wall after {reversed_m:.2f} m (effort {abs(effort.x):.2f})"  # type: ignore[union-attr]
                )
                return Status.SUCCESS
        else:
            self.pushing_since = None
        if reversed_m > self.params.max_distance_m:
            return self.fail(
                keys.FailureReason.PARKING_FAILED, f"no wall behind after {reversed_m:.2f} m"
            )
        # neither moving nor pushing: something keeps the base from reversing (the velocity
        # filter refusing a motion toward a wall it sees at the side), not the parking wall
        if self.stalled(-reversed_m - (1.0 if push else 0.0)):
            return self.fail(
                keys.FailureReason.PARKING_FAILED,
                f"not reversing after {reversed_m:.2f} m, and not pushing",
            )
        v = self.params.fast_speed if reversed_m < self.params.slow_after_m else self.params.speed
        self.command(Command(-v, 0.0, 0.0, blind_reverse=True))
        self.feedback_message = f"reversing blind: {reversed_m:.2f} m" + (
            f", effort {abs(effort.x):.2f}" if effort is not None else ""
        )
        return Status.RUNNING
