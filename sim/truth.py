"""Ground truth of a simulated run: true poses, contacts, clearance, distance driven.

The robot never sees this; scorers and tests do. Poses are recorded every physics step;
clearance is computed lazily, for all poses recorded since the last query at once
(one vectorised distance computation instead of one per step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import ROBOT_RADIUS, FloatArray

from .obstacles import Obstacles


@dataclass(frozen=True)
class Contact:
    """The robot began touching something (a pymunk collision *begin* event)."""

    time: float  # s
    x: float  # m, contact point, world frame
    y: float  # m
    label: str  # "wall", "object:<name>" or "parking_wall"
    segment: tuple[float, float, float, float] | None  # the touched segment, None for a circle
    parking: bool


class GroundTruth:
    """What really happened (world frame, SI units)."""

    def __init__(self, obstacles: Obstacles, radius: float = ROBOT_RADIUS) -> None:
        self._obstacles = obstacles
        self._radius = radius
        self._rows: list[tuple[float, float, float, float]] = []
        self._done = 0  # rows whose clearance is folded into the minima
        self._min_clearance = np.inf
        self._min_parking_clearance = np.inf
        self._distance = 0.0
        self.contacts: list[Contact] = []
        self.sealed_rooms: list[str] = []  # rooms a fault closed before PICO entered them

    # -- recording (by the world) -------------------------------------------------------
    def record_pose(self, t: float, x: float, y: float, yaw: float) -> None:
        self._rows.append((t, x, y, yaw))

    def record_contact(self, contact: Contact) -> None:
        self.contacts.append(contact)

    def geometry_changed(self) -> None:
        """Fold in the poses so far against the old geometry before it changes."""
        self._fold()

    # -- queries --------------------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        """True pose now: x, y (m), yaw (rad)."""
        _, x, y, yaw = self._rows[-1]
        return x, y, yaw

    @property
    def trajectory(self) -> FloatArray:
        """Every physics step's true pose, ``(T, 4)``: t, x, y, yaw."""
        return np.asarray(self._rows, dtype=float).reshape(-1, 4)

    @property
    def collision_contacts(self) -> list[Contact]:
        return [c for c in self.contacts if not c.parking]

    @property
    def parking_contacts(self) -> list[Contact]:
        return [c for c in self.contacts if c.parking]

    @property
    def collisions(self) -> int:
        """Contact begin events with anything but the parking wall."""
        return sum(1 for c in self.contacts if not c.parking)

    @property
    def min_clearance(self) -> float:
        """Smallest clearance of the robot disc over the run, parking wall excluded, m."""
        self._fold()
        return float(self._min_clearance)

    @property
    def min_parking_clearance(self) -> float:
        """Smallest clearance to the parking wall over the run (``inf`` if none), m."""
        self._fold()
        return float(self._min_parking_clearance)

    @property
    def clearance_now(self) -> float:
        """Clearance of the robot disc to the nearest obstacle but the parking wall, m."""
        _, x, y, _ = self._rows[-1]
        other, _ = self._obstacles.clearances(np.array([[x, y]]), self._radius)
        return float(other[0])

    @property
    def distance(self) -> float:
        """Path length driven, m."""
        self._fold()
        return self._distance

    def _fold(self) -> None:
        start = max(self._done - 1, 0)
        if len(self._rows) <= self._done:
            return
        block = np.asarray(self._rows[start:], dtype=float)
        new = block[self._done - start :, 1:3]
        other, parking = self._obstacles.clearances(new, self._radius)
        if len(other):
            self._min_clearance = min(self._min_clearance, float(other.min()))
            self._min_parking_clearance = min(self._min_parking_clearance, float(parking.min()))
        steps = np.diff(block[:, 1:3], axis=0)
        self._distance += float(np.hypot(steps[:, 0], steps[:, 1]).sum())
        self._done = len(self._rows)
