"""The IO layer between a ``RobotIO`` and the tree: data gathering and command sending.

Before each tick ``SensorBridge.before_tick`` reads whatever is new from the IO and writes
one snapshot to the blackboard (``pico_bt.core.keys``): the time, the last scan (kept, with its
age, when nothing new came), its valid points in the robot frame, odometry and control
effort. It also resets ``/command`` to STOP, so a tree that commands nothing stops the base.

After the tick ``after_tick`` takes the tree's ``/command``, passes it through the final
velocity filter (which no tree bug can bypass), sends it once, speaks what the tree queued
in ``/speech`` and records what was sent in ``/command_sent``.

The filter judges the last scan, so it allows for its age when the command leaves: the
robot may have moved ``age x speed`` since (late scans, a slow tick), which is added to the
clearance it keeps; when the tick began with a scan older than ``BLIND_AFTER_S`` (the laser has
gone silent) the base stops until a new one comes. Before the first scan nothing is judged
(there are no points to judge). A fresh scan (age 0, every tick of a 10 Hz tree on a 10 Hz laser)
leaves the filter as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import py_trees
from py_trees.common import Access

from pico_bt.control.velocity_filter import FilteredCommand, FilterParams, filter_command
from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData, RobotIO
from pico_bt.core.scan import ScanPoints, scan_to_points

# s: with no scan for this long the robot is blind and stops (three missed 10 Hz scans; a
# 0.5 s command watchdog would stop the real base about then too)
BLIND_AFTER_S = 0.35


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
        self.client.set(keys.COMMAND_SENT, self.sent)
        self.client.set(keys.SPEECH, [])

    def before_tick(self) -> Snapshot:
        now = self.io.now()
        scan = self.io.read_laser_data()
        if scan is not None:
            self.laser = scan
            self.points = scan_to_points(scan)
        odom = self.io.read_odometry_data()
        if odom is not None:
            self.odometry = odom
        effort = self.io.read_control_effort()
        if effort is not None:
            self.effort = effort
        age = now - self.laser.timestamp if self.laser is not None else float("inf")
        self.age = age
        self.client.set(keys.TIME, now)
        self.client.set(keys.LASER, self.laser)
        self.client.set(keys.LASER_AGE, age)
        self.client.set(keys.POINTS, self.points)
        self.client.set(keys.ODOMETRY, self.odometry)
        self.client.set(keys.EFFORT, self.effort)
        self.client.set(keys.COMMAND, Command())
        self.client.set(keys.SPEECH, [])
        return Snapshot(now, self.laser, age, scan is not None, self.odometry, self.effort)

    def after_tick(self) -> Command:
        wanted = self.client.get(keys.COMMAND)
        if not isinstance(wanted, Command):
            wanted = Command()
        # blind: no new scan for a while when the tick began; the age when the command leaves
        # (later than that when the tick's compute takes time) sets the extra clearance
        self.blind = self.laser is not None and self.age > BLIND_AFTER_S
        age = self.io.now() - self.laser.timestamp if self.laser is not None else 0.0
        if self.blind:
            wanted = Command(blind_reverse=wanted.blind_reverse)
        params = self.filter_params
        if age > 0.0 and not self.blind:
            moved = age * max(_speed(wanted), _speed(self.sent))
            params = replace(params, safety_distance=params.safety_distance + moved)
        filtered = filter_command(wanted, self.points, params)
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
