"""The room check refuses a bay merged into the hallway however narrow (``off_the_hallway``).

Generated course hospital 9595 (default tree, realistic): bay E, 1.8 x 1.8 m, open to the
hallway along its whole side, was taken for the square where arms meet and merged into the
hallway; its floor (1.61 m across, 0.85 m from anything but hallway) was no room to the
room check (narrower than ``ROOM_RUN_MIN``, nearer the walls than ``ROOM_IN_HALLWAY``): the
tree claimed success with 7 of 8 rooms. Off the hallway's side walls its floor is only its
other arms, 4 m long or more.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from py_trees.common import Status

from pico_bt.core import keys
from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.room_check import OFF_SIDE, floor_in_no_room, off_the_hallway
from pico_bt.mapping.world_model import new_world_model
from tests.behaviours.test_hospital_grid import grid_of, segment_on
from tests.pico_bt.mapping.test_regions import Line, grid_states

SIDES = (-0.7, 0.7)
# the hallway (x -0.5..10, y -0.7..0.7) and a bay north of it (x 4..5.6, y 0.7..2.4: 1.6 m across, as 9595's E), its
# whole side open; no wall line handed over (no cut): one region
HALL_WALLS: list[Line] = [
    (-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 4.0, 0.7), (5.6, 0.7, 10.0, 0.7),
    (-0.5, -0.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7),
]  # fmt: skip
BAY_WALLS: list[Line] = [(4.0, 0.7, 4.0, 2.4), (4.0, 2.4, 5.6, 2.4), (5.6, 0.7, 5.6, 2.4)]
FREE = [(-0.5, -0.7, 10.0, 0.7), (4.0, 0.7, 5.6, 2.4)]


def merged(depth: float = 2.4) -> tuple[Segmentation, np.ndarray]:
    """The hallway and the bay (``depth``: its back wall's y) segmented as one region."""
    bay = [(4.0, 0.7, 4.0, depth), (4.0, depth, 5.6, depth), (5.6, 0.7, 5.6, depth)]
    st, frame = grid_states([FREE[0], (4.0, 0.7, 5.6, depth)], HALL_WALLS + bay)
    return segment(st, frame, known_window(st, 2), np.zeros((0, 4)), 0.0, np.zeros(2)), st


def cut_across(seg: Segmentation, xs: tuple[float, ...]) -> Segmentation:
    """``seg`` with cuts across the hallway at ``xs`` (a cell of free floor no region holds
    each, as the bay's side walls' lines traced across the hallway leave them in 9595)."""
    labels = seg.labels.copy()
    _, cols = seg.frame.cells(np.array([[x, 0.0] for x in xs]))
    rows, _ = seg.frame.cells(np.array([[0.0, -0.7], [0.0, 0.7]]))
    r0, c0 = seg.window.rows.start, seg.window.cols.start
    for c in cols:
        labels[rows[0] - r0 : rows[1] - r0 + 1, c - c0] = 0
    return replace(seg, labels=labels)


def test_a_bay_merged_into_the_hallway_is_floor_in_no_room() -> None:
    seg, st = merged()
    assert len(seg.regions) == 1  # the bay is hallway: what the check must see
    seg = cut_across(seg, (4.0, 5.6))
    left = floor_in_no_room(seg, st, {0}, 0.0, 1.4, SIDES)
    assert [p.where for p in left] == [OFF_SIDE]  # nothing before
    x, y = left[0].x, left[0].y
    assert 4.0 < x < 5.6 and 1.0 < y < 2.4 and left[0].area_m2 >= 1.2


def test_a_deep_bay_merged_into_the_hallway_is_floor_in_no_room() -> None:
    # 2.8 m deep: the hallway's floor runs 4.2 m across in front of it, more than
    # ROOM_RUN_MAX (where arms meet), so "as wide as a room" never saw it
    seg, st = merged(depth=3.5)
    left = floor_in_no_room(seg, st, {0}, 0.0, 1.4, SIDES)
    assert [p.where for p in left] == [OFF_SIDE]  # nothing before


def test_an_arm_off_the_hallway_is_no_bay() -> None:
    # a T: an arm 1.5 m wide and 4.3 m long south of the hallway (x 7..8.5, y -5..-0.7)
    walls: list[Line] = [(7.0, -5.0, 7.0, -0.7), (8.5, -5.0, 8.5, -0.7), (7.0, -5.0, 8.5, -5.0)]
    hall_walls = [w for w in HALL_WALLS if w != (-0.5, -0.7, 10.0, -0.7)]
    hall_walls += [(-0.5, -0.7, 7.0, -0.7), (8.5, -0.7, 10.0, -0.7)]
    st, frame = grid_states(FREE + [(7.0, -5.0, 8.5, -0.7)], hall_walls + BAY_WALLS + walls)
    seg = segment(st, frame, known_window(st, 2), np.zeros((0, 4)), 0.0, np.zeros(2))
    pieces = off_the_hallway(seg, st, 0.0, SIDES)
    assert len(pieces) == 1 and 4.0 < pieces[0].x < 5.6  # the bay, not the arm
    assert off_the_hallway(seg, st, 0.0, ()) == []  # no hallway measured: no sides


def test_segment_rooms_claims_nothing_with_the_bay_merged() -> None:
    # the deep bay (2.8 m): ticked on the blackboard, the hallway measured 1.4 m wide
    bay = [(4.0, 0.7, 4.0, 3.5), (4.0, 3.5, 5.6, 3.5), (5.6, 0.7, 5.6, 3.5)]
    grid = grid_of([FREE[0], (4.0, 0.7, 5.6, 3.5)], HALL_WALLS + bay)
    status, msg, board = segment_on(grid, np.zeros((0, 4)))
    assert status == Status.FAILURE, msg  # success with the bay unseen before
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN and OFF_SIDE in msg
    assert board.get(keys.WORLD_MODEL) == new_world_model()
