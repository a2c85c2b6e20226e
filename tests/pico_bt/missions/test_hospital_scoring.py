"""Hospital scoring from ground truth and the tour lower bound (pico_bt.missions.hospital.scoring, .bound)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.mapping.world_model import Corner, Room, WorldModel, new_world_model
from pico_bt.missions.hospital.bound import hospital_tour_lower_bound, room_entry_points
from pico_bt.missions.hospital.scoring import (
    FOUND_PHRASE,
    PARKED_PHRASE,
    rooms_found,
    score_hospital,
)
from pico_bt.worlds.maps import load_map, point_in_polygon
from tests.paths import PROJECT

HOSPITAL = load_map(PROJECT / "maps" / "hospital.yaml")  # start (0.6, 0, 0): model = map - 0.6 in x


def trajectory(*rows: tuple[float, float, float, float]) -> np.ndarray:
    return np.asarray(rows, dtype=float)


@pytest.mark.parametrize(
    ("x", "yaw", "parked"),
    [(0.2, 0.0, True), (0.215, 0.3, True), (0.5, 0.0, False), (0.2, math.pi, False)],
)
def test_parked_means_the_back_against_the_parking_wall(x: float, yaw: float, parked: bool) -> None:
    traj = trajectory((0.0, 0.6, 0.0, 0.0), (10.0, x, 0.0, yaw), (20.0, 3.0, 0.0, 0.0))
    score = score_hospital(HOSPITAL, None, traj, [(10.0, PARKED_PHRASE)])
    assert score.parked is parked
    assert not score_hospital(HOSPITAL, None, traj, []).parked  # never said it


@pytest.mark.parametrize(("x", "found"), [(8.55, True), (8.2, False)])
def test_object_found_means_saying_so_next_to_it(x: float, found: bool) -> None:
    traj = trajectory((0.0, 0.6, 0.0, 0.0), (30.0, x, -5.45, 0.0))
    score = score_hospital(HOSPITAL, None, traj, [(30.0, FOUND_PHRASE)])
    assert score.object_found is found
    assert score.object_distance_m == pytest.approx(8.9 - x - 0.2, abs=1e-6)


def test_rooms_found_counts_the_true_rooms_holding_an_explored_room_of_the_model() -> None:
    hall = new_world_model().rooms[0]

    def room(i: int, x0: float, x1: float, y0: float, y1: float, explored: bool = True) -> Room:
        cs = tuple(Corner(x=x - 0.6, y=y) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)))
        return Room(id=i, name=str(i), parent=0, depth=1, corners=cs, explored=explored)

    model = WorldModel(
        rooms=(
            hall,
            room(1, 1.5, 4.5, 0.7, 3.7),
            room(2, 2.0, 6.0, -3.7, -0.7),
            room(3, 6.0, 10.0, -6.2, -3.7, False),
        )
    )
    assert rooms_found(HOSPITAL, model) == 2
    assert rooms_found(HOSPITAL, None) == 0
    assert score_hospital(HOSPITAL, model, trajectory((0.0, 0.6, 0.0, 0.0)), []).rooms_total == 5


def test_room_entry_points_lie_just_inside_the_door_from_the_hallway_side() -> None:
    entry = room_entry_points(HOSPITAL)
    assert sorted(entry) == ["A", "B", "C", "D", "E"]
    assert entry["A"] == pytest.approx((2.9, 0.9)) and entry["E"] == pytest.approx((7.4, -3.9))
    rooms = {r.name: r for r in HOSPITAL.annotations.rooms}
    assert all(point_in_polygon(p, rooms[n].polygon) for n, p in entry.items())


def test_the_tour_lower_bound_is_between_the_farthest_room_and_a_hand_made_tour() -> None:
    length, time_s = hospital_tour_lower_bound(HOSPITAL, resolution=0.05)
    assert time_s == pytest.approx(length / 0.5)
    start = np.array([0.6, 0.0])
    farthest = max(math.dist(start, p) for p in room_entry_points(HOSPITAL).values())
    assert 2 * farthest < length
    # start -> A -> C -> B -> D -> E -> back, straight legs with the hallway's corners: < 36 m
    assert length < 36.0
