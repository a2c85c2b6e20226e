"""Search behaviours: the deepest rooms, the door stack to one, finding the object, standing
next to it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.search import (
    FindObject,
    PlanDoorStackToRoom,
    PlanObjectSearch,
    StandNextToObject,
)
from pico_bt.core import keys
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.mapping.object_search import ObjectEstimate
from pico_bt.mapping.world_model import Door, Room, WorldModel
from pico_bt.worlds.maps import point_segment_distance, polygon_segments
from tests.behaviours.hospital_helpers import (
    LocalisedBoard,
    corners,
    hospital_model,
    run,
    small_hospital,
)

WALLS = small_hospital()
BOX = [(5.9, -5.5), (6.2, -5.5), (6.2, -5.2), (5.9, -5.2)]  # the object, in room C
WITH_OBJECT = np.vstack([WALLS, polygon_segments(BOX)])


def board_in(
    room: int,
    pose: tuple[float, float, float],
    walls: np.ndarray = WITH_OBJECT,
    model: WorldModel | None = None,
) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=pose, walls=walls)
    board.set(keys.WORLD_MODEL, model if model is not None else hospital_model(current_room=room))
    board.set(keys.MAP_WALLS, WALLS)
    return board


def with_second_deep_room() -> WorldModel:
    """The small hospital plus a room D behind A, also two doors from the start."""
    m = hospital_model()
    d = Door(id=3, p1=(1.0, 1.5), p2=(1.0, 2.3), rooms=(1, 4), normal=(1.0, 0.0))
    a = m.room(1).model_copy(update={"doors": (0, 3)})
    rd = Room(
        id=4,
        name="D",
        parent=1,
        entrance=3,
        depth=2,
        doors=(3,),
        corners=corners(-2, 1, 0.7, 3.7),
        explored=True,
    )
    return m.model_copy(update={"doors": (*m.doors, d), "rooms": (m.rooms[0], a, *m.rooms[2:], rd)})


def test_plan_object_search_takes_the_deepest_room() -> None:
    board = board_in(0, (1.0, 0.0, 0.0))
    [tick] = run(PlanObjectSearch("Plan"), board, 1)
    assert tick.status == Status.SUCCESS and board.get(keys.SEARCH_ROOMS) == [3]


def test_plan_object_search_takes_every_tied_room() -> None:
    board = board_in(0, (1.0, 0.0, 0.0), model=with_second_deep_room())
    run(PlanObjectSearch("Plan"), board, 1)
    assert sorted(board.get(keys.SEARCH_ROOMS)) == [3, 4]


def test_the_route_to_the_room_is_a_stack_of_doors_next_on_top() -> None:
    board = board_in(0, (1.0, 0.0, 0.0))
    board.set(keys.SEARCH_ROOMS, [3])
    [tick] = run(PlanDoorStackToRoom("Doors"), board, 1)
    assert tick.status == Status.SUCCESS
    assert board.get(keys.DOOR_STACK) == [2, 1]  # B's hallway door first, then C's
    assert board.get(keys.SEARCH_ROOMS) == []
    [tick] = run(PlanDoorStackToRoom("Doors"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_from_one_tied_room_to_the_other_through_their_parents() -> None:
    board = board_in(
        3, (5.5, -5.0, 0.0), model=with_second_deep_room().model_copy(update={"current_room": 3})
    )
    board.set(keys.SEARCH_ROOMS, [4])
    run(PlanDoorStackToRoom("Doors"), board, 1)
    assert board.get(keys.DOOR_STACK) == [3, 0, 1, 2]  # out of C, out of B, into A, into D


def test_find_object_sees_a_compact_cluster_well_inside_the_room() -> None:
    board = board_in(3, (5.5, -4.1, -math.pi / 2))
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.SUCCESS and len(ticks) == 3  # seen in 3 scans
    obj: ObjectEstimate = board.get(keys.OBJECT)
    # the centroid of the faces in view, the nearest point on them
    assert math.dist(obj.centre, (6.05, -5.35)) < 0.2 and obj.extent < 0.5
    assert float(point_segment_distance(np.array(obj.nearest), polygon_segments(BOX)).min()) < 0.02


def test_no_object_in_an_empty_room() -> None:
    board = board_in(3, (5.5, -4.1, -math.pi / 2), walls=WALLS)
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.OBJECT_NOT_FOUND


def test_the_object_seen_through_a_door_is_not_in_this_room() -> None:
    board = board_in(2, (5.5, -2.6, -math.pi / 2))  # in B, looking through C's door at the object
    ticks = run(FindObject("Find"), board, 10, move=False)
    assert ticks[-1].status == Status.FAILURE


def test_stand_next_to_the_object_at_the_safety_distance() -> None:
    board = board_in(3, (5.5, -4.1, -math.pi / 2))
    run(FindObject("Find"), board, 10, move=False)
    ticks = run(StandNextToObject("Next to it"), board, 100)
    assert ticks[-1].status == Status.SUCCESS
    x, y, a = board.odom_pose  # type: ignore[misc]
    clearance = (
        float(point_segment_distance(np.array([x, y]), polygon_segments(BOX)).min()) - ROBOT_RADIUS
    )
    assert clearance == pytest.approx(0.18, abs=0.04)
    to_obj = math.atan2(-5.35 - y, 6.05 - x)
    assert abs((a - to_obj + math.pi) % (2 * math.pi) - math.pi) < 0.5  # facing it


def test_wedged_nearer_than_the_safety_distance_is_next_to_the_object() -> None:
    # course hospital 4214 under emc2018: the drive into the room ended 0.05 m from the
    # object (not there in phase 1) and 0.06 m from a wall opposite; PICO could not move
    # away to the safety distance, StandNextToObject failed (blocked) and the search went
    # on to the other rooms (object_not_found). PICO that cannot move is next to it.
    board = board_in(3, (6.05, -4.95, -math.pi / 2))
    assert run(FindObject("Find"), board, 10, move=False)[-1].status == Status.SUCCESS
    ticks = run(StandNextToObject("Next to it"), board, 100, move=False)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1]
    assert "as near the object as it gets: 0.05 m" in ticks[-1].feedback
