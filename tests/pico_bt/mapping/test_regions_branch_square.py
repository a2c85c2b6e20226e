"""A T's branch whose first piece is square runs across the main arm, not along it: the
rest of the branch beyond that piece is hallway going on, not part of the bay beside it.

Generated course hospital 10511 (default tree, realistic; ended ``rooms_unseen``, "1.7 m^2
in the hallway, off its side as a bay"): the T's branch (1.5 m wide, 4.3 m long) was cut
at its mouth and, 1.5 m on, by the cut off bay B's south wall across it. That square
first piece was taken to run the way the main arm it came from runs (along the axis), so
the rest of the branch beyond it (1.4 x 2.0 m, open to B along B's 2.05 m side) was no
hallway going on; it merged with B (8.6 m^2 for a 5.4 m^2 bay) and the first piece was
left as floor off the hallway's side. The room check was honest: the model had no room
there, the branch was segmented wrong. Drawn in the test (``test_regions``' helpers), the
hallway's sides handed over as ``SegmentRooms`` hands them.
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import known_window
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.room_check import floor_in_no_room
from tests.pico_bt.mapping.test_regions import Line, grid_states

# the main arm (x -0.5..10, y -0.7..0.7); the branch north off it (x 5..6.4, up to y 5);
# bay B west of the branch (x 2.55..5, y 2.2..4.4), its east side open from y 2.25 to 4.3
# (stubs 0.05 and 0.1 m); room D east of it (x 6.4..9, y 1.3..4.75), its door y 2.9..4.0
FREE = [(-0.5, -0.7, 10.0, 0.7), (5.0, 0.7, 6.4, 5.0), (2.55, 2.2, 5.0, 4.4), (6.4, 1.3, 9.0, 4.75)]
WALLS: list[Line] = [
    (-0.5, -0.7, 10.0, -0.7), (-0.5, -0.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7),
    (-0.5, 0.7, 5.0, 0.7), (6.4, 0.7, 10.0, 0.7),
    (5.0, 0.7, 5.0, 2.25), (5.0, 4.3, 5.0, 5.0), (5.0, 5.0, 6.4, 5.0),
    (6.4, 0.7, 6.4, 2.9), (6.4, 4.0, 6.4, 5.0),
    (2.55, 2.2, 5.0, 2.2), (2.55, 4.4, 5.0, 4.4), (2.55, 2.2, 2.55, 4.4),
    (6.4, 1.3, 9.0, 1.3), (6.4, 4.75, 9.0, 4.75), (9.0, 1.3, 9.0, 4.75),
]  # fmt: skip
SIDES = (-0.7, 0.7)


def _segmented() -> tuple[Segmentation, np.ndarray]:
    st, frame = grid_states(FREE, WALLS)
    seg = segment(
        st, frame, known_window(st, 2), np.asarray(WALLS, dtype=float), 0.0, np.zeros(2), SIDES
    )
    return seg, st


def test_a_branch_past_its_square_first_piece_is_hallway_and_the_bay_beside_it_a_room() -> None:
    seg, _ = _segmented()
    branch = [seg.region_at(np.array([5.7, y])) for y in (1.4, 3.3, 4.7)]
    bay, room = seg.region_at(np.array([3.8, 3.3])), seg.region_at(np.array([7.7, 3.0]))
    assert branch == [0, 0, 0], seg.regions
    assert bay is not None and room is not None and len({0, bay, room}) == 3, seg.regions
    assert sorted(r.id for r in seg.regions if r.kind == "room") == sorted([bay, room])
    # the bay is the bay alone (2.45 x 2.2 m), not the branch beside it too
    assert next(r.area for r in seg.regions if r.id == bay) < 6.0


def test_no_floor_of_the_branch_is_left_off_the_hallway() -> None:
    seg, st = _segmented()
    joined = {r.id for r in seg.regions if r.depth >= 0}
    assert floor_in_no_room(seg, st, joined, 0.0, 1.4, SIDES) == []
