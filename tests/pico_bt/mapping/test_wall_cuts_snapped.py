"""A short wall line fitted a few degrees off the building's axis is traced along the
axis: its trace meets the door's far jamb, and does not slant on across the room beyond.

Generated course hospital 6312 (default tree, realistic; a false success, 5 of 6 rooms):
rooms C and D side by side north of the hallway, a 0.6 m door in the wall between them.
The line fitted to the door's south jamb (0.53 m) lay 5 degrees off the axis (within
``AXIS_TOLERANCE``); traced on along it, it passed the far jamb 0.14 m beside the wall and
ran 2.3 m on across D to its back wall. Through that cut, wider than a door and spanning
both sides, C and D were taken for one room. Drawn in the test (``test_regions``' helpers),
the walls true on the grid, the jamb's fitted line slanted.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.wall_cuts import find_cuts
from tests.pico_bt.mapping.test_regions import Line, grid_states

# the hallway (x -0.5..10, y -0.7..0.7); room C north of it (x 2..4.6, y 0.7..3.5, its
# door into the hallway x 3..3.6); bay D east of C (x 4.6..6.6, y 0.7..3.6), its whole
# south side open; the door between them in the wall x 4.6, y 1.15..1.75
FREE = [(-0.5, -0.7, 10.0, 0.7), (2.0, 0.7, 4.6, 3.5), (4.6, 0.7, 6.6, 3.6)]
WALLS: list[Line] = [
    (-0.5, -0.7, 10.0, -0.7), (-0.5, -0.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7),
    (-0.5, 0.7, 3.0, 0.7), (3.6, 0.7, 4.6, 0.7), (6.6, 0.7, 10.0, 0.7),
    (2.0, 0.7, 2.0, 3.5), (2.0, 3.5, 4.6, 3.5), (4.6, 3.6, 6.6, 3.6), (6.6, 0.7, 6.6, 3.6),
    (4.6, 0.7, 4.6, 1.15), (4.6, 1.75, 4.6, 3.6),
]  # fmt: skip
# the fitted lines: the south jamb's 5.6 degrees off (through its cells, leaning into D)
LINES: list[Line] = [*WALLS[:-2], (4.58, 0.69, 4.625, 1.15), (4.6, 1.75, 4.6, 3.6)]
SIDES = (-0.7, 0.7)


def test_a_slanted_jamb_line_cuts_the_door_not_the_room_beyond() -> None:
    st, frame = grid_states(FREE, WALLS)
    cuts = find_cuts(st, frame, np.asarray(LINES, dtype=float), 0.0, SIDES)
    # the cut off the jamb's north end crosses the door and ends at its far jamb (y 1.75)
    off_jamb = [c for c in cuts if np.hypot(c.p1[0] - 4.6, c.p1[1] - 1.15) < 0.1]
    assert off_jamb and all(max(c.p1[1], c.p2[1]) < 1.9 for c in off_jamb), cuts


def test_two_rooms_through_a_door_beside_a_slanted_jamb_line_are_two() -> None:
    st, frame = grid_states(FREE, WALLS)
    seg: Segmentation = segment(
        st, frame, known_window(st, 2), np.asarray(LINES, dtype=float), 0.0, np.zeros(2), SIDES
    )
    c, d = seg.region_at(np.array([3.3, 2.5])), seg.region_at(np.array([5.6, 2.5]))
    assert c is not None and d is not None and len({0, c, d}) == 3, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == sorted([c, d])
