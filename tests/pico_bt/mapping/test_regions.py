"""Rooms, bays and doorways from the occupancy grid (``pico_bt.mapping.regions``).

Each grid is drawn in the test: free boxes, walls drawn occupied (one cell thick, as a
course heightmap's thinnest wall), the wall lines handed over as the localiser would fit
them. The course's hospitals score a room when an explored region's centre lies in it, so
every room and bay must be one region of its own, however many doorways lead into it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pico_bt.mapping.occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    GridFrame,
    OccupancyParams,
    known_window,
    new_grid,
    states,
)
from pico_bt.mapping.regions import Segmentation, segment
from pico_bt.mapping.wall_cuts import wall_pieces

PARAMS = OccupancyParams(x_range=(-2.0, 12.0), y_range=(-8.0, 8.0))
Box = tuple[float, float, float, float]
Line = tuple[float, float, float, float]

# a straight hallway 1.4 m wide from the parking wall (x -0.5) to x 10, the start at the origin
HALL: Box = (-0.5, -0.7, 10.0, 0.7)
HALL_ENDS: list[Line] = [(-0.5, -0.7, -0.5, 0.7), (10.0, -0.7, 10.0, 0.7)]


def grid_from_text(rows: Sequence[str], res: float, pad: int) -> tuple[np.ndarray, GridFrame]:
    """A run's grid drawn as text (``.`` free, ``#`` occupied, space unknown; the first row
    the top), ringed by ``pad`` cells of unknown (a trace must lie on the grid), with its frame
    (the drawing's bottom-left corner at the origin)."""
    code = {".": FREE, "#": OCCUPIED, " ": UNKNOWN}
    width = max(len(r) for r in rows)
    st = np.array([[code[ch] for ch in r.ljust(width)] for r in rows[::-1]], dtype=np.int8)
    st = np.pad(st, pad, constant_values=UNKNOWN)
    return st, GridFrame((-pad * res, -pad * res), res, st.shape)


def grid_states(
    free: list[Box],
    walls: list[Line],
    gaps: Sequence[Box] = (),
) -> tuple[np.ndarray, GridFrame]:
    """The cell states of a grid with ``free`` boxes, ``walls`` occupied, then ``gaps``
    (boxes) free again; and its frame."""
    frame, logodds = new_grid(PARAMS)
    res = frame.resolution
    rows, cols = frame.shape
    gx, gy = np.meshgrid(
        frame.origin[0] + res * np.arange(cols), frame.origin[1] + res * np.arange(rows)
    )
    for x0, y0, x1, y1 in free:
        logodds[(gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)] = -2.0
    for w in walls:
        a, b = np.asarray(w[0:2]), np.asarray(w[2:4])
        n = int(math.ceil(float(np.hypot(*(b - a))) / (res / 4))) + 1
        r, c = frame.cells(a + np.linspace(0, 1, n)[:, None] * (b - a))
        logodds[r, c] = 2.0
    for x0, y0, x1, y1 in gaps:
        logodds[(gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)] = -2.0
    return states(logodds, PARAMS), frame


def segmented(
    free: list[Box],
    walls: list[Line],
    lines: list[Line] | None = None,
    gaps: Sequence[Box] = (),
) -> Segmentation:
    """The segmentation of the drawn grid; ``lines`` the fitted wall lines (the walls)."""
    st, frame = grid_states(free, walls, gaps)
    fitted = np.asarray(walls if lines is None else lines, dtype=float)
    return segment(st, frame, known_window(st, 2), fitted, 0.0, np.zeros(2))


def region_at(seg: Segmentation, x: float, y: float) -> int | None:
    return seg.region_at(np.array([x, y]))


def rooms(seg: Segmentation) -> list[int]:
    return [r.id for r in seg.regions if r.kind == "room"]


def box_walls(x0: float, y0: float, x1: float, y1: float, *, skip: str = "") -> list[Line]:
    """A room's four walls; the sides in ``skip`` (N, S, E, W) left to the caller."""
    sides = {
        "S": (x0, y0, x1, y0),
        "N": (x0, y1, x1, y1),
        "W": (x0, y0, x0, y1),
        "E": (x1, y0, x1, y1),
    }
    return [w for k, w in sides.items() if k not in skip]


def test_a_bay_as_narrow_as_a_hallway_is_a_room_of_its_own() -> None:
    # a bay 1.5 m wide and 2.5 m deep off the hallway's south side, its whole 1.5 m side open:
    # as narrow as a hallway's arm, but it is a bay
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 4.0, -0.7), (5.5, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(4.0, -3.2, 5.5, -0.7, skip="N")
    seg = segmented([HALL, (4.0, -3.2, 5.5, -0.7)], walls)
    bay = region_at(seg, 4.75, -2.0)
    assert bay is not None and bay != region_at(seg, 4.75, 0.0), seg.regions
    assert rooms(seg) == [bay]
    assert [round(math.dist(d.p1, d.p2), 1) for d in seg.doorways] == [1.5]


def test_the_hallway_past_clutter_that_narrows_it_is_still_hallway() -> None:
    # a room south of the hallway (x 6..9, its door x 6.5..7.3); its west wall's line runs on
    # across the hallway and meets a slanted obstacle leaning off the north wall: the cut
    # there is the 1 m passage beside the obstacle, not the hallway's width
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 6.5, -0.7), (7.3, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(6.0, -3.7, 9.0, -0.7, skip="N")
    obstacle = (5.5, 0.7, 6.5, -0.1)
    seg = segmented([HALL, (6.0, -3.7, 9.0, -0.7)], [*walls, obstacle])
    hallway = region_at(seg, 0.0, 0.0)
    assert region_at(seg, 9.0, 0.0) == hallway == 0, seg.regions
    assert len(rooms(seg)) == 1 and region_at(seg, 7.5, -2.0) in rooms(seg)


def test_an_l_arm_is_hallway() -> None:
    # the L: the second arm (x 6.6..8, 5 m long) leaves the main arm's far end to the north
    walls = [
        (-0.5, -0.7, 8.0, -0.7), (-0.5, 0.7, 6.6, 0.7), (8.0, -0.7, 8.0, 5.7),
        (6.6, 0.7, 6.6, 5.7), (6.6, 5.7, 8.0, 5.7), (-0.5, -0.7, -0.5, 0.7),
    ]  # fmt: skip
    seg = segmented([(-0.5, -0.7, 8.0, 0.7), (6.6, 0.7, 8.0, 5.7)], walls)
    assert [r.kind for r in seg.regions] == ["hallway"], seg.regions
    assert region_at(seg, 7.3, 5.0) == region_at(seg, 7.3, 0.0) == 0


def test_a_room_cut_across_between_two_cabinets_is_one_room() -> None:
    # a 3.5 x 3 m room north of the hallway (door x 2..2.8); two cabinets on its side walls
    # whose fronts line up (y 2.0): the cut between them is wider than any door
    walls = [(-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 2.0, 0.7), (2.8, 0.7, 10.0, 0.7)]
    walls += HALL_ENDS + box_walls(1.0, 0.7, 4.5, 3.7, skip="S")
    cabinets = box_walls(1.0, 2.0, 1.5, 2.6) + box_walls(4.0, 2.0, 4.5, 2.6)
    free = [HALL, (1.0, 0.7, 4.5, 2.0), (1.5, 2.0, 4.0, 3.7), (1.0, 2.6, 4.5, 3.7)]
    seg = segmented(free, walls + cabinets)
    near, far = region_at(seg, 2.4, 1.3), region_at(seg, 2.4, 3.2)
    assert near is not None and near == far != 0, seg.regions
    assert rooms(seg) == [near]


def test_a_wall_line_fitted_over_an_opening_does_not_hide_it() -> None:
    # the bay's open side (x 4..6.4) lies on the hallway's south wall line, which the
    # localiser fitted as one line from end to end; the grid shows the opening
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 4.0, -0.7), (6.4, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(4.0, -3.1, 6.4, -0.7, skip="N")
    lines = [w for w in walls if w[1] != -0.7 or w[3] != -0.7] + [(-0.5, -0.7, 10.0, -0.7)]
    seg = segmented([HALL, (4.0, -3.1, 6.4, -0.7)], walls, lines)
    bay = region_at(seg, 5.2, -2.0)
    assert bay is not None and bay != 0 and rooms(seg) == [bay], seg.regions


def test_wall_pieces_are_where_the_grid_holds_the_line_as_wall() -> None:
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 4.0, -0.7), (6.4, -0.7, 10.0, -0.7)]
    st, frame = grid_states([HALL, (4.0, -3.1, 6.4, -0.7)], walls)
    pieces = wall_pieces(st, frame, np.array([-0.5, -0.7, 10.0, -0.7]))
    ends = sorted(round(float(x), 1) for p in pieces for x in (p[0], p[2]))
    assert ends == [-0.5, 4.0, 6.4, 10.0]


def test_a_gap_of_two_cells_in_a_wall_joins_no_two_rooms() -> None:
    # a room north of the hallway through a 0.8 m door; two cells of the wall between them
    # (x 3.3..3.4) never hit by the laser: free on the grid, no way PICO could pass
    walls = [(-0.5, -0.7, 10.0, -0.7), (-0.5, 0.7, 2.0, 0.7), (2.8, 0.7, 10.0, 0.7)]
    walls += HALL_ENDS + box_walls(1.0, 0.7, 4.0, 3.7, skip="S")
    seg = segmented([HALL, (1.0, 0.7, 4.0, 3.7)], walls, gaps=[(3.28, 0.66, 3.38, 0.74)])
    room = region_at(seg, 2.5, 2.5)
    assert room is not None and room != 0 and rooms(seg) == [room], seg.regions


def test_rooms_with_three_doorways_a_nested_room_and_a_loop_count_once() -> None:
    # A (x 1..4) and B (x 4..7) north of the hallway, each with a door to it, and a door
    # between them (a loop); C (x 1..7, y 3.7..6.2) nested behind both, a door into each:
    # A and B have three doorways each
    walls = [(-0.5, -0.7, 10.0, -0.7)] + HALL_ENDS
    walls += [(-0.5, 0.7, 2.0, 0.7), (2.8, 0.7, 5.0, 0.7), (5.8, 0.7, 10.0, 0.7)]
    walls += [(1.0, 0.7, 1.0, 6.2), (7.0, 0.7, 7.0, 6.2), (1.0, 6.2, 7.0, 6.2)]
    walls += [(4.0, 0.7, 4.0, 1.6), (4.0, 2.4, 4.0, 3.7)]  # A | B, door y 1.6..2.4
    walls += [(1.0, 3.7, 2.0, 3.7), (2.8, 3.7, 5.0, 3.7), (5.8, 3.7, 7.0, 3.7)]  # doors to C
    seg = segmented([HALL, (1.0, 0.7, 7.0, 6.2)], walls)
    found = [region_at(seg, x, y) for x, y in ((2.5, 2.2), (5.5, 2.2), (4.0, 5.0))]
    assert None not in found, seg.regions
    a, b, c = (int(k) for k in found if k is not None)
    assert len({a, b, c, 0}) == 4 and sorted(rooms(seg)) == sorted([a, b, c]), seg.regions
    depth = {r.id: r.depth for r in seg.regions}
    assert (depth[a], depth[b], depth[c]) == (1, 1, 2)
    pairs = sorted(tuple(sorted(d.rooms)) for d in seg.doorways)
    assert len(pairs) == len(set(pairs)) == 5  # one doorway per pair of neighbours


def test_a_slice_of_hallway_between_two_cuts_is_hallway() -> None:
    # two rooms south of the hallway (x 0..2 and 2.8..5, doors x 0.6..1.4 and 3.5..4.3);
    # their side walls' lines at x 2.0 and 2.8 run on across the hallway: a slice 0.8 m long
    walls = [(-0.5, 0.7, 10.0, 0.7)] + HALL_ENDS
    walls += [(-0.5, -0.7, 0.6, -0.7), (1.4, -0.7, 3.5, -0.7), (4.3, -0.7, 10.0, -0.7)]
    walls += box_walls(0.0, -3.7, 2.0, -0.7, skip="N") + box_walls(2.8, -3.7, 5.0, -0.7, skip="N")
    seg = segmented([HALL, (0.0, -3.7, 2.0, -0.7), (2.8, -3.7, 5.0, -0.7)], walls)
    assert region_at(seg, 2.4, 0.0) == region_at(seg, 8.0, 0.0) == 0, seg.regions
    assert len(rooms(seg)) == 2


def test_bays_opposite_each_other_off_a_short_arm_piece_are_two_rooms() -> None:
    # a T: an arm 1.3 m wide leaves the hallway south (x 6.5..7.8, to y -7); 2.3 m down it
    # two bays open their whole side onto it, one each side (course seed 3049): the arm's
    # piece before them is as short as a narrow bay, but the arm goes on past its far end;
    # the bays and the arm between them were one region (6 of 8 rooms, a false success)
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 6.5, -0.7), (7.8, -0.7, 10.0, -0.7)]
    walls += [(6.5, -0.7, 6.5, -3.1), (6.5, -5.5, 6.5, -7.0), (6.5, -7.0, 7.8, -7.0)]
    walls += [(7.8, -0.7, 7.8, -3.0), (7.8, -5.6, 7.8, -7.0)]
    walls += HALL_ENDS + box_walls(4.1, -5.5, 6.5, -3.1, skip="E")
    walls += box_walls(7.8, -5.6, 10.7, -3.0, skip="W")
    free = [HALL, (6.5, -7.0, 7.8, -0.7), (4.1, -5.5, 6.5, -3.1), (7.8, -5.6, 10.7, -3.0)]
    seg = segmented(free, walls)
    west, east = region_at(seg, 5.3, -4.3), region_at(seg, 9.2, -4.3)
    assert region_at(seg, 7.15, -4.3) == region_at(seg, 7.15, -2.0) == 0, seg.regions
    assert region_at(seg, 7.15, -6.5) == 0
    assert west is not None and east is not None and west != east
    assert sorted(rooms(seg)) == sorted([west, east])


def test_a_sliver_of_a_bay_joined_to_it_does_not_take_the_bay_into_the_hallway() -> None:
    # a bay 2.2 m wide off the hallway's south side (x 6.5..8.7, 2.8 m deep), a free-standing
    # line of clutter in it 0.35 m from its west wall (x 6.85, y -1.2..-3.3): the line's cut
    # runs on north across the hallway, and the strip between it and the west wall is a
    # sliver, one room with the bay through the cuts across it; as a sliver it then joined
    # its largest neighbour, the hallway, and took the bay with it (course seed 3014: the bay
    # in the hallway, 4 of 5 rooms)
    walls = [(-0.5, 0.7, 10.0, 0.7), (-0.5, -0.7, 6.5, -0.7), (8.7, -0.7, 10.0, -0.7)]
    walls += HALL_ENDS + box_walls(6.5, -3.5, 8.7, -0.7, skip="N")
    clutter = [(6.85, -1.2, 6.85, -3.3)]
    seg = segmented([HALL, (6.5, -3.5, 8.7, -0.7)], walls + clutter)
    bay = region_at(seg, 7.8, -2.5)
    assert bay is not None and bay != 0, seg.regions
    assert rooms(seg) == [bay]
    assert region_at(seg, 6.65, -1.0) == bay


def test_a_door_through_a_thick_wall_joins_its_two_sides() -> None:
    # a room north of the hallway behind a wall 0.15 m thick, its door x 3.0..3.8; the
    # localiser fitted each jamb's faces a little differently (y 0.7 and 0.85 west, 0.75
    # and 0.8 east): four cuts across the door side by side, covering its thickness, each
    # with one room beside it; no doorway joined them and the room was left out (course
    # seed 3101: two nested rooms behind such a door, the phase failed)
    grid_walls = [(-0.5, -0.7, 10.0, -0.7), *HALL_ENDS, *box_walls(1.0, 0.85, 6.0, 3.9, skip="S")]
    fitted = [*grid_walls, (-0.5, 0.7, 3.0, 0.7), (-0.5, 0.85, 3.0, 0.85)]
    fitted += [(3.8, 0.75, 10.0, 0.75), (3.8, 0.8, 10.0, 0.8)]
    st, frame = grid_states([HALL, (1.0, 0.85, 6.0, 3.9), (3.0, 0.7, 3.8, 0.85)], grid_walls)
    # the wall, 0.15 m thick, either side of the door
    gx, gy = np.meshgrid(
        frame.origin[0] + frame.resolution * np.arange(frame.shape[1]),
        frame.origin[1] + frame.resolution * np.arange(frame.shape[0]),
    )
    for x0, x1 in ((-0.5, 2.99), (3.81, 10.0)):
        st[(gx >= x0) & (gx <= x1) & (gy >= 0.68) & (gy <= 0.87)] = OCCUPIED
    seg = segment(st, frame, known_window(st, 2), np.asarray(fitted, float), 0.0, np.zeros(2))
    room = region_at(seg, 3.5, 2.5)
    assert room is not None and room != 0, seg.regions
    assert rooms(seg) == [room]
    assert [r.depth for r in seg.regions if r.id == room] == [1]
