"""A still thing's side seen from nearer is nothing that moved in (``moving_view.moved_in``).

Course hospital 9103 (the default tree, on the grid after the hand-over): driving 0.5 m past
the object (still, there since parking) 0.8 m off, PICO saw more of its side than a second
before, when that side was edge-on; the odometry between the two scans was off by 8 mm and
0.005 rad, which put 10-19 of its returns a scan just beyond the object's edge in the
earlier scan: space seen through. /moved_in held them, FindObject took the object for
something that moved in, and the search failed (object_not_found). The poses here are the
run's: the true ones, and the after pose as the odometry put it.
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.perception.moving_view import moved_in
from tests.behaviours.helpers import scan_at, segments
from tests.behaviours.test_find_object_moving import box_at

BEFORE = (4.5158, -6.2623, 4.7816)
AFTER = (4.5615, -6.7602, 4.8012)
AFTER_BY_ODOMETRY = (4.5608, -6.7680, 4.7958)  # 8 mm and 0.005 rad off
ROOM = segments([(3.0, -9.0), (7.0, -9.0), (7.0, -4.5), (3.0, -4.5), (3.0, -9.0)])


def circle(cx: float, cy: float, r: float, n: int = 64) -> np.ndarray:
    a = np.linspace(0.0, 2 * math.pi, n + 1)
    return segments([(cx + r * math.cos(t), cy + r * math.sin(t)) for t in a])


def test_the_side_of_a_still_object_seen_from_nearer_did_not_move_in() -> None:
    world = np.vstack([ROOM, circle(5.3, -6.8, 0.15)])
    before, after = scan_at(BEFORE, world), scan_at(AFTER, world)
    assert not moved_in(before, BEFORE, after, AFTER_BY_ODOMETRY).any()
    assert not moved_in(before, BEFORE, after, AFTER).any()


def test_a_box_stepped_in_beside_it_is_still_found() -> None:
    still = np.vstack([ROOM, circle(5.3, -6.8, 0.15)])
    before = scan_at(BEFORE, still)
    after = scan_at(AFTER, np.vstack([still, box_at(4.6, -7.8, side=0.4)]))
    moved = moved_in(before, BEFORE, after, AFTER_BY_ODOMETRY)
    assert moved.sum() >= 20
