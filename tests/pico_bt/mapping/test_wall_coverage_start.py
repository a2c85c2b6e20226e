"""``BesideStart``: the side walls from the parking wall to 1.8 m past the start, seen over
the corridor drives (``pico_bt.mapping.wall_coverage_start``)."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.wall_coverage_start import BesideStart

# The hallway as measured at the start (0.9, 0): the parking wall 1 m behind (assumed), its
# end 30 m ahead (unknown yet), the side walls at y = +-0.6.
FRAME = Rectangle.from_limits(np.array([0.9, 0.0]), 0.0, -1.0, 30.0, -0.6, 0.6)
START_U = float(FRAME.to_frame(np.array([0.9, 0.0]))[0])


def _scan(gap: tuple[float, float] | None = None) -> np.ndarray:
    """Points every 0.05 m on both side walls from x 0 (the parking wall) to 4, in beam order
    (the right wall forward, then the left wall back), but for ``gap`` on the right."""
    x = np.arange(0.0, 4.0, 0.05)
    right = x if gap is None else x[(x < gap[0]) | (x > gap[1])]
    return np.vstack(
        [
            np.column_stack([right, np.full(len(right), -0.6)]),
            np.column_stack([x[::-1], np.full(len(x), 0.6)]),
        ]
    )


def _stretch() -> BesideStart:
    beside = BesideStart(FRAME, START_U)
    beside.set_back(np.array([0.0, 0.0]))  # the drive back measured the parking wall at x 0
    return beside


def test_solid_walls_seen_twice_leave_nothing_unseen() -> None:
    beside = _stretch()
    assert beside.add_scan(_scan())
    assert beside.unseen() > 4.0  # one scan is not enough: a stray return is one scan's
    assert beside.add_scan(_scan())
    assert beside.unseen() == 0.0
    assert not beside.add_scan(_scan())  # nothing new: no copy to publish


def test_a_door_beside_the_start_stays_unseen_until_counted() -> None:
    # generated hospital 72: the door at x 0.75..1.85, the start at 0.9 beside it
    beside = _stretch()
    for _ in range(2):
        beside.add_scan(_scan((0.75, 1.85)))
    # the points beside the gap (0.70, 1.90) have a neighbour across it and do not count:
    # the last that does at 0.65, the first after it at 1.95, less 2 x 0.15
    assert beside.unseen() == pytest.approx(1.0, abs=0.06)
    beside.add_door(np.array([0.75, -0.6]), np.array([1.85, -0.6]))
    assert beside.unseen() == 0.0


def test_only_the_stretch_to_beside_start_past_the_start_counts() -> None:
    beside = _stretch()
    for _ in range(2):
        beside.add_scan(_scan((3.0, 3.8)))  # a door 2.1 m past the start: the drive's
    assert beside.unseen() == 0.0


def test_until_the_parking_wall_is_measured_the_assumed_one_leaves_a_stretch_unseen() -> None:
    # the start 0.4 m before the parking wall (x 0), as on the default map; assumed 1 m behind
    frame = Rectangle.from_limits(np.array([0.4, 0.0]), 0.0, -1.0, 30.0, -0.6, 0.6)
    beside = BesideStart(frame, float(frame.to_frame(np.array([0.4, 0.0]))[0]))
    for _ in range(2):
        beside.add_scan(_scan())
    # x -0.6..0 holds no wall; the first 0.1 (the corner) and the half gap beside x 0.05
    # are not asked for: -0.5..-0.1 on both sides
    assert beside.unseen() == pytest.approx(2 * 0.4, abs=0.11)
    copy = beside.copy()
    copy.set_back(np.array([0.0, 0.0]))
    assert copy.unseen() == 0.0 and beside.unseen() > 0.0  # a copy is its own
