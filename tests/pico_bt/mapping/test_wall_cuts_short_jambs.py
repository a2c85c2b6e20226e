"""A door between two rooms whose whole shared wall is the door and its two jambs: the
jambs' lines are shorter than ``MIN_CUT_WALL``, yet the door is cut.

Generated course hospital 6308 (grid tree and default tree, realistic): bays A and C side
by side south of the hallway, 1.85 m deep, the wall between them a 1.15 m door between
jambs of 0.3 and 0.4 m. The localiser fitted a 0.31 m line to one jamb and none to the
other; no line of ``MIN_CUT_WALL`` cut the door, A and C were one region (5.95 x 1.85 m, a
room's box) and the tree claimed success with 5 of 6 rooms. A short line cuts when the
trace off it ends on a far jamb (a wall going on along its line), a door's width away.
Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.wall_cuts import MIN_CUT_WALL, Cut, find_cuts
from tests.pico_bt.mapping.test_regions import HALL_ENDS, Line, grid_states

# the hallway (x -0.5..10, y -0.7..0.7); bays A (x 0.2..2.85) and C (2.85..6.15) south of
# it, 1.85 m deep, open to the hallway between stubs; the wall between them at x 2.85 a
# door (y -2.25..-1.1) between a 0.3 m and a 0.4 m jamb
HALLWAY: Line = (-0.5, -0.7, 10.0, 0.7)
ROOMS: Line = (0.2, -2.55, 6.15, -0.7)
LINES: list[Line] = [
    (-0.5, 0.7, 10.0, 0.7), *HALL_ENDS, (-0.5, -0.7, 0.2, -0.7), (5.4, -0.7, 10.0, -0.7),
    (2.55, -0.7, 2.9, -0.7), (0.2, -2.55, 6.15, -2.55), (0.2, -2.55, 0.2, -0.7),
    (6.15, -2.55, 6.15, -0.7),
]  # fmt: skip
UPPER_JAMB: Line = (2.85, -1.1, 2.85, -0.7)
LOWER_JAMB: Line = (2.85, -2.55, 2.85, -2.25)


def _segmented(lines: list[Line]) -> tuple[Segmentation, list[Cut]]:
    st, frame = grid_states([HALLWAY, ROOMS], LINES + [UPPER_JAMB, LOWER_JAMB])
    fitted = np.asarray(lines, dtype=float)
    seg = segment(st, frame, known_window(st, 2), fitted, 0.0, np.zeros(2), (-0.7, 0.7))
    return seg, find_cuts(st, frame, fitted, 0.0, (-0.7, 0.7))


def test_a_door_between_short_jambs_parts_the_two_rooms() -> None:
    # the localiser's line on the upper jamb a cell short at each end (6308: 0.31 m)
    jamb: Line = (2.85, -1.08, 2.85, -0.72)
    assert 0.25 < abs(jamb[3] - jamb[1]) < MIN_CUT_WALL
    seg, _ = _segmented([*LINES, jamb])
    a, c = seg.region_at(np.array([1.5, -1.8])), seg.region_at(np.array([4.5, -1.8]))
    assert a is not None and c is not None and 0 not in (a, c), seg.regions
    assert a != c, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == sorted((a, c))
    door = [d for d in seg.doorways if set(d.rooms) == {a, c}]
    assert len(door) == 1 and 1.0 < np.hypot(*np.subtract(door[0].p2, door[0].p1)) < 1.3


def test_a_short_line_pointing_at_a_wall_across_cuts_nothing() -> None:
    # off the jamb's other end the trace crosses the hallway to its far wall (across the
    # line): no door of a short line, no cut across the hallway from it
    jamb: Line = (2.85, -1.08, 2.85, -0.72)
    _, cuts = _segmented([*LINES, jamb])
    across = [
        c
        for c in cuts
        if max(abs(c.p1[0] - 2.85), abs(c.p2[0] - 2.85)) < 0.1 and max(c.p1[1], c.p2[1]) > -0.6
    ]
    assert across == [], across
