"""A square piece of a T's arm runs along the arm: a room opening off the arm's side is a
room, not more hallway.

Generated course hospital 3801 (a false success, "7 of 8 rooms found"): room E, 2.8 m by
1.7 m, opens with its whole 1.7 m side onto the arm; the cuts off its north and south walls
across the arm leave a piece of the arm about as long as it is wide, whose box says
nothing about which way it runs. Taken along the building's axis (the hallway's at the
start), room E beside it, as narrow as a hallway and in the same band, was "the hallway
going on": merged into the hallway, its centre in no room, success claimed with a room
unseen. The piece runs the way the hallway came into it: across the cut that joined it.
Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import HALL_ENDS, Line, region_at, rooms, segmented


def test_a_room_off_a_square_piece_of_an_arm_is_a_room() -> None:
    # the hallway (x -0.5..10, y -0.7..0.7); the arm north from it, x 5..6.2, y 0.7..7;
    # room E east of the arm (x 6.2..9, y 1.5..3.2), its whole west side open to the arm
    walls: list[Line] = [
        (-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 5.0, 0.7), (6.2, 0.7, 10.0, 0.7), *HALL_ENDS,
        (5.0, 0.7, 5.0, 7.0), (5.0, 7.0, 6.2, 7.0),
        (6.2, 0.7, 6.2, 1.5), (6.2, 3.2, 6.2, 7.0),
        (6.2, 1.5, 9.0, 1.5), (6.2, 3.2, 9.0, 3.2), (9.0, 1.5, 9.0, 3.2),
    ]  # fmt: skip
    free = [(-0.5, -0.7, 10.0, 0.7), (5.0, 0.7, 6.2, 7.0), (6.2, 1.5, 9.0, 3.2)]
    seg = segmented(free, walls)
    # the arm, its square piece beside the room among it, is hallway
    assert region_at(seg, 5.6, 1.0) == region_at(seg, 5.6, 2.3) == region_at(seg, 5.6, 5.0) == 0
    room = region_at(seg, 7.6, 2.3)
    assert room is not None and room != 0, seg.regions
    assert rooms(seg) == [room], seg.regions
