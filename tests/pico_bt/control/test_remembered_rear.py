"""The velocity filter and the rear memory together: the base never moves into what it saw
and has since lost from the laser's view (a course hospital, seed 12600: PICO side-drove its
flank into a thin obstacle it had seen edge-on at the field's edge, -124 deg at contact)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.control.velocity_filter import filter_command
from pico_bt.core.io import PICO_BEAMS, ROBOT_RADIUS, Command, LaserData, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.runtime.sensing import SensorBridge, with_points
from tests.scans import INCREMENT, ranges_of_walls

NOTHING = ScanPoints.empty(PICO_BEAMS)

# The remembered points (robot frame, m) the filter judged at tick 316 of that run, 0.1 s
# before contact: an edge-on obstacle at -120..-115 deg, its points 2-10 cm apart in range.
REMEMBERED_12600 = np.array(
    [
        [-0.113, -0.192],
        [-0.129, -0.234],
        [-0.157, -0.305],
        [-0.194, -0.400],
        [-0.202, -0.419],
        [-0.219, -0.462],
        [-0.244, -0.526],
    ]
)
SIDE_DRIVE_12600 = Command(-0.043, -0.484, -0.052)  # what the base was sent then


def test_an_edge_on_obstacle_remembered_in_the_rear_blocks_the_side_drive_into_it() -> None:
    out = filter_command(SIDE_DRIVE_12600, with_points(NOTHING, REMEMBERED_12600))
    assert out.blocked
    nearest = REMEMBERED_12600[0] / np.hypot(*REMEMBERED_12600[0])
    assert out.vx * nearest[0] + out.vy * nearest[1] <= 1e-9  # nothing toward it


def test_a_lone_remembered_point_is_no_obstacle() -> None:
    """A spurious return remembered behind stays what it was in its scan: unsupported."""
    lone = np.array([[-0.12, -0.22]])
    out = filter_command(SIDE_DRIVE_12600, with_points(NOTHING, lone))
    assert not out.blocked
    assert (out.vx, out.vy) == (SIDE_DRIVE_12600.vx, SIDE_DRIVE_12600.vy)


class _ScriptedIO:
    """A robot at ``pose`` that moves by whatever the bridge sends, 0.1 s a tick, its laser
    ray-cast (the simulator's caster, noiseless) against ``walls`` (world frame)."""

    def __init__(self, pose: tuple[float, float, float], walls: list) -> None:
        self.pose, self.walls, self.t = pose, walls, 0.0
        self.fresh = True

    def _robot_frame(self, xy: tuple[float, float]) -> tuple[float, float]:
        x, y, a = self.pose
        dx, dy = xy[0] - x, xy[1] - y
        return (math.cos(a) * dx + math.sin(a) * dy, -math.sin(a) * dx + math.cos(a) * dy)

    def read_laser_data(self) -> LaserData | None:
        if not self.fresh:
            return None
        local = [(self._robot_frame(p), self._robot_frame(q)) for p, q in self.walls]
        return LaserData(0.01, 10.0, -2.0, 2.0, INCREMENT, ranges_of_walls(local), self.t)

    def read_odometry_data(self) -> OdometryData | None:
        if not self.fresh:
            return None
        self.fresh = False
        return OdometryData(*self.pose, self.t)

    def read_control_effort(self) -> None:
        return None

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        x, y, a = self.pose
        dt = 0.1
        self.pose = (
            x + (math.cos(a) * vx - math.sin(a) * vy) * dt,
            y + (math.sin(a) * vx + math.cos(a) * vy) * dt,
            a + va * dt,
        )
        self.t = round(self.t + dt, 3)
        self.fresh = True

    def speak(self, text: str) -> None:
        pass

    def ok(self) -> bool:
        return True

    def now(self) -> float:
        return self.t


def _distance_to_segment(p: tuple[float, float], seg: tuple) -> float:
    a, b = np.asarray(seg[0], float), np.asarray(seg[1], float)
    q = np.asarray(p[:2], float)
    t = float(np.clip((q - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0))
    return float(np.hypot(*(q - a - t * (b - a))))


def test_side_driving_along_a_thin_obstacle_slanting_away_behind_never_touches_it() -> None:
    """The 12600 geometry: facing +y, side-driving right (+x) with a thin obstacle ahead of
    the right flank, slanting away at about -110 deg; it leaves the laser's view as PICO
    passes it. The bridge (rear memory and filter) must keep the disc off it."""
    plank = ((0.37, -0.11), (1.10, -0.45))
    io = _ScriptedIO((0.0, 0.0, math.radians(89.0)), [plank])
    bridge = SensorBridge(io)
    closest = math.inf
    for _ in range(25):
        bridge.before_tick()
        bridge.client.set("/command", Command(-0.03, -0.45, -0.05))
        bridge.after_tick()
        closest = min(closest, _distance_to_segment(io.pose[:2], plank))
    assert closest > ROBOT_RADIUS
