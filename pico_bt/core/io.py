"""The robot IO contract, mirroring the EMC framework's ``emc::IO``.

The messages carry the fields of the EMC framework (``emc/data.h``):

* ``LaserData``: ``range_min``, ``range_max``, ``angle_min``, ``angle_max``,
  ``angle_increment``, ``ranges`` and ``timestamp``. Beam 0 is on the right
  (``angle_min``), angles increase counter-clockwise. A reading outside
  ``[range_min, range_max)`` is invalid: the EMC simulator reports 0 for "no hit", a Hokuyo
  (the real PICO's laser) reports range_max for "no return". The beam count and spacing are
  the message's: 1000 over +-2 rad in the EMC framework, 1081 over +-2.356 on the Hokuyo.
* ``OdometryData``: absolute pose ``x``, ``y``, ``a`` in the odometry frame and ``timestamp``.
* ``ControlEffort``: motor-current proxy per axis ``x``, ``y``, ``th`` and ``timestamp``.

``RobotIO`` is what the executive talks to: the simulator is one implementation and a
real-robot bridge would be another. Like ``emc::IO::readLaserData`` the ``read_*`` methods
return a message only when a *new* one arrived since the last call, else ``None``.
Time is the IO's: ``now()`` is its clock (simulated or real) and ``sleep(dt)`` waits for
the next control period (the simulator advances its physics instead of sleeping), as
``emc::Rate::sleep`` did.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

# PICO's laser as the EMC framework exposes it (the simulator's default; real messages carry
# their own geometry, which every consumer reads from the message).
PICO_BEAMS = 1000
PICO_ANGLE_MIN = -2.0  # rad, beam 0 (right)
PICO_ANGLE_MAX = 2.0  # rad, last beam (left)
PICO_RANGE_MIN = 0.01  # m
PICO_RANGE_MAX = 10.0  # m

# PICO's base limits (enforced on the robot, per component).
MAX_TRANSLATION = 0.5  # m/s
MAX_ROTATION = 1.2  # rad/s
ROBOT_RADIUS = 0.2  # m, footprint modelled as a disc


@dataclass(frozen=True, eq=False)
class LaserData:
    """One laser scan (fields of ``emc::LaserData``)."""

    range_min: float
    range_max: float
    angle_min: float
    angle_max: float
    angle_increment: float
    ranges: FloatArray
    timestamp: float

    @property
    def angles(self) -> FloatArray:
        """Beam angles in the robot frame, rad."""
        return np.asarray(
            self.angle_min + self.angle_increment * np.arange(len(self.ranges)), dtype=np.float64
        )

    @property
    def valid(self) -> npt.NDArray[np.bool_]:
        """Mask of beams whose range lies within ``[range_min, range_max)`` (a reading at
        range_max is a Hokuyo's "no return")."""
        r = self.ranges
        return (r >= self.range_min) & (r < self.range_max)


@dataclass(frozen=True)
class OdometryData:
    """Absolute odometry pose (fields of ``emc::OdometryData``): m, m, rad, s."""

    x: float
    y: float
    a: float
    timestamp: float


@dataclass(frozen=True)
class ControlEffort:
    """Motor-effort proxy per axis (fields of ``emc::ControlEffort``), dimensionless, s."""

    x: float
    y: float
    th: float
    timestamp: float

    @property
    def magnitude(self) -> float:
        return float(np.hypot(self.x, self.y))


@dataclass(frozen=True)
class Command:
    """A base velocity reference in the robot frame: m/s, m/s, rad/s.

    ``blind_reverse`` is the explicit request to drive backwards into the laser's unseen
    rear (parking); without it the velocity filter refuses backward motion.
    """

    vx: float = 0.0
    vy: float = 0.0
    va: float = 0.0
    blind_reverse: bool = False

    @property
    def is_stop(self) -> bool:
        return self.vx == 0.0 and self.vy == 0.0 and self.va == 0.0


STOP = Command()


@runtime_checkable
class RobotIO(Protocol):
    """What the executive needs of a robot: ``emc::IO`` plus its clock."""

    def read_laser_data(self) -> LaserData | None:
        """The newest scan if one arrived since the last call, else ``None``."""

    def read_odometry_data(self) -> OdometryData | None:
        """The newest odometry if it arrived since the last call, else ``None``."""

    def read_control_effort(self) -> ControlEffort | None:
        """The newest control effort if it arrived since the last call, else ``None``."""

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        """Command the base velocity in the robot frame (m/s, m/s, rad/s)."""

    def speak(self, text: str) -> None:
        """Say ``text`` (printed or recorded in simulation)."""

    def ok(self) -> bool:
        """False once the IO has shut down."""

    def now(self) -> float:
        """The IO's clock, s."""

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds`` (a simulator advances its world by that much)."""


@dataclass
class SpeechLog:
    """Speech recorded with its time, for IO implementations that do not talk."""

    lines: list[tuple[float, str]] = field(default_factory=list)

    def say(self, time: float, text: str) -> None:
        self.lines.append((time, text))

    def said(self, text: str) -> bool:
        return any(t == text for _, t in self.lines)
