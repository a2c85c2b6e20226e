"""What a simulator knows that the robot does not: the contract scoring reads.

A ``GroundTruth`` comes with a simulated IO (``SimulatedIO.truth``); a real robot has none,
and its runs report the ground-truth fields as ``null``. Missions score a run from it
(``pico_bt.missions``); nothing inside the tree ever reads it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from pico_bt.core.io import FloatArray, RobotIO


class GroundTruth(Protocol):
    """The true state of a simulated run, for scoring and pictures."""

    @property
    def pose(self) -> tuple[float, float, float]: ...  # x, y, yaw in the map frame, m, rad
    @property
    def collisions(self) -> int: ...  # contacts with anything but the intended parking wall
    @property
    def min_clearance(self) -> float: ...  # m, smallest footprint-to-obstacle distance so far
    @property
    def distance(self) -> float: ...  # m driven
    @property
    def trajectory(self) -> FloatArray: ...  # (T, 4): t, x, y, yaw


class SpeechRecord(Protocol):
    """What the robot said, with the IO clock's time (the simulator keeps it)."""

    @property
    def lines(self) -> Sequence[tuple[float, str]]: ...


class SimulatedIO(RobotIO, Protocol):
    """A ``RobotIO`` that also knows the truth (the simulator)."""

    @property
    def truth(self) -> GroundTruth: ...
