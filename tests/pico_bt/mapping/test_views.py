"""Where to look at a frontier from (``pico_bt.mapping.views.first_in_sight``)."""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import FREE, OCCUPIED, UNKNOWN
from pico_bt.mapping.views import first_in_sight


def wall_with_a_door() -> np.ndarray:
    """Free floor in rows 0-19, a wall along row 20 open in columns 18-21 (a door), the
    unknown beyond it (rows 21-39): a room not yet seen through its door."""
    st = np.full((40, 40), UNKNOWN, dtype=np.int8)
    st[:20] = FREE
    st[20] = OCCUPIED
    st[20, 18:22] = FREE
    return st


BEYOND = np.array([[25, c] for c in range(17, 23)])  # the unknown behind the door
BESIDE = (17, 3)  # floor beside the door: the wall hides the room from it
FACING = (15, 19)  # floor in front of the door


def test_the_cheapest_view_the_wall_hides_the_frontier_from_is_passed_over() -> None:
    st = wall_with_a_door()
    assert first_in_sight(st, np.array([BESIDE, FACING]), BEYOND) == 1


def test_the_cheapest_view_is_kept_when_it_sees() -> None:
    st = wall_with_a_door()
    assert first_in_sight(st, np.array([FACING, BESIDE]), BEYOND) == 0


def test_no_view_when_none_sees_the_unknown() -> None:
    st = wall_with_a_door()
    st[20, 18:22] = OCCUPIED  # the door shut
    assert first_in_sight(st, np.array([BESIDE, FACING]), BEYOND) is None
