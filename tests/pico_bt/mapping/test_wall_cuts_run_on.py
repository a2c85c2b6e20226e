"""A bay's open side is cut though the wall runs on past the line's end: the rest of a
wall the localiser fitted no line to, a thick corner turning away from the floor.

Generated course hospitals 3614, 3717, 3725 (grid tree, realistic; each ended
``rooms_unseen``, no room counted): off the hallway's side line, the trace to the wall
across a bay's open side met occupied cells on the line beyond ``CORNER_SKIP`` and stopped
("a corner"): in 3717 0.76 m of the hallway's side between the fitted line's end and the
bay's stub; in 3614 the 0.2 m thick side wall of the room beside the bay. The bay merged
into the hallway, floor in no room. Passed over now when the floor the trace comes out on
is the floor beside the line's end; a wall across the line's end (the room behind it)
still stops the trace. Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.wall_cuts import find_cuts
from tests.pico_bt.mapping.test_regions import Line, grid_states, region_at, rooms, segmented


def _thick(x0: float, x1: float, y0: float, y1: float) -> list[Line]:
    """A wall along y from ``x0`` to ``x1`` thick, drawn as lines a cell apart."""
    return [(float(x), y0, float(x), y1) for x in np.arange(x0, x1 + 1e-9, 0.05)]


def test_a_bay_behind_a_thick_corner_is_cut_off_the_hallway() -> None:
    # the hallway (x -0.5..10, y -0.7..0.7); the bay at its west end (x -0.5..1.5,
    # y 0.7..3.2), its whole 2 m south side open; room R east of it (x 1.7..5), its door
    # into the hallway x 3..3.8, between them a wall 0.2 m thick (x 1.5..1.7)
    lines: list[Line] = [
        (-0.5, -0.7, 10.0, -0.7), (-0.5, -0.7, -0.5, 3.2), (10.0, -0.7, 10.0, 0.7),
        (1.7, 0.7, 3.0, 0.7), (3.8, 0.7, 10.0, 0.7),
        (-0.5, 3.2, 1.5, 3.2), (1.5, 0.7, 1.5, 3.2), (1.7, 0.7, 1.7, 3.2),
        (1.7, 3.2, 5.0, 3.2), (5.0, 0.7, 5.0, 3.2),
    ]  # fmt: skip
    walls = lines + _thick(1.5, 1.7, 0.7, 3.2)
    free = [(-0.5, -0.7, 10.0, 0.7), (-0.5, 0.7, 1.5, 3.2), (1.7, 0.7, 5.0, 3.2)]
    seg = segmented(free, walls, lines)
    bay, room = region_at(seg, 0.5, 2.0), region_at(seg, 3.4, 2.0)
    assert region_at(seg, 0.5, 0.0) == region_at(seg, 8.0, 0.0) == 0, seg.regions
    assert bay is not None and room is not None and len({0, bay, room}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted([bay, room])


def test_a_bay_past_wall_the_line_was_not_fitted_to_is_cut_off_the_hallway() -> None:
    # the bay south of the hallway (x 5.2..8.2, y -3.2..-0.7), its open side 2.5 m between
    # 0.25 m stubs (x 5.45..7.95); the hallway's south wall fitted 0.75 m short of the west
    # stub and 0.65 m short of the east one: from neither line end is the bay's far side
    # within CUT_RANGE but past the wall
    lines: list[Line] = [
        (-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7),
        (-0.5, -0.7, 4.7, -0.7), (8.6, -0.7, 10.0, -0.7),
        (5.2, -3.2, 5.2, -0.7), (8.2, -3.2, 8.2, -0.7), (5.2, -3.2, 8.2, -3.2),
    ]  # fmt: skip
    walls = [*lines, (4.7, -0.7, 5.45, -0.7), (7.95, -0.7, 8.6, -0.7)]
    free = [(-0.5, -0.7, 10.0, 0.7), (5.2, -3.2, 8.2, -0.7)]
    seg = segmented(free, walls, lines)
    bay = region_at(seg, 6.7, -2.0)
    assert region_at(seg, 0.0, 0.0) == region_at(seg, 9.0, 0.0) == 0, seg.regions
    assert bay is not None and bay != 0 and rooms(seg) == [bay], seg.regions


def test_a_wall_across_the_lines_end_still_stops_the_trace() -> None:
    # the hallway's north wall ends at its east end wall, 0.2 m thick (x 10..10.2), a room
    # behind it (x 10.2..12.5, y -0.7..1.5): no cut through the wall across that room
    lines: list[Line] = [(-0.5, 0.7, 10.0, 0.7), (10.0, -0.7, 10.0, 0.7), (10.2, -0.7, 10.2, 1.5)]
    walls = lines + _thick(10.0, 10.2, -0.7, 0.7)
    st, frame = grid_states([(-0.5, -0.7, 10.0, 0.7), (10.2, -0.7, 11.9, 1.5)], walls)
    cuts = find_cuts(st, frame, np.asarray(lines, dtype=float), 0.0)
    assert not [c for c in cuts if max(c.p1[0], c.p2[0]) > 10.1], cuts
