"""``IsBesideStartSeen``: the look along the hallway from beside the start (go_to_start.yaml)
is taken only when the corridor drives (``watch_beside_start``) left some of the side walls
from the parking wall to 1.8 m past the start unseen; on ray-cast scans."""

from __future__ import annotations

import math

import numpy as np
import py_trees
from py_trees.common import Status

from pico_bt.behaviours.exploration import AverageFeatures, MeasureHallway
from pico_bt.behaviours.hallway_doors import AddHallwayDoors, IsBesideStartSeen
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.core import keys
from pico_bt.mapping.wall_coverage_start import BesideStart
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import new_world_model
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run, small_hospital
from tests.behaviours.test_hallway_doors import WALLS as DOOR_BESIDE_START


def _drive_out_and_back(
    walls: np.ndarray, start_x: float, back_from: tuple[float, float, float] | None = None
) -> LocalisedBoard:
    """Measure the hallway at ``start_x``, drive toward its end (stopping once all is seen)
    and back (from ``back_from``, as if leaving a room there) to 0.5 m before the parking
    wall, both watching the walls beside the start."""
    board = LocalisedBoard(odom_pose=(start_x, 0.0, 0.0), walls=walls)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=start_x, y=0.0, yaw=0.0)))
    board.set(keys.DOOR_STACK, [])
    run(MeasureHallway("Measure"), board, 1, move=False)
    out = ExploreCorridor.Params(stop_m=3.0, stop_when_seen=True, watch_beside_start=True)
    assert run(ExploreCorridor("Out", out), board, 300)[-1].status == Status.SUCCESS
    assert board.odom_pose is not None and board.odom_pose[0] > 3.0
    if back_from is not None:
        board.odom_pose = back_from
    back = ExploreCorridor.Params(toward="start", stop_m=0.5, watch_beside_start=True)
    assert run(ExploreCorridor("Back", back), board, 400)[-1].status == Status.SUCCESS
    assert board.odom_pose is not None and board.odom_pose[0] < 0.7
    return board


def _seen(board: LocalisedBoard) -> Status:
    return run(IsBesideStartSeen("Seen?"), board, 1, move=False)[-1].status


def test_walls_seen_beside_the_start_need_no_look() -> None:
    # the small hospital: solid walls from the parking wall to 2.1 m (room A's door)
    board = _drive_out_and_back(small_hospital(), 0.6)
    beside: BesideStart = board.get(keys.BESIDE_START)
    assert beside.unseen() == 0.0
    assert _seen(board) == Status.SUCCESS


def test_a_door_beside_the_start_not_counted_needs_the_look_and_is_then_seen() -> None:
    # generated hospital 72's start: the door of room A from 0.15 m behind to 0.95 m past it.
    # The drive back sets off at x 2.2 facing away from the door's wall (out of room C
    # across the hallway, as on 72) and passes the door turning, its far jamb behind
    board = _drive_out_and_back(DOOR_BESIDE_START, 0.9, back_from=(2.2, 0.0, math.pi / 2))
    assert not board.get(keys.WORLD_MODEL).doors  # not counted either way
    assert _seen(board) == Status.FAILURE
    board.odom_pose = (0.5, 0.0, 0.0)  # turned round: facing along the hallway
    look = py_trees.composites.Sequence("Look", memory=True)
    look.add_children([AverageFeatures("Average"), AddHallwayDoors("Add")])
    assert run(look, board, 40, move=False)[-1].status == Status.SUCCESS
    assert [tuple(np.round(d.center, 1)) for d in board.get(keys.WORLD_MODEL).doors] == [
        (1.3, -0.6)
    ]
    assert _seen(board) == Status.SUCCESS  # the door counted: nothing left unseen


def test_a_door_beside_the_start_counted_on_the_drive_back_needs_no_look() -> None:
    # the same door, the drive back setting off along the centre line: it faces both jambs
    board = _drive_out_and_back(DOOR_BESIDE_START, 0.9)
    assert len(board.get(keys.WORLD_MODEL).doors) == 1
    assert _seen(board) == Status.SUCCESS


def test_nothing_watched_is_not_seen() -> None:
    assert _seen(LocalisedBoard(walls=segments([(0.0, -1.0), (0.0, 1.0)]))) == Status.FAILURE
