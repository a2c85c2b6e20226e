"""The object's nearest point is not a stray return (one beam read short amid the object's)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.localisation import build_wall_index
from pico_bt.mapping.object_search import object_sightings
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
