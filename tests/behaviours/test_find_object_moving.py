"""FindObject takes only a still object: a box walking through the room is not the object
(a generated hospital under moving_object, seed 3: a crossing box 0.6 m ahead was stood next
to and announced, 3.6 m from the object)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.search import FindObject
from pico_bt.core import keys
from pico_bt.worlds.maps import polygon_segments
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_hospital_search import WALLS, board_in

VIEW = (5.5, -4.1, -math.pi / 2)  # in room C, looking south


def box_at(x: float, y: float = -5.35, side: float = 0.3) -> np.ndarray:
    h = side / 2
    return polygon_segments([(x - h, y - h), (x + h, y - h), (x + h, y + h), (x - h, y + h)])


@pytest.mark.parametrize("speed", [0.3, 0.2])  # m/s across the view (0.15: 0.03 m in 3 scans)
def test_a_box_walking_through_the_view_is_not_the_object(speed: float) -> None:
    board = board_in(3, VIEW, walls=WALLS)
    node = FindObject("Find")
    statuses = []
    for k in range(10):
        board.walls = np.vstack([WALLS, box_at(4.8 + speed * 0.1 * k)])
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses[-1] == Status.FAILURE, statuses
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_a_box_standing_still_is_the_object() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.0)]))
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS and len(ticks) == 3


def test_a_still_object_first_seen_a_little_off_is_the_object() -> None:
    """The first sighting 0.2 m off (seen partly, or as PICO stopped), then still: the
    object (a generated hospital, seed 30, unfaulted: the object was missed when every
    sighting had to lie within 0.03 m of the first)."""
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box_at(5.2)]))
    node = FindObject("Find")
    statuses = [t.status for t in run(node, board, 1, move=False)]
    board.walls = np.vstack([WALLS, box_at(5.0)])
    statuses += [t.status for t in run(node, board, 9, move=False)]
    assert statuses[-1] == Status.SUCCESS and len(statuses) <= 4, statuses


def test_a_still_object_whose_centre_jitters_is_the_object() -> None:
    """A still object's centroid moves up to about 0.012 m from scan to scan (its edge beams
    come and go); it is still the object (a generated hospital, seed 47, under moving_object:
    0.0114 m between the two newest sightings, the object never taken, the search failed)."""
    board = board_in(3, VIEW, walls=WALLS)
    node = FindObject("Find")
    statuses = []
    for k in range(10):
        board.walls = np.vstack([WALLS, box_at(5.0 + (0.006 if k % 2 else -0.006))])
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses[-1] == Status.SUCCESS and len(statuses) == 3, statuses


def test_a_still_object_is_taken_beside_a_box_walking_through_seen_as_often() -> None:
    """A box walking through and the still object, both seen in every scan, the box first:
    the object is taken (a generated hospital, seed 49, under moving_object: only the most
    often seen track was asked whether it walked, the box's, and the look failed)."""
    board = board_in(3, VIEW, walls=WALLS)
    node = FindObject("Find")
    statuses = []
    for k in range(10):
        board.walls = np.vstack([WALLS, box_at(4.9 - 0.03 * k), box_at(5.7)])
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses[-1] == Status.SUCCESS, statuses
    assert math.dist(board.get(keys.OBJECT).centre, (5.7, -5.35)) < 0.2
