"""Localise maps no wall on which something moved in lately (``/moved_in``): a box crossing a
room is no wall of it (generated 5311 under moving_object: the box's faces, mapped as walls
while it crossed the object's room in phase 1, lay 0.1 m from where the object appeared
after parking; the object search took the object for part of those walls, "no object in
view", the mission failed)."""

from __future__ import annotations

import numpy as np
import py_trees

from pico_bt.behaviours.localise import MOVED_NEAR_LINE_M, Localise
from pico_bt.core import keys
from pico_bt.core.io import OdometryData
from tests.behaviours.helpers import Board, scan_at, segments
from tests.behaviours.hospital_helpers import small_hospital

START = (1.0, 0.0, 0.0)  # PICO in the hallway facing along it: the odometry's origin
# a 0.4 m box standing in the hallway 1.8 m ahead (x 2.8..3.2, y 0.1..0.5)
BOX = segments([(2.8, 0.1), (3.2, 0.1), (3.2, 0.5), (2.8, 0.5), (2.8, 0.1)])
WALLS = np.vstack([small_hospital(), BOX])


def _mapped(moved: np.ndarray | None) -> np.ndarray:
    """The walls Localise maps from its first scan, ``moved`` the ``/moved_in`` places."""
    py_trees.blackboard.Blackboard.clear()  # a new run: no walls mapped before
    board = Board(odom_pose=None)
    board.client.set(keys.TIME, board.time)
    board.client.set(keys.ODOMETRY, OdometryData(0.0, 0.0, 0.0, board.time))
    board.client.set(keys.POINTS, scan_at(START, WALLS, board.time))
    if moved is not None:
        board.set(keys.MOVED_IN, moved)
    node = Localise("Localise")
    node.tick_once()
    return np.asarray(board.get(keys.MAP_WALLS)) + np.array([1.0, 0.0, 1.0, 0.0])  # map frame


def _on_the_box(walls: np.ndarray) -> np.ndarray:
    mid = 0.5 * (walls[:, 0:2] + walls[:, 2:4])
    return (np.abs(mid[:, 0] - 3.0) < 0.3) & (np.abs(mid[:, 1] - 0.3) < 0.3)


def test_the_face_of_a_box_that_moved_in_is_no_wall() -> None:
    assert _on_the_box(_mapped(None)).any()  # a box standing still: its face is mapped
    # where its face was seen moving in, a second ago: in the odometry frame (start = 0)
    y = np.linspace(0.12, 0.48, 20)
    moved = np.column_stack([np.full(20, 1.8), y, np.full(20, -1.0)])
    walls = _mapped(moved)
    assert not _on_the_box(walls).any()
    assert len(walls) >= 3  # the hallway's walls are mapped all the same
    # places off to the side, farther than MOVED_NEAR_LINE_M from the face: mapped again
    aside = moved + np.array([0.0, 0.5 + MOVED_NEAR_LINE_M, 0.0])
    assert _on_the_box(_mapped(aside)).any()
