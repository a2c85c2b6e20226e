"""A region as narrow as a hallway and longer than any room, entered across its narrow
side, is an arm of the hallway however short the cut into it.

Generated course hospital 10711 under emc2018 (default tree; ended ``rooms_unseen``, "7.0
m^2 too long for one room"): an L hallway 1.2 m wide, an obstacle leaning into the corner
where the second arm leaves the main arm's end. The cut across the arm's mouth, off the
main arm's inner wall, ended on the obstacle: 0.65 m of the arm's 1.17 m, under
``ARM_CUT_SHARE``; no cut parted the corner from the main arm (no square piece to turn
into the arm). The arm, 6.6 m long, was counted as a room too long for one. At function
level with the run's boxes (the axis frame, m) and cut.
"""

from __future__ import annotations

from pico_bt.mapping.regions import _more_hallway
from pico_bt.mapping.wall_cuts import Cut

# the main arm to the corner (u -0.45..9.7, v -0.7..0.45), the second arm north of it
# (u 8.5..9.67, v 0.5..7.1); the mouth's cut along u, from the inner wall to the obstacle
MAIN = (-0.45, 9.7, -0.7, 0.45)
MOUTH = Cut((8.53, 0.48), (9.18, 0.48))


def test_an_arm_longer_than_any_room_is_hallway_through_a_short_cut() -> None:
    assert _more_hallway(MAIN, (8.5, 9.67, 0.5, 7.1), MOUTH, 0.0)


def test_a_narrow_room_through_a_door_at_its_end_is_no_hallway() -> None:
    # a room as narrow as a hallway but as long as a room (4.5 m), its door at its end
    assert not _more_hallway(MAIN, (8.5, 9.67, 0.5, 5.0), MOUTH, 0.0)


def test_a_long_region_beside_the_hallway_through_a_door_on_its_long_side_is_no_hallway() -> None:
    # a strip as long as the L's arm but along the main arm, entered through a door in the
    # main arm's side (its long side)
    assert not _more_hallway(MAIN, (1.0, 7.5, 0.5, 1.7), Cut((3.0, 0.48), (3.65, 0.48)), 0.0)
