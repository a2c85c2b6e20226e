"""A gap of a cell or two in the raster of a wall past its fitted line's end is more wall,
not an opening: the trace goes on to the bay's open side beyond it.

Generated course hospital 9616 (default tree, realistic; ended ``rooms_unseen``, "14.2 m^2
too long for one room"): the L's second arm, room C beside it, then bay D, its 2.05 m side
open to the arm between a 0.3 m stub and the arm's wall going on. The line fitted to the
arm's side wall beside C ended 0.43 m short of the wall between C and D; past the corner
the stub's cells lay a cell farther out than the wall the line was fitted to, so the trace
off the line's end came out on free floor for 0.1 m, met the stub a cell beside the line
and stopped there (a "cut" under ``MIN_CUT``). No cut crossed D's open side (no line was
fitted to the arm's wall north of it): the arm and D one region, too long for a room.
Drawn in the test (``test_regions``' helpers), the hallway's sides handed over as
``SegmentRooms`` hands them.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.wall_cuts import find_cuts
from tests.pico_bt.mapping.test_regions import Line, grid_states

# the L: the main arm (x -0.5..8, y -0.7..0.7), the second arm north off its end (x 6.6..8,
# up to y 6.7); east of the arm room C (x 8.1..10.5, y 0.7..2.95; its door into the arm
# y 0.9..1.7) and bay D (x 8..10.5, y 3.0..5.5), D's west side open to the arm from the
# top of a stub (y 3.3) to the arm's wall going on (y 5.3)
FREE = [(-0.5, -0.7, 8.0, 0.7), (6.6, 0.7, 8.0, 6.7), (8.1, 0.7, 10.5, 2.9), (8.0, 3.0, 10.5, 5.5)]
LINES: list[Line] = [
    (-0.5, -0.7, 8.0, -0.7), (-0.5, 0.7, 6.6, 0.7), (-0.5, -0.7, -0.5, 0.7),
    (6.6, 0.7, 6.6, 6.7), (6.6, 6.7, 8.0, 6.7), (8.0, -0.7, 8.0, 0.9),
    # the arm's side wall beside C, fitted 0.25 m short of its end (y 2.85)
    (8.0, 1.7, 8.0, 2.6),
    (8.0, 0.7, 10.5, 0.7), (10.5, 0.7, 10.5, 5.5), (8.1, 2.95, 10.5, 2.95), (8.0, 5.5, 10.5, 5.5),
]  # fmt: skip
# on the grid: the side wall drawn to y 2.85, then the stub a cell farther out (x 8.05,
# y 2.95..3.3): a cell of free floor on the line between them; the arm's wall north of D
# (y 5.3..6.7) has no line fitted
WALLS: list[Line] = [*LINES, (8.0, 2.6, 8.0, 2.85), (8.05, 2.95, 8.05, 3.3), (8.0, 5.3, 8.0, 6.7)]


def _segmented() -> Segmentation:
    st, frame = grid_states(FREE, WALLS)
    return segment(
        st, frame, known_window(st, 2), np.asarray(LINES, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip


def test_the_trace_off_a_line_goes_on_over_a_gap_in_its_walls_raster() -> None:
    st, frame = grid_states(FREE, WALLS)
    cuts = find_cuts(st, frame, np.asarray(LINES, dtype=float), 0.0, (-0.7, 0.7))
    # a cut along x 8 across D's open side, from the stub's top to the wall going on
    side = [c for c in cuts if abs(c.p1[0] - 8.0) < 0.1 and abs(c.p2[0] - 8.0) < 0.1]
    spans = [sorted((c.p1[1], c.p2[1])) for c in side]
    assert any(lo < 3.5 and hi > 5.1 for lo, hi in spans), cuts


def test_a_bay_past_a_gap_in_the_arms_wall_is_a_room_and_the_arm_hallway() -> None:
    seg = _segmented()
    arm, bay, room = (seg.region_at(np.array(p)) for p in ((7.3, 4.5), (9.3, 4.2), (9.3, 1.8)))
    assert seg.region_at(np.array([0.0, 0.0])) == arm == 0, seg.regions
    assert bay is not None and room is not None and len({0, bay, room}) == 3, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == sorted([bay, room])
