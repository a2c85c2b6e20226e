"""``SegmentRooms`` claims no rooms when a region is no one room (``room_check.rooms_not_one``).

Generated course hospitals 3313 and 3326 were false successes ("7 of 8", "5 of 6 rooms
found"): spaces no cut parted were counted as one room whose centre lay in another. Here two
rooms north of the hallway, one beside the other through a 0.8 m door whose wall line the
localiser never handed over (no cut): one region 6.5 m long.
"""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.core import keys
from pico_bt.mapping.world_model import new_world_model
from tests.behaviours.test_hospital_grid import grid_of, segment_on


def rooms_behind_each_other(wall_line: bool) -> tuple[object, np.ndarray]:
    """The hallway (x -0.5..8, y -0.7..0.7), a 3 x 3 m room north of it through a 0.8 m
    door and a 3.5 x 3 m room east of that through a 0.8 m door in the wall x 4, that
    wall's line handed over or not."""
    walls = [
        (-0.5, -0.7, 8.0, -0.7), (-0.5, 0.7, 2.0, 0.7), (2.8, 0.7, 8.0, 0.7),
        (-0.5, -0.7, -0.5, 0.7), (8.0, -0.7, 8.0, 0.7),
        (1.0, 0.7, 1.0, 3.7), (1.0, 3.7, 7.5, 3.7), (7.5, 0.7, 7.5, 3.7),
    ]  # fmt: skip
    between = [(4.0, 0.7, 4.0, 2.0), (4.0, 2.8, 4.0, 3.7)]
    grid = grid_of([(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 7.5, 3.7)], walls + between)
    handed = walls + (between if wall_line else [])
    return grid, np.asarray(handed, dtype=float)


def test_two_rooms_no_cut_parted_are_no_success() -> None:
    status, msg, board = segment_on(*rooms_behind_each_other(wall_line=False))
    assert status == Status.FAILURE, msg  # it claimed one room before
    assert (
        board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN
        and "too long for one room" in msg
    )
    x, y = board.get(keys.UNCLAIMED_FLOOR)  # a point of the merged region, to look again
    assert 1.0 < x < 7.5 and 0.7 < y < 3.7
    assert board.get(keys.WORLD_MODEL) == new_world_model()  # nothing claimed


def test_the_same_rooms_cut_apart_are_two() -> None:
    status, msg, board = segment_on(*rooms_behind_each_other(wall_line=True))
    assert status == Status.SUCCESS, msg
    assert [r.kind for r in board.get(keys.WORLD_MODEL).rooms].count("room") == 2
