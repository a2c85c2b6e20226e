"""The clocks a robot run follows (``pico_bt.robots.clocks``), on a fake wall clock."""

from __future__ import annotations

import pytest

from pico_bt.robots.clocks import SimClock, StampClock


class FakeWall:
    def __init__(self, t: float = 1000.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def test_robot_stamps_are_carried_over_by_the_smallest_delay_seen() -> None:
    wall = FakeWall()
    clock = StampClock(wall)  # the run's clock starts at 0 here
    wall.t += 2.0
    # the robot's clock is 5000 s off; this message took 30 ms
    assert clock.local(stamp=5001.97, arrived=clock.now()) == pytest.approx(2.0)
    wall.t += 0.1
    # a faster one (10 ms) lowers the offset: later ages are measured against it
    assert clock.local(stamp=5002.09, arrived=clock.now()) == pytest.approx(2.1)
    assert clock.local(stamp=5002.0, arrived=clock.now()) == pytest.approx(2.01)
    # an unstamped message takes its arrival time
    assert clock.local(stamp=0.0, arrived=1.5) == 1.5


def test_the_simulated_clock_never_runs_backwards() -> None:
    clock = SimClock()
    assert not clock.seen
    clock.advance(3.0)
    clock.advance(2.0)
    assert clock.now() == 3.0 and clock.seen
    assert clock.local(stamp=2.5, arrived=99.0) == 2.5
