"""A wall mapped before anything could tell it had moved in is unmapped once something is
seen to have moved in all along it (generated 5624 under moving_object: the box's faces were
mapped from the first scan that saw it, just after a turn, when no scan a second older was
left to compare with; the object appeared beside them after parking and the search took it
for part of them, "no object in view"). A long wall a box stood beside stays mapped."""

from __future__ import annotations

import numpy as np
import py_trees

from pico_bt.behaviours.localise import Localise
from pico_bt.core import keys
from pico_bt.core.io import OdometryData
from tests.behaviours.helpers import Board, scan_at
from tests.behaviours.test_localise_moved_in import START, WALLS, _on_the_box

FRAME = np.array([1.0, 0.0, 1.0, 0.0])  # odometry frame (start = 0) -> map frame


def _mapped_then(moved: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The walls Localise maps from its first scan (nothing moved in yet), and after a
    second scan 0.35 m on, when ``moved`` (odometry frame) is where something moved in."""
    py_trees.blackboard.Blackboard.clear()  # a new run: no walls mapped before
    board = Board(odom_pose=None)
    board.client.set(keys.TIME, board.time)
    board.client.set(keys.ODOMETRY, OdometryData(0.0, 0.0, 0.0, board.time))
    board.client.set(keys.POINTS, scan_at(START, WALLS, board.time))
    node = Localise("Localise")
    node.tick_once()
    first = np.asarray(board.get(keys.MAP_WALLS)) + FRAME
    board.time += 0.1
    board.client.set(keys.TIME, board.time)
    board.client.set(keys.ODOMETRY, OdometryData(0.35, 0.0, 0.0, board.time))
    board.client.set(keys.POINTS, scan_at((START[0] + 0.35, 0.0, 0.0), WALLS, board.time))
    board.set(keys.MOVED_IN, moved)
    node.tick_once()
    return first, np.asarray(board.get(keys.MAP_WALLS)) + FRAME


def _places(x: float, y0: float, y1: float) -> np.ndarray:
    y = np.linspace(y0, y1, 20)
    return np.column_stack([np.full(20, x), y, np.full(20, 0.05)])


def test_a_box_face_mapped_before_it_was_seen_moving_in_is_unmapped() -> None:
    first, after = _mapped_then(_places(1.8, 0.12, 0.48))  # all along the box's face
    assert _on_the_box(first).any()  # mapped: nothing had moved in yet
    assert not _on_the_box(after).any()
    assert len(after) >= len(first) - 1  # the hallway's walls stay


def test_a_long_wall_a_box_stood_beside_stays_mapped() -> None:
    # a box beside the hallway's side wall (y -0.7 in the hallway of small_hospital): the
    # wall, much longer than the box, stays mapped
    side = _places(2.0, -0.6, -0.6) + np.column_stack([np.linspace(0, 0.4, 20), np.zeros((20, 2))])
    first, after = _mapped_then(side)
    assert _side_wall_beside_the_box(first) and _side_wall_beside_the_box(after)


def _side_wall_beside_the_box(walls: np.ndarray) -> bool:
    """A mapped line along the hallway's side wall (y -0.7) past both ends of the box."""
    on_line = (np.abs(walls[:, 1] + 0.7) < 0.05) & (np.abs(walls[:, 3] + 0.7) < 0.05)
    lo, hi = np.minimum(walls[:, 0], walls[:, 2]), np.maximum(walls[:, 0], walls[:, 2])
    return bool((on_line & (lo < 2.9) & (hi > 3.5)).any())
