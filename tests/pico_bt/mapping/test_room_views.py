"""Wall positions, what views saw of them, the turn that brings points in view, and the view
point chosen by visibility (``pico_bt.mapping.room_views``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.mapping.room_views import (
    FIELD_OF_VIEW,
    seen_counts,
    view_point,
    view_turn,
    wall_of,
    wall_positions,
    well_placed,
)
from pico_bt.mapping.rooms import Rectangle

# A 4 m (along u = x) by 3 m room, entered through its -u wall (x = -2) at y = 0.
ROOM = Rectangle.from_limits(np.array([0.0, 0.0]), 0.0, -2.0, 2.0, -1.5, 1.5)
ENTRANCE_WALL = 1  # the -u end


def test_wall_positions_keep_off_the_corners_and_can_leave_out_a_wall() -> None:
    every = wall_positions(ROOM)
    assert wall_of(ROOM, np.array([-2.0, 0.0])) == ENTRANCE_WALL
    no_entrance = wall_positions(ROOM, skip_wall=ENTRANCE_WALL)
    assert len(every) - len(no_entrance) == int(np.count_nonzero(every.wall == ENTRANCE_WALL))
    assert not np.any(no_entrance.xy[:, 0] < -1.99)
    # 0.6 m off every corner, normals into the room
    uv = ROOM.to_frame(every.xy)
    on_end = np.isclose(np.abs(uv[:, 0]), 2.0)
    assert np.all(np.abs(uv[on_end, 1]) <= 1.5 - 0.6 + 1e-9)
    assert np.all(np.einsum("ij,ij->i", every.normal, -every.xy) > 0)


def test_a_view_sees_what_is_in_its_field_of_view_in_range_and_not_too_oblique() -> None:
    pos = wall_positions(ROOM, skip_wall=ENTRANCE_WALL)
    just_in = np.array([[-1.5, 0.0, 0.0]])  # 0.5 m inside the door, facing in
    assert np.all(seen_counts(pos, just_in) == 1)  # this room is in view on entering
    facing_out = np.array([[-1.5, 0.0, math.pi]])
    behind = seen_counts(pos, facing_out)
    far_wall = pos.wall == 0
    assert np.all(behind[far_wall] == 0)  # the far wall is behind it
    # three views count three times; from the far corner the near end of the side wall
    # beside it is seen too obliquely
    assert np.all(seen_counts(pos, np.repeat(just_in, 3, axis=0)) == 3)
    corner = np.array([[1.5, 1.0]])
    ok = well_placed(pos, corner)[0]
    side = (pos.wall == 2) & (pos.xy[:, 0] < -1.0)
    assert not ok[side].any()


def test_view_turn_is_the_smallest_turn_that_brings_the_points_in_view() -> None:
    pose = (0.0, 0.0, 0.0)
    assert view_turn(np.zeros((0, 2)), pose) == 0.0
    assert view_turn(np.array([[1.0, 0.5]]), pose) == 0.0  # already in view
    # straight behind: turn until it is just inside the field of view, either way
    behind = view_turn(np.array([[-1.0, 0.0]]), pose)
    assert behind is not None and abs(behind) == pytest.approx(math.pi - FIELD_OF_VIEW)
    # behind and to the left: turn left only as far as needed
    left = view_turn(np.array([[-1.0, 0.2]]), pose)
    assert left is not None and left > 0
    assert left == pytest.approx(math.atan2(0.2, -1.0) - FIELD_OF_VIEW)
    # points all round cannot be in view at once
    ring = np.array([[math.cos(a), math.sin(a)] for a in np.linspace(0, 2 * math.pi, 9)[:-1]])
    assert view_turn(ring, pose) is None


def test_the_view_point_is_where_pico_is_when_everything_is_in_view_from_there() -> None:
    pos = wall_positions(ROOM, skip_wall=ENTRANCE_WALL)
    found = view_point(ROOM, pos, (-1.5, 0.0, 0.0))
    assert found is not None
    point, heading = found
    assert point == pytest.approx([-1.5, 0.0]) and heading == pytest.approx(0.0)


def test_the_view_point_sees_the_positions_not_seen_on_entering_from_one_heading() -> None:
    # a long narrow room (5 m by 2.5 m): no point sees all its walls well, but what was not
    # seen from just inside the door (the far end of the side walls, too oblique) is seen
    # from one point deeper in, facing in
    long_room = Rectangle.from_limits(np.array([0.0, 0.0]), 0.0, -2.5, 2.5, -1.25, 1.25)
    pos = wall_positions(long_room, skip_wall=1)
    here = (-2.0, 0.0, 0.0)
    assert view_point(long_room, pos, here) is None
    left = pos.subset(seen_counts(pos, np.array([here])) == 0)
    assert 0 < len(left) < len(pos)
    found = view_point(long_room, left, here)
    assert found is not None
    point, heading = found
    assert np.all(seen_counts(left, np.array([[point[0], point[1], heading]])) == 1)
    assert -2.0 < point[0] < 0.0 and abs(heading) < 0.1  # further in, not to the centre


def test_no_view_point_when_the_walls_all_round_must_be_seen_at_once() -> None:
    every = wall_positions(ROOM)  # the entrance wall too: it is behind any view of the rest
    assert view_point(ROOM, every, (-1.5, 0.0, 0.0)) is None
