"""Generic motions: turn by an angle, drive part of the way toward the furthest point.

Each move tracks its setpoint with odometry reset to zero where the move began
(``pico_bt.control.drive.pose_delta``), as the team's drive control did.
"""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import (
    Setpoint,
    drive_to_setpoint,
    pose_delta,
    remaining_turn_command,
    to_local,
)
from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import OdometryData
from pico_bt.perception.furthest import furthest_point

from .base import BehaviourParams, MovingBehaviour

DEFAULT_PERIOD = 0.1  # s, assumed tick period before two ticks have been seen
STALL_TIME = 3.0  # s without getting closer to the target: the move is blocked
STALL_PROGRESS = 0.02  # m or rad of progress that resets the stall timer


class TimedMove(MovingBehaviour):
    """A move with a period estimate and stall detection on the IO clock."""

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self._last_time: float | None = None
        self._best = math.inf
        self._best_time = 0.0

    def initialise(self) -> None:
        self._last_time = None
        self._best = math.inf
        self._best_time = self.now

    def period(self) -> float:
        now = self.now
        dt = DEFAULT_PERIOD if self._last_time is None else now - self._last_time
        self._last_time = now
        return dt if dt > 1e-6 else DEFAULT_PERIOD

    def stalled(self, remaining: float) -> bool:
        """True when ``remaining`` has not shrunk by STALL_PROGRESS for STALL_TIME s."""
        if remaining < self._best - STALL_PROGRESS:
            self._best = remaining
            self._best_time = self.now
        return self.now - self._best_time > STALL_TIME

    def fail(self, reason: keys.FailureReason, message: str) -> Status:
        self.halt()
        self.bb.set(keys.FAILURE, reason)
        self.feedback_message = message
        return Status.FAILURE


class TurnBy(TimedMove):
    """Turn in place by an angle, tracked with odometry.

    Blackboard: ``/odometry`` (r), ``/command_sent`` (r), ``/command`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        angle_deg: float = Field(ge=-720, le=720, description="CCW positive, degrees")

    def initialise(self) -> None:
        super().initialise()
        self.turned = 0.0
        self.prev_a: float | None = None

    def update(self) -> Status:
        odom = self.odometry
        if odom is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        if self.prev_a is not None:
            self.turned += wrap_angle(odom.a - self.prev_a)
        self.prev_a = odom.a
        remaining = math.radians(self.params.angle_deg) - self.turned
        dt = self.period()
        cmd = remaining_turn_command(remaining, self.last_command, dt)
        if cmd.is_stop and abs(remaining) < 0.05:
            self.halt()
            self.feedback_message = f"turned {math.degrees(self.turned):.0f} deg"
            return Status.SUCCESS
        if self.stalled(abs(remaining)):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "turn not progressing")
        self.command(cmd)
        self.feedback_message = f"turning: {math.degrees(remaining):.0f} deg to go"
        return Status.RUNNING


class DriveTowardFurthestPoint(TimedMove):
    """Drive a fraction of the way toward the furthest point of the scan, facing it.

    Blackboard: ``/points`` (ScanPoints, r), ``/odometry`` (r), ``/command_sent`` (r),
    ``/command`` (w), ``/failure`` (w).
    """

    class Params(BehaviourParams):
        fraction: float = Field(default=0.25, gt=0, le=1)
        max_step_m: float = Field(default=2.0, gt=0, description="longest step, m")

    def initialise(self) -> None:
        super().initialise()
        self.start: OdometryData | None = self.odometry
        self.target: Setpoint | None = None
        fp = furthest_point(self.points)
        if fp is not None and self.start is not None:
            step = min(self.params.fraction * fp.distance, self.params.max_step_m)
            self.target = Setpoint(
                step * math.cos(fp.bearing), step * math.sin(fp.bearing), fp.bearing
            )

    def update(self) -> Status:
        if self.start is None or self.odometry is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        if self.target is None:
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "no furthest point in the scan")
        local = to_local(self.target, pose_delta(self.start, self.odometry))
        out = drive_to_setpoint(local, self.last_command, self.period())
        if out.reached:
            self.halt()
            self.feedback_message = "reached the step toward the furthest point"
            return Status.SUCCESS
        if self.stalled(out.distance + abs(out.heading_error) * 0.1):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED, "blocked on the way to the furthest point"
            )
        self.command(out.command)
        self.feedback_message = f"toward the furthest point: {out.distance:.2f} m to go"
        return Status.RUNNING
