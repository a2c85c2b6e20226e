"""Planning on the semantic map: passage points, door routes, the push order."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.control.planning import (
    Route,
    doors_to_explore,
    passage_heading,
    passage_points,
    push_order,
    route_to_room,
)
from pico_bt.mapping.world_model import Door
from tests.behaviours.hospital_helpers import hospital_model

DOOR = Door(id=0, p1=(2.1, 0.7), p2=(2.9, 0.7), rooms=(0, 1), normal=(0.0, -1.0))


def test_passage_points_either_way_through_a_door() -> None:
    front, behind = passage_points(DOOR, 0, 0.4, 0.5)
    assert front == pytest.approx((2.5, 0.3)) and behind == pytest.approx((2.5, 1.2))
    front, behind = passage_points(DOOR, 1, 0.4, 0.5)
    assert front == pytest.approx((2.5, 1.1)) and behind == pytest.approx((2.5, 0.2))
    assert passage_heading(DOOR, 0) == pytest.approx(math.pi / 2)
    assert passage_heading(DOOR, 1) == pytest.approx(-math.pi / 2)
    with pytest.raises(KeyError):
        passage_points(DOOR, 5)


def test_a_door_whose_far_side_is_unknown_can_still_be_passed() -> None:
    new = DOOR.model_copy(update={"rooms": (0,)})
    _, behind = passage_points(new, 0, 0.4, 0.4)
    assert behind == pytest.approx((2.5, 1.1))


def test_route_to_a_room_through_the_tree() -> None:
    model = hospital_model(current_room=1)
    assert [d.id for d in route_to_room(model, 3)] == [0, 1, 2]  # A -> hallway -> B -> C
    assert route_to_room(model, 1) == []


def test_route_length_and_goal() -> None:
    r = Route(((1.0, 0.0), (1.0, 2.0)), None, "t")
    assert r.length_from(np.zeros(2)) == pytest.approx(3.0) and r.goal == pytest.approx((1.0, 2.0))
    with pytest.raises(ValueError):
        Route(())


def test_push_order_puts_the_nearest_door_last() -> None:
    model = hospital_model()
    assert push_order(list(model.doors), np.array([6.0, 0.0])) == [2, 0, 1]


def test_doors_to_explore_are_those_with_an_unknown_far_side() -> None:
    model = hospital_model()
    unknown = model.door(2).model_copy(update={"rooms": (2,)})
    model = model.model_copy(update={"doors": (*model.doors[:2], unknown)})
    assert [d.id for d in doors_to_explore(model, 2)] == [2]
    assert doors_to_explore(model, 2, exclude={2}) == []
    assert doors_to_explore(model, 0) == []
