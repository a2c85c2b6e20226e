"""No success with a room unseen: SegmentRooms fails when the grid shows floor no room holds.

Grids drawn in the test (``test_hospital_grid``'s hallway with a room north through a 0.8 m
door and a bay south); the wall lines handed over are what the localiser fitted, which may
miss a wall: whatever the cuts then make of the grid, a room the grid shows must be a room
of the world model, or the phase fails and nothing is claimed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.frontiers import IsExplored
from pico_bt.core import keys
from pico_bt.mapping.world_model import WorldModel
from tests.behaviours.helpers import tick_once
from tests.behaviours.hospital_helpers import LocalisedBoard
from tests.behaviours.test_hospital_grid import grid_of, hallway_and_room, segment_on


def test_the_whole_grid_in_rooms_succeeds() -> None:
    grid, walls = hallway_and_room()
    status, msg, board = segment_on(grid, walls)
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert status == Status.SUCCESS, msg
    assert [r.kind for r in model.rooms].count("room") == 2


def test_a_room_merged_into_the_hallway_fails_the_phase() -> None:
    # the localiser fitted no line along the hallway's north wall nor the room's: no cut
    # across the room's door, so the room's floor falls into the hallway's region (it was
    # one room fewer, and a success)
    grid, walls = hallway_and_room()
    fitted = walls[(walls[:, 1] < 0.5) & (walls[:, 3] < 0.5)]
    status, msg, board = segment_on(grid, fitted)
    assert status == Status.FAILURE, msg
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN
    assert "in no room" in msg


def test_a_room_seen_through_a_crack_but_joined_by_no_doorway_fails_the_phase() -> None:
    # a 2.6 x 2.4 m room south of the hallway's far part (x 6.8..9.4), seen through a 0.1 m
    # crack in the hallway's wall: no doorway joins it, so it was left out (and the phase
    # succeeded)
    _, walls = hallway_and_room()
    extra = [(6.8, -0.7, 6.8, -3.1), (6.8, -3.1, 9.4, -3.1), (9.4, -3.1, 9.4, -0.7)]
    free = [(-0.5, -0.7, 8.0, 0.7), (1.0, 0.7, 4.0, 3.7), (4.0, -3.1, 6.4, -0.7)]
    free += [(6.8, -3.1, 9.4, -0.7)]
    grid = grid_of(free, [tuple(w) for w in walls] + extra)
    # the crack: two cells of the wall the laser went through
    r, c = grid.frame.cells(np.array([[7.5, -0.7], [7.525, -0.7]]))
    grid.logodds[r, c] = -2.0
    status, msg, board = segment_on(grid, np.vstack([walls, np.asarray(extra)]))
    assert status == Status.FAILURE, msg
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN


def crack_board(crack: float) -> LocalisedBoard:
    """The hallway and room of ``hallway_and_room``, and beyond the hallway's south wall
    (x 1..3) a wedge of floor the laser saw through a gap ``crack`` m wide at x 2: free
    cells fanning out to y -3, unknown past them (a frontier, outside the building)."""
    grid, _ = hallway_and_room()
    frame = grid.frame
    res = frame.resolution
    gx, gy = np.meshgrid(
        frame.origin[0] + res * np.arange(frame.shape[1]),
        frame.origin[1] + res * np.arange(frame.shape[0]),
    )
    wedge = (gy < -0.75) & (gy > -3.0) & (np.abs(gx - 2.0) < 0.05 + 0.4 * (-0.75 - gy))
    grid.logodds[wedge] = -2.0
    gap = (np.abs(gy + 0.7) <= 0.06) & (np.abs(gx - 2.0) <= crack / 2)
    grid.logodds[gap] = -2.0
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0))
    board.set(keys.OCCUPANCY, grid)
    board.set(keys.GIVEN_UP, [])
    return board


def test_a_frontier_seen_through_a_crack_in_a_wall_leaves_nothing_unseen() -> None:
    # course seed 1005: a wedge seen through a raster wall's missing pixel; its frontier was
    # given up, forgiven, given up again, and the final check failed the run (0 of 6 rooms)
    crack_board(0.1)
    strict = IsExplored("strict?", IsExplored.Params(strict=True))
    status, msg = tick_once(strict)
    assert status == Status.SUCCESS, msg
    # through an opening PICO can pass (a 0.6 m door) the same frontier is a room unseen
    crack_board(0.6)
    status, msg = tick_once(IsExplored("strict?", IsExplored.Params(strict=True)))
    assert status == Status.FAILURE, msg


def bay_merged_into_hallway() -> tuple[Any, np.ndarray]:
    """A 1.2 m hallway (y -0.5..0.7) and a 1.9 x 2 m bay off its north side (x 2..3.9), open
    along its whole side, with the lines fitted along the hallway's south wall only: the grid
    and the fitted walls."""
    walls = [(-0.5, -0.5, 8.0, -0.5), (-0.5, 0.7, 2.0, 0.7), (3.9, 0.7, 8.0, 0.7)]
    walls += [(-0.5, -0.5, -0.5, 0.7), (8.0, -0.5, 8.0, 0.7)]
    walls += [(2.0, 0.7, 2.0, 2.7), (2.0, 2.7, 3.9, 2.7), (3.9, 2.7, 3.9, 0.7)]
    grid = grid_of([(-0.5, -0.5, 8.0, 0.7), (2.0, 0.7, 3.9, 2.7)], walls)
    return grid, np.asarray([w for w in walls if max(w[1], w[3]) < 0.5], dtype=float)


def test_a_small_room_merged_into_the_hallway_fails_the_phase() -> None:
    # a hallway 1.2 m wide (y -0.5..0.7) and a bay 1.9 x 2 m off its north side (x 2..3.9),
    # open along its whole side; no line fitted along the hallway's north wall nor the bay's:
    # no cut across its open side, so the bay is hallway, and 1.9 m across, its floor is
    # never 1 m from a wall (course seed 3104: 7 of 8 rooms and a false success). The
    # hallway is as wide as a room both ways there
    status, msg, board = segment_on(*bay_merged_into_hallway())
    assert status == Status.FAILURE, msg
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOMS_UNSEEN
    assert "as wide as a room" in msg


def test_where_arms_meet_the_hallway_is_no_room() -> None:
    # a T: an arm 1.4 m wide and 4 m long leaves the hallway south at x 4..5.4; where the
    # arms meet the floor is wider than a hallway both ways, and runs on along both arms
    walls = [(-0.5, 0.7, 8.0, 0.7), (-0.5, -0.7, 4.0, -0.7), (5.4, -0.7, 8.0, -0.7)]
    walls += [(-0.5, -0.7, -0.5, 0.7), (8.0, -0.7, 8.0, 0.7)]
    walls += [(4.0, -0.7, 4.0, -4.7), (5.4, -0.7, 5.4, -4.7), (4.0, -4.7, 5.4, -4.7)]
    grid = grid_of([(-0.5, -0.7, 8.0, 0.7), (4.0, -4.7, 5.4, -0.7)], walls)
    status, msg, _ = segment_on(grid, np.asarray(walls, dtype=float))
    assert status == Status.SUCCESS, msg


def test_a_bay_beside_a_short_piece_of_the_hallways_side_is_a_room() -> None:
    # a bay at the hallway's parking end (x -0.5..2.5, y -3.7..-0.7) open to x 2.0, the
    # hallway's wall beside it 1.5 m before C's door (x 3.5..4.5): SegmentRooms hands the
    # measured hallway's sides to the segmentation, so the bay's open side is cut off that
    # short piece (course seed 3256: the bay merged into the hallway, rooms_unseen)
    walls = [(-0.5, 0.7, 8.0, 0.7), (2.0, -0.7, 3.5, -0.7), (4.5, -0.7, 8.0, -0.7)]
    walls += [(-0.5, -3.7, -0.5, 0.7), (8.0, -0.7, 8.0, 0.7), (-0.5, -3.7, 6.0, -3.7)]
    walls += [(2.5, -3.7, 2.5, -0.7), (6.0, -3.7, 6.0, -0.7)]
    grid = grid_of([(-0.5, -0.7, 8.0, 0.7), (-0.5, -3.7, 6.0, -0.7)], walls)
    status, msg, board = segment_on(grid, np.asarray(walls, dtype=float))
    assert status == Status.SUCCESS, msg
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert [r.kind for r in model.rooms].count("room") == 2, msg
