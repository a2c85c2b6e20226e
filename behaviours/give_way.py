"""Giving way to something that moved in and stands in PICO's way.

A box crossing PICO's way (the ``moving_object`` fault, as a person would) waits while PICO
is within 0.5 m of it and in its way; a move that keeps pressing on towards it, repulsed by
the safety layer, never lets it go: both wait for the other (a generated hospital, seed 65,
under moving_object: PICO and a box 0.3 m apart in the hallway for 30 s, no progress, the
mission over). Where something moved in lately (``/moved_in``, the IO layer's) and still
stands (a return there now) within ``GIVE_WAY_NEAR_M`` ahead, the move gives way: it steps
``GIVE_WAY_BACK_M`` away, the reverse step every giving way and backing off takes
(``motion.BackStep``: straight back blind only where a scan it remembers saw the whole way
free, else a step aside in view, else none; it stops stepping at anything it sees beside or
behind it, ``GIVE_WAY_REAR_M``) and waits until nothing that moved in stands within
``GIVE_WAY_CLEAR_M``, at most ``GIVE_WAY_WAIT_S``; then it goes on. At most ``GIVE_WAYS``
times a move. (Backing straight back blind the way it came, a generated hospital, seed 5410,
under moving_object: PICO had come through a door at an angle and backed into its jamb.)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pico_bt.control.drive import POSITION_TOLERANCE
from pico_bt.core.geometry import to_parent
from pico_bt.core.io import ROBOT_RADIUS, Command, FloatArray, OdometryData
from pico_bt.core.scan import ScanPoints

from .motion import BackStep, RecentPoints
from .standing import moved_places

# m: a place where something moved in, within this of PICO's centre and ahead, is in its way
# (the box waits within 0.5 m clearance: its centre within ~1 m of PICO's)
GIVE_WAY_NEAR_M = 0.9
GIVE_WAY_AHEAD_RAD = 1.0  # rad: ahead means within this of PICO's heading
# m: a return this near a place where something moved in: it still stands there
STILL_THERE_M = 0.1
# places: this many standing in the way make something there (a box 1 m off: 60 and more)
GIVE_WAY_PLACES = 15
GIVE_WAY_BACK_M = 0.4  # m stepped away: 0.3 m clearance becomes 0.7
GIVE_WAY_SPEED = 0.2  # m/s reversing
GIVE_WAY_BACK_S = 3.0  # s: backing off ends after this at the latest
# m: ... or when a return beside or behind PICO (in view: the laser sees 115 deg each side)
# lies this near its footprint: backing blind, the way it came is not always the way behind
# (a generated hospital, seed 5130: PICO had turned before giving way, and backed to 0.02 m
# from a wall)
GIVE_WAY_REAR_M = 0.12
GIVE_WAY_CLEAR_M = 1.5  # m: waiting ends when nothing that moved in stands this near ...
GIVE_WAY_WAIT_S = 6.0  # s: ... or after this (a 2 m crossing at 0.3 m/s takes 6.7 s in all)
GIVE_WAYS = 3  # a move gives way at most this often


def standing_moved(places: FloatArray, points: FloatArray) -> FloatArray:
    """The ``places`` (K, 2) where something moved in that still hold a return of ``points``
    (N, 2), one frame."""
    p = np.asarray(places, dtype=float).reshape(-1, 2)
    q = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) == 0 or len(q) == 0:
        return np.zeros((0, 2))
    d = np.hypot(p[:, None, 0] - q[None, :, 0], p[:, None, 1] - q[None, :, 1]).min(axis=1)
    return p[d <= STILL_THERE_M]


@dataclass
class GiveWay:
    """A move's giving way (module docstring): ``step`` every tick before the move drives;
    a command while giving way, None while the move should drive on. It keeps the scans of
    the last seconds itself (``motion.RecentPoints``: what the step back may take)."""

    count: int = 0
    phase: str = ""  # "" | "back" | "wait"
    since: float = 0.0  # s: the phase began then
    back: BackStep | None = None  # the step away, planned as giving way begins
    message: str = ""
    memory: RecentPoints = field(default_factory=RecentPoints)

    def step(
        self,
        now: float,
        pose: tuple[float, float, float],
        odom: OdometryData | None,
        moved: FloatArray | None,
        scan: ScanPoints,
        last: Command,
        period: Callable[[], float],
    ) -> Command | None:
        """``pose`` global, ``odom`` the same instant in the odometry frame, ``moved`` the
        ``/moved_in`` places, ``scan`` the points (robot frame), ``last`` the command sent
        the tick before, ``period`` the control period (s; called only while stepping)."""
        if odom is not None:
            self.memory.add(scan, odom)
        points = scan.xy
        at = (odom.x, odom.y, odom.a) if odom is not None else None
        places = moved_places(moved, at, pose)
        standing = standing_moved(places, to_parent(pose, points)) if len(places) else places
        rel = standing - np.array(pose[0:2])
        dist = np.hypot(rel[:, 0], rel[:, 1])
        if self.phase == "":
            bearing = np.arctan2(rel[:, 1], rel[:, 0]) - pose[2]
            ahead = np.abs(np.remainder(bearing + math.pi, 2 * math.pi) - math.pi)
            in_way = (dist <= GIVE_WAY_NEAR_M) & (ahead <= GIVE_WAY_AHEAD_RAD)
            if self.count >= GIVE_WAYS or int(np.count_nonzero(in_way)) < GIVE_WAY_PLACES:
                return None
            self.count += 1
            self.phase, self.since = "back", now
            self.back = None
            if odom is not None:
                self.back = BackStep.plan(self.memory, odom, GIVE_WAY_BACK_M, GIVE_WAY_SPEED, scan)
        if self.phase == "back":
            step = self.back
            p = np.asarray(points, dtype=float).reshape(-1, 2)
            rear = p[p[:, 0] < 0.05]
            blocked = rear.size > 0 and float(np.hypot(rear[:, 0], rear[:, 1]).min()) < (
                ROBOT_RADIUS + GIVE_WAY_REAR_M
            )
            left = 0.0
            if step is not None and step.way is not None and odom is not None:
                left = step.remaining(odom)
            if left > POSITION_TOLERANCE and now - self.since < GIVE_WAY_BACK_S and not blocked:
                assert step is not None and odom is not None
                how = "backing off" if step.straight_back else f"stepping back {step.side}"
                self.message = f"giving way to something that moved in: {how}, {left:.2f} m to go"
                return step.command(odom, last, period(), self.memory)
            self.phase, self.since = "wait", now
        near = int(np.count_nonzero(dist <= GIVE_WAY_CLEAR_M))
        if near >= GIVE_WAY_PLACES and now - self.since < GIVE_WAY_WAIT_S:
            self.message = f"giving way: waiting for what moved in to pass ({near} places)"
            return Command()
        self.phase = ""
        return None
