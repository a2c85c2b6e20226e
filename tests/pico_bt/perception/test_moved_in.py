"""Where something moved in (``moving_view.moved_in``, ``MovedInMemory``): returns in space an
earlier scan saw through. A still world has none, from a robot driving or standing; a box
stepping in is found, and only it (generated hospital seed 77 under moving_object: a box
that crossed PICO's way and then waited for it in a doorway was taken for the object)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.perception.moving_view import MOVED_KEEP_S, MOVED_MAX_TURN, MovedInMemory, moved_in
from tests.behaviours.helpers import scan_at
from tests.behaviours.hospital_helpers import small_hospital
from tests.behaviours.test_find_object_moving import box_at

WALLS = small_hospital()
IN_B = (5.5, -1.1, -math.pi / 2)  # in room B (x 4..7, y -3.7..-0.7), looking south
AHEAD = (5.5, -1.4, -math.pi / 2)  # 0.3 m on


def test_a_still_world_has_nothing_moved_in_driving_or_standing() -> None:
    for before, after in ((IN_B, AHEAD), (IN_B, IN_B), ((2.0, 0.0, 0.0), (2.5, 0.0, 0.0))):
        a, b = scan_at(before, WALLS), scan_at(after, WALLS)
        assert not moved_in(a, before, b, after).any()


def test_a_box_stepped_in_is_found_and_only_it() -> None:
    box = box_at(5.2, -2.5, side=0.4)
    a = scan_at(IN_B, WALLS)
    b = scan_at(AHEAD, np.vstack([WALLS, box]))
    moved = moved_in(a, IN_B, b, AHEAD)
    assert moved.sum() >= 20
    xy = b.xy[moved] @ np.array([[0.0, -1.0], [1.0, 0.0]]) + np.array(AHEAD[:2])  # robot->world
    assert np.all(np.abs(xy - (5.2, -2.5)) <= 0.21 + 1e-6)


def test_the_memory_compares_a_second_apart_keeps_ten_seconds_and_forgets_turns() -> None:
    box = np.vstack([WALLS, box_at(5.2, -2.5, side=0.4)])
    m = MovedInMemory()
    assert not m.add(scan_at(IN_B, WALLS), IN_B, 0.0)
    assert not m.add(scan_at(IN_B, box), IN_B, 0.5)  # too soon to compare with
    assert m.add(scan_at(IN_B, box), IN_B, 1.0) and len(m.places)
    assert not m.add(scan_at(IN_B, box), IN_B, 2.0)  # standing still since: nothing new
    assert len(m.places)  # but remembered ...
    assert m.add(scan_at(IN_B, box), IN_B, 1.1 + MOVED_KEEP_S) and not len(m.places)  # ... so long
    turned = MovedInMemory()
    turned.add(scan_at(IN_B, WALLS), IN_B, 0.0)
    turned.add(scan_at(IN_B, WALLS), IN_B, 0.5, turn=2 * MOVED_MAX_TURN)  # the scans are dropped
    assert not turned.add(scan_at(IN_B, box), IN_B, 1.0) and not len(turned.places)
