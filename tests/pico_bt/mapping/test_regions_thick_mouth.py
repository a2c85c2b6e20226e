"""An L's arm behind two cuts 6 cells apart across its mouth is more hallway.

Generated course hospital 9553 (default tree, realistic; ended ``rooms_unseen``, "9.0 m^2
too long for one room"): the L's second arm leaves the main arm's end; across its mouth a
cut from the hallway's north wall and, 0.3013 m farther in, one from the south wall of the
bay opening off the arm's east side (its line traced west across the arm). Cuts side by
side within ``SLIVER_CELLS`` (6 cells, 0.30 m) are one doorway; these, 6 cells apart on the
grid and 0.0013 m over on their lines, were two: the strip between them a sliver, the arm
reached from the hallway only through it, never more hallway, and counted as a room 7 m
long (a speck in the strip had parted it in two, neither going on into the arm as a
piece of hallway). A cut's line is known to half a cell (it is drawn on the grid's cells).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import segment
from tests.pico_bt.mapping.test_regions import Line, grid_states

# the main arm (x -0.5..8, y -0.7..0.7), its north wall up to the L's arm (x 6.6..8, y
# 0.7..5.5); east of the arm a bay (x 8..10.5, y 1.01..3.5) open along the arm's side, its
# south wall's line 0.31 m north of the hallway's
LINES: list[Line] = [
    (-0.5, 0.7, 6.6, 0.7), (-0.5, -0.7, 8.0, -0.7), (-0.5, -0.7, -0.5, 0.7),
    (8.0, -0.7, 8.0, 1.01), (8.0, 1.01, 10.5, 1.01), (10.5, 1.01, 10.5, 3.5),
    (8.0, 3.5, 10.5, 3.5), (8.0, 3.5, 8.0, 5.5), (6.6, 0.7, 6.6, 5.5), (6.6, 5.5, 8.0, 5.5),
]  # fmt: skip
FREE = [(-0.5, -0.7, 8.0, 0.7), (6.6, 0.7, 8.0, 5.5), (8.0, 1.01, 10.5, 3.5)]


def test_the_arm_behind_two_cuts_a_sliver_apart_is_hallway() -> None:
    # a speck of the heightmap in the strip between the two cuts (its core a cell wide once
    # eroded: two slivers, neither running on into the arm)
    st, frame = grid_states(FREE, [*LINES, (7.3, 0.85, 7.3, 0.85)])
    seg = segment(
        st, frame, known_window(st, 2), np.asarray(LINES, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip
    assert seg.region_at(np.array([3.0, 0.0])) == 0
    assert seg.region_at(np.array([7.3, 4.5])) == 0, seg.regions  # a room 4.5 m long before
    bay = seg.region_at(np.array([9.3, 2.3]))
    assert bay not in (None, 0) and [r.kind for r in seg.regions] == ["hallway", "room"]
