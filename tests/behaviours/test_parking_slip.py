"""ReverseUntilContact under wheel slip: the odometry of a stalled base keeps moving, so the
scan ahead tells that the base is still (the fault sweeps found parking failing every time)."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from pico_bt.behaviours.parking import SCAN_STILL_M, ReverseUntilContact
from pico_bt.core import keys
from pico_bt.core.io import ControlEffort
from tests.behaviours.helpers import Board, laser_from_ranges, tick_n

WALL_AHEAD_M = 1.5  # the wall PICO faces while it reverses against the parking wall


def reverse_against_the_wall(scan_step_m: float) -> list[Status]:
    """Push against the wall (effort high) while the odometry slips backwards at 0.15 m/s and
    the ranges ahead grow by ``scan_step_m`` per tick."""
    board = Board(odom_pose=(0.5, 0.0, 0.0))
    board.set(keys.EFFORT, ControlEffort(-0.6, 0.0, 0.0, 0.0))
    node = ReverseUntilContact("Reverse")
    rng = np.random.default_rng(0)
    statuses = []
    for k in range(15):
        board.odom_pose = (0.5 - 0.015 * k, 0.0, 0.0)  # the wheels turn: odometry "moves"
        noise = rng.normal(0.0, 0.005, 1000)
        board.set(keys.LASER, laser_from_ranges(WALL_AHEAD_M + k * scan_step_m + noise, 0.1 * k))
        [tick] = tick_n(node, board, 1)
        statuses.append(tick.status)
        if tick.status != Status.RUNNING:
            break
    return statuses


def test_pushing_with_a_still_scan_is_touching_the_wall_even_if_the_wheels_slip() -> None:
    statuses = reverse_against_the_wall(0.0)
    assert statuses[-1] == Status.SUCCESS
    assert 3 <= len(statuses) <= 5  # held for settle_s (0.2 s) once the scan was seen still


def test_pushing_while_the_scan_moves_is_not_touching() -> None:
    statuses = reverse_against_the_wall(0.015)  # really reversing at 0.15 m/s
    assert set(statuses) == {Status.RUNNING}
    assert 4 * SCAN_STILL_M < 0.015  # the two cases are far apart against the threshold
