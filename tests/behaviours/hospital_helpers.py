"""Helpers for the hospital behaviour tests: a board that also writes the localised pose.

``LocalisedBoard`` is ``helpers.Board`` plus what ``Localise`` would write: ``/pose`` equal to
the fake odometry pose (the global frame is the odometry frame here: perfect localisation)
and a good ``/pose_quality``. Worlds are small synthetic hospitals built from segments.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import py_trees

from pico_bt.behaviours.localise import PoseQuality, PoseStatus
from pico_bt.control.drive import Pose2D
from pico_bt.core import keys
from pico_bt.mapping.world_model import (
    HALLWAY_ID,
    Corner,
    Door,
    Room,
    WorldModel,
)
from pico_bt.mapping.world_model import Pose2D as ModelPose
from tests.behaviours.helpers import DT, Board, Tick, segments, tick_n

GOOD = PoseQuality(PoseStatus.OK, 0.01, 0.005, 0.0, 1, 0)
LOST = PoseQuality(PoseStatus.LOST, 0.5, 0.1, 3.0, 1, 9)


@dataclass
class LocalisedBoard(Board):
    """``Board`` writing ``/pose`` (= the odometry pose) and ``/pose_quality`` each snapshot."""

    quality: PoseQuality = GOOD

    def snapshot(self) -> None:
        super().snapshot()
        if self.odom_pose is not None:
            self.set(keys.POSE, Pose2D(*self.odom_pose))
        self.set(keys.POSE_QUALITY, self.quality)


def run(
    node: py_trees.behaviour.Behaviour,
    board: Board,
    n: int,
    *,
    move: bool = True,
    dt: float = DT,
    until: Callable[[Tick], bool] | None = None,
) -> list[Tick]:
    return tick_n(node, board, n, dt=dt, move=move, until=until)


# --- a small hospital ---------------------------------------------------------------------
#
# Hallway x 0..8, y -0.7..0.7. Room A north (x 1..4, y 0.7..3.7) with a 0.8 m door at
# x 2.1..2.9; room B south (x 4..7, y -3.7..-0.7) with a 0.8 m door at x 5.1..5.9, and a
# 0.8 m door in B's south wall (x 5.1..5.9, y -3.7) into room C (x 4..7, y -6..-3.7).

HALL = (0.0, 8.0, -0.7, 0.7)
A_DOOR = ((2.1, 0.7), (2.9, 0.7))
B_DOOR = ((5.1, -0.7), (5.9, -0.7))
C_DOOR = ((5.1, -3.7), (5.9, -3.7))


def small_hospital() -> np.ndarray:
    return segments(
        [(0.0, -0.7), (0.0, 0.7)],
        [(8.0, -0.7), (8.0, 0.7)],
        [(0.0, 0.7), (2.1, 0.7)],
        [(2.9, 0.7), (8.0, 0.7)],
        [(0.0, -0.7), (5.1, -0.7)],
        [(5.9, -0.7), (8.0, -0.7)],
        [(1.0, 0.7), (1.0, 3.7), (4.0, 3.7), (4.0, 0.7)],
        [(4.0, -0.7), (4.0, -3.7), (5.1, -3.7)],
        [(5.9, -3.7), (7.0, -3.7), (7.0, -0.7)],
        [(4.0, -3.7), (4.0, -6.0), (7.0, -6.0), (7.0, -3.7)],
    )


def corners(x0: float, x1: float, y0: float, y1: float) -> tuple[Corner, ...]:
    return tuple(Corner(x=x, y=y) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


def hospital_model(
    current_room: int = HALLWAY_ID, pose: tuple[float, float, float] = (1.0, 0.0, 0.0)
) -> WorldModel:
    """The small hospital fully explored: hallway 0, A 1, B 2, C 3 (behind B)."""
    doors = (
        Door(id=0, p1=A_DOOR[0], p2=A_DOOR[1], rooms=(0, 1), normal=(0.0, -1.0)),
        Door(id=1, p1=B_DOOR[0], p2=B_DOOR[1], rooms=(0, 2), normal=(0.0, 1.0)),
        Door(id=2, p1=C_DOOR[0], p2=C_DOOR[1], rooms=(2, 3), normal=(0.0, 1.0)),
    )
    rooms = (
        Room(
            id=0,
            name="hallway",
            kind="hallway",
            depth=0,
            doors=(0, 1),
            corners=corners(*HALL),
            explored=True,
        ),
        Room(
            id=1,
            name="A",
            parent=0,
            entrance=0,
            depth=1,
            doors=(0,),
            corners=corners(1, 4, 0.7, 3.7),
            explored=True,
        ),
        Room(
            id=2,
            name="B",
            parent=0,
            entrance=1,
            depth=1,
            doors=(1, 2),
            corners=corners(4, 7, -3.7, -0.7),
            explored=True,
        ),
        Room(
            id=3,
            name="C",
            parent=2,
            entrance=2,
            depth=2,
            doors=(2,),
            corners=corners(4, 7, -6.0, -3.7),
            explored=True,
        ),
    )
    x, y, a = pose
    return WorldModel(
        rooms=rooms, doors=doors, pose=ModelPose(x=x, y=y, yaw=a), current_room=current_room
    )
