"""The IO layer between a ``RobotIO`` and the tree: data gathering and command sending.

Before each tick ``SensorBridge.before_tick`` reads whatever is new from the IO and writes
one snapshot to the blackboard (``pico_bt.core.keys``): the time, the last scan (kept, with
its age, when nothing new came), its valid points in the robot frame, odometry and control
effort; a scan older than the odometry (a late scan) comes moved into the robot's frame at
that odometry, so the points and the pose the tree builds on them are of one time, the
newest; after a tick whose command left late (compute time charged, ``tick_overrun``) or on
odometry gone stale, the odometry (and the scan with it) is carried on by the last command
to when this tick's command will leave. It also resets ``/command`` to STOP, so a tree that
commands nothing stops the base.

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

import math
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np
import py_trees
from py_trees.common import Access

from pico_bt.control import compiled
from pico_bt.control.velocity_filter import FilteredCommand, FilterParams, filter_command
from pico_bt.core import keys
from pico_bt.core.geometry import relative
from pico_bt.core.io import Command, ControlEffort, FloatArray, LaserData, OdometryData, RobotIO
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.perception.moving_view import STALE_SCAN_S, MovedInMemory, scan_stale
from pico_bt.trees import board

# s: with no scan for this long the robot is blind and stops (three missed 10 Hz scans; a
# 0.5 s command watchdog would stop the real base about then too): the same age at which a
# scan is no view for the behaviours (``moving_view.scan_stale``), one number for both
BLIND_AFTER_S = STALE_SCAN_S
# s: a scan and an odometry message this close in time count as simultaneous, and a lag this
# short as none: a robot's messages come a few ms apart, in either order (a simulator's at the
# same instant); a late scan or a slow tick (faults) is 0.1 s and more
SAME_TIME_S = 0.02
ODOMETRY_KEPT = 64  # odometry messages kept for moving late scans (6 s at 10 Hz)
# The laser sees -2..+2 rad: a side-step can sweep the disc into a corner behind it that the
# robot saw a moment ago (the moving-object sweeps found PICO repulsed from a box into one).
# The filter also judges the points seen near the robot that have since gone into the
# unseen rear (kept in the odometry frame while they stay unseen, within REAR_KEEP_M and for
# REAR_KEEP_S), those within REAR_REACH_M; not for a blind reverse, which asks to touch what
# is behind (parking).
REAR_KEEP_M = 1.0  # m: points this near are remembered when they leave the laser's view
REAR_KEEP_S = 30.0  # s: then forgotten (odometry drifts)
REAR_REACH_M = 0.6  # m from the centre: farther points cannot stop a step of one tick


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
            keys.MOVED_IN,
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
        self._rear = np.zeros((0, 3))  # remembered points: x, y (odometry frame, m), time seen
        self._moved = MovedInMemory()  # where something moved in lately (odometry frame)
        # s: the last tick's compute, from its snapshot to its command leaving, as the runner
        # charged it (0 without a compute model; a replay charges the same, where the IO's
        # clock would round it to the simulator's steps)
        self.compute_s = 0.0
        board.write(self.client, keys.COMMAND_SENT, self.sent)
        board.write(self.client, keys.SPEECH, [])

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
        seen_from = self._odometry_at_scan()
        if scan is not None and seen_from is not None:
            self._remember(seen_from, now)
            pose = (seen_from.x, seen_from.y, seen_from.a)
            self._moved.add(self.points, pose, self.points.timestamp, self._turn_rate())
        age = now - self.laser.timestamp if self.laser is not None else float("inf")
        self.age = age
        board.write(self.client, keys.TIME, now)
        board.write(self.client, keys.LASER, self.laser)
        board.write(self.client, keys.LASER_AGE, age)
        points, odometry = self._tree_view()
        board.write(self.client, keys.POINTS, points)
        board.write(self.client, keys.ODOMETRY, odometry)
        board.write(self.client, keys.EFFORT, self.effort)
        board.write(self.client, keys.COMMAND, Command())
        board.write(self.client, keys.SPEECH, [])
        board.write(self.client, keys.MOVED_IN, self._moved.places)
        return Snapshot(now, self.laser, age, scan is not None, self.odometry, self.effort)

    def _odometry_at_scan(self) -> OdometryData | None:
        """The odometry of the last scan's time: the newest, or for a scan older than it (a
        late scan) the pose between the two odometry messages around the scan's time,
        interpolated (a laser faster than the odometry, the Hokuyo's 36 Hz against 10 Hz,
        is a few ms older than a message that came up to 0.1 s after the one before it:
        the one before is not the scan's pose, and moving its points by the odometry since
        that one moved them by motion they had already seen)."""
        odom, laser = self.odometry, self.laser
        if odom is None or laser is None or odom.timestamp <= laser.timestamp + SAME_TIME_S:
            return odom
        t = laser.timestamp
        after = odom
        for o in reversed(self._odometry_history):
            if o.timestamp <= t:
                return _between(o, after, t)
            after = o
        return odom

    def _turn_rate(self) -> float:
        """rad/s: how fast the base turned between the two newest odometry messages."""
        if len(self._odometry_history) < 2:
            return 0.0
        a, b = self._odometry_history[-2], self._odometry_history[-1]
        dt = b.timestamp - a.timestamp
        return abs(math.remainder(b.a - a.a, 2.0 * math.pi)) / dt if dt > 0 else 0.0

    def _ahead(self, odom: OdometryData, now: float) -> OdometryData:
        """``odom`` carried on to when this tick's command will leave: by the last command
        sent (a constant body twist), over the odometry's age now plus the last tick's
        compute time. Both are nothing in a simulated run without faults and a few ms on a
        robot (under ``SAME_TIME_S``: ``odom`` as it is); under ``tick_overrun`` they are
        0.15-0.25 s, 0.1 m at 0.5 m/s, and a PICO steering on where it had been overshot each
        goal by that (circling its scan points, rooms unmeasured)."""
        lead = now - odom.timestamp + self.compute_s
        c = self.sent
        if lead <= SAME_TIME_S or not (c.vx or c.vy or c.va):
            return odom
        dx, dy, da = c.vx * lead, c.vy * lead, c.va * lead
        h = odom.a + 0.5 * da  # the translation turns with the base: its mean heading
        ch, sh = float(np.cos(h)), float(np.sin(h))
        return OdometryData(
            odom.x + ch * dx - sh * dy,
            odom.y + sh * dx + ch * dy,
            odom.a + da,
            odom.timestamp + lead,
        )

    def _tree_view(self) -> tuple[ScanPoints, OdometryData | None]:
        """The scan points and the odometry the tree sees, of one time: the newest odometry,
        and a scan older than it (a late scan) moved into the robot's frame at that odometry
        by the odometry between the two. The pose the localiser builds on it is then PICO's
        pose now, not the scan's: a moving PICO steering on a pose 0.1-0.15 s old overshot
        every final heading and circled its goal (under scan_latency:
        "blocked 0.07 m before the end of the route to the scan point", rooms unmeasured);
        the earlier fix, the odometry of the scan's time, kept scan and pose agreeing but
        the pose late."""
        odom, past = self.odometry, self._odometry_at_scan()
        if odom is None or past is None:
            return self.points, odom
        odom = self._ahead(odom, self.io.now())
        if past is odom:
            return self.points, odom
        return _moved(self.points, past, odom), odom

    def points_now(self) -> tuple[ScanPoints, float]:
        """The last scan's points in the robot's frame now, and how long ago (s) the newer of
        the scan and the odometry was taken: a scan older than the odometry is moved by the
        odometry between them (the odometry kept from about the scan's time)."""
        now = self.io.now()
        laser, odom = self.laser, self.odometry
        if laser is None:
            return self.points, 0.0
        past = self._odometry_at_scan()
        if odom is None or past is None or past is odom:
            return self.points, now - laser.timestamp
        return _moved(self.points, past, odom), now - odom.timestamp

    def _remember(self, seen_from: OdometryData, now: float) -> None:
        """Keep the remembered points that are still unseen and the new scan's near ones."""
        pose = (seen_from.x, seen_from.y, seen_from.a)
        fov = self.filter_params.fov_half_angle
        c, s = np.cos(pose[2]), np.sin(pose[2])
        rear = compiled.remember(
            self._rear, pose, c, s, now, REAR_KEEP_M, REAR_KEEP_S, fov, self.points.xy
        )
        if rear is None:  # a bearing on the field's edge: numpy's, to the last bit
            rear = remembered(self._rear, pose, now, fov, self.points.xy)
        self._rear = rear

    def rear_points(self) -> FloatArray:
        """The remembered points now in the laser's unseen rear within ``REAR_REACH_M``, in the
        robot's frame now (by the newest odometry), ``(M, 2)``."""
        odom = self.odometry
        if odom is None or len(self._rear) == 0:
            return np.zeros((0, 2))
        pose = (odom.x, odom.y, odom.a)
        fov = self.filter_params.fov_half_angle
        c, s = np.cos(pose[2]), np.sin(pose[2])
        local = compiled.rear_local(self._rear, pose, c, s, REAR_REACH_M, fov)
        return local if local is not None else rear_in_view(self._rear, pose, fov)

    def after_tick(self) -> Command:
        wanted = board.get(self.client, keys.COMMAND)
        if not isinstance(wanted, Command):
            wanted = Command()
        # blind: no new scan for a while when the tick began
        self.blind = self.laser is not None and scan_stale(self.age)
        if self.blind:
            wanted = Command(blind_reverse=wanted.blind_reverse)
        points, lag = self.points_now()
        if not wanted.blind_reverse and (wanted.vx or wanted.vy):
            points = with_points(points, self.rear_points())
        params = self.filter_params
        if lag > SAME_TIME_S and not self.blind:
            moved = lag * max(_speed(wanted), _speed(self.sent))
            params = replace(params, safety_distance=params.safety_distance + moved)
        filtered = filter_command(wanted, points, params)
        self.last_filtered = filtered
        self.io.send_base_reference(filtered.vx, filtered.vy, filtered.va)
        for text in board.get(self.client, keys.SPEECH) or []:
            self.io.speak(str(text))
        board.write(self.client, keys.SPEECH, [])
        self.sent = Command(filtered.vx, filtered.vy, filtered.va, wanted.blind_reverse)
        board.write(self.client, keys.COMMAND_SENT, self.sent)
        return self.sent


def _between(a: OdometryData, b: OdometryData, t: float) -> OdometryData:
    """The odometry pose at ``t`` between the messages ``a`` (at or before ``t``) and ``b``
    (after it), linear in position and in heading (the shorter way round)."""
    span = b.timestamp - a.timestamp
    if span <= 0.0 or t <= a.timestamp:
        return a
    f = min(1.0, (t - a.timestamp) / span)
    da = float(np.arctan2(np.sin(b.a - a.a), np.cos(b.a - a.a)))
    return OdometryData(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.a + f * da, t)


def _moved(points: ScanPoints, seen_from: OdometryData, now: OdometryData) -> ScanPoints:
    """``points`` seen from the odometry pose ``seen_from`` in the robot's frame at ``now``
    (a rotation shifts the beams' bearings, so ``angle_min`` with them)."""
    dx, dy, da = relative((seen_from.x, seen_from.y, seen_from.a), (now.x, now.y, now.a))
    c, s = np.cos(da), np.sin(da)
    rx, ry = points.xy[:, 0] - dx, points.xy[:, 1] - dy
    xy = _columns(c * rx + s * ry, -s * rx + c * ry)
    return replace(
        points,
        xy=xy,
        ranges=np.hypot(xy[:, 0], xy[:, 1]),
        angles=np.arctan2(xy[:, 1], xy[:, 0]),
        angle_min=points.angle_min - float(da),
    )


def _speed(c: Command) -> float:
    return float((c.vx * c.vx + c.vy * c.vy) ** 0.5)


def with_points(points: ScanPoints, extra: FloatArray) -> ScanPoints:
    """``points`` and ``extra`` (robot frame, m) as one set, the extra ones after the scan's in
    the order of their bearing (so that neighbours support each other, ``scan.supported_mask``)."""
    if len(extra) == 0:
        return points
    angles = np.arctan2(extra[:, 1], extra[:, 0])
    order = np.argsort(angles, kind="stable")
    extra, angles = extra[order], angles[order]
    return replace(
        points,
        xy=np.vstack([points.xy, extra]),
        ranges=np.concatenate([points.ranges, np.hypot(extra[:, 0], extra[:, 1])]),
        angles=np.concatenate([points.angles, angles]),
        index=np.concatenate([points.index, points.n_beams + np.arange(len(extra))]),
        n_beams=points.n_beams + len(extra),
    )


def _from_frame(pose: tuple[float, float, float], xy: FloatArray) -> FloatArray:
    """Points of the frame at ``pose`` in its parent frame."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return _columns(pose[0] + c * xy[:, 0] - s * xy[:, 1], pose[1] + s * xy[:, 0] + c * xy[:, 1])


def _to_frame(pose: tuple[float, float, float], xy: FloatArray) -> FloatArray:
    """Points of the parent frame in the frame at ``pose``."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    dx, dy = xy[:, 0] - pose[0], xy[:, 1] - pose[1]
    return _columns(c * dx + s * dy, -s * dx + c * dy)


def _columns(x: FloatArray, y: FloatArray) -> FloatArray:
    """``np.column_stack([x, y])`` for two float columns, without its per-call wrappers."""
    out = np.empty((len(x), 2))
    out[:, 0] = x
    out[:, 1] = y
    return out


# The numpy forms of the rear memory (``compiled`` computes them in one pass each, the same
# bits; these answer where a bearing lies too close to the field's edge for it to tell, and
# are what its tests compare against).
def remembered(
    old: FloatArray, pose: tuple[float, float, float], now: float, fov: float, xy: FloatArray
) -> FloatArray:
    """The remembered points ``old`` (x, y, time seen) still near, recent and unseen from
    ``pose`` (or at its field's edge and seen lately), then the points ``xy`` (seen from
    ``pose``, robot frame) within ``REAR_KEEP_M``."""
    if len(old):
        local = _to_frame(pose, old[:, :2])
        # near and recent, then unseen: the bearing only of those (the same points kept)
        near = np.hypot(local[:, 0], local[:, 1]) < REAR_KEEP_M
        near &= now - old[:, 2] < REAR_KEEP_S
        idx = near.nonzero()[0]
        local = local[idx]
        bearing = np.abs(np.arctan2(local[:, 1], local[:, 0]))
        unseen = bearing > fov
        # at the field's edge and seen lately: kept too (``compiled.REAR_EDGE_BAND``)
        unseen |= (now - old[idx, 2] < compiled.REAR_EDGE_KEEP_S) & (
            bearing > fov - compiled.REAR_EDGE_BAND
        )
        old = old[idx[unseen]]
    xy = xy[np.hypot(xy[:, 0], xy[:, 1]) < REAR_KEEP_M]
    new = _from_frame(pose, xy)
    rear = np.empty((len(old) + len(new), 3))  # (``vstack`` of the two, without its wrappers)
    rear[: len(old)] = old
    rear[len(old) :, 0:2] = new
    rear[len(old) :, 2] = now
    return rear


def rear_in_view(rear: FloatArray, pose: tuple[float, float, float], fov: float) -> FloatArray:
    """The remembered points within ``REAR_REACH_M`` of ``pose`` and beyond ``fov`` of its
    heading, in its frame."""
    local = _to_frame(pose, rear[:, :2])
    # the near ones, then of those the unseen (the bearing only of the near ones)
    local = local[np.hypot(local[:, 0], local[:, 1]) < REAR_REACH_M]
    unseen = np.abs(np.arctan2(local[:, 1], local[:, 0])) > fov
    return np.asarray(local[unseen])
