"""A bay at the far end of a T's arm is cut off the arm, though the arm's side wall is in
pieces shorter than a hallway's side (doors between them).

Generated course hospital 3313 (a false success, "7 of 8 rooms found"): the arm's west wall
in pieces of 1.58 and 1.33 m between two doors (5.4 m together); off its far piece the
trace to the arm's end wall, a wall across the line, was no cut (only a line as long as a
hallway's side cuts up to one), so the bay and the arm were one region, counted as a room
whose centre lay in the room beside the arm. Drawn in the test (``test_regions``' helpers).
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import HALL_ENDS, Line, region_at, segmented


def test_a_bay_at_an_arms_end_is_cut_off_the_arm() -> None:
    # the hallway (x -0.5..10, y -0.7..0.7); the arm north from it, x 5..6.4, y 0.7..6.5;
    # room R west of the arm (x 3..5, y 0.7..4.4) with a 0.8 m door into it (y 2..2.8)
    # and one into the bay (x 3.9..4.7); the bay west of the arm's end (x 3..5, y 4.5..6.5),
    # its whole east side open to the arm
    walls: list[Line] = [
        (-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 3.0, 0.7), (6.4, 0.7, 10.0, 0.7), *HALL_ENDS,
        (3.0, 0.7, 3.0, 6.5), (3.0, 6.5, 6.4, 6.5), (6.4, 0.7, 6.4, 6.5),
        (3.0, 0.7, 5.0, 0.7), (3.0, 4.45, 3.9, 4.45), (4.7, 4.45, 5.0, 4.45),
        (5.0, 0.7, 5.0, 2.0), (5.0, 2.8, 5.0, 4.45),
    ]  # fmt: skip
    free = [(-0.5, -0.7, 10.0, 0.7), (5.0, 0.7, 6.4, 6.5), (3.0, 0.7, 5.0, 6.5)]
    seg = segmented(free, walls)
    arm, room, bay = region_at(seg, 5.7, 3.0), region_at(seg, 4.0, 2.5), region_at(seg, 4.0, 5.5)
    assert arm == region_at(seg, 5.7, 0.0) == region_at(seg, 5.7, 5.5) == 0, seg.regions
    assert room is not None and bay is not None and len({0, room, bay}) == 3, seg.regions
    assert sorted(r.kind for r in seg.regions) == ["hallway", "room", "room"]
