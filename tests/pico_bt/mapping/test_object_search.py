"""Finding the object: compact clusters well inside a known room, persistent over scans."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.mapping.localisation import build_wall_index
from pico_bt.mapping.object_search import ObjectTracker, object_sightings, standing_point
from pico_bt.mapping.rooms import Rectangle
from pico_bt.worlds.maps import polygon_segments
from tests.behaviours.helpers import scan_at

ROOM = Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 4.0, 0.0, 3.0)
ROOM_WALLS = polygon_segments([(0, 0), (4, 0), (4, 3), (0, 3)])
BOX = polygon_segments([(2.5, 2.0), (2.8, 2.0), (2.8, 2.3), (2.5, 2.3)])


def global_scan(pose: tuple[float, float, float], walls: np.ndarray) -> np.ndarray:
    pts = scan_at(pose, walls)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack(
        [
            pose[0] + c * pts.xy[:, 0] - s * pts.xy[:, 1],
            pose[1] + s * pts.xy[:, 0] + c * pts.xy[:, 1],
        ]
    )


def test_the_object_is_a_compact_cluster_inside_the_room() -> None:
    xy = global_scan((0.5, 0.5, 0.6), np.vstack([ROOM_WALLS, BOX]))
    [s] = object_sightings(xy, np.array([0.5, 0.5]), ROOM, build_wall_index(ROOM_WALLS))
    assert s.points >= 10 and s.extent < 0.45
    assert math.dist(s.nearest, (2.5, 2.0)) < 0.03  # the corner facing the robot


def test_walls_are_not_objects_even_beyond_a_door() -> None:
    door_walls = np.vstack(
        [
            polygon_segments([(0, 0), (4, 0), (4, 3), (0, 3)])[[0, 2, 3]],
            [[4, 0, 4, 1], [4, 1.8, 4, 3], [6, -2, 6, 5]],
        ]
    )
    xy = global_scan((1.0, 1.4, 0.0), door_walls)
    assert object_sightings(xy, np.array([1.0, 1.4]), ROOM) == []


def test_a_long_thing_is_not_compact_and_few_points_are_noise() -> None:
    long = np.array([[1.0, 1.5, 3.2, 1.5]])
    xy = global_scan((0.5, 0.5, 0.3), np.vstack([ROOM_WALLS, long]))
    assert object_sightings(xy, np.array([0.5, 0.5]), ROOM) == []
    stray = np.array([[2.0, 1.5], [0.1, 0.1]])
    assert object_sightings(stray, np.zeros(2), ROOM) == []


def test_the_tracker_confirms_what_persists() -> None:
    xy = global_scan((0.5, 0.5, 0.6), np.vstack([ROOM_WALLS, BOX]))
    sights = object_sightings(xy, np.array([0.5, 0.5]), ROOM)
    t = ObjectTracker()
    t.add(sights, 0)
    t.add([], 1)
    assert t.best(2) is None
    t.add(sights, 2)
    est = t.best(2)
    assert est is not None and est.seen == 2


def test_standing_point_keeps_the_distance_and_faces_the_object() -> None:
    p, yaw = standing_point(np.array([3.0, 0.0]), np.array([0.0, 0.0]), 0.38)
    assert p == pytest.approx((2.62, 0.0)) and yaw == pytest.approx(0.0)


def test_the_unseen_side_of_clutter_seen_before_is_not_the_object() -> None:
    # a bar of clutter in the room: phase 1 saw its left half (the points with x < 1.6),
    # the rest of its face is new; the object stands 0.5 m away from it
    bar = np.array([[1.0, 1.5, 2.0, 1.5]])
    obj = polygon_segments([(2.5, 2.0), (2.8, 2.0), (2.8, 2.3), (2.5, 2.3)])
    xy = global_scan((1.5, 0.5, math.pi / 2), np.vstack([ROOM_WALLS, bar, obj]))
    walls = build_wall_index(ROOM_WALLS)
    on_bar = np.abs(xy[:, 1] - 1.5) < 0.02
    known = on_bar & (xy[:, 0] < 1.6)
    # without the flags the bar's new stretch is a compact cluster, as is the object
    assert len(object_sightings(xy, np.array([1.5, 0.5]), ROOM, walls)) == 2
    [s] = object_sightings(xy, np.array([1.5, 0.5]), ROOM, walls, known=known)
    assert math.dist(s.centre, (2.65, 2.15)) < 0.2  # the object, not the bar
    # scattered single returns are noise, known flags or not
    stray = np.column_stack([np.linspace(1.0, 3.0, 6), np.full(6, 1.2)])
    assert object_sightings(stray, np.zeros(2), ROOM, known=np.zeros(6, dtype=bool)) == []
    with pytest.raises(ValueError, match="one flag per point"):
        object_sightings(xy, np.array([1.5, 0.5]), ROOM, walls, known=known[:-1])


def test_the_end_of_clutter_a_wall_line_was_fitted_on_is_not_the_object() -> None:
    # course seed 3042: the tip of an arc of clutter, its body on a wall line the localiser
    # fitted in phase 1 (so its points are that wall and dropped), the tip past the line's
    # end never seen: a compact cluster of new points, and PICO said it found the object
    # 6 m from it. The object stands 0.35 m or more from everything: a cluster that goes on
    # (points closer than CLUSTER_GAP) into points of a wall or of clutter is that thing
    bar = np.array([[1.0, 1.5, 2.0, 1.5]])
    xy = global_scan((1.5, 0.5, math.pi / 2), np.vstack([ROOM_WALLS, bar, BOX]))
    fitted = build_wall_index(np.vstack([ROOM_WALLS, [[0.9, 1.5, 1.75, 1.5]]]))
    [s] = object_sightings(xy, np.array([1.5, 0.5]), ROOM, fitted)
    assert math.dist(s.centre, (2.65, 2.15)) < 0.2  # the object, not the bar's tip
