"""Generic motions: turn by an angle, drive part of the way toward the furthest point, and
back off the way the robot came (a recovery).

Each move tracks its setpoint with odometry reset to zero where the move began
(``pico_bt.control.drive.pose_delta``), as the team's drive control did.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt
import py_trees
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import (
    MAX_ACCELERATION,
    POSITION_TOLERANCE,
    ROTATION_GAIN,
    TRANSLATION_GAIN,
    Setpoint,
    approach_speed,
    drive_to_setpoint,
    pose_delta,
    remaining_turn_command,
    to_local,
)
from pico_bt.control.velocity_filter import (
    MAX_PROJECTIONS,
    FilterParams,
    blocking_points,
)
from pico_bt.core import keys
from pico_bt.core.geometry import to_parent, wrap_angle
from pico_bt.core.io import ROBOT_RADIUS, Command, FloatArray, OdometryData
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.perception.furthest import furthest_points
from pico_bt.perception.openings import free_ahead
from pico_bt.perception.point_window import PointWindow

from .base import STALL_WINDOW_S, BehaviourParams, MovingBehaviour, StallMonitor

DEFAULT_PERIOD = 0.1  # s, assumed tick period before two ticks have been seen
STALL_TIME = STALL_WINDOW_S  # s without getting closer to the target: the move is blocked
# s: a gap this long between two ticks of a move means its branch was paused (the safety
# layer overruled it): the pause is left out of the stall window (the time before it still
# counts) and the control period is not stretched.
PAUSE_GAP = 0.35


RECENT_SCANS = 50  # scans kept by ``RecentPoints``: 5 s at 10 Hz (odometry drifts ~1 cm)
RECENT_STRIDE = 3  # every third point of each: 4 mm apart at 1 m, enough for obstacles


class RecentPoints:
    """The supported points of the last ``RECENT_SCANS`` scans, kept in the odometry frame
    and handed back in the robot's current frame: what was seen a moment ago beside or
    behind the robot (outside the laser's 229 degrees) is still an obstacle.

    ``around`` hands back every kept point (~16k); ``within`` only those near a place, for
    the queries that look no farther (the velocity filter's reach, the mouth point's disc,
    a detour's grid): the points are picked in the odometry frame, where they are kept, and
    only those are moved into the robot's frame, with the same values and in the same order
    as ``around``'s rows (``_to_robot``: per point, not a matrix product, whose rounding
    depends on where a row falls in the array)."""

    def __init__(self) -> None:
        # the kept points, oldest scan first, as contiguous x and y columns (issue 13: no
        # copy of every kept point per scan, and ``within`` reads two columns)
        self._window = PointWindow(RECENT_SCANS)
        self._stamp: float | None = None  # the newest kept scan's
        # each kept scan's odometry pose and the scan itself (its beams: ``seen_free``)
        self._views: list[tuple[tuple[float, float, float], ScanPoints]] = []
        self._stack: FloatArray | None = None  # the kept points as one array, oldest first

    def add(self, points: ScanPoints, odom: OdometryData) -> None:
        if len(points) == 0:
            return
        stamp = points.timestamp
        if self._views and self._stamp == stamp:
            return  # the same scan again (no new one this tick)
        xy = points.xy[supported_mask(points)][::RECENT_STRIDE]
        self._window.add(to_parent((odom.x, odom.y, odom.a), xy))
        self._stamp = stamp
        self._views.append(((odom.x, odom.y, odom.a), points))
        del self._views[:-RECENT_SCANS]
        self._stack = None

    def _kept(self) -> FloatArray:
        """Every kept point in the odometry frame, oldest scan first, ``(N, 2)``."""
        if self._stack is None:
            self._stack = self._window.stack()
        return self._stack

    def __len__(self) -> int:
        return len(self._window)

    def around(self, odom: OdometryData) -> FloatArray:
        """Every kept point in the robot frame at ``odom``, ``(N, 2)``."""
        if not self._views:
            return np.zeros((0, 2))
        return _to_robot(odom, self._kept())

    def within(self, odom: OdometryData, centre: FloatArray, radius: float) -> FloatArray:
        """The kept points within ``radius`` (m) of ``centre`` (odometry frame) in the robot
        frame at ``odom``: the rows of ``around(odom)`` that lie there, in its order, plus
        any up to ``WITHIN_SLACK`` beyond (a query then applies its own test to them, in
        the robot frame, and finds exactly what it would among all of ``around``'s)."""
        r = radius + WITHIN_SLACK
        near = self._window.nearer(float(centre[0]), float(centre[1]), r * r)
        xs, ys = self._window.columns()
        return _columns_to_robot(odom, xs[near], ys[near])

    def seen_free(self, odom: OdometryData, query: FloatArray) -> npt.NDArray[np.bool_]:
        """Which of ``query`` (robot frame at ``odom``, ``(N, 2)``) a kept scan saw free: a
        beam of it passed the place by ``SEEN_FREE_MARGIN`` before it returned (or did not
        return at all). A place outside every kept scan's cone is not known free."""
        return self.seen(odom, query)[0]

    def seen(
        self, odom: OdometryData, query: FloatArray
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """``(free, covered)`` for ``query`` (robot frame at ``odom``): seen free by a kept
        scan (``seen_free``), and within a kept scan's cone at all (free or not: what is
        covered and not free was seen taken, or hidden behind something nearer)."""
        free = np.zeros(len(query), dtype=bool)
        covered = np.zeros(len(query), dtype=bool)
        if len(query) == 0:
            return free, covered
        q = to_parent((odom.x, odom.y, odom.a), query)
        for (x, y, a), scan in self._views:
            if scan.n_beams == 0:
                continue
            d = q - (x, y)
            dist = np.hypot(d[:, 0], d[:, 1])
            bearing = (np.arctan2(d[:, 1], d[:, 0]) - a + math.pi) % (2.0 * math.pi) - math.pi
            beam = np.rint((bearing - scan.angle_min) / scan.angle_increment).astype(np.int64)
            inside = (beam >= 0) & (beam < scan.n_beams)
            ranges = np.full(scan.n_beams, np.inf)  # no return: nothing before the range
            ranges[scan.index] = scan.ranges
            covered |= inside
            free[inside] |= ranges[beam[inside]] >= dist[inside] + SEEN_FREE_MARGIN
        return free, covered


# m: a beam that returned at least this much beyond a place saw it free (range noise, the
# beam's width at a grazing wall)
SEEN_FREE_MARGIN = 0.05


def _to_robot(odom: OdometryData, pts: FloatArray) -> FloatArray:
    """Odometry-frame points ``(N, 2)`` in the robot frame at ``odom``, point by point
    (``geometry.to_child``'s transform without the matrix product: the same rounding for a
    point wherever it stands in ``pts``)."""
    return _columns_to_robot(odom, pts[:, 0], pts[:, 1])


def _columns_to_robot(odom: OdometryData, x: FloatArray, y: FloatArray) -> FloatArray:
    """``_to_robot`` of the points whose coordinates are ``x`` and ``y`` (odometry frame)."""
    c, s = math.cos(odom.a), math.sin(odom.a)
    dx, dy = x - odom.x, y - odom.y
    out = np.empty((len(dx), 2))
    np.add(dx * c, dy * s, out=out[:, 0])
    np.subtract(dy * c, dx * s, out=out[:, 1])
    return out


# m: ``RecentPoints.within`` also hands back points this far beyond the radius asked for:
# a distance measured in the odometry frame and the same one in the robot frame differ by
# rounding only (~1e-14 m at 10 m), so no point a query would count is left out.
WITHIN_SLACK = 1e-6


FILTER = FilterParams()  # the velocity filter's parameters, as the IO layer applies them


def clear_of(cmd: Command, obstacles: FloatArray, params: FilterParams = FILTER) -> Command:
    """``cmd`` without the part of its translation toward ``obstacles`` (robot frame points,
    ``(N, 2)``) in the disc's swept band within the filter's reach: the velocity filter's
    rule, applied to points the laser no longer sees (``RecentPoints``: beside and behind
    the robot, where a sideways move near the edge of the seen cone sweeps)."""
    if len(obstacles) == 0 or (cmd.vx == 0.0 and cmd.vy == 0.0):
        return cmd
    reach = params.robot_radius + params.safety_distance
    near = obstacles[np.hypot(obstacles[:, 0], obstacles[:, 1]) < reach]
    return _clear_of_near(cmd, near, params)


def clear_of_remembered(
    cmd: Command, memory: RecentPoints, odom: OdometryData, params: FilterParams = FILTER
) -> Command:
    """``clear_of(cmd, memory.around(odom), params)``, moving only the remembered points
    within the filter's reach into the robot's frame (``RecentPoints.within``)."""
    if len(memory) == 0 or (cmd.vx == 0.0 and cmd.vy == 0.0):
        return cmd
    reach = params.robot_radius + params.safety_distance
    near = memory.within(odom, np.array([odom.x, odom.y]), reach)
    near = near[np.hypot(near[:, 0], near[:, 1]) < reach]
    return _clear_of_near(cmd, near, params)


def _clear_of_near(cmd: Command, near: FloatArray, params: FilterParams) -> Command:
    """``clear_of``'s projections, given the obstacle points within the filter's reach."""
    v = np.array([cmd.vx, cmd.vy], dtype=float)
    for _ in range(MAX_PROJECTIONS):
        ahead = near[blocking_points(near, v, params)]
        if len(ahead) == 0:
            break
        normals = ahead / np.hypot(ahead[:, 0], ahead[:, 1])[:, None]
        toward = normals @ v
        k = int(np.argmax(toward))
        if toward[k] <= 0.0:
            break
        v = v - toward[k] * normals[k]
    else:
        v = np.zeros(2)
    if float(np.hypot(*v)) < 1e-6:
        v = np.zeros(2)
    return Command(float(v[0]) + 0.0, float(v[1]) + 0.0, cmd.va, cmd.blind_reverse)


# m beyond the footprint: the clearance the safety layer keeps while a move passes a narrow
# opening (``/passage``): a corridor 0.5 m wide leaves 0.05 m beside the disc.
PASSAGE_CLEARANCE = 0.03
# s: how long a declared passage holds without renewal: long enough to carry it from one move
# to the next (a tick or two), short enough to lapse when the robot does something else.
PASSAGE_HOLD = 0.5


def declare_passage(bb: Any, now: float) -> None:
    """Renew ``/passage`` (``keys.Passage``): the robot is passing a narrow opening."""
    bb.set(keys.PASSAGE, keys.Passage(PASSAGE_CLEARANCE, now + PASSAGE_HOLD))


class TimedMove(MovingBehaviour):
    """A move with a period estimate and stall detection on the IO clock (``StallMonitor``).

    Blackboard (besides ``MovingBehaviour``'s): ``/failure`` (FailureReason, w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self._last_time: float | None = None
        self._ticked_at: float | None = None
        self.stall = StallMonitor()

    def initialise(self) -> None:
        self._last_time = None
        self.stall.reset(self.now)

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """``PicoBehaviour.tick``, with the stall window counting only the move's own ticks:
        after a pause (the branch was not ticked for more than ``PAUSE_GAP``: the safety
        layer overruled it) the window is moved on by the pause less one ordinary period.
        The time without progress before the pause still counts, so a move that takes turns
        with the safety layer fails after ``STALL_TIME`` s of its own ticks without progress
        (not never, as when each pause restarted the window)."""
        now = self.now
        if self.status == Status.RUNNING and self._ticked_at is not None:
            gap = now - self._ticked_at
            if gap > PAUSE_GAP:
                self.stall.since += gap - DEFAULT_PERIOD
        self._ticked_at = now
        yield from super().tick()

    def period(self) -> float:
        """Seconds since this move's last tick (``DEFAULT_PERIOD`` on its first); after a
        pause (more than ``PAUSE_GAP``) ``DEFAULT_PERIOD``: the control period is not
        stretched over the pause (the stall window leaves it out, see ``tick``)."""
        now = self.now
        dt = DEFAULT_PERIOD if self._last_time is None else now - self._last_time
        self._last_time = now
        if dt > PAUSE_GAP:
            return DEFAULT_PERIOD
        return dt if dt > 1e-6 else DEFAULT_PERIOD

    @property
    def _best_time(self) -> float:
        """When the move last made progress (s); moves that resume after a pause set it."""
        return self.stall.since

    @_best_time.setter
    def _best_time(self, now: float) -> None:
        self.stall.since = now

    def stalled(self, remaining: float) -> bool:
        """True when ``remaining`` has not shrunk by ``base.STALL_PROGRESS`` for STALL_TIME s."""
        return self.stall.stalled(self.now, remaining)

    def fail(self, reason: keys.FailureReason, message: str) -> Status:
        self.halt()
        self.bb.set(keys.FAILURE, reason)
        self.feedback_message = message
        return Status.FAILURE


RECENT_POINTS_KEY = "/recent_points"


class RememberingMove(TimedMove):
    """A move that keeps what it sees: each tick it adds the scan to the shared memory
    ``/recent_points`` (``RecentPoints``, odometry frame), so it and the moves after it know
    what lies beside and behind the robot, where the laser does not look.

    Blackboard (besides ``TimedMove``'s): ``/recent_points`` (RecentPoints, r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(RECENT_POINTS_KEY, access=Access.WRITE)

    def remember(self) -> RecentPoints:
        """The shared memory, with this tick's scan added (made on first use)."""
        memory: RecentPoints | None = self._read(RECENT_POINTS_KEY)
        if memory is None:
            memory = RecentPoints()
            self.bb.set(RECENT_POINTS_KEY, memory)
        odom = self.odometry
        if odom is not None:
            memory.add(self.points, odom)
        return memory


class TurnBy(RememberingMove):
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
        self.remember()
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


SEARCH_TRAIL_KEY = "/search_trail"
# m: the clearance a search step keeps from what is ahead of it when it ends, the team's 0.15 m
STEP_CLEARANCE = 0.15
STEP_BAND = 0.22  # m, half the swept band a step's way is checked in (the disc and noise)


class DriveTowardFurthestPoint(RememberingMove):
    """Drive a fraction of the way toward the furthest point of the scan, facing it.

    The step ends ``STEP_CLEARANCE`` before what lies in its way (``free_ahead``), and does
    not go back: among the furthest points of the scan's sectors (farthest first) it takes
    the first whose step ends at least ``revisit_m`` from every place a search step started
    (``/search_trail``), else the farthest (nothing new is in reach). Steps shorter than
    ``min_step_m`` are not taken.

    Blackboard: ``/points`` (ScanPoints, r), ``/odometry`` (r), ``/command_sent`` (r),
    ``/search_trail`` (tuple of (x, y), odometry frame, r/w), ``/command`` (w),
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        fraction: float = Field(default=0.25, gt=0, le=1)
        max_step_m: float = Field(default=2.0, gt=0, description="longest step, m")
        min_step_m: float = Field(default=0.3, ge=0, description="shortest step worth taking, m")
        revisit_m: float = Field(
            default=0.8, ge=0, description="a step ending this near an earlier one goes back, m"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(SEARCH_TRAIL_KEY, access=Access.WRITE)

    def _choose(self, start: OdometryData) -> tuple[Setpoint | None, bool]:
        """The step (move frame) and whether it goes somewhere new."""
        points = self.points
        trail: tuple[tuple[float, float], ...] = self._read(SEARCH_TRAIL_KEY) or ()
        fallback: Setpoint | None = None
        for fp in furthest_points(points):
            free = free_ahead(points, fp.bearing, STEP_BAND) - STEP_CLEARANCE
            step = min(self.params.fraction * fp.distance, self.params.max_step_m, free)
            if step < self.params.min_step_m:
                continue
            target = Setpoint(step * math.cos(fp.bearing), step * math.sin(fp.bearing), fp.bearing)
            heading = start.a + fp.bearing
            end = (start.x + step * math.cos(heading), start.y + step * math.sin(heading))
            if all(math.dist(end, t) >= self.params.revisit_m for t in trail):
                return target, True
            if fallback is None:
                fallback = target
        return fallback, False

    def initialise(self) -> None:
        super().initialise()
        self.start: OdometryData | None = self.odometry
        self.target: Setpoint | None = None
        self.new = False
        if self.start is not None:
            self.target, self.new = self._choose(self.start)
            trail = self._read(SEARCH_TRAIL_KEY) or ()
            self.bb.set(SEARCH_TRAIL_KEY, (*trail, (self.start.x, self.start.y)))

    def update(self) -> Status:
        self.remember()
        if self.start is None or self.odometry is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        if self.target is None:
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "no furthest point in the scan")
        local = to_local(self.target, pose_delta(self.start, self.odometry))
        out = drive_to_setpoint(local, self.last_command, self.period())
        if out.reached:
            self.halt()
            self.feedback_message = "reached the step toward the furthest point" + (
                "" if self.new else " (back where the search has been)"
            )
            return Status.SUCCESS
        if self.stalled(out.distance + abs(out.heading_error) * 0.1):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED, "blocked on the way to the furthest point"
            )
        self.command(out.command)
        self.feedback_message = f"toward the furthest point: {out.distance:.2f} m to go"
        return Status.RUNNING


# m: the band a step's way is checked in is this much narrower than the disc on either side
# (a wall the robot passes at the safety distance is not in its way; range noise)
WAY_INSET = 0.02
WAY_SAMPLE = 0.04  # m, spacing of the places checked along and across a step's way
# deg, the seen directions BackOff may step in when the way straight back is not known free:
# the most backward first (the laser's edge, within the velocity filter's seen cone), down to
# a step half sideways-forward (still away from what stopped the move ahead)
SIDE_BEARINGS_DEG = (100.0, 90.0, 80.0, 70.0, 60.0)


def step_way(direction: FloatArray, length: float, radius: float = ROBOT_RADIUS) -> FloatArray:
    """The places (robot frame, ``(N, 2)``) a disc of ``radius`` sweeps on a straight step of
    ``length`` m along the unit ``direction``, beyond where it stands now, ``WAY_INSET``
    narrower on each side, every ``WAY_SAMPLE`` m."""
    half = radius - WAY_INSET
    along = np.arange(0.0, length + half + 1e-9, WAY_SAMPLE)
    across = np.linspace(-half, half, max(int(round(2.0 * half / WAY_SAMPLE)) + 1, 2))
    t, n = (g.ravel() for g in np.meshgrid(along, across))
    u = np.asarray(direction, dtype=float)
    p = np.column_stack([t * u[0] - n * u[1], t * u[1] + n * u[0]])
    s = np.clip(t, 0.0, length)  # nearest point of the centre's path
    in_sweep = np.hypot(t - s, n) <= half
    return p[in_sweep & (np.hypot(p[:, 0], p[:, 1]) > radius)]


class BackStep:
    """One step of ``length`` m away from what lies ahead, from the pose ``start``: the one
    reverse step ``BackOff`` and ``corridor.FollowCorridor``'s giving way both take.

    The laser never sees behind the robot: it reverses straight back blind
    (``Command.blind_reverse``), holding its heading (odometry drifts most in turns), only
    where a scan it remembers (``RecentPoints.seen_free``) saw the whole way free, and even
    then never toward what was seen there (``clear_of``). Where the way back is not known
    free (not seen for the memory's 5 s, or something remembered in it: a jamb, a block the
    robot turned its back on), it steps the same distance in the most backward seen
    direction (``SIDE_BEARINGS_DEG``, left or right) whose way no kept scan saw taken (its
    leading part lies in the laser's cone, which watches it; of its trailing flank, beside
    the disc and outside the cone, only what was seen counts), heading held; where none is,
    ``way`` is None: there is no step to take (``plan``)."""

    def __init__(
        self, start: OdometryData, length: float, speed: float, way: FloatArray | None
    ) -> None:
        self.start = start
        self.length = length  # m
        self.speed = speed  # m/s, reversing straight back
        # the unit step direction in the start's frame: (-1, 0) straight back; None: nowhere
        self.way = way

    @staticmethod
    def plan(
        memory: RecentPoints, start: OdometryData, length: float, speed: float, points: ScanPoints
    ) -> BackStep:
        """The step from ``start``: straight back if seen free, else the side way (of two,
        the one farther from the nearest point of ``points``), else none."""
        back = np.array([-1.0, 0.0])
        if memory.seen_free(start, step_way(back, length)).all():
            return BackStep(start, length, speed, back)
        for deg in SIDE_BEARINGS_DEG:
            ways = []
            for sign in (1.0, -1.0):
                b = math.radians(sign * deg)
                u = np.array([math.cos(b), math.sin(b)])
                free, covered = memory.seen(start, step_way(u, length))
                if (free | ~covered).all():
                    ways.append(u)
            if ways:
                way = ways[0] if len(ways) == 1 else _roomier(ways, points)
                return BackStep(start, length, speed, way)
        return BackStep(start, length, speed, None)

    @property
    def straight_back(self) -> bool:
        return self.way is not None and float(self.way[0]) == -1.0 and float(self.way[1]) == 0.0

    @property
    def side(self) -> str:
        """The side stepped to: "left", "right" ("" straight back or nowhere)."""
        if self.way is None or self.straight_back:
            return ""
        return "left" if self.way[1] > 0 else "right"

    def remaining(self, odom: OdometryData) -> float:
        """Metres left of the step at ``odom``."""
        if self.straight_back:
            return reverse_remaining(self.start, odom, self.length)
        assert self.way is not None
        local = to_local(self._target(), pose_delta(self.start, odom))
        return math.hypot(local.x, local.y)

    def _target(self) -> Setpoint:
        assert self.way is not None
        return Setpoint(self.length * float(self.way[0]), self.length * float(self.way[1]), 0.0)

    def command(
        self, odom: OdometryData, last: Command, dt: float, memory: RecentPoints
    ) -> Command:
        """One tick of the step at ``odom`` (``last``: the command sent the tick before)."""
        remaining = self.remaining(odom)
        if self.straight_back:
            return reverse_command(self.start, odom, remaining, self.speed, last, dt, memory)
        local = to_local(self._target(), pose_delta(self.start, odom))
        out = drive_to_setpoint(local, last, dt)
        return clear_of_remembered(out.command, memory, odom)


def _roomier(ways: list[FloatArray], points: ScanPoints) -> FloatArray:
    """Of two step directions, the one pointing farther from the nearest scan point."""
    xy = points.xy
    if len(xy) == 0:
        return ways[0]
    near = xy[int(np.argmin(np.hypot(xy[:, 0], xy[:, 1])))]
    return ways[0] if float(ways[0] @ near) <= float(ways[1] @ near) else ways[1]


class BackOff(RememberingMove):
    """Back off by ``distance_m``: out of a dead end, or away from a corridor's mouth it could
    not pass, before trying again: the ``BackStep`` (straight back blind only where a
    remembered scan saw the way free, else a step aside in view). Where no way is known
    free it fails at once (``SETPOINT_BLOCKED``); so too when it stops moving. Backing out
    of a narrow opening (``passage``), it declares the passage as the moves that went in did.

    Blackboard: ``/odometry`` (r), ``/points`` (r), ``/command_sent`` (r), ``/command`` (w),
    ``/failure`` (w), ``/passage`` (keys.Passage, w, with ``passage``),
    ``/recent_points`` (RecentPoints, r/w).
    """

    class Params(BehaviourParams):
        distance_m: float = Field(default=0.4, gt=0, le=1.0, description="how far back, m")
        speed: float = Field(default=0.2, gt=0, le=0.5, description="reversing speed, m/s")
        passage: bool = Field(
            default=False,
            description="backing out of a narrow opening: declare the passage (/passage)",
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.PASSAGE, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        start = self.odometry
        self.step: BackStep | None = None
        if start is None:
            return
        memory = self.remember()
        self.step = BackStep.plan(
            memory, start, self.params.distance_m, self.params.speed, self.points
        )

    def update(self) -> Status:
        memory = self.remember()
        odom = self.odometry
        step = self.step
        if step is None or odom is None:
            return self.fail(keys.FailureReason.NO_SENSOR_DATA, "no odometry")
        if step.way is None:
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "no way back or aside known free")
        if self.params.passage:
            declare_passage(self.bb, self.now)
        remaining = step.remaining(odom)
        done = self.params.distance_m - remaining
        if remaining <= POSITION_TOLERANCE:
            self.halt()
            self.feedback_message = (
                f"backed off {done:.2f} m"
                if step.straight_back
                else f"stepped {done:.2f} m back to the {step.side}"
                " (the way straight back not known free)"
            )
            return Status.SUCCESS
        if self.stalled(remaining):
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                "cannot back off" if step.straight_back else "cannot step aside",
            )
        self.command(step.command(odom, self.last_command, self.period(), memory))
        self.feedback_message = (
            f"backing off: {remaining:.2f} m to go"
            if step.straight_back
            else f"stepping back to the {step.side}: {remaining:.2f} m to go"
        )
        return Status.RUNNING


def reverse_remaining(start: OdometryData, odom: OdometryData, distance_m: float) -> float:
    """Metres left to reverse of ``distance_m`` straight back from ``start``."""
    return distance_m + pose_delta(start, odom).x  # moved.x < 0 going back


def reverse_command(
    start: OdometryData,
    odom: OdometryData,
    remaining: float,
    speed: float,
    last: Command,
    dt: float,
    memory: RecentPoints,
) -> Command:
    """One tick of reversing blind straight back from ``start`` (``BackOff``): gently
    accelerated up to ``speed``, holding the heading and the line (the drift sideways and in
    yaw since ``start`` steered out), clear of what was seen there (``/recent_points``)."""
    moved = pose_delta(start, odom)
    v = approach_speed(remaining, TRANSLATION_GAIN, MAX_ACCELERATION, dt, speed)
    vx = max(-v, last.vx - MAX_ACCELERATION * dt)  # accelerate backward gently
    cmd = Command(vx, -moved.y * TRANSLATION_GAIN, -moved.yaw * ROTATION_GAIN, blind_reverse=True)
    return clear_of_remembered(cmd, memory, odom)
