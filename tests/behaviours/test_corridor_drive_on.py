"""The corridor drive's net (``ExploreCorridor(drive_on_m)``): at its farthest stop with a
stretch of wall still unseen it drives on nearer the end wall, and where it still cannot see
the stretch it fails ``walls_unseen``, never a success."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureHallway
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.core import keys
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import new_world_model
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run
from tests.behaviours.test_room_view_covered import CoveredBoard

# the default tree's corridor drive: 3 m before the end wall at the latest, then 1 m
FARTHEST, NEARER = 3.0, 1.0


def _board(walls: np.ndarray, x: float = 0.6) -> LocalisedBoard:
    """PICO at (``x``, 0) facing along the hallway, the hallway measured."""
    board = LocalisedBoard(odom_pose=(x, 0.0, 0.0), walls=walls)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=x, y=0.0, yaw=0.0)))
    board.set(keys.DOOR_STACK, [])
    board.set(keys.FAILURE, keys.FailureReason.NONE)  # as the runner starts every run
    run(MeasureHallway("Measure"), board, 1, move=False)
    return board


def _drive(drive_on: bool) -> ExploreCorridor:
    params = ExploreCorridor.Params(
        stop_m=FARTHEST, stop_when_seen=True, drive_on_m=NEARER if drive_on else None
    )
    return ExploreCorridor("Corridor", params)


def _hall_with_box_near_the_end() -> np.ndarray:
    """Hallway 0..12 x -0.7..0.7, solid walls, a 0.3 m box against the left wall at x
    9.3..9.6: the wall just behind it (9.6..9.9) is hidden from the farthest stop (x 9.0)."""
    return segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(12.0, -0.7), (12.0, 0.7)],
        [(0.0, -0.7), (12.0, -0.7)],
        [(0.0, 0.7), (12.0, 0.7)],
        [(9.3, 0.35), (9.6, 0.35), (9.6, 0.65), (9.3, 0.65), (9.3, 0.35)],
    )


def test_a_stretch_hidden_at_the_farthest_stop_makes_the_drive_go_on_until_it_is_seen() -> None:
    before = _board(_hall_with_box_near_the_end())
    ticks = run(_drive(False), before, 400)
    assert ticks[-1].status == Status.SUCCESS  # the drive without the net: success at 9.0
    assert before.odom_pose[0] < 9.1  # type: ignore[index]
    board = _board(_hall_with_box_near_the_end())
    ticks = run(_drive(True), board, 400)
    assert ticks[-1].status == Status.SUCCESS
    assert "every wall up to the end seen" in ticks[-1].feedback
    assert 9.2 < board.odom_pose[0] < 11.1  # type: ignore[index]  # on, beside the box


def _hall_with_a_gap_near_the_end() -> np.ndarray:
    """Hallway 0..12 x -0.7..0.7 whose left wall has a 2 m opening at x 9.5..11.5 with nothing
    behind it in range: wider than any door (never counted) and never seen as wall."""
    return segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(12.0, -0.7), (12.0, 0.7)],
        [(0.0, -0.7), (12.0, -0.7)],
        [(0.0, 0.7), (9.5, 0.7)],
        [(11.5, 0.7), (12.0, 0.7)],
    )


def test_a_stretch_never_seen_fails_walls_unseen_and_again_when_started_again() -> None:
    before = _board(_hall_with_a_gap_near_the_end())
    ticks = run(_drive(False), before, 400)
    assert ticks[-1].status == Status.SUCCESS  # without the net: a success with wall unseen
    board = _board(_hall_with_a_gap_near_the_end())
    ticks = run(_drive(True), board, 400)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN
    assert 10.8 < board.odom_pose[0] < 11.1  # type: ignore[index]  # 1 m before the end
    again = run(_drive(True), board, 50)  # a retry from there sees everything ahead ...
    assert again[-1].status == Status.FAILURE  # ... and still claims nothing
    assert board.get(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN


def _hall_open_just_past_the_start() -> LocalisedBoard:
    """Generated 8221's hallway: 5.4 m, PICO starting at 0.9 with its right wall seen only a
    stub beside the start (to 0.95), then open to 2.55 with nothing behind in range (wider
    than any door: the drive never counts it), so the opening is not one the drive set off in
    (8221's door 0.85..1.9 was not counted driving away: the drive left it to the look)."""
    walls = segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(5.4, -0.7), (5.4, 0.7)],
        [(0.0, 0.7), (5.4, 0.7)],
        [(0.0, -0.7), (0.95, -0.7)],
        [(2.55, -0.7), (5.4, -0.7)],
    )
    return _board(walls, x=0.9)


def test_the_walls_beside_the_start_are_left_to_the_look_there() -> None:
    def drive(watch: bool) -> tuple[Status, LocalisedBoard]:
        board = _hall_open_just_past_the_start()
        params = ExploreCorridor.Params(
            stop_m=FARTHEST, stop_when_seen=True, watch_beside_start=watch, drive_on_m=NEARER
        )
        return run(ExploreCorridor("Corridor", params), board, 300)[-1].status, board

    status, board = drive(watch=False)  # nothing looks beside the start later: the net acts
    assert status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN
    status, board = drive(watch=True)  # IsBesideStartSeen's look takes it after the drive back
    assert status == Status.SUCCESS
    assert board.odom_pose[0] < 2.5  # type: ignore[index]  # stopped at the farthest stop
    assert board.get(keys.BESIDE_START) is not None


def test_a_covered_view_at_the_nearer_stop_is_waited_out_before_walls_unseen() -> None:
    """A hand in front of the laser while PICO stands at the nearer stop hides the stretch as
    surely as a wall would: the few scans standing wait it out (``moving_view.CoveredWait``,
    up to 8 s) instead of running out under it; uncovered again, the stretch truly unseen
    still fails ``walls_unseen``."""
    # the opening with a room behind it (x 9..12, to y 3.7): its beams return, the view is
    # not covered but by the hand
    walls = np.vstack([_hall_with_a_gap_near_the_end(), segments([(9.0, 3.7), (12.0, 3.7)])])
    walls = np.vstack([walls, segments([(12.0, 0.7), (12.0, 3.7)], [(9.0, 0.7), (9.0, 3.7)])])
    plain = _board(walls)
    board = CoveredBoard(odom_pose=plain.odom_pose, walls=plain.walls)
    for key in (keys.WORLD_MODEL, keys.DOOR_STACK, keys.FAILURE, keys.HALLWAY):
        board.set(key, plain.get(key))
    drive = _drive(True)
    ticks = run(drive, board, 400, until=lambda t: "looking" in t.feedback)
    assert "looking" in ticks[-1].feedback
    board.covered = True
    covered = run(drive, board, 30)  # 3 s covered: six times the scans standing needs
    assert all(t.status == Status.RUNNING for t in covered), covered[-1].feedback
    board.covered = False
    ticks = run(drive, board, 20)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.WALLS_UNSEEN
