"""The room routine while something stands in the room (a box crossing, waiting while PICO
is in its way: the moving_object fault): a scan with it in view is no view of the walls it
may hide, and the look stands until it is gone (generated hospitals under moving_object,
seeds 59, 64 and 75: a door's jamb hidden behind the box for the 0.2 s the room was 'in
view', the door and the room behind it never found). Room B of the small hospital is
x 4..7, y -3.7..-0.7, its door to C centred at (5.5, -3.7), behind the box here."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.room_view import MAX_STAND, GatherFeatures, TurnToView
from pico_bt.behaviours.standing import standing_inside
from pico_bt.core import keys
from pico_bt.core.geometry import to_parent
from pico_bt.perception.moving_view import COVERED_WAIT_S
from tests.behaviours.hospital_helpers import LocalisedBoard, run, small_hospital
from tests.behaviours.test_find_object_moving import box_at
from tests.behaviours.test_room_view import INSIDE_FACING_IN, B, board_in_b, c_doors

BOX = box_at(5.5, -2.6, side=0.4)  # between PICO and the door to C


def boxed_board() -> LocalisedBoard:
    board = board_in_b(INSIDE_FACING_IN)
    board.walls = np.vstack([small_hospital(), BOX])
    return board


def test_something_standing_in_the_room_is_seen_and_an_empty_room_is_not() -> None:
    for walls, expected in ((np.vstack([small_hospital(), BOX]), True), (small_hospital(), False)):
        board = board_in_b(INSIDE_FACING_IN)
        board.walls = walls
        board.snapshot()
        xy = to_parent(INSIDE_FACING_IN, board.get(keys.POINTS).xy)
        assert standing_inside(xy, B) is expected


def test_gather_takes_no_view_while_something_stands_in_the_room() -> None:
    board = boxed_board()
    node = GatherFeatures("Gather")
    run(node, board, 10, move=False)
    assert board.get(keys.ROOM_VIEWS).shape == (0, 3)
    assert not c_doors(board.get(keys.FEATURES))  # its jambs are behind the box
    board.walls = small_hospital()  # the box is gone
    run(node, board, 3, move=False)
    assert board.get(keys.ROOM_VIEWS).shape == (3, 3)
    assert c_doors(board.get(keys.FEATURES))


def test_turn_to_view_stands_while_something_stands_in_the_room() -> None:
    board = boxed_board()  # no views yet: the far walls are still to see
    node = TurnToView("Look")
    ticks = run(node, board, int(3 * MAX_STAND / 0.1), move=False)
    assert all(t.status == Status.RUNNING for t in ticks), ticks[-1].feedback
    assert all(t.command.is_stop for t in ticks)
    # it stands no longer than the covered-view limit and the stand after it
    more = run(node, board, int((COVERED_WAIT_S + MAX_STAND) / 0.1) + 5, move=False)
    assert more[-1].status == Status.SUCCESS, more[-1].feedback
    assert "seen too few times" in more[-1].feedback


def test_turn_to_view_stands_while_the_laser_is_silent() -> None:
    """No scan for 2 s (laser_outage): the stand waits, not timing out blind (generated
    hospitals 5000, 5020 and 5024 under laser_outage: 'seen too few times' after MAX_STAND
    without a scan, the room's doors unseen, rooms missed)."""
    board = board_in_b(INSIDE_FACING_IN)  # no views yet: the far walls are still to see
    node = TurnToView("Look")
    board.set(keys.LASER_AGE, 1.0)
    ticks = run(node, board, int(3 * MAX_STAND / 0.1), move=False)
    assert all(t.status == Status.RUNNING for t in ticks), ticks[-1].feedback
    board.set(keys.LASER_AGE, 0.0)  # scans again: the usual stand, then on
    more = run(node, board, int(MAX_STAND / 0.1) + 3, move=False)
    assert more[-1].status == Status.SUCCESS, more[-1].feedback
