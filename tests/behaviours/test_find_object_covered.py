"""FindObject waits while a sector of the view sees nothing (someone's hand on the laser):
the covered scans do not count against the look (generated hospital seed 40 under
blanked_sector: the sector covered the object through both looks, and the room was given up)."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.search import FindObject
from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from tests.behaviours.helpers import BEAM_ANGLES, laser_at
from tests.behaviours.hospital_helpers import run
from tests.behaviours.test_find_object_moving import VIEW, box_at
from tests.behaviours.test_hospital_search import WALLS, board_in

# the object's bearing from VIEW is -0.38 rad: a 0.7 rad sector about it reads no return
COVERED = np.abs(BEAM_ANGLES + 0.38) < 0.35


def test_the_look_waits_while_the_view_is_covered_then_finds_the_object() -> None:
    walls = np.vstack([WALLS, box_at(5.0)])
    board = board_in(3, VIEW, walls=walls)
    board.walls = None  # the scans are written below
    node = FindObject("Find")
    statuses = []
    for k in range(60):
        laser = laser_at(VIEW, walls, board.time)
        if k < 30:  # 3 s covered
            ranges = np.where(COVERED, math.inf, laser.ranges)
            laser = type(laser)(**{**laser.__dict__, "ranges": ranges})
        board.set(keys.LASER, laser)
        board.set_points(scan_to_points(laser))
        statuses.extend(t.status for t in run(node, board, 1, move=False))
        if statuses[-1] != Status.RUNNING:
            break
    assert statuses[-1] == Status.SUCCESS, node.feedback_message
    assert len(statuses) > 30  # it waited out the covered view
