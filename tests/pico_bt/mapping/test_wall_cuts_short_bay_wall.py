"""A bay's side wall that ends a little short of the hallway's side line still ends the
trace along that side: the bay's open side is cut.

Generated course hospital 3438 (grid tree, realistic; ended ``rooms_unseen``, 0 of 6 rooms):
bays C and E side by side south of the hallway, no stub between them; on the grid the wall
between them and E's far side wall ended 0.1 m short of the line of the hallway's side
(the line fitted to the hallway's face of a wall up to 4 px thick, the walls' end faces
grazed by the rays along the side), so the trace along the side, one cell either side of
its line, passed over both and ran on to the hallway's end wall, past ``CUT_RANGE``: the
bays merged into the hallway. Drawn in the test (``test_regions``' helpers), the hallway's
sides handed over as ``SegmentRooms`` hands them.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from tests.pico_bt.mapping.test_regions import Line, grid_states

HALL_END = 7.7  # m: the hallway's east end wall, 0.2 m past bay E's east wall


def _segmented(short: float) -> Segmentation:
    # the hallway (x -0.5..7.7, y -0.7..0.7); bays C (x 2..4.8) and E (4.8..7.5) south of
    # it, 2.5 m deep; C's open side from a 0.25 m stub to the wall between the bays, E's
    # from that wall to its east wall; those two walls end ``short`` (m) below the side
    lines: list[Line] = [
        (-0.5, 0.7, HALL_END, 0.7), (-0.5, -0.7, -0.5, 0.7), (HALL_END, -0.7, HALL_END, 0.7),
        (-0.5, -0.7, 2.25, -0.7), (7.5, -0.7, HALL_END, -0.7),
        (2.0, -3.2, 2.0, -0.7), (4.8, -3.2, 4.8, -0.7 - short), (7.5, -3.2, 7.5, -0.7 - short),
        (2.0, -3.2, 7.5, -3.2),
    ]  # fmt: skip
    st, frame = grid_states([(-0.5, -0.7, HALL_END, 0.7), (2.0, -3.2, 7.5, -0.7)], lines)
    return segment(
        st, frame, known_window(st, 2), np.asarray(lines, dtype=float), 0.0, np.zeros(2),
        (-0.7, 0.7),
    )  # fmt: skip


def _bays(seg: Segmentation) -> list[int | None]:
    return [seg.region_at(np.array([x, -2.0])) for x in (3.4, 6.1)]


def test_bays_whose_side_walls_end_short_of_the_hallways_side_are_rooms() -> None:
    seg = _segmented(0.1)
    bays = _bays(seg)
    assert seg.region_at(np.array([1.0, 0.0])) == seg.region_at(np.array([7.0, 0.0])) == 0
    assert None not in bays and 0 not in bays and len(set(bays)) == 2, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == sorted(bays)  # type: ignore[type-var]


def test_bays_whose_side_walls_reach_the_hallways_side_are_rooms() -> None:
    # the same with the walls drawn to the side's line (as before the fix)
    seg = _segmented(0.0)
    bays = _bays(seg)
    assert None not in bays and 0 not in bays and len(set(bays)) == 2, seg.regions
