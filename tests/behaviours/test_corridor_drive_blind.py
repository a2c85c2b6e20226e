"""The corridor drive's net and a stretch looked at through a covered sector: before it fails
``walls_unseen`` the drive turns to face the stretch and looks again (generated 5062 under
blanked_sector: a hand over the laser's left from before the farthest stop until just before
the nearer one; there the last door lay beside PICO, its rear jamb out of view, never
counted: the run ended walls_unseen in the corridor, no room seen). A stretch never seen as
wall however it is looked at still fails ``walls_unseen``."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from tests.behaviours.helpers import BEAM_ANGLES, laser_at, laser_from_ranges, segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run
from tests.behaviours.test_corridor_drive_on import _board, _drive, _hall_with_a_gap_near_the_end

# rad: the covered sector, PICO's left from 0.15 rad to the edge of the laser's field
LEFT = (0.15, 2.1)


class LeftCoveredBoard(LocalisedBoard):
    """Writes ``/laser`` and ``/points`` itself: while PICO is between ``cover_x`` along the
    hallway, no return in the sector ``LEFT`` (someone beside the laser)."""

    cover_x = (0.0, 0.0)

    def snapshot(self) -> None:
        walls, self.walls = self.walls, None
        super().snapshot()
        self.walls = walls
        assert self.odom_pose is not None and walls is not None
        laser = laser_at(self.odom_pose, walls, self.time)
        if self.cover_x[0] <= self.odom_pose[0] <= self.cover_x[1]:
            r = laser.ranges.copy()
            r[(LEFT[0] <= BEAM_ANGLES) & (LEFT[1] >= BEAM_ANGLES)] = 0.0
            laser = laser_from_ranges(r, laser.timestamp)
        self.set(keys.LASER, laser)
        self.set_points(scan_to_points(laser))


def _covered(walls: np.ndarray, cover_x: tuple[float, float]) -> LeftCoveredBoard:
    plain = _board(walls)
    board = LeftCoveredBoard(odom_pose=plain.odom_pose, walls=plain.walls)
    board.cover_x = cover_x
    for key in (keys.WORLD_MODEL, keys.DOOR_STACK, keys.FAILURE, keys.HALLWAY):
        board.set(key, plain.get(key))
    return board


def _hall_with_a_door_beside_the_nearer_stop() -> np.ndarray:
    """Hallway 0..12 x -0.7..0.7; in its left wall a 1.2 m door at x 10.3..11.5 into a room
    (x 9.5..12, to y 3.2): from the nearer stop (x 11.0) its rear jamb is behind the laser's
    field of view."""
    return segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(12.0, -0.7), (12.0, 0.7)],
        [(0.0, -0.7), (12.0, -0.7)],
        [(0.0, 0.7), (10.3, 0.7)],
        [(11.5, 0.7), (12.0, 0.7)],
        [(9.5, 0.7), (9.5, 3.2), (12.0, 3.2), (12.0, 0.7)],
    )


def test_a_door_passed_blind_is_looked_at_before_the_net_acts() -> None:
    walls = _hall_with_a_door_beside_the_nearer_stop()
    seeing = run(_drive(True), _board(walls), 400)  # without the cover: counted driving by
    assert seeing[-1].status == Status.SUCCESS, seeing[-1].feedback
    board = _covered(walls, (6.0, 10.7))  # the cover lifts 0.3 m before the nearer stop
    drive = _drive(True)
    ticks = run(drive, board, 400)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert any("to look" in t.feedback for t in ticks)  # it turned to the door ...
    assert len(drive.tracker.doors(drive.params.min_sightings)) == 1  # ... and counted it
    assert board.get(keys.FAILURE) is keys.FailureReason.NONE


def test_a_stretch_never_seen_as_wall_still_fails_after_the_look() -> None:
    # the 2 m opening at 9.5..11.5 was in the covered sector from afar; a room behind it
    # (x 9..12, to y 3.7): its beams return, no view is covered but by the hand
    walls = np.vstack([_hall_with_a_gap_near_the_end(), segments([(9.0, 3.7), (12.0, 3.7)])])
    walls = np.vstack([walls, segments([(12.0, 0.7), (12.0, 3.7)], [(9.0, 0.7), (9.0, 3.7)])])
    board = _covered(walls, (0.0, 6.5))
    ticks = run(_drive(True), board, 400)
    assert any("to look" in t.feedback for t in ticks)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN


def test_a_door_ahead_of_the_farthest_stop_under_the_cover_is_driven_to() -> None:
    """The cover on at the farthest stop (9.0 here), a door ahead under it: the drive goes
    on, and once the cover lifts it counts the door driving to the nearer stop (a guard: a
    rule that took the stretch under the cover for passed blind stopped at 9.0, the door
    never counted; generated 5062 under such a rule, 4 rooms of 5)."""
    walls = segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(12.0, -0.7), (12.0, 0.7)],
        [(0.0, -0.7), (12.0, -0.7)],
        [(0.0, 0.7), (10.0, 0.7)],
        [(10.8, 0.7), (12.0, 0.7)],
        [(9.0, 0.7), (9.0, 3.7), (12.0, 3.7), (12.0, 0.7)],  # the room behind the door
    )
    board = _covered(walls, (6.0, 9.5))  # the cover lifts driving on
    drive = _drive(True)
    ticks = run(drive, board, 400)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert board.odom_pose[0] > 9.5  # type: ignore[index]  # drove on, past the cover
    assert len(drive.tracker.doors(drive.params.min_sightings)) == 1  # and counted the door
