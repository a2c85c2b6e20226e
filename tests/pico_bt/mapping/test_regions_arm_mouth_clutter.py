"""An L's second arm whose mouth clutter narrows is still hallway.

Generated course hospitals 6077 and 6098 (grid tree, realistic; ended ``rooms_not_one``,
"too long for one room"): an L hallway 1.2 m wide, a slanted obstacle leaning off the
outer corner into the second arm's mouth. The cut off the hallway's inner wall across the
mouth ended on the obstacle's tip, 0.73 m of the arm's 0.97 m (under ``ARM_CUT_SHARE``):
the arm (6.2 m long, the square piece where the arms meet on the hallway's band) was
counted as a room. A square hallway piece turns into a region as long as an arm, on the
piece's band, through a cut across the region's narrow side, however clutter narrows it.
Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import Line, region_at, rooms, segmented

# the main arm x -0.5..8 (y -0.7..0.5), the second arm south of its far end, x 6.8..8 to
# y -6.5 (1.2 m wide); a slanted obstacle leans off the arm's outer wall into its mouth,
# its tip on the line of the hallway's south wall
LINES: list[Line] = [
    (-0.5, 0.5, 8.0, 0.5), (-0.5, -0.7, 6.8, -0.7), (-0.5, -0.7, -0.5, 0.5),
    (8.0, 0.5, 8.0, -6.5), (6.8, -0.7, 6.8, -6.5), (6.8, -6.5, 8.0, -6.5),
]  # fmt: skip
FREE = [(-0.5, -0.7, 8.0, 0.5), (6.8, -6.5, 8.0, -0.7)]


def _hallway_and_rooms(obstacle: Line) -> tuple[set[int | None], list[int]]:
    seg = segmented(FREE, [*LINES, obstacle], LINES)
    points = [(0.0, 0.0), (4.0, 0.0), (7.4, 0.0), (7.4, -3.0), (7.4, -6.0)]
    return {region_at(seg, x, y) for x, y in points}, rooms(seg)


def test_an_arm_whose_mouth_clutter_narrows_is_hallway() -> None:
    hall, found = _hallway_and_rooms((8.0, -0.2, 7.55, -0.65))
    assert hall == {0} and found == [], (hall, found)


def test_an_arm_with_its_mouth_clear_is_hallway() -> None:
    # the same L, the obstacle farther into the main arm (its mouth the arm's width)
    hall, found = _hallway_and_rooms((4.0, 0.5, 3.6, 0.1))
    assert hall == {0} and found == [], (hall, found)
