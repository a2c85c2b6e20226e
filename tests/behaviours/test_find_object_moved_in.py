"""FindObject takes nothing that moved in lately for the object (``/moved_in``, from the IO
layer): a box that crossed PICO's way and then stood, waiting for PICO in its way, is still
the box (a generated hospital, seed 77, under moving_object: it was stood next to and
announced, the object in the same room never looked for)."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.search import FindObject
from pico_bt.core import keys
from pico_bt.perception.moving_view import COVERED_WAIT_S
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_find_object_moving import VIEW, box_at
from tests.behaviours.test_hospital_search import WALLS, board_in


def test_a_box_standing_where_something_moved_in_is_not_the_object() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    # where its face stepped in 1.5 s ago (x, y in the odometry frame: here the global one;
    # one place a beam, 15 beams over its 0.3 m at 1.1 m: the IO layer's runs are 10 and more)
    face = np.column_stack([np.linspace(4.86, 5.14, 15), np.full(15, -5.2), np.full(15, -1.5)])
    board.set(keys.MOVED_IN, face)
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE, ticks[-1].feedback
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_a_still_object_away_from_what_moved_in_is_the_object() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    board.set(keys.MOVED_IN, np.array([[6.2, -5.0, 0.0]]))  # something 1.2 m off
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS and len(ticks) == 3


def test_the_look_waits_while_something_moves_in_the_room() -> None:
    """Something moving in the room now may hide the object: the look waits (up to the
    covered-view limit) instead of failing after its five scans (a generated hospital, seed
    5118, under moving_object: a box crossing in front of the object through both looks,
    'no object in view', no room left to search)."""
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    moving = np.column_stack([np.linspace(5.8, 6.2, 15), np.full(15, -4.8), np.full(15, np.inf)])
    board.set(keys.MOVED_IN, moving)  # 15 places inside C, seen "now" on every tick
    node = FindObject("Find")
    ticks = run(node, board, int(COVERED_WAIT_S / 0.1) - 5, move=False)
    assert all(t.status == Status.RUNNING for t in ticks), ticks[-1].feedback
    assert "something moves in view" in ticks[-1].feedback
    more = run(node, board, 40, move=False)  # it waited its limit: then it looks
    assert more[-1].status == Status.SUCCESS, more[-1].feedback


def test_the_trail_of_a_box_that_went_on_beside_the_object_is_not_the_object() -> None:
    """Generated 5321 under moving_object: a box crossed the object's room close beside the
    object 3 s before PICO looked, and went on; the places its faces moved in through lie
    0.25-0.6 m from the object's centre, in space free now: the object is the object."""
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    trail = np.column_stack([np.linspace(5.28, 5.6, 15), np.full(15, -5.35), np.full(15, -3.0)])
    board.set(keys.MOVED_IN, trail)
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
