"""Following the exit corridor out, after the team's plan (``specs/mission.md``, challenge 1).

``FollowCorridor`` drives along the corridor in its centre, aligned with its walls, with
setpoints ``lookahead_m`` ahead, until more than ``free_m`` is free on both sides (out of
the corridor). On the course's maps it must also notice when this goes wrong:

* a narrow corridor (0.5 m leaves 5 cm beside the disc) lets the velocity filter refuse any
  sideways motion: when it would refuse most of the holonomic command, the robot drives
  straight ahead and steers toward the centre instead, or turns its drive a little further
  toward the centre line (``passable_command``: off the axis of a 0.5 m exit flush with a
  side wall, the free jamb's corner refuses both);
* the way ahead closes (a wall across it within ``dead_end_m``, for ``dead_end_s``), or the
  "corridor" ends before ``min_length_m`` (a recess between cabinets): ``DEAD_END``;
* it stops moving for ``StallMonitor``'s window: ``SETPOINT_BLOCKED``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import POSITION_TOLERANCE, Setpoint, drive_to_setpoint
from pico_bt.core import keys
from pico_bt.core.io import MAX_ROTATION, ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.perception.lines import LineSegment, fit_lines
from pico_bt.perception.openings import free_along

from .base import BehaviourParams
from .motion import (
    BackStep,
    RecentPoints,
    RememberingMove,
    declare_passage,
)
from .passable import passable_command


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
    """Free distance to the left and right beside the robot (|x| < beside_m), m, to the
    supported points (``core.scan.supported_mask``): a stray return is no wall."""
    xy = points.xy[supported_mask(points)]
    beside = np.abs(xy[:, 0]) < beside_m
    left = xy[beside & (xy[:, 1] > 0), 1]
    right = -xy[beside & (xy[:, 1] < 0), 1]
    return (
        float(left.min()) if len(left) else math.inf,
        float(right.min()) if len(right) else math.inf,
    )


STEER_GAIN = 2.0  # 1/s: rad/s of turn per rad of bearing to the setpoint, when steering
# m: a dead end closes the corridor across its middle: the way-ahead check looks along the
# corridor's centre line this far either side (a jamb met off-centre lies outside it)
DEAD_END_BAND = 0.1

# Giving way (generated escape rooms 11 and 59 under moving_object: a box stepped across the
# corridor's end in front of PICO and waited there while PICO was in its way; PICO took it
# for a dead end, gave the exit up and got lost outside). A way ahead that closes in by a
# jump is something that stepped in, not a dead end: a wall across a corridor is seen from
# afar and comes nearer only as fast as the robot drives.
# m: the way ahead came this much nearer from one tick to the next than the robot drove ...
STEPPED_IN_M = 0.5
# s: ... this long or less before it closed: something stepped into the way
STEPPED_IN_RECENT_S = 4.0
# m: the robot backs off this far, out of the way of a box that waits for it (the fault's box
# pauses while PICO is within 0.5 m of it and in its path), ...
GIVE_WAY_M = 0.5
GIVE_WAY_SPEED = 0.2  # m/s, reversing
# s: ... and waits at most this long for the way ahead to clear, ...
GIVE_WAY_WAIT_S = 5.0
# m: ... clear meaning this much free along the centre line; then it follows on
GIVE_WAY_CLEAR_M = 1.0
GIVE_WAYS = 3  # times per corridor; a way closed after that is a dead end
# m: off its centre line with one wall beyond ``free_m``, the robot is still in the corridor
# while the two walls beside it lie as far apart as when both were within ``free_m`` (course
# rasters' walls are jagged by up to 4 px, 0.1 m; the space between a wall and a cabinet
# beside it is as wide only by chance). Generated escape room 47 under moving_object: a box
# crossing its 1.47 m corridor pushed PICO 0.5 m off the centre line; the corridor read as
# 1.6 m long, a dead end, and the exit was given up.
SAME_CORRIDOR_M = 0.15


class FollowCorridor(RememberingMove):
    """Follow the corridor centred and aligned with its walls until out of it.

    Out of the corridor means more than ``free_m`` free on both sides for ``out_ticks``
    ticks, after having been inside it (walls within ``free_m`` on both sides, all along,
    or off the centre line with the walls as far apart as then: ``SAME_CORRIDOR_M``)
    for at least ``min_length_m`` of driving; out after a shorter stretch, the way was a
    recess or the space between a wall and the clutter beside it: ``DEAD_END``, as when
    less than ``dead_end_m`` is free straight along the corridor for ``dead_end_s``.
    A way that closes in by a jump (``STEPPED_IN_M``) shortly before it closes is something
    that stepped in, a person or a box crossing, not a dead end: the robot gives way (backs
    off ``GIVE_WAY_M``, waits up to ``GIVE_WAY_WAIT_S`` for the way to clear) and follows on,
    at most ``GIVE_WAYS`` times. Stuck for ``StallMonitor``'s window: ``SETPOINT_BLOCKED``.
    While it runs it declares
    ``/passage`` (the safety layer keeps ``motion.PASSAGE_CLEARANCE`` from the corridor's
    walls; the corridor's own rule is equal distance left and right).

    Blackboard: ``/points`` (r), ``/odometry`` (r), ``/command_sent`` (r), ``/command`` (w),
    ``/failure`` (w), ``/passage`` (keys.Passage, w), ``/recent_points`` (r/w).
    """

    class Params(BehaviourParams):
        # 0.35 m: 6 cm off the axis at the mouth of a 0.5 m corridor is put right within its
        # first 0.3 m, before the jambs (a longer lookahead merges more slowly)
        lookahead_m: float = Field(default=0.35, gt=0, description="setpoint distance ahead, m")
        free_m: float = Field(
            default=1.0, gt=0, description="free space on both sides that ends the corridor, m"
        )
        out_ticks: int = Field(default=3, ge=1)
        min_length_m: float = Field(
            default=2.0,
            ge=0,
            description="driven inside before leaving counts as out (exit corridors are > 3 m), m",
        )
        dead_end_m: float = Field(
            default=0.25, ge=0, description="free straight ahead below this: a dead end, m"
        )
        dead_end_s: float = Field(default=1.0, ge=0, description="... for this long, s")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.PASSAGE, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        self.width: float | None = None
        self.inside = False
        self.out_count = 0
        self.travelled = 0.0  # m driven since the move began
        self.run_from: float | None = None  # travelled when walls closed in on both sides
        self.longest = 0.0  # m, the longest drive with walls on both sides all along
        self.walled_width: float | None = None  # m, left + right free when last walled in
        self.prev: tuple[float, float] | None = None
        self.closed_since: float | None = None
        self.last_ahead: tuple[float, float] | None = None  # (ahead, travelled) last tick
        self.jumped_at = -math.inf  # s: when the way ahead last came nearer by a jump
        self.give_ways = 0
        self.giving_way: str | None = None  # "back", then "wait"
        self.give_way_step: BackStep | None = None  # the step back, planned as it begins
        self.give_way_since = 0.0

    def _odometry_step(self) -> None:
        odom = self.odometry
        if odom is None:
            return
        if self.prev is not None:
            self.travelled += math.hypot(odom.x - self.prev[0], odom.y - self.prev[1])
        self.prev = (odom.x, odom.y)

    def _offset(self, view: CorridorView) -> float:
        """How far (m) the corridor's centre line lies to the robot's left."""
        if view.left is not None and view.right is not None:
            self.width = view.left + view.right
            offset = (view.left - view.right) / 2  # > 0: the centre is to the left
        elif self.width is not None and view.left is not None:
            offset = view.left - self.width / 2
        elif self.width is not None and view.right is not None:
            offset = self.width / 2 - view.right
        else:
            offset = 0.0
        return offset

    def _target(self, view: CorridorView, offset: float) -> Setpoint:
        c, s = math.cos(view.axis), math.sin(view.axis)
        la = self.params.lookahead_m
        return Setpoint(la * c - offset * s, la * s + offset * c, view.axis)

    @staticmethod
    def _free_along_centre(points: ScanPoints, view: CorridorView, offset: float) -> float:
        """How far ahead the corridor's centre line runs free (m, from abeam the robot)."""
        c, s = math.cos(view.axis), math.sin(view.axis)
        abeam = np.array([-offset * s, offset * c])
        return free_along(points, abeam, np.array([c, s]), DEAD_END_BAND) - ROBOT_RADIUS

    def update(self) -> Status:
        declare_passage(self.bb, self.now)
        memory = self.remember()
        self._odometry_step()
        points = self.points
        if self.giving_way is not None:
            return self._give_way(points, memory)
        left_free, right_free = side_clearance(points)
        free = self.params.free_m
        walled = left_free < free and right_free < free  # walls on both sides: in a corridor
        # or still in it off its centre line, one wall beyond free_m (a corridor wider than
        # free_m, the robot pushed aside by a box crossing it): as wide as when walled in
        wide = left_free + right_free
        aside = (
            self.run_from is not None
            and self.walled_width is not None
            and abs(wide - self.walled_width) <= SAME_CORRIDOR_M
        )
        if walled or aside:
            if walled:
                self.walled_width = wide
            if self.run_from is None:
                self.run_from = self.travelled
            self.longest = max(self.longest, self.travelled - self.run_from)
            self.inside = True
        else:
            self.run_from = None
        if self.inside and left_free > free and right_free > free:
            self.out_count += 1
            if self.out_count >= self.params.out_ticks:
                if self.longest < self.params.min_length_m:
                    return self.fail(
                        keys.FailureReason.DEAD_END,
                        f"the corridor ended after {self.longest:.1f} m: not the way out",
                    )
                self.halt()
                self.feedback_message = (
                    f"out of the corridor: {left_free:.1f} m / {right_free:.1f} m free"
                )
                return Status.SUCCESS
        else:
            self.out_count = 0

        view = corridor_view(fit_lines(points))
        offset = self._offset(view)
        ahead = self._free_along_centre(points, view, offset)
        self._note_jump(ahead)
        if ahead < self.params.dead_end_m:
            if self.closed_since is None:
                self.closed_since = self.now
            if self.now - self.closed_since >= self.params.dead_end_s:
                stepped_in = self.now - self.jumped_at <= STEPPED_IN_RECENT_S
                if stepped_in and self.inside and self.give_ways < GIVE_WAYS:
                    return self._start_giving_way(ahead, memory)
                return self.fail(
                    keys.FailureReason.DEAD_END, f"the way ahead is closed {ahead:.2f} m on"
                )
        else:
            self.closed_since = None
        target = self._target(view, offset)
        out = drive_to_setpoint(target, self.last_command, self.period())
        bearing = math.atan2(target.y, target.x)
        speed = math.hypot(out.command.vx, out.command.vy)
        steer = Command(speed, 0.0, max(-MAX_ROTATION, min(MAX_ROTATION, STEER_GAIN * bearing)))
        cmd = passable_command(out.command, points, (steer,), turn_toward=offset)
        if self.stalled(-self.travelled):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "no way forward in the corridor")
        self.command(cmd)
        sides = f"L {view.left:.2f}" if view.left is not None else "L -"
        sides += f" R {view.right:.2f}" if view.right is not None else " R -"
        self.feedback_message = (
            f"following the corridor ({sides}, axis {math.degrees(view.axis):+.0f} deg"
            + (", steering" if cmd is steer else "")
            + ")"
        )
        return Status.RUNNING

    def _note_jump(self, ahead: float) -> None:
        """Note when the way ahead comes nearer by more than the robot drove, by a jump."""
        if self.last_ahead is not None:
            before, at = self.last_ahead
            if ahead < before - (self.travelled - at) - STEPPED_IN_M:
                self.jumped_at = self.now
        self.last_ahead = (ahead, self.travelled)

    def _start_giving_way(self, ahead: float, memory: RecentPoints) -> Status:
        self.give_ways += 1
        self.giving_way = "back"
        odom = self.odometry
        self.give_way_step = (
            None
            if odom is None
            else BackStep.plan(memory, odom, GIVE_WAY_M, GIVE_WAY_SPEED, self.points)
        )
        self.stall.reset(self.now)
        self.halt()
        self.feedback_message = (
            f"giving way ({self.give_ways}/{GIVE_WAYS}): something stepped in {ahead:.2f} m on"
        )
        return Status.RUNNING

    def _give_way(self, points: ScanPoints, memory: RecentPoints) -> Status:
        """Step ``GIVE_WAY_M`` away (``motion.BackStep``, as ``BackOff``: straight back blind
        only where a remembered scan saw the way free, else aside in view; where neither is
        known free, no step), then stand until the way ahead is clear; then follow on."""
        odom = self.odometry
        step = self.give_way_step
        if odom is None or step is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        if self.giving_way == "back":
            remaining = step.remaining(odom) if step.way is not None else 0.0
            if remaining > POSITION_TOLERANCE and not self.stalled(remaining):
                self.command(step.command(odom, self.last_command, self.period(), memory))
                how = "backing off" if step.straight_back else f"stepping back to the {step.side}"
                self.feedback_message = f"giving way: {how}, {remaining:.2f} m to go"
                return Status.RUNNING
            self.giving_way, self.give_way_since = "wait", self.now
        self.halt()
        view = corridor_view(fit_lines(points))
        ahead = self._free_along_centre(points, view, self._offset(view))
        waited = self.now - self.give_way_since
        if ahead >= GIVE_WAY_CLEAR_M or waited > GIVE_WAY_WAIT_S:
            self.giving_way = None
            self.closed_since, self.last_ahead, self.jumped_at = None, None, -math.inf
            self.stall.reset(self.now)
            self.feedback_message = f"following on after giving way: {ahead:.2f} m free ahead"
            return Status.RUNNING
        self.feedback_message = f"giving way: waiting, {ahead:.2f} m free ahead"
        return Status.RUNNING
