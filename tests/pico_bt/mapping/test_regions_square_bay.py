"""A square bay as wide as a hallway is a room, not the square where the hallway's arms meet.

Generated course hospital 9595 (default tree, realistic; a false success, "7 of 8 rooms"):
bay E, 1.8 x 1.8 m, open to the hallway along its whole side, its floor 1.61 x 1.67 m on
the grid: within a hallway's width both ways, so "about square", and the cut across its
open side spanned its narrow side: taken for the square where arms meet, more hallway, and
E was never counted. A square where arms meet opens on across another side as wide as a
hallway; the bay opens on only through a door (0.6 m, into the room beside it).
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import segment
from pico_bt.mapping.room_check import floor_in_no_room
from tests.pico_bt.mapping.test_regions import HALL, HALL_ENDS, Line, grid_states

# the bay (x 4..5.65, y 0.7..2.35) north of the hallway, its whole south side open; a room
# east of it (x 5.65..8.65, y 0.7..3.7) through a 0.6 m door in the wall x 5.65 and a door
# from the hallway
LINES: list[Line] = [
    *HALL_ENDS, (-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 4.0, 0.7), (5.65, 0.7, 6.5, 0.7),
    (7.3, 0.7, 10.0, 0.7), (4.0, 0.7, 4.0, 2.35), (4.0, 2.35, 5.65, 2.35),
    (5.65, 0.7, 5.65, 1.3), (5.65, 1.9, 5.65, 3.7), (5.65, 3.7, 8.65, 3.7),
    (8.65, 0.7, 8.65, 3.7),
]  # fmt: skip
FREE = [HALL, (4.0, 0.7, 5.65, 2.35), (5.65, 0.7, 8.65, 3.7)]


def test_a_square_bay_opening_on_only_through_a_door_is_a_room() -> None:
    st, frame = grid_states(FREE, LINES)
    seg = segment(
        st, frame, known_window(st, 2), np.asarray(LINES, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip
    bay = seg.region_at(np.array([4.8, 1.6]))
    room = seg.region_at(np.array([7.2, 2.5]))
    assert seg.region_at(np.array([2.0, 0.0])) == 0, seg.regions
    assert bay not in (None, 0), seg.regions  # the hallway took it before
    assert room not in (None, 0, bay), seg.regions
    assert {(0, bay), (bay, room)} <= {tuple(sorted(d.rooms)) for d in seg.doorways}
    assert floor_in_no_room(seg, st, {r.id for r in seg.regions}, 0.0, 1.4) == []


def test_the_square_where_arms_meet_is_still_hallway() -> None:
    # the same bay's floor running on south as an arm 1.65 m wide (x 4..5.65, y -5..-0.7):
    # a T, the square at the foot of the bay is where the arms meet, and the bay's own
    # square opens on only through its door
    lines = [ln for ln in LINES if ln != (-0.5, -0.7, 10.0, -0.7)]
    lines += [(-0.5, -0.7, 4.0, -0.7), (5.65, -0.7, 10.0, -0.7), (4.0, -5.0, 4.0, -0.7)]
    lines += [(5.65, -5.0, 5.65, -0.7), (4.0, -5.0, 5.65, -5.0)]
    st, frame = grid_states([*FREE, (4.0, -5.0, 5.65, -0.7)], lines)
    seg = segment(
        st, frame, known_window(st, 2), np.asarray(lines, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip
    assert seg.region_at(np.array([4.8, 0.0])) == 0, seg.regions
    assert seg.region_at(np.array([4.8, -4.0])) == 0, seg.regions
    assert seg.region_at(np.array([4.8, 1.6])) not in (None, 0), seg.regions
