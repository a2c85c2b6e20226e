"""FindObject takes nothing that moved in lately for the object (``/moved_in``, from the IO
layer): a box that crossed PICO's way and then stood, waiting for PICO in its way, is still
the box (a generated hospital, seed 77, under moving_object: it was stood next to and
announced, the object in the same room never looked for)."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.search import FindObject
from pico_bt.core import keys
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_find_object_moving import VIEW, box_at
from tests.behaviours.test_hospital_search import WALLS, board_in


def test_a_box_standing_where_something_moved_in_is_not_the_object() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    # where its faces stepped in a second ago (x, y in the odometry frame: here the global one)
    board.set(keys.MOVED_IN, np.array([[4.85, -5.2, 0.0], [5.0, -5.2, 0.0], [5.15, -5.25, 0.0]]))
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE, ticks[-1].feedback
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_a_still_object_away_from_what_moved_in_is_the_object() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    board.set(keys.MOVED_IN, np.array([[6.2, -5.0, 0.0]]))  # something 1.2 m off
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS and len(ticks) == 3
