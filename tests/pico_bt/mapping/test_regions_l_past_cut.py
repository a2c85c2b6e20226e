"""An L-shaped hallway past a cut across it near the start is still hallway.

Generated course hospital 3326 (a false success, "5 of 6 rooms found"): a bay's side wall
beside the start, traced past its end across the hallway, cut the start's 1.2 m^2 off the
rest; the rest, the whole L (11 m by 6 m), was no hallway by its box, so it was counted as
a room. Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import region_at, rooms, segmented


def test_an_l_hallway_past_a_cut_beside_the_start_is_hallway() -> None:
    # the L of test_an_l_arm_is_hallway (x -0.5..8, then north x 6.6..8 to y 5.7) with a
    # bay north of the start (x 0.3..2.5, y 0.7..3.2), its whole south side open: its side
    # walls traced south cut across the hallway at x 0.3 and 2.5. A slanted wall leans off
    # the L's inner corner (6.2, 0.7)-(6.6, 1.1): the corner's walls are fitted short of it
    # and cut nothing there, so the hallway past x 2.5, both arms, is one region
    lines = [
        (-0.5, -0.7, 8.0, -0.7), (-0.5, 0.7, 0.3, 0.7), (2.5, 0.7, 6.2, 0.7),
        (8.0, -0.7, 8.0, 5.7), (6.6, 1.1, 6.6, 5.7), (6.6, 5.7, 8.0, 5.7), (-0.5, -0.7, -0.5, 0.7),
        (0.3, 0.7, 0.3, 3.2), (0.3, 3.2, 2.5, 3.2), (2.5, 3.2, 2.5, 0.7),
    ]  # fmt: skip
    walls = [*lines, (6.2, 0.7, 6.6, 0.7), (6.6, 0.7, 6.6, 1.1), (6.2, 0.7, 6.6, 1.1)]
    free = [(-0.5, -0.7, 8.0, 0.7), (6.6, 0.7, 8.0, 5.7), (0.3, 0.7, 2.5, 3.2)]
    seg = segmented(free, walls, lines)
    hall = {region_at(seg, x, y) for x, y in [(0.0, 0.0), (4.0, 0.0), (7.3, 0.0), (7.3, 5.0)]}
    assert hall == {0}, seg.regions
    bay = region_at(seg, 1.4, 2.0)
    assert bay is not None and rooms(seg) == [bay], seg.regions
