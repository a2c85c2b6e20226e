"""Two bays' open sides side by side along a wall no measured hallway side runs on, a stub
between them: both are cut.

Generated course hospital 6210 under ``emc2018`` (grid tree; ended ``rooms_not_one``): the
T's branch (not the hallway PICO measured, so its walls are no hallway side) had bays E and
F side by side along its east wall, a 0.35 m stub between their open sides; the wall past
F's 2.05 m opening was fitted 0.3 m. The trace off the branch's wall cut E's opening up to
the stub and stopped; nothing cut F's, and F and the branch were one region. The trace off
any line goes on past a stub (``wall_cuts.STUB_RUN``) to the next opening on the line.
Drawn in the test (``test_regions``' helpers), no hallway sides handed over.
"""

from __future__ import annotations

from tests.pico_bt.mapping.test_regions import Line, region_at, rooms, segmented

# a hallway x -0.5..7.7 (y -0.7..0.7); bays E (x 3..5.1) and F (5.1..7.4) south of it,
# 2.5 m deep, their open sides x 3..4.95 and 5.3..7.35 with a 0.35 m stub between them and
# 0.35 m of the hallway's wall past F's
WALLS: list[Line] = [
    (-0.5, 0.7, 7.7, 0.7), (-0.5, -0.7, -0.5, 0.7), (7.7, -0.7, 7.7, 0.7),
    (-0.5, -0.7, 3.0, -0.7), (4.95, -0.7, 5.3, -0.7), (7.35, -0.7, 7.7, -0.7),
    (3.0, -3.2, 3.0, -0.7), (5.1, -3.2, 5.1, -0.7), (7.4, -3.2, 7.4, -0.7),
    (3.0, -3.2, 7.4, -3.2),
]  # fmt: skip
FREE = [(-0.5, -0.7, 7.7, 0.7), (3.0, -3.2, 7.4, -0.7)]


def test_two_bays_either_side_of_a_stub_are_two_rooms() -> None:
    seg = segmented(FREE, WALLS)
    e, f = region_at(seg, 4.0, -2.0), region_at(seg, 6.2, -2.0)
    hall = {region_at(seg, x, 0.0) for x in (0.0, 4.0, 6.2, 7.5)}
    assert hall == {0}, seg.regions
    assert e is not None and f is not None and len({0, e, f}) == 3, seg.regions
    assert sorted(rooms(seg)) == sorted((e, f)), seg.regions


def test_a_door_then_a_wall_across_cuts_one_opening() -> None:
    # a room's door (x 1..2) in its north wall, the wall past the far jamb turning south
    # 0.3 m on (the room's corner): nothing past the jamb to cut
    walls: list[Line] = [
        (-0.5, 0.7, 7.7, 0.7), (-0.5, -0.7, -0.5, 0.7), (7.7, -0.7, 7.7, 0.7),
        (-0.5, -0.7, 1.0, -0.7), (2.0, -0.7, 7.7, -0.7),
        (0.0, -3.2, 0.0, -0.7), (2.3, -3.2, 2.3, -0.7), (0.0, -3.2, 2.3, -3.2),
    ]  # fmt: skip
    seg = segmented([(-0.5, -0.7, 7.7, 0.7), (0.0, -3.2, 2.3, -0.7)], walls)
    room = region_at(seg, 1.2, -2.0)
    assert room not in (None, 0) and rooms(seg) == [room], seg.regions
    assert region_at(seg, 5.0, 0.0) == 0
