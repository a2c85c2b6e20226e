"""Shared helpers for behaviour tests: a seeded blackboard, synthetic scans, ``tick_n``.

``Board`` is the test's stand-in for the IO layer (``pico_bt.runtime.sensing.SensorBridge``): it
writes the sensor snapshot, resets ``/command`` to STOP before each tick and copies the
command into ``/command_sent`` after it. ``tick_n`` ticks a behaviour (or a tree) on a fake
clock and, when asked, integrates the command kinematically into the fake odometry and
re-casts the scan from the new pose, so a move can be driven to its end without a simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    Command,
    FloatArray,
    LaserData,
    OdometryData,
)
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.sim.laser import cast_rays

BEAM_INCREMENT = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)  # rad
BEAM_ANGLES = PICO_ANGLE_MIN + BEAM_INCREMENT * np.arange(PICO_BEAMS)  # rad, robot frame
DT = 0.1  # s, the default tick period of the fake clock

Pose = tuple[float, float, float]


# --- synthetic scans ---------------------------------------------------------------------


def segments(*polylines: Sequence[tuple[float, float]]) -> FloatArray:
    """Polylines ``[(x, y), ...]`` as an ``(N, 4)`` segment array (world frame, m)."""
    rows = [(*line[k], *line[k + 1]) for line in polylines for k in range(len(line) - 1)]
    return np.asarray(rows, dtype=float).reshape(-1, 4)


def laser_from_ranges(ranges: FloatArray, timestamp: float = 0.0) -> LaserData:
    """PICO's 1000-beam scan from ranges; ``inf`` (no hit) becomes 0 (invalid), as in EMC."""
    r = np.asarray(ranges, dtype=float)
    r = np.where(np.isfinite(r), r, 0.0)
    return LaserData(
        PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, BEAM_INCREMENT, r, timestamp
    )


def covered_ahead(laser: LaserData) -> LaserData:
    """``laser`` with a hand in front of it: no return within 0.8 rad of ahead."""
    r = laser.ranges.copy()
    r[np.abs(BEAM_ANGLES) < 0.8] = 0.0
    return laser_from_ranges(r, laser.timestamp)


def laser_at(pose: Pose, walls: FloatArray, timestamp: float = 0.0) -> LaserData:
    """The scan seen from ``pose`` (world frame) among ``walls`` ``(N, 4)``."""
    x, y, yaw = pose
    ranges = cast_rays(np.array([x, y]), yaw + BEAM_ANGLES, walls, max_range=PICO_RANGE_MAX)
    return laser_from_ranges(ranges, timestamp)


def scan_at(pose: Pose, walls: FloatArray, timestamp: float = 0.0) -> ScanPoints:
    """Scan points (robot frame) seen from ``pose`` among ``walls``."""
    return scan_to_points(laser_at(pose, walls, timestamp))


def scan_of_ranges(ranges: FloatArray) -> ScanPoints:
    return scan_to_points(laser_from_ranges(ranges))


# --- the blackboard, as the IO layer writes it ---------------------------------------------


@dataclass
class Board:
    """The IO layer's side of the blackboard, with a fake clock and a fake odometry.

    ``odom_pose`` is the odometry pose (None: no odometry). ``walls`` (world frame = the
    odometry frame here), when given, are re-scanned from the pose before every tick.
    """

    time: float = 0.0
    odom_pose: Pose | None = (0.0, 0.0, 0.0)
    walls: FloatArray | None = None
    client: Any = field(init=False)

    def __post_init__(self) -> None:
        self.client = py_trees.blackboard.Client(name="test IO")
        for key in (
            keys.TIME,
            keys.POINTS,
            keys.ODOMETRY,
            keys.COMMAND_SENT,
            keys.COMMAND,
            keys.SPEECH,
            keys.PHASE,
            keys.FAILURE,
        ):
            self.client.register_key(key, access=Access.WRITE)
        self.client.set(keys.COMMAND_SENT, Command())
        self.client.set(keys.SPEECH, [])
        self.snapshot()

    # the snapshot ------------------------------------------------------------------------

    def snapshot(self) -> None:
        """Write time, odometry and (with ``walls``) the scan, and reset ``/command``."""
        self.client.set(keys.TIME, self.time)
        self.client.set(keys.ODOMETRY, self.odometry)
        if self.walls is not None:
            assert self.odom_pose is not None
            self.client.set(keys.POINTS, scan_at(self.odom_pose, self.walls, self.time))
        self.client.set(keys.COMMAND, Command())

    @property
    def odometry(self) -> OdometryData | None:
        if self.odom_pose is None:
            return None
        x, y, a = self.odom_pose
        return OdometryData(x, y, a, self.time)

    def set_points(self, points: ScanPoints) -> None:
        self.client.set(keys.POINTS, points)

    def set_sent(self, cmd: Command) -> None:
        self.client.set(keys.COMMAND_SENT, cmd)

    def set(self, key: str, value: Any) -> None:
        """Write any key (registered for writing on first use)."""
        if not self.client.is_registered(key, access=Access.WRITE):
            self.client.register_key(key, access=Access.WRITE)
        self.client.set(key, value)

    def get(self, key: str, default: Any = None) -> Any:
        return py_trees.blackboard.Blackboard.storage.get(key, default)

    @property
    def command(self) -> Command:
        cmd: Command = self.client.get(keys.COMMAND)
        return cmd

    # the world ---------------------------------------------------------------------------

    def integrate(self, cmd: Command, dt: float) -> None:
        """Move the odometry pose by ``cmd`` (robot frame) over ``dt`` (exact for a constant
        command when it does not rotate; midpoint heading otherwise)."""
        assert self.odom_pose is not None
        x, y, a = self.odom_pose
        mid = a + 0.5 * cmd.va * dt
        c, s = math.cos(mid), math.sin(mid)
        self.odom_pose = (
            x + (c * cmd.vx - s * cmd.vy) * dt,
            y + (s * cmd.vx + c * cmd.vy) * dt,
            wrap_angle(a + cmd.va * dt),
        )


@dataclass(frozen=True)
class Tick:
    """What one tick gave: status, feedback, the command written, and the pose before it."""

    status: Status
    feedback: str
    command: Command
    time: float
    pose: Pose | None


Tickable = py_trees.behaviour.Behaviour | py_trees.trees.BehaviourTree


def tick_once(node: Tickable) -> tuple[Status, str]:
    if isinstance(node, py_trees.trees.BehaviourTree):
        node.tick()
        return node.root.status, node.root.feedback_message
    node.tick_once()
    return node.status, node.feedback_message


def tick_n(
    node: Tickable,
    board: Board,
    n: int,
    *,
    dt: float = DT,
    move: bool = False,
    until: Callable[[Tick], bool] | None = None,
) -> list[Tick]:
    """Tick ``node`` up to ``n`` times, ``dt`` apart on the fake clock.

    Before each tick the board writes the snapshot (and resets ``/command``); after it the
    command goes to ``/command_sent`` and, with ``move``, is integrated into the odometry.
    Stops early after a tick that is not RUNNING, or when ``until(tick)`` holds.
    """
    out: list[Tick] = []
    for _ in range(n):
        board.snapshot()
        pose = board.odom_pose
        status, feedback = tick_once(node)
        cmd = board.command
        board.set_sent(cmd)
        tick = Tick(status, feedback, cmd, board.time, pose)
        out.append(tick)
        if move:
            board.integrate(cmd, dt)
        board.time += dt
        if status != Status.RUNNING or (until is not None and until(tick)):
            break
    return out


# --- scripted stubs ------------------------------------------------------------------------


class Scripted(py_trees.behaviour.Behaviour):
    """A leaf that returns the statuses it is given, one per tick (the last one repeats)."""

    def __init__(self, *statuses: Status, name: str = "scripted") -> None:
        super().__init__(name=name)
        self.script = list(statuses) or [Status.RUNNING]
        self.ticks = 0

    def update(self) -> Status:
        status = self.script[min(self.ticks, len(self.script) - 1)]
        self.ticks += 1
        self.feedback_message = f"scripted tick {self.ticks}: {status.value}"
        return status
