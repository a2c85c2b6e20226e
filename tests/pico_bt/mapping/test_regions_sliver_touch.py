"""A sliver a cabinet's front parted from its room goes back to that room, not to a larger
one it touches across a short door.

Generated course hospital 6214 under ``emc2018`` (grid tree; ended ``rooms_not_one``): a
cut off a cabinet's front parted a 0.3 m strip of room E; the strip touched E along the
1.4 m cut and the larger room G only at the end of their door's cut, and joined G (a
sliver joined its largest neighbour): G's box then held E's floor. A sliver joins the
neighbour it touches along ``SLIVER_TOUCH`` times as much cut as its largest or more.
Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import (
    HALL,
    HALL_ENDS,
    Line,
    box_walls,
    region_at,
    rooms,
    segmented,
)

# north of the hallway: room W (x -2..2, y 0.7..4.6, its door x 0..0.8) and room E (x 2..4.6,
# its door x 3.5..4.3), a door between them in E's west wall (y 3.6..4.2); a 2 m cabinet
# along E's west wall (x 2..2.4, y 0.7..2.7), its front traced north to E's north wall
WALLS: list[Line] = [
    (-2.0, -0.7, 10.0, -0.7), *HALL_ENDS, (-0.5, 0.7, 0.0, 0.7), (0.8, 0.7, 3.5, 0.7),
    (4.3, 0.7, 10.0, 0.7), (-2.0, 0.7, -0.5, 0.7), (-2.0, 0.7, -2.0, 4.6), (-2.0, 4.6, 4.6, 4.6),
    (4.6, 0.7, 4.6, 4.6), (2.0, 0.7, 2.0, 3.6), (2.0, 4.2, 2.0, 4.6),
    *box_walls(2.0, 0.7, 2.4, 2.7),
]  # fmt: skip
FREE = [HALL, (-2.0, 0.7, 2.0, 4.6), (2.0, 0.7, 4.6, 4.6)]


def test_a_strip_behind_a_cabinet_is_its_rooms() -> None:
    seg = segmented(FREE, WALLS)
    w, e, strip = (region_at(seg, x, y) for x, y in ((0.0, 2.5), (3.5, 2.5), (2.2, 4.0)))
    assert w is not None and e is not None and len({0, w, e}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted((w, e)), seg.regions
    assert strip == e, seg.regions
