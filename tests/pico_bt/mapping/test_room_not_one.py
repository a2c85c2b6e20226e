"""No one room: a region of the segmentation that is two spaces counted as one.

``room_check.rooms_not_one`` on segmentations drawn cell by cell (regions' labels on a
0.05 m grid, cuts one cell thick between them), the course's false successes among them:
generated course 3313 (a bay at the far end of a T's arm merged into the arm, the arm
counted as a room around the room beside it: "7 of 8 rooms found") and 3326 (an L-shaped
hallway cut off from the start and counted as a room, 11 m long: "5 of 6").
"""

from __future__ import annotations

import numpy as np

from pico_bt.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, GridFrame, Window
from pico_bt.mapping.regions import Region, Segmentation
from pico_bt.mapping.room_check import NOT_ONE_ROOM, TOO_EMPTY, TOO_LONG, rooms_not_one

RES = 0.05
ORIGIN = (-5.0, -5.0)
SHAPE = (300, 300)  # 15 x 15 m
FRAME = GridFrame(ORIGIN, RES, SHAPE)


CUT, WALL = -1, -2  # boxes of free cells in no region, of occupied cells


def drawn(
    boxes: dict[int, list[tuple[float, float, float, float]]],
) -> tuple[Segmentation, np.ndarray]:
    """Regions (id -> free boxes x0, y0, x1, y1, m) drawn as labels, id 0 the hallway, and
    the grid's states (the regions free, ``CUT`` boxes free in no region, ``WALL`` boxes
    occupied, the rest unknown); later boxes overwrite earlier ones."""
    labels = np.zeros(SHAPE, dtype=np.int64)
    state = np.full(SHAPE, UNKNOWN, dtype=np.int8)
    ys = ORIGIN[1] + RES * np.arange(SHAPE[0])
    xs = ORIGIN[0] + RES * np.arange(SHAPE[1])
    gx, gy = np.meshgrid(xs, ys)
    for rid, parts in boxes.items():
        for x0, y0, x1, y1 in parts:
            box = (gx >= x0 - 1e-9) & (gx < x1 - 1e-9) & (gy >= y0 - 1e-9) & (gy < y1 - 1e-9)
            labels[box] = max(rid + 1, 0)
            state[box] = OCCUPIED if rid == WALL else FREE
    regions = []
    for rid in sorted(k for k in boxes if k >= 0):
        r, c = np.nonzero(labels == rid + 1)
        pts = np.column_stack([xs[c], ys[r]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        corners = ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1]))
        inside = tuple(pts[len(pts) // 2])
        kind = "hallway" if rid == 0 else "room"
        regions.append(Region(rid, kind, corners, len(r) * RES * RES, inside, 0 if rid == 0 else 1))
    window = Window(slice(0, SHAPE[0]), slice(0, SHAPE[1]))
    return Segmentation(tuple(regions), (), labels, window, FRAME), state


HALLWAY = [(-4.0, -0.7, 8.0, 0.7)]


def test_a_room_beside_another_is_one_room() -> None:
    seg, st = drawn({0: HALLWAY, 1: [(0.0, 0.8, 3.0, 4.0)], 2: [(3.1, 0.8, 7.0, 4.0)]})
    assert rooms_not_one(seg, st, 0.0, {0, 1, 2}) == []


def test_a_bay_merged_into_an_arm_around_the_room_beside_it_is_no_one_room() -> None:
    # 3313: the arm (x 3.1..4.5) north from the hallway to y 6.5, the bay at its end (x
    # 1.5..3.1, y 4.4..6.5) not cut from it; the room beside the arm (x 1.5..3.0, y 0.8..4.3)
    # opens into it through a 0.8 m door (x 3.0..3.1, y 2..2.8). One region, arm and bay:
    # its box holds the room
    seg, st = drawn(
        {
            0: HALLWAY,
            1: [(3.1, 0.8, 4.5, 6.5), (1.5, 4.4, 3.1, 6.5)],
            2: [(1.5, 0.8, 3.0, 4.3)],
            WALL: [(3.0, 0.8, 3.1, 6.5), (1.5, 4.3, 3.1, 4.4)],
            CUT: [(3.0, 2.0, 3.1, 2.8)],
        }
    )
    out = rooms_not_one(seg, st, 0.0, {0, 1, 2})
    assert len(out) == 1 and out[0].where == NOT_ONE_ROOM
    assert seg.region_at(np.array([out[0].x, out[0].y])) == 1  # a point of the merged region


def test_a_room_longer_than_any_room_is_no_one_room() -> None:
    # 3326: the hallway's L beyond a cut near the start, 11 m along and 1.2 m wide, taken
    # for a room; and two rooms north-south through a door not cut, 6.5 m together
    seg, st = drawn({0: [(-4.0, -0.7, -3.0, 0.7)], 1: [(-2.9, -0.6, 8.0, 0.6)]})
    assert [p.where for p in rooms_not_one(seg, st, 0.0, {0, 1})] == [TOO_LONG]
    seg, st = drawn({0: HALLWAY, 1: [(0.0, 0.8, 3.0, 7.3)]})
    assert len(rooms_not_one(seg, st, 0.0, {0, 1})) == 1
    seg, st = drawn({0: HALLWAY, 1: [(0.0, 0.8, 4.5, 5.8)]})  # the largest room drawn: 4.5 x 5
    assert rooms_not_one(seg, st, 0.0, {0, 1}) == []


def test_a_corner_a_cut_parted_from_its_room_is_a_piece_of_it() -> None:
    # 3327: cuts from a triangle to the walls parted a corner off its room; the corner lies
    # inside the rest's box, but touches it across the cuts (free cells in no region)
    corner = (2.5, 2.1, 5.0, 4.6)
    rest = [(0.0, 0.8, 5.0, 4.6)]
    cuts = [(2.45, 2.05, 5.0, 2.1), (2.45, 2.05, 2.5, 4.6)]  # a cell thick
    seg, st = drawn({0: HALLWAY, 1: rest, CUT: cuts, 2: [corner]})
    assert rooms_not_one(seg, st, 0.0, {0, 1, 2}) == []
    # the same corner walled off (a cell, 0.05 m) but for a 0.8 m door is a room of its own
    # (2.5 x 2.5 m) inside the other's box
    door = [(2.45, 3.0, 2.5, 3.8)]
    seg, st = drawn({0: HALLWAY, 1: rest, WALL: cuts, 2: [corner], CUT: door})
    assert len(rooms_not_one(seg, st, 0.0, {0, 1, 2})) == 1


def test_turned_with_the_building_the_same() -> None:
    # the boxes are along the building's axis, not the grid's: a 5.5 x 3 m room and its
    # neighbour turned 30 deg with the axis are one room each; along the grid's axes the
    # first's box would be 6.3 m long
    angle = np.radians(30.0)
    labels = np.zeros(SHAPE, dtype=np.int64)
    ys = ORIGIN[1] + RES * np.arange(SHAPE[0])
    xs = ORIGIN[0] + RES * np.arange(SHAPE[1])
    gx, gy = np.meshgrid(xs, ys)
    u = np.cos(angle) * gx + np.sin(angle) * gy
    v = -np.sin(angle) * gx + np.cos(angle) * gy
    labels[(u >= 0) & (u < 5.5) & (v >= 0.8) & (v < 3.8)] = 2
    labels[(u >= 5.6) & (u < 8.5) & (v >= 0.8) & (v < 3.8)] = 3
    labels[(u >= -2) & (u < 9) & (np.abs(v) < 0.7)] = 1
    st = np.where(labels > 0, FREE, OCCUPIED).astype(np.int8)
    regions = tuple(
        Region(k - 1, "hallway" if k == 1 else "room", ((0, 0),) * 4, 1.0, (0.0, 0.0), 0)
        for k in (1, 2, 3)
    )
    seg = Segmentation(regions, (), labels, Window(slice(0, 300), slice(0, 300)), FRAME)
    assert rooms_not_one(seg, st, float(angle), {0, 1, 2}) == []
    assert len(rooms_not_one(seg, st, 0.0, {0, 1, 2})) == 1


def test_two_rooms_offset_through_a_door_not_cut_fill_too_little_of_their_box() -> None:
    # 3326: room B (x 0..2.6, y 0.8..3.5) and room E beyond it, offset (x 1.8..4.8,
    # y 3.6..6.4), through a 0.8 m door not cut (x 2..2.8 in the wall y 3.5..3.6): one
    # region 5.6 m tall, 4.8 m wide, 0.57 of its box; no other floor lies in the box
    seg, st = drawn(
        {0: HALLWAY, 1: [(0.0, 0.8, 2.6, 3.5), (1.8, 3.6, 4.8, 6.4), (2.0, 3.5, 2.8, 3.6)]}
    )
    out = rooms_not_one(seg, st, 0.0, {0, 1})
    assert len(out) == 1 and out[0].where == TOO_EMPTY
    # one room of the same size with cabinets along three walls (0.6 m deep) and a triangle
    # of clutter in it fills its box all the same
    room = [(0.0, 0.8, 4.5, 5.0)]
    cabinets = [
        (0.0, 0.8, 0.6, 2.8),
        (3.9, 2.0, 4.5, 4.0),
        (1.0, 4.4, 3.0, 5.0),
        (2.0, 2.5, 2.8, 3.2),
    ]
    seg, st = drawn({0: HALLWAY, 1: room, WALL: cabinets})
    assert rooms_not_one(seg, st, 0.0, {0, 1}) == []
