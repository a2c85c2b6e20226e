"""The time a robot run follows: the robot's simulated clock, or the laptop's with the
robot's stamps carried over to it.

* ``SimClock``: ROS ``/clock`` (``use_sim_time``). ``now()`` is the newest clock message and
  a message's time is its own stamp; waiting a period means waiting until the clock has
  advanced by it, however long that takes in wall time (a lock-step simulator advances
  only when it got the command, so a run is as fast as both sides compute).
* ``StampClock``: a real robot. ``now()`` is the laptop's monotonic clock since the
  connection; a message's stamp (the robot's clock, which may be seconds off the laptop's)
  is carried over by the smallest offset seen between arrival and stamp (the one-way delay
  plus the clock offset, bounded from above by every message, as NTP bounds it), so scan
  ages stay honest and the robot's own spacing of scans is kept. An unstamped message
  (stamp 0) takes its arrival time.

Both are fed from the connection's thread and read from the run's; the numbers are single
floats, replaced whole.
"""

from __future__ import annotations

import time
from collections.abc import Callable

WallClock = Callable[[], float]


class StampClock:
    """The laptop's clock since ``start``, with robot stamps mapped onto it."""

    sim = False

    def __init__(self, wall: WallClock = time.monotonic) -> None:
        self._wall = wall
        self._t0 = wall()
        self._offset: float | None = None

    def now(self) -> float:
        return self._wall() - self._t0

    def arrival(self) -> float:
        """The time of a message arriving now."""
        return self.now()

    def local(self, stamp: float, arrived: float) -> float:
        """A message's time on this clock from its stamp and its arrival time."""
        if stamp <= 0.0:
            return arrived
        gap = arrived - stamp
        if self._offset is None or gap < self._offset:
            self._offset = gap
        return stamp + self._offset


class SimClock:
    """The robot's simulated clock (``/clock``); message stamps are on it already."""

    sim = True

    def __init__(self) -> None:
        self.time = 0.0
        self.seen = False  # a /clock message arrived

    def now(self) -> float:
        return self.time

    def arrival(self) -> float:
        return self.time

    def local(self, stamp: float, arrived: float) -> float:
        return stamp

    def advance(self, t: float) -> None:
        """A new ``/clock`` message (a clock never runs backwards: an older one is ignored)."""
        if t > self.time or not self.seen:
            self.time = t
            self.seen = True
