"""No false success in the object search: what is taken for the object is confirmed.

A course hospital, seed 10721 under emc2018 (the default tree, on the grid after the
hand-over): from 2.6 m, a 0.11 m piece of an obstacle's hook, the rest of it hidden behind
its nearer side, was taken for the object. It stood 0.11 m from a cell phase 1 had seen
occupied (the hook's outer side), nearer than the object ever stands to clutter (0.35 m);
PICO drove up to it, never saw it again (from there the hook ran on into that clutter),
stood next to it and said "I found the object!" 13.2 m from the object.

* a piece 0.15 m from clutter phase 1 saw is that clutter, not the object (``FindObject``);
* from next to it the candidate must be seen again (``ConfirmObject``), else it is given up:
  ``/object`` cleared, its centre on ``/given_up_objects``, the look fails;
* a candidate given up is never taken again.
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.frontiers import OccupancyMap
from pico_bt.behaviours.search import ConfirmObject, FindObject, StandNextToObject
from pico_bt.core import keys
from pico_bt.mapping.object_search import ObjectEstimate
from pico_bt.mapping.occupancy import OccupancyParams, new_grid
from pico_bt.worlds.maps import polygon_segments
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_hospital_search import WALLS, board_in

KNOWN = OccupancyParams(x_range=(-1.0, 9.0), y_range=(-7.0, 5.0))
# room C (x 4..7, y -6..-3.7); PICO looks south from its north side
VIEW = (5.5, -4.1, -math.pi / 2)
BAR = (4.4, -5.0, 5.6, -5.0)  # clutter phase 1 saw (its north side), across the room


def box(x0: float, y0: float) -> np.ndarray:
    """A 0.3 m box with its south-west corner at (x0, y0)."""
    return polygon_segments([(x0, y0), (x0 + 0.3, y0), (x0 + 0.3, y0 + 0.3), (x0, y0 + 0.3)])


def known_bar(segment: tuple[float, float, float, float] = BAR) -> OccupancyMap:
    """Phase 1's grid: room C free, the segment occupied (its cells, 0.05 m)."""
    frame, logodds = new_grid(KNOWN)
    xs = frame.origin[0] + frame.resolution * np.arange(frame.shape[1])
    ys = frame.origin[1] + frame.resolution * np.arange(frame.shape[0])
    gx, gy = np.meshgrid(xs, ys)
    logodds[(gx >= 4.0) & (gx <= 7.0) & (gy >= -6.0) & (gy <= -3.7)] = -2.0
    a, b = np.asarray(segment[:2]), np.asarray(segment[2:])
    r, c = frame.cells(a + np.linspace(0.0, 1.0, 200)[:, None] * (b - a))
    logodds[r, c] = 2.0
    return OccupancyMap(frame, logodds, KNOWN)


def test_a_piece_beside_clutter_seen_before_is_that_clutter() -> None:
    # a compact 0.3 m thing 0.15 m off the bar's end: nearer than the object stands to
    # clutter (the course's 0.35 m); phase 1 saw the bar, not this (the hook of 10721)
    walls = np.vstack([WALLS, np.array([BAR]), box(5.75, -5.15)])
    board = board_in(3, VIEW, walls=walls)
    board.set(keys.KNOWN_OCCUPANCY, known_bar())
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE, ticks[-1].feedback
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_the_object_as_near_clutter_as_it_stands_is_still_found() -> None:
    walls = np.vstack([WALLS, np.array([BAR]), box(5.95, -5.15)])  # 0.35 m off the bar's end
    board = board_in(3, VIEW, walls=walls)
    board.set(keys.KNOWN_OCCUPANCY, known_bar())
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    obj: ObjectEstimate = board.get(keys.OBJECT)
    assert math.dist(obj.centre, (6.1, -5.0)) < 0.2


def test_the_object_driven_up_to_is_seen_again_from_next_to_it() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box(5.9, -5.5)]))
    assert run(FindObject("Find"), board, 10, move=False)[-1].status == Status.SUCCESS
    assert run(StandNextToObject("Next to it"), board, 100)[-1].status == Status.SUCCESS
    ticks = run(ConfirmObject("Confirm"), board, 20, move=False)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert len(ticks) == 3  # seen in 3 scans
    assert board.get(keys.OBJECT) is not None
    assert not board.get(keys.GIVEN_UP_OBJECTS)


def test_a_candidate_not_seen_again_from_next_to_it_is_given_up() -> None:
    # seen from afar as a piece (its end in view, the rest hidden): from next to it the bar
    # runs on into the part phase 1 saw, and too wide for the object: not seen again
    bar = (4.4, -5.0, 6.6, -5.0)
    board = board_in(3, (6.2, -4.6, -math.pi / 2), walls=np.vstack([WALLS, np.array([bar])]))
    board.set(keys.KNOWN_OCCUPANCY, known_bar((4.4, -5.0, 5.4, -5.0)))
    board.set(keys.OBJECT, ObjectEstimate((6.2, -5.0), (6.2, -5.0), 0.11, 4))
    ticks = run(ConfirmObject("Confirm"), board, 20, move=False)
    assert ticks[-1].status == Status.FAILURE, ticks[-1].feedback
    assert len(ticks) == 3  # three scans without it: it cannot be seen in 3 of 5
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND
    assert board.get(keys.OBJECT) is None
    assert board.get(keys.GIVEN_UP_OBJECTS) == [(6.2, -5.0)]
    assert "given up" in ticks[-1].feedback


def test_nothing_there_is_given_up_too() -> None:
    board = board_in(3, (5.5, -4.9, -math.pi / 2), walls=WALLS)  # the candidate is gone
    board.set(keys.OBJECT, ObjectEstimate((5.5, -5.5), (5.5, -5.35), 0.3, 5))
    ticks = run(ConfirmObject("Confirm"), board, 20, move=False)
    assert ticks[-1].status == Status.FAILURE and board.get(keys.OBJECT) is None


def test_a_candidate_given_up_is_not_taken_again() -> None:
    board = board_in(3, VIEW, walls=np.vstack([WALLS, box(5.9, -5.5)]))
    board.set(keys.GIVEN_UP_OBJECTS, [(6.05, -5.5)])  # its near face's centre, given up
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE, ticks[-1].feedback
    board.set(keys.GIVEN_UP_OBJECTS, [(6.05, -4.5)])  # another, 1 m off: it is found
    assert run(FindObject("Find"), board, 10, move=False)[-1].status == Status.SUCCESS


def test_the_object_at_the_edge_of_the_view_is_faced_before_it_is_confirmed() -> None:
    # A course hospital, seed 11694 (on the grid after the hand-over): PICO stood next to the
    # real object turned so that it lay at +103 deg, the edge of the view; its cluster ran to
    # the last beam (where it ends not seen), it was not seen again in 3 scans and the object
    # itself was given up. Turned to face it first, it is seen and confirmed.
    board = board_in(
        3, (6.05, -4.85, math.radians(167.0)), walls=np.vstack([WALLS, box(5.9, -5.5)])
    )
    board.set(keys.OBJECT, ObjectEstimate((6.05, -5.3), (6.05, -5.2), 0.3, 5))
    ticks = run(ConfirmObject("Confirm"), board, 200)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert not board.get(keys.GIVEN_UP_OBJECTS)
    obj: ObjectEstimate = board.get(keys.OBJECT)
    assert math.dist(obj.centre, (6.05, -5.35)) < 0.2  # the centre of the faces seen
    assert any("turning to face it" in t.feedback for t in ticks)


def test_the_object_in_view_is_confirmed_without_a_turn() -> None:
    # a candidate well inside the view (here 40 deg off the heading): no turn, the 3 scans
    board = board_in(
        3, (6.05, -4.85, math.radians(-50.0)), walls=np.vstack([WALLS, box(5.9, -5.5)])
    )
    board.set(keys.OBJECT, ObjectEstimate((6.05, -5.3), (6.05, -5.2), 0.3, 5))
    ticks = run(ConfirmObject("Confirm"), board, 20, move=False)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert len(ticks) == 3
