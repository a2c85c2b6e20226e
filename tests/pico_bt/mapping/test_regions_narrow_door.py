"""Doors the grid draws imperfectly are still cut: the narrowest the rules allow (0.5 m), one
with an unseen cell at its jamb.

The grid measures a door short: a scan's endpoints on a jamb's face fill the cell they fall
in, which can reach up to a cell (5 cm) into the opening on each side. Drawn here as the
jambs' walls running one cell on into the door, the fitted lines ending at the true jambs.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import UNKNOWN, known_window
from pico_bt.mapping.regions import segment
from tests.pico_bt.mapping.test_regions import (
    HALL,
    HALL_ENDS,
    box_walls,
    grid_states,
    region_at,
    rooms,
    segmented,
)

CELL = 0.05  # m: the grid's resolution (OccupancyParams)


def test_a_half_metre_door_between_two_rooms_the_grid_measures_short_is_cut() -> None:
    # B south of the hallway (x 2.5..6, y -3.2..-0.7; door to the hallway x 4..5); C behind B
    # (y -5.2..-3.2) through a 0.5 m door x 3.0..3.5 in the wall between them, as the bundled
    # small map has it: on the grid the opening between the jambs' cells is 0.4 m
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 4.0, -0.7), (5.0, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(2.5, -5.2, 6.0, -0.7, skip="N")
    lines = [*walls, (2.5, -3.2, 3.0, -3.2), (3.5, -3.2, 6.0, -3.2)]
    drawn = [*walls, (2.5, -3.2, 3.0 + CELL, -3.2), (3.5 - CELL, -3.2, 6.0, -3.2)]
    seg = segmented([HALL, (2.5, -5.2, 6.0, -0.7)], drawn, lines)
    b, c = region_at(seg, 4.5, -2.0), region_at(seg, 4.5, -4.2)
    assert b is not None and c is not None and len({0, b, c}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted([b, c])
    pairs = sorted(tuple(sorted(d.rooms)) for d in seg.doorways)
    assert pairs == sorted([tuple(sorted((0, b))), tuple(sorted((b, c)))])
    depth = {r.id: r.depth for r in seg.regions}
    assert (depth[b], depth[c]) == (1, 2)


def test_a_door_with_an_unseen_cell_at_its_jamb_is_cut() -> None:
    # D south of the hallway (x 1..4, door x 1.9..2.9): the jamb's cells end a cell short of
    # its face, the cell at its corner, grazed by as many rays as hit it, stays unknown, and
    # the wall's line ends between them (bundled large map, seed 4: the trace from the line's
    # end stopped at that cell, D merged into the hallway, 5 of 6 rooms)
    walls = [(-0.5, 0.7, 10.0, 0.7), (2.9, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(1.0, -3.7, 4.0, -0.7, skip="N")
    lines = [*walls, (-0.5, -0.7, 1.85, -0.7)]
    st, frame = grid_states([HALL, (1.0, -3.7, 4.0, -0.7)], [*walls, (-0.5, -0.7, 1.8, -0.7)])
    r, c = frame.cells(np.array([[1.9, -0.7]]))
    st[r, c] = UNKNOWN
    seg = segment(st, frame, known_window(st, 2), np.asarray(lines), 0.0, np.zeros(2))
    room = region_at(seg, 2.5, -2.0)
    assert room is not None and room != 0 and rooms(seg) == [room], seg.regions
    assert len(seg.doorways) == 1


def test_a_door_beside_a_corner_off_a_two_metre_wall_the_grid_measures_short_is_cut() -> None:
    # A north of the hallway (x 1..4, door x 1.5..2.2); B behind A (y 3.7..6) through a 0.9 m
    # door x 3.0..3.9 that ends 0.1 m before A's east wall: the door's far side is the wall
    # across its line, which cuts only off a wall as long as a hallway's side (2 m), and A's
    # north wall west of the door is 2 m, fitted 2 cm short (bundled chain map, seed 9: no
    # cut, B merged with A, 4 of 5 rooms)
    walls = [(-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 1.5, 0.7), (2.2, 0.7, 10.0, 0.7)]
    walls += HALL_ENDS + [(1.0, 0.7, 1.0, 6.0), (4.0, 0.7, 4.0, 6.0), (1.0, 6.0, 4.0, 6.0)]
    between = [(1.0, 3.7, 3.0, 3.7), (3.9, 3.7, 4.0, 3.7)]
    lines = [*walls, (1.01, 3.7, 2.99, 3.7)]
    seg = segmented([HALL, (1.0, 0.7, 4.0, 6.0)], walls + between, lines)
    a, b = region_at(seg, 2.5, 2.2), region_at(seg, 2.5, 4.8)
    assert a is not None and b is not None and len({0, a, b}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted([a, b])
    depth = {r.id: r.depth for r in seg.regions}
    assert (depth[a], depth[b]) == (1, 2)


def test_a_cut_across_a_room_ending_at_a_doorway_does_not_join_the_room_behind() -> None:
    # generated hospital 5019 (held out): A (x 0..4.15, y -3.8..-0.7) and C (x 4.15..6.8,
    # y -4.3..-0.7) south of the hallway; A's south wall line (4 m) runs on across C to C's
    # east wall at the jamb of C's 0.95 m door (y -3.75..-2.8) into D (x 6.8..9.5); the cut
    # across C touched D through the doorway with the ring past its end: C and D merged
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 1.5, -0.7), (2.5, -0.7, 5.3, -0.7)]
    walls += [(6.0, -0.7, 10.0, -0.7)] + HALL_ENDS
    walls += [(0.0, -3.8, 4.15, -3.8), (0.0, -3.8, 0.0, -0.7), (4.15, -4.3, 4.15, -0.7)]
    walls += [(4.15, -4.3, 6.8, -4.3), (6.8, -4.8, 6.8, -3.75), (6.8, -2.8, 6.8, -0.7)]
    walls += [(6.8, -4.8, 9.5, -4.8), (9.5, -4.8, 9.5, -2.1), (6.8, -2.1, 9.5, -2.1)]
    free = [HALL, (0.0, -3.8, 4.15, -0.7), (4.15, -4.3, 6.8, -0.7), (6.8, -4.8, 9.5, -2.1)]
    seg = segmented(free, walls)
    c, d = region_at(seg, 5.5, -2.0), region_at(seg, 8.2, -3.4)
    assert c is not None and d is not None and len({0, c, d}) == 3, seg.regions
    assert len(rooms(seg)) == 3
