"""The IO layer between a ``RobotIO`` and the tree: data gathering and command sending.

Before each tick ``SensorBridge.before_tick`` reads whatever is new from the IO and writes
one snapshot to the blackboard (with a late scan, the odometry of the scan's time) (``pico_bt.core.keys``): the time, the last scan (kept, with its
age, when nothing new came), its valid points in the robot frame, odometry and control
effort. It also resets ``/command`` to STOP, so a tree that commands nothing stops the base.

After the tick ``after_tick`` takes the tree's ``/command``, passes it through the final
velocity filter (which no tree bug can bypass), sends it once, speaks what the tree queued
in ``/speech`` and records what was sent in ``/command_sent``.

The filter judges the last scan, so it allows for its age when the command leaves: a scan
older than the odometry (a late scan) is moved into the robot's frame now by the odometry
between the two, and for the time since the newest of them (a slow tick) the robot may have
moved ``lag x speed``, which is added to the clearance it keeps; when the tick began with a scan older than ``BLIND_AFTER_S`` (the laser has
gone silent) the base stops until a new one comes. Before the first scan nothing is judged
(there are no points to judge). A fresh scan (age 0, every tick of a 10 Hz tree on a 10 Hz laser)
leaves the filter as it was.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np
import py_trees
from py_trees.common import Access

from pico_bt.control.velocity_filter import FilteredCommand, FilterParams, filter_command
from pico_bt.core import keys
from pico_bt.core.geometry import relative
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData, RobotIO
from pico_bt.core.scan import ScanPoints, scan_to_points

# s: with no scan for this long the robot is blind and stops (three missed 10 Hz scans; a
# 0.5 s command watchdog would stop the real base about then too)
BLIND_AFTER_S = 0.35
ODOMETRY_KEPT = 64  # odometry messages kept for moving late scans (6 s at 10 Hz)


@dataclass
class Snapshot:
    """What the IO layer wrote before one tick (kept for logs and progress)."""

    time: float
    laser: LaserData | None
    laser_age: float
    new_laser: bool
    odometry: OdometryData | None
    effort: ControlEffort | None


@dataclass
class SensorBridge:
    """Writes one sensor snapshot before each tick and sends one command after it."""

    io: RobotIO
    filter_params: FilterParams = field(default_factory=FilterParams)

    def __post_init__(self) -> None:
        self.client = py_trees.blackboard.Client(name="IO")
        for key in (
            keys.TIME,
            keys.LASER,
            keys.LASER_AGE,
            keys.POINTS,
            keys.ODOMETRY,
            keys.EFFORT,
            keys.COMMAND_SENT,
            keys.COMMAND,
            keys.SPEECH,
        ):
            self.client.register_key(key, access=Access.WRITE)
        self.laser: LaserData | None = None
        self.points: ScanPoints = ScanPoints.empty()
        self.odometry: OdometryData | None = None
        self.effort: ControlEffort | None = None
        self.sent = Command()
        self.last_filtered: FilteredCommand | None = None
        self.blind = False  # the last command was stopped because the scan was too old
        self.age = 0.0  # s: age of the scan when the last tick began
        self._odometry_history: deque[OdometryData] = deque(maxlen=ODOMETRY_KEPT)
        self._polled_scan = False  # poll() read a scan the next snapshot has not reported
        self.client.set(keys.COMMAND_SENT, self.sent)
        self.client.set(keys.SPEECH, [])

    def poll(self) -> bool:
        """Read what is new from the IO without a tick (the next snapshot reports it as new);
        True once a scan and odometry have arrived."""
        scan = self.io.read_laser_data()
        if scan is not None:
            self.laser = scan
            self.points = scan_to_points(scan)
            self._polled_scan = True
        odom = self.io.read_odometry_data()
        if odom is not None:
            self.odometry = odom
            self._odometry_history.append(odom)
        effort = self.io.read_control_effort()
        if effort is not None:
            self.effort = effort
        return self.laser is not None and self.odometry is not None

    def before_tick(self) -> Snapshot:
        now = self.io.now()
        polled = self._polled_scan
        self._polled_scan = False
        scan = self.laser if polled else None
        self.poll()
        if self._polled_scan:
            scan = self.laser
        self._polled_scan = False
        age = now - self.laser.timestamp if self.laser is not None else float("inf")
        self.age = age
        self.client.set(keys.TIME, now)
        self.client.set(keys.LASER, self.laser)
        self.client.set(keys.LASER_AGE, age)
        self.client.set(keys.POINTS, self.points)
        self.client.set(keys.ODOMETRY, self._odometry_at_scan())
        self.client.set(keys.EFFORT, self.effort)
        self.client.set(keys.COMMAND, Command())
        self.client.set(keys.SPEECH, [])
        return Snapshot(now, self.laser, age, scan is not None, self.odometry, self.effort)

    def _odometry_at_scan(self) -> OdometryData | None:
        """The odometry the tree sees: the newest, or for a scan older than it (a late scan)
        the one from the scan's time, so the scan and the pose the tree reads agree (measured
        over 30 generated maps of the shorter bundled mission under scan_latency: 29 -> 30
        succeeded, min clearance +0.012 m, Wilcoxon p = 0.007)."""
        odom, laser = self.odometry, self.laser
        if odom is None or laser is None or odom.timestamp <= laser.timestamp:
            return odom
        past = next(
            (o for o in reversed(self._odometry_history) if o.timestamp <= laser.timestamp), None
        )
        return past if past is not None else odom

    def points_now(self) -> tuple[ScanPoints, float]:
        """The last scan's points in the robot's frame now, and how long ago (s) the newer of
        the scan and the odometry was taken: a scan older than the odometry is moved by the
        odometry between them (the odometry kept from about the scan's time)."""
        now = self.io.now()
        laser, odom = self.laser, self.odometry
        if laser is None:
            return self.points, 0.0
        if odom is None or odom.timestamp <= laser.timestamp:
            return self.points, now - laser.timestamp
        past = next(
            (o for o in reversed(self._odometry_history) if o.timestamp <= laser.timestamp), None
        )
        if past is None:
            return self.points, now - laser.timestamp
        dx, dy, da = relative((past.x, past.y, past.a), (odom.x, odom.y, odom.a))
        c, s = np.cos(da), np.sin(da)
        rx, ry = self.points.xy[:, 0] - dx, self.points.xy[:, 1] - dy
        xy = np.column_stack([c * rx + s * ry, -s * rx + c * ry])
        moved = replace(
            self.points,
            xy=xy,
            ranges=np.hypot(xy[:, 0], xy[:, 1]),
            angles=np.arctan2(xy[:, 1], xy[:, 0]),
        )
        return moved, now - odom.timestamp

    def after_tick(self) -> Command:
        wanted = self.client.get(keys.COMMAND)
        if not isinstance(wanted, Command):
            wanted = Command()
        # blind: no new scan for a while when the tick began
        self.blind = self.laser is not None and self.age > BLIND_AFTER_S
        if self.blind:
            wanted = Command(blind_reverse=wanted.blind_reverse)
        points, lag = self.points_now()
        params = self.filter_params
        if lag > 0.0 and not self.blind:
            moved = lag * max(_speed(wanted), _speed(self.sent))
            params = replace(params, safety_distance=params.safety_distance + moved)
        filtered = filter_command(wanted, points, params)
        self.last_filtered = filtered
        self.io.send_base_reference(filtered.vx, filtered.vy, filtered.va)
        for text in self.client.get(keys.SPEECH) or []:
            self.io.speak(str(text))
        self.client.set(keys.SPEECH, [])
        self.sent = Command(filtered.vx, filtered.vy, filtered.va, wanted.blind_reverse)
        self.client.set(keys.COMMAND_SENT, self.sent)
        return self.sent


def _speed(c: Command) -> float:
    return float((c.vx * c.vx + c.vy * c.vy) ** 0.5)
