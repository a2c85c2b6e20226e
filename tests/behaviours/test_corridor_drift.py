"""The corridor drive where the localised pose has drifted from the hallway measured at the
start (generated hospital 8011: 15 m down the hallway both side walls seen 0.15 m beside
their lines, 1 degree turned): the walls are read where the scan sees them
(``pico_bt.mapping.wall_coverage.lateral_offset``), so the last door, 2 m before the end
wall, is counted and the walls are seen (before: neither, and the mission claimed 5 of 6
rooms a success)."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import MeasureHallway
from pico_bt.behaviours.hallway_drive import ExploreCorridor
from pico_bt.core import keys
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.wall_coverage import WallCoverageParams, lateral_offset
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import WorldModel, new_world_model
from tests.behaviours.helpers import segments
from tests.behaviours.hospital_helpers import LocalisedBoard, run

P = WallCoverageParams()

# --- lateral_offset ---------------------------------------------------------------------------


def _side_walls(shift: float) -> tuple[np.ndarray, np.ndarray]:
    """Points every 0.05 m on both side walls (v = +-0.7, moved by ``shift``) from 0 to 4 m,
    and a room's wall 1.2 m beyond the left one."""
    u = np.arange(0.0, 4.0, 0.05)
    along = np.concatenate([u, u, u])
    v = np.concatenate([np.full(len(u), -0.7), np.full(len(u), 0.7), np.full(len(u), 1.9)])
    return along, v + np.where(v < 1.0, shift, 0.0)


@pytest.mark.parametrize("shift", [-0.16, 0.12, 0.2])
def test_the_offset_is_where_the_walls_are_seen(shift: float) -> None:
    assert lateral_offset(*_side_walls(shift), 0.0, 0.7, P) == pytest.approx(shift, abs=1e-9)


def test_a_few_centimetres_keep_the_lines_as_measured() -> None:
    assert lateral_offset(*_side_walls(0.04), 0.0, 0.7, P) == 0.0


def test_no_side_wall_near_pico_no_offset() -> None:
    along, v = _side_walls(0.15)
    assert lateral_offset(along, v, 10.0, 0.7, P) == 0.0  # every point 6 m or more behind
    assert lateral_offset(along[:10], v[:10], 0.0, 0.7, P) == 0.0  # too few


# --- the drive --------------------------------------------------------------------------------

# generated hospital 8011's hallway: x 0..18.35, y -0.7..0.7, the start at x 0.75; room F
# north (x 14.9..18.35, y 0.7..3.3) with a 1.2 m door at x 16.3..17.5, 0.85 m from the end
WALLS = segments(
    [(0.0, -0.7), (0.0, 0.7)],
    [(18.35, -0.7), (18.35, 3.3), (14.9, 3.3), (14.9, 0.7)],
    [(0.0, -0.7), (18.35, -0.7)],
    [(0.0, 0.7), (16.3, 0.7)],
    [(17.5, 0.7), (18.35, 0.7)],
)


def _drive(drift_rad: float) -> tuple[LocalisedBoard, list[tuple[float, float]]]:
    board = LocalisedBoard(odom_pose=(0.75, 0.0, 0.0), walls=WALLS)
    board.set(keys.WORLD_MODEL, new_world_model(ModelPose(x=0.75, y=0.0, yaw=0.0)))
    board.set(keys.DOOR_STACK, [])
    run(MeasureHallway("Measure"), board, 1, move=False)
    hall: Rectangle = board.get(keys.HALLWAY)
    # the hallway as measured by a pose turned ``drift_rad`` off: down the hallway its lines
    # and the walls seen part (as a drifting pose sees the walls part from the lines)
    start = np.array([0.75, 0.0])
    us, vs = (float(x) for x in hall.to_frame(start))
    limits = (-hall.half_u - us, hall.half_u - us, -hall.half_v - vs, hall.half_v - vs)
    board.set(keys.HALLWAY, Rectangle.from_limits(start, drift_rad, *limits))
    params = ExploreCorridor.Params(stop_m=3.0, stop_when_seen=True, walls_as_seen=True)
    node = ExploreCorridor("Corridor", params)
    assert run(node, board, 500)[-1].status == Status.SUCCESS
    model: WorldModel = board.get(keys.WORLD_MODEL)
    return board, sorted(
        (round(float(d.center[0]), 1), round(float(d.center[1]), 1)) for d in model.doors
    )


def test_the_last_door_is_counted_as_measured() -> None:
    board, doors = _drive(0.0)
    assert doors == [(16.9, 0.7)]
    assert board.odom_pose is not None and board.odom_pose[0] < 15.35  # all seen: stopped early


def test_the_last_door_is_counted_with_the_pose_drifted() -> None:
    # 0.6 degrees: 0.17 m across 16 m down (beyond WALL_TOL 0.12 and DOOR_ON_WALL 0.15)
    board, doors = _drive(0.01)
    assert doors == [(16.9, 0.7)]
    assert board.odom_pose is not None and board.odom_pose[0] < 15.35  # all seen: stopped early
