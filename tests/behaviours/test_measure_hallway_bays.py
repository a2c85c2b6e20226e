"""``MeasureHallway`` where one side of the hallway is openings end to end (course hospital
6040: three open bays side by side, 0.1-0.3 m stubs between their doorways; 6223 under
emc2018: two doorways and the wall beyond far ahead), on ray-cast scans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureHallway
from pico_bt.core import keys
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import new_world_model
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run

# Hallway x -1..8, y -0.7..0.7; its left side is three bays 2.2-2.5 m wide (back wall at
# y 3.2), their dividers ending in 0.1 m stubs at x 1.0 and 3.5 and 6.0; the wall beside the
# start ends 0.4 m behind it, the last 1 m of the side is wall again.
BAYS = segments(
    [(-1.0, 0.7), (-1.0, -0.7), (8.0, -0.7), (8.0, 0.7), (7.0, 0.7)],
    [(-1.0, 0.7), (-0.4, 0.7)],
    [(-1.0, 0.7), (-1.0, 3.2), (7.0, 3.2), (7.0, 0.7)],
    [(0.95, 0.7), (1.05, 0.7)],
    [(1.0, 0.7), (1.0, 3.2)],
    [(3.45, 0.7), (3.55, 0.7)],
    [(3.5, 0.7), (3.5, 3.2)],
    [(5.95, 0.7), (6.05, 0.7)],
    [(6.0, 0.7), (6.0, 3.2)],
)


def _measure(
    walls: np.ndarray, pose: tuple[float, float, float], jambs: bool = True
) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=pose, walls=walls)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=pose[0], y=pose[1], yaw=pose[2])))
    node = MeasureHallway("Measure")
    [tick] = run(node, board, 1, move=False)
    assert tick.status == Status.SUCCESS, board.get(keys.FAILURE)
    assert ("through the jambs" in node.feedback_message) is jambs
    return board


@pytest.mark.parametrize("yaw_deg", [0.0, 6.7, -6.4])
def test_a_side_of_open_bays_is_the_line_through_their_jambs(yaw_deg: float) -> None:
    board = _measure(BAYS, (0.0, 0.1, math.radians(yaw_deg)))
    hall: Rectangle = board.get(keys.HALLWAY)
    assert abs(hall.angle) < 0.01
    assert hall.half_v == pytest.approx(0.7, abs=0.02)  # not the bays' back wall (1.95)
    assert hall.cy == pytest.approx(0.0, abs=0.02)
    assert hall.from_frame(np.array([hall.half_u, 0.0]))[0] == pytest.approx(8.0, abs=0.05)


def test_the_same_side_on_the_right_and_the_bays_walls_leave_the_end_alone() -> None:
    mirrored = BAYS * np.array([1.0, -1.0, 1.0, -1.0])
    board = _measure(mirrored, (0.0, -0.1, 0.0))
    hall: Rectangle = board.get(keys.HALLWAY)
    assert hall.half_v == pytest.approx(0.7, abs=0.02) and hall.cy == pytest.approx(0.0, abs=0.02)
    # the end wall, not a divider (which ends on the jamb line, outside the hallway)
    assert hall.from_frame(np.array([hall.half_u, 0.0]))[0] == pytest.approx(8.0, abs=0.05)


def test_a_solid_hallway_is_measured_as_before() -> None:
    solid = np.vstack([BAYS, segments([(-0.4, 0.7), (7.0, 0.7)])])
    board = _measure(solid, (0.0, 0.1, 0.0), jambs=False)
    hall: Rectangle = board.get(keys.HALLWAY)
    assert hall.half_v == pytest.approx(0.7, abs=0.02)


def test_open_space_with_one_wall_still_fails() -> None:
    board = LocalisedBoard(odom_pose=(0.0, 0.0, 0.0), walls=segments([(-1.0, -0.7), (8.0, -0.7)]))
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.0, y=0.0, yaw=0.0)))
    [tick] = run(MeasureHallway("Measure"), board, 1, move=False)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.HALLWAY_NOT_FOUND
