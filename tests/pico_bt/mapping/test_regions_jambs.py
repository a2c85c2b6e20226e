"""Doors whose far jamb the grid shows in part are still cut; a wall ending at a wall across
it (a T) cuts nothing in the room behind.

Seen on generated course hospitals (3204, 3248): a door between two rooms not cut, the two
merged, and the room count matched all the same because a strip of another room was cut off
as a room of its own through a T. Each grid is drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import OCCUPIED, UNKNOWN, GridFrame, known_window
from pico_bt.mapping.regions import Segmentation, segment
from tests.pico_bt.mapping.test_regions import (
    HALL,
    HALL_ENDS,
    Box,
    Line,
    box_walls,
    grid_states,
    region_at,
    rooms,
)

# two rooms south of the hallway, A (x 1..4) and D (x 4..7), y -3.2..-0.7, each with a door
# to the hallway (x 1.5..2.5 and 5..6); the wall between them (x 4) has a door whose upper
# jamb (0.3 m, up to the hallway's wall) is too short for a fitted line
SOUTH_ROOMS: list[Box] = [HALL, (1.0, -3.2, 7.0, -0.7)]
SOUTH_WALLS: list[Line] = [
    (-0.5, 0.7, 10.0, 0.7),
    (-0.5, -0.7, 1.5, -0.7),
    (2.5, -0.7, 5.0, -0.7),
    (6.0, -0.7, 10.0, -0.7),
    *HALL_ENDS,
    *box_walls(1.0, -3.2, 7.0, -0.7, skip="N"),
]


def _segment(st: np.ndarray, frame: GridFrame, lines: list[Line]) -> Segmentation:
    return segment(st, frame, known_window(st, 2), np.asarray(lines), 0.0, np.zeros(2))


def _set(st: np.ndarray, frame: GridFrame, box: Box, value: int) -> None:
    """Cells whose centres lie in ``box`` set to ``value``."""
    x0, y0, x1, y1 = box
    res = frame.resolution
    ys = frame.origin[1] + res * (np.arange(st.shape[0]) + 0.5)
    xs = frame.origin[0] + res * (np.arange(st.shape[1]) + 0.5)
    rows = (ys >= y0) & (ys <= y1)
    cols = (xs >= x0) & (xs <= x1)
    st[np.ix_(rows, cols)] = value


def _two_rooms(seg: Segmentation) -> None:
    a, d = region_at(seg, 2.5, -2.0), region_at(seg, 5.5, -2.0)
    assert a is not None and d is not None and len({0, a, d}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted([a, d])
    assert any(set(door.rooms) == {a, d} for door in seg.doorways), seg.doorways


def test_a_door_whose_far_jamb_is_seen_only_at_its_tip_is_cut() -> None:
    # the wall below the door (y -3.2..-1.6, 1.6 m: short of a hallway's side, so a wall
    # across its line ends no cut) and the jamb above it (y -1.0..-0.7): the grid holds the
    # jamb's first 0.15 m, the rest up to the hallway's wall unknown (3204: A and D merged)
    below = (4.0, -3.2, 4.0, -1.6)
    st, frame = grid_states(SOUTH_ROOMS, [*SOUTH_WALLS, below, (4.0, -1.0, 4.0, -0.85)])
    _set(st, frame, (3.96, -0.84, 4.04, -0.76), UNKNOWN)
    _two_rooms(_segment(st, frame, [*SOUTH_WALLS, below]))


def test_a_door_with_its_far_jamb_behind_two_unseen_cells_is_cut() -> None:
    # a 1.25 m door (y -2.25..-1.0) off a 0.95 m wall: the two cells before the jamb's face
    # on the line unknown (3248: C and E merged)
    below = (4.0, -3.2, 4.0, -2.25)
    st, frame = grid_states(SOUTH_ROOMS, [*SOUTH_WALLS, below, (4.0, -1.0, 4.0, -0.7)])
    _set(st, frame, (3.96, -1.08, 4.04, -1.02), UNKNOWN)
    col = frame.cells(np.array([[4.0, -1.1]]))[1][0]
    assert (st[:, col] == UNKNOWN).sum() >= 2  # the two cells, on the line
    _two_rooms(_segment(st, frame, [*SOUTH_WALLS, below]))


def test_a_door_with_a_jagged_far_jamb_is_cut() -> None:
    # a 1 m door (y -2.0..-1.0) off a 1.2 m wall: the jamb's first 0.1 m a cell off the
    # line, a gap of 0.1 m, then the rest on the line (3248, from the wall below the door)
    below = (4.0, -3.2, 4.0, -2.0)
    jamb = [(4.05, -1.0, 4.05, -0.92), (4.0, -0.8, 4.0, -0.7)]
    st, frame = grid_states(SOUTH_ROOMS, [*SOUTH_WALLS, below, *jamb])
    r, c = frame.cells(np.array([[4.0, -0.95]]))
    assert st[r[0], c[0]] != OCCUPIED  # the line itself meets the jamb only past the gap
    _two_rooms(_segment(st, frame, [*SOUTH_WALLS, below]))


def test_a_wall_ending_at_a_wall_across_it_cuts_nothing_in_the_room_behind() -> None:
    # C north of the hallway (x 1..5, y 0.7..3.2, door x 2..3) with a box of clutter at
    # (3.55, 2.0); E behind it (x 1..3.5, y 3.2..6.0, door to C x 1.5..2.3); F east of it
    # (x 5..8, y 2.0..4.5, door to C y 2.4..3.0). E's east wall and F's south wall (2.8 and
    # 3 m, as long as a hallway's side) each meet a wall of C across their line, a T; traced
    # on through it, they crossed C to the box and cut its corner off as a room (3204)
    walls = [(-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 2.0, 0.7), (3.0, 0.7, 10.0, 0.7)]
    walls += [*HALL_ENDS, (1.0, 0.7, 1.0, 6.0), (5.0, 0.7, 5.0, 2.4), (5.0, 3.0, 5.0, 4.5)]
    walls += [
        (1.0, 3.2, 1.5, 3.2),
        (2.3, 3.2, 5.0, 3.2),
        (1.0, 6.0, 3.5, 6.0),
        (3.5, 3.2, 3.5, 6.0),
    ]
    walls += [(5.0, 2.0, 8.0, 2.0), (8.0, 2.0, 8.0, 4.5), (5.0, 4.5, 8.0, 4.5)]
    box = [(3.45, 1.9, 3.65, 1.9), (3.65, 1.9, 3.65, 2.1), (3.65, 2.1, 3.45, 2.1)]
    box += [(3.45, 2.1, 3.45, 1.9)]
    free = [HALL, (1.0, 0.7, 5.0, 3.2), (1.0, 3.2, 3.5, 6.0), (5.0, 2.0, 8.0, 4.5)]
    st, frame = grid_states(free, walls + box)
    seg = _segment(st, frame, walls)
    c, e, f = region_at(seg, 2.5, 1.5), region_at(seg, 2.2, 4.6), region_at(seg, 6.5, 3.2)
    assert c is not None and e is not None and f is not None, seg.regions
    assert len({0, c, e, f}) == 4, seg.regions
    assert region_at(seg, 4.3, 2.7) == c
    assert sorted(rooms(seg)) == sorted([c, e, f]), seg.regions


def test_a_bays_open_side_off_a_line_fitted_short_of_a_thick_corner_is_cut() -> None:
    # the hallway (x -0.5..6.6) ends at a bay south of it (x 4..6.5, y -3.7..-0.7) open
    # from its west wall to a 0.1 m jamb (x 4.0..6.4), too short for a line; the bay's west
    # wall two cells thick, and the hallway's wall line fitted 0.07 m short of it: 0.125 m
    # of wall past the line's end before the open side (3257: no cut, the bay merged into
    # the hallway, floor in no room, rooms_unseen)
    hall: Box = (-0.5, -0.7, 6.6, 0.7)
    walls = [(-0.5, 0.7, 6.6, 0.7), (-0.5, -0.7, 4.0, -0.7), (6.4, -0.7, 6.6, -0.7)]
    walls += [(-0.5, -0.7, -0.5, 0.7), (6.6, -0.7, 6.6, 0.7)]
    walls += box_walls(4.0, -3.7, 6.5, -0.7, skip="N")
    thick = (4.05, -3.7, 4.05, -0.7)
    lines = [w for w in walls if w != (6.4, -0.7, 6.6, -0.7)]
    lines = [w if w[2] != 4.0 else (-0.5, -0.7, 3.93, -0.7) for w in lines]
    st, frame = grid_states([hall, (4.0, -3.7, 6.5, -0.7)], [*walls, thick])
    seg = _segment(st, frame, lines)
    bay = region_at(seg, 5.2, -2.2)
    assert bay is not None and bay != 0 and rooms(seg) == [bay], seg.regions
    assert {0, bay} in [set(d.rooms) for d in seg.doorways], seg.doorways


def test_a_bays_open_side_off_a_short_piece_of_the_hallways_side_is_cut() -> None:
    # a bay south of the hallway at its parking end (x -0.5..2.5, y -3.7..-0.7), open from
    # the parking wall's line to x 2.0; the hallway's wall beside it only 1.5 m (x 2.0..3.5)
    # before C's door (x 3.5..4.5): off a line that short a wall across ahead ends no cut,
    # unless the line is the measured hallway's side (3256: the bay merged into the hallway)
    walls = [(-0.5, 0.7, 10.0, 0.7), (2.0, -0.7, 3.5, -0.7), (4.5, -0.7, 10.0, -0.7)]
    walls += [(-0.5, -3.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7), (-0.5, -3.7, 6.0, -3.7)]
    walls += [(2.5, -3.7, 2.5, -0.7), (6.0, -3.7, 6.0, -0.7)]
    st, frame = grid_states([HALL, (-0.5, -3.7, 6.0, -0.7)], walls)
    window = known_window(st, 2)
    seg = segment(st, frame, window, np.asarray(walls), 0.0, np.zeros(2), (-0.7, 0.7))
    bay, c = region_at(seg, 1.0, -2.2), region_at(seg, 4.2, -2.2)
    assert bay is not None and c is not None and len({0, bay, c}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted([bay, c])
    pairs = sorted(tuple(sorted(d.rooms)) for d in seg.doorways)
    assert pairs == sorted([tuple(sorted((0, bay))), tuple(sorted((0, c)))]), pairs
    # the measured hallway unknown, the short piece is still one wall with the 5.5 m past
    # C's door (wall_cuts.CHAIN_GAP: an arm's side is measured by no one): the same cut
    # (it was hallway floor before the chain)
    unmeasured = segment(st, frame, window, np.asarray(walls), 0.0, np.zeros(2))
    assert region_at(unmeasured, 1.0, -2.2) not in (None, 0)
