"""The narrowest door the rules allow (0.5 m) cuts two rooms apart on the grid.

The grid measures a door short: a scan's endpoints on a jamb's face fill the cell they fall
in, which can reach up to a cell (5 cm) into the opening on each side. Drawn here as the
jambs' walls running one cell on into the door, the fitted lines ending at the true jambs.
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import (
    HALL,
    HALL_ENDS,
    box_walls,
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
