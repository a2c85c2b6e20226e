"""Bays side by side along the hallway's side are each cut off it, though no wall line runs
along the side between them.

Generated course hospital 3739 (grid tree, realistic; ended ``rooms_unseen``): bays C, E
and F side by side south of the hallway, their open sides between stubs of 0.1-0.3 m and
the walls between the bays; no line was fitted along the hallway's side between C's and
F's openings (the stubs are shorter than a line), so no trace crossed E's: E merged into
the hallway, floor in no room. Off a piece of the measured hallway's side the trace goes on
past each opening's far end to the next opening. Drawn in the test (``test_regions``'
helpers), the hallway's sides handed over as ``SegmentRooms`` hands them.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import segment
from tests.pico_bt.mapping.test_regions import HALL_ENDS, Line, grid_states


def test_three_bays_side_by_side_are_three_rooms() -> None:
    # the hallway (x -0.5..10, y -0.7..0.7); bays C (x 2..4.6), E (4.6..7.2), F (7.2..9.7)
    # south of it, 2.5 m deep, their open sides between 0.2 m stubs
    lines: list[Line] = [
        (-0.5, 0.7, 10.0, 0.7), *HALL_ENDS, (-0.5, -0.7, 2.0, -0.7), (9.7, -0.7, 10.0, -0.7),
        (2.0, -3.2, 2.0, -0.7), (4.6, -3.2, 4.6, -0.7), (7.2, -3.2, 7.2, -0.7),
        (9.7, -3.2, 9.7, -0.7), (2.0, -3.2, 9.7, -3.2),
    ]  # fmt: skip
    stubs: list[Line] = [
        (2.0, -0.7, 2.2, -0.7), (4.4, -0.7, 4.8, -0.7), (7.0, -0.7, 7.4, -0.7),
        (9.5, -0.7, 9.7, -0.7),
    ]  # fmt: skip
    st, frame = grid_states([(-0.5, -0.7, 10.0, 0.7), (2.0, -3.2, 9.7, -0.7)], lines + stubs)
    seg = segment(
        st, frame, known_window(st, 2), np.asarray(lines, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip
    at = [seg.region_at(np.array([x, -2.0])) for x in (3.3, 5.9, 8.4)]
    bays = sorted(a for a in at if a is not None)
    assert seg.region_at(np.array([5.0, 0.0])) == 0, seg.regions
    assert len(bays) == 3 and 0 not in bays and len(set(bays)) == 3, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == bays
