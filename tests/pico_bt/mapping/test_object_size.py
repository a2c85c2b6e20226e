"""The object search refuses what cannot be the object from its size: too narrow with both
ends seen, too wide, or running to the edge of the view (where it ends is not seen)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.localisation import build_wall_index
from pico_bt.mapping.object_search import MAX_EXTENT, MIN_EXTENT, object_sightings
from pico_bt.worlds.maps import polygon_segments
from tests.pico_bt.mapping.test_object_search import ROOM, ROOM_WALLS, global_scan

WALLS = build_wall_index(ROOM_WALLS)
ROBOT = (0.5, 0.5)


def _square(cx: float, cy: float, side: float) -> np.ndarray:
    h = side / 2
    return polygon_segments(
        [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    )


def _sightings(things: np.ndarray, yaw: float) -> list:
    xy = global_scan((*ROBOT, yaw), np.vstack([ROOM_WALLS, things]))
    return object_sightings(xy, np.array(ROBOT), ROOM, WALLS)


def test_a_thing_narrower_than_the_object_seen_whole_is_refused() -> None:
    # a 0.1 m post (course hospital 3724 took a 0.1 m piece for the object): both its ends
    # seen against the wall behind; the 0.3 m box at the same place is found
    assert _sightings(_square(2.5, 1.8, 0.1), 0.6) == []
    [box] = _sightings(_square(2.5, 1.8, 0.3), 0.6)
    assert box.extent >= MIN_EXTENT


def test_a_narrow_view_cut_by_something_in_front_is_not_judged_narrow() -> None:
    # the box half hidden behind a thin screen nearer PICO: only ~0.1 m of it in view, kept
    # (the screen, 0.17 m long 0.8 m from PICO, hides bearings 0.40-0.61 rad: the box's near
    # face and most of its left one; the screen itself, both its ends seen, is too narrow)
    box = _square(2.55, 1.75, 0.3)
    screen = np.array([[1.237, 0.812, 1.156, 0.958]])
    [s] = _sightings(np.vstack([box, screen]), 0.6)
    assert s.extent < MIN_EXTENT
    assert math.dist(s.centre, (2.4, 1.85)) < 0.06


def test_a_thing_wider_than_a_compact_object_is_refused() -> None:
    assert MAX_EXTENT < 1.2
    assert _sightings(_square(2.4, 1.9, 1.2), 0.6) == []


def test_a_thing_running_to_the_edge_of_the_view_is_refused() -> None:
    # the box at the edge of the laser's view (beam 0 at -2 rad): part of it beyond the edge,
    # where it ends not seen (it may run on into clutter); turned to see it whole, it is found
    box = _square(2.5, 1.8, 0.3)
    bearing = math.atan2(1.8 - ROBOT[1], 2.5 - ROBOT[0])
    assert _sightings(box, bearing + 2.0) == []
    assert len(_sightings(box, bearing)) == 1
