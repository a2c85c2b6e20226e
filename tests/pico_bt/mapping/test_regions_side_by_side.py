"""Cuts side by side too near for floor between them to be a region are one doorway
(``pico_bt.mapping.regions.SLIVER_CELLS``)."""

from __future__ import annotations

from .test_regions import box_walls, region_at, rooms, segmented


def test_two_rooms_side_walls_a_quarter_metre_apart_leave_the_hallway_whole() -> None:
    # generated hospital 7113 under emc2018: a 1.25 m hallway, PICO 0.45 m from the
    # parking wall; the room south's west wall (x 0.05) and the room north's (x 0.3) each
    # cut across the hallway, 0.25 m apart: the floor between them took no region, and the
    # start's piece of hallway (0.5 m long) joined nothing (rooms_unseen)
    hall = (-0.45, -0.625, 5.0, 0.625)
    south, north = (0.05, -3.4, 3.0, -0.625), (0.3, 0.625, 4.0, 3.6)
    walls = [(-0.45, -0.625, -0.45, 0.625), (5.0, -0.625, 5.0, 0.625)]
    walls += [(-0.45, -0.625, 0.85, -0.625), (2.1, -0.625, 5.0, -0.625)]
    walls += [(-0.45, 0.625, 1.0, 0.625), (2.2, 0.625, 5.0, 0.625)]
    walls += box_walls(*south, skip="N") + box_walls(*north, skip="S")
    seg = segmented([hall, south, north], walls)
    assert region_at(seg, 0.0, 0.0) == region_at(seg, 4.0, 0.0) == 0, seg.regions
    found = rooms(seg)
    assert len(found) == 2 and {r.depth for r in seg.regions if r.id in found} == {1}
    assert region_at(seg, 1.5, -2.0) in found and region_at(seg, 2.0, 2.0) in found
