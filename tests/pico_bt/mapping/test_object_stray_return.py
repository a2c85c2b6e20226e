"""The object's nearest point is not a stray return (one beam read short amid the object's)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.localisation import build_wall_index
from pico_bt.mapping.object_search import ObjectSighting, ObjectTracker, object_sightings
from pico_bt.mapping.rooms import Rectangle
from pico_bt.worlds.maps import polygon_segments
from tests.pico_bt.mapping.test_object_search import global_scan

ROOM = Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 4.0, 0.0, 3.0)
ROOM_WALLS = polygon_segments([(0, 0), (4, 0), (4, 3), (0, 3)])
# a round object of radius 0.15 m at (2, 1.5), drawn as a 24-gon
CENTRE = np.array([2.0, 1.5])
RING = [
    (2.0 + 0.15 * math.cos(a), 1.5 + 0.15 * math.sin(a))
    for a in np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
]
ROBOT = np.array([1.35, 1.5])


def sighting(xy: np.ndarray) -> tuple[float, float]:
    [s] = object_sightings(xy, ROBOT, ROOM, build_wall_index(ROOM_WALLS))
    return s.nearest


def test_a_stray_short_return_amid_the_object_is_not_its_nearest_point() -> None:
    xy = global_scan((*ROBOT, 0.0), np.vstack([ROOM_WALLS, polygon_segments(RING)]))
    d = np.hypot(*(xy - ROBOT).T)
    on_object = np.flatnonzero(np.hypot(*(xy - CENTRE).T) < 0.2)
    true_nearest = xy[on_object[np.argmin(d[on_object])]]
    assert math.dist(sighting(xy), true_nearest) < 0.01
    # one beam amid the object's points reads 0.11 m short (generated hospital seed 33 under
    # moving_object: PICO took it for the object's face and stopped 0.31 m from the object)
    k = on_object[len(on_object) // 2 + 2]
    bad = xy.copy()
    bad[k] = ROBOT + (xy[k] - ROBOT) * (d[k] - 0.11) / d[k]
    assert math.dist(sighting(bad), true_nearest) < 0.02


def test_a_stray_return_far_short_amid_the_object_does_not_split_it() -> None:
    """One beam amid the object's points read 1.5 m short lies far from its neighbours in
    beam order: it must not cut the object in two (a generated hospital, seed 47, under
    moving_object: the two halves, centres 0.15 m apart, made the still object 'walking');
    FindObject leaves such returns out (``drop_strays``)."""
    xy = global_scan((*ROBOT, 0.0), np.vstack([ROOM_WALLS, polygon_segments(RING)]))
    [whole] = object_sightings(xy, ROBOT, ROOM, build_wall_index(ROOM_WALLS))
    d = np.hypot(*(xy - ROBOT).T)
    on_object = np.flatnonzero(np.hypot(*(xy - CENTRE).T) < 0.2)
    k = on_object[len(on_object) // 2 - 3]
    bad = xy.copy()
    bad[k] = ROBOT + (xy[k] - ROBOT) * 0.3 / d[k]  # 0.3 m from PICO, well inside the room
    assert len(object_sightings(bad, ROBOT, ROOM, build_wall_index(ROOM_WALLS))) == 2
    [s] = object_sightings(bad, ROBOT, ROOM, build_wall_index(ROOM_WALLS), drop_strays=True)
    assert s.points == whole.points - 1
    assert math.dist(s.centre, whole.centre) < 0.005


def test_two_pieces_of_one_scan_give_a_track_one_centre() -> None:
    """Sightings of one scan that fall into one track are one centre (points-weighted), so
    the track's newest centres are of different scans."""
    t = ObjectTracker()
    t.add([ObjectSighting((2.0, 1.5), (1.9, 1.5), 0.3, 20)], 0)
    t.add(
        [
            ObjectSighting((1.95, 1.45), (1.9, 1.45), 0.15, 10),
            ObjectSighting((2.05, 1.55), (1.95, 1.55), 0.15, 10),
        ],
        1,
    )
    [track] = t.tracks
    assert len(track.centres) == 2 and track.scans == {0, 1}
    assert np.allclose(track.centres[-1], (2.0, 1.5))
