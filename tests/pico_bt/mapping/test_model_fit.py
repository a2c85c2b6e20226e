"""The door stack's world model checked against the walls the laser mapped (model_fit)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.model_fit import BoxParams, rooms_counted_twice, walls_beyond_rooms
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import Corner, WorldModel
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import hospital_model, small_hospital


def without_room_c(model: WorldModel) -> WorldModel:
    """The small hospital's model as a door stack that never went through B's south door
    would hold it: no room C, no door 2."""
    rooms = tuple(
        r.model_copy(update={"doors": tuple(d for d in r.doors if d != 2)})
        for r in model.rooms
        if r.name != "C"
    )
    doors = tuple(d for d in model.doors if d.id != 2)
    return model.model_copy(update={"rooms": rooms, "doors": doors})


def turned(walls: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return np.hstack([walls[:, 0:2] @ rot.T, walls[:, 2:4] @ rot.T])


def test_every_wall_of_the_explored_hospital_lies_in_a_room() -> None:
    fit = walls_beyond_rooms(hospital_model(), small_hospital())
    assert fit.holds and fit.beyond_m == 0.0 and fit.where is None
    assert fit.rooms == 4 and fit.walls == len(small_hospital())


def test_walls_of_a_room_never_entered_are_beyond_every_room() -> None:
    # room C (x 4..7, y -6..-3.7) seen through B's south door but never entered: its far
    # wall (3 m) and side walls (2.3 m each) lie beyond every extent, less the margin's
    fit = walls_beyond_rooms(without_room_c(hospital_model()), small_hospital())
    assert not fit.holds
    assert 5.0 < fit.beyond_m < 7.6, fit
    assert fit.where is not None and fit.where[1] < -3.7


def test_the_hallway_measured_counts_and_the_axis_is_the_hallways() -> None:
    # a model holding nothing but the hallway's name: its measured rectangle explains its
    # walls, turned with the building (the extents are boxes along the hallway's axis)
    model = hospital_model().model_copy(update={"rooms": hospital_model().rooms[:1]})
    model = model.model_copy(
        update={
            "rooms": (model.rooms[0].model_copy(update={"corners": (), "doors": ()}),),
            "doors": (),
        }
    )
    hall_walls = segments([(0.0, -0.7), (8.0, -0.7)], [(0.0, 0.7), (8.0, 0.7)])
    angle = 0.5
    hall = Rectangle(4.0 * math.cos(angle), 4.0 * math.sin(angle), angle, 4.0, 0.7)
    fit = walls_beyond_rooms(model, turned(hall_walls, angle), hall)
    assert fit.holds and fit.beyond_m == 0.0
    # the same walls against the rectangle left unturned: the ends reach beyond it
    flat = Rectangle(4.0, 0.0, 0.0, 4.0, 0.7)
    assert not walls_beyond_rooms(model, turned(hall_walls, angle), flat).holds


def test_a_short_stray_piece_beyond_is_not_a_room() -> None:
    walls = np.vstack([small_hospital(), segments([(9.0, 0.0), (9.2, 0.0)])])
    fit = walls_beyond_rooms(hospital_model(), walls)
    assert fit.holds and 0.1 < fit.beyond_m <= BoxParams().max_beyond_m
    assert fit.where is not None and abs(fit.where[0] - 9.1) < 1e-9


def test_no_walls_mapped_hold() -> None:
    fit = walls_beyond_rooms(hospital_model(), np.zeros((0, 4)))
    assert fit.holds and fit.walls == 0


def measured_twice(model: WorldModel, name: str = "B", shift: float = 0.1) -> WorldModel:
    """``model`` with room ``name`` measured a second time as a new room (a loop's second
    door), its corners ``shift`` m off the first measure's."""
    first = next(r for r in model.rooms if r.name == name)
    again = first.model_copy(
        update={
            "id": max(r.id for r in model.rooms) + 1,
            "name": "Z",
            "corners": tuple(Corner(x=c.x + shift, y=c.y - shift) for c in first.corners),
        }
    )
    return model.model_copy(update={"rooms": (*model.rooms, again)})


def test_rooms_side_by_side_are_not_one_room_twice() -> None:
    twice = rooms_counted_twice(hospital_model(), 0.0)
    assert twice is not None and twice.share < 0.2, twice


def test_a_room_measured_again_as_a_new_one_overlaps_most_of_it() -> None:
    twice = rooms_counted_twice(measured_twice(hospital_model()), 0.0)
    assert twice is not None and twice.share > 0.8
    assert {twice.room, twice.other} == {"Z", "B"}


def test_fewer_than_two_measured_rooms_say_nothing() -> None:
    model = hospital_model()
    one = model.model_copy(
        update={"rooms": tuple(r for r in model.rooms if r.name in ("hallway", "A"))}
    )
    assert rooms_counted_twice(one, 0.0) is None
