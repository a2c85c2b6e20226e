"""The room routine while a sector of the view sees nothing: a covered scan is no view of the
walls it hides, and the look stands until the view clears (a generated hospital, seed 49,
under blanked_sector: room B 'in view' from three covered scans in 0.2 s, the door to C in
the covered sector never seen, C never explored and the object in it never found)."""

from __future__ import annotations

from dataclasses import dataclass

from py_trees.common import Status

from pico_bt.behaviours.room_view import MAX_STAND, GatherFeatures, TurnToView
from pico_bt.core import keys
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.moving_view import COVERED_WAIT_S, CoveredWait
from tests.behaviours.helpers import covered_ahead, laser_at
from tests.behaviours.hospital_helpers import LocalisedBoard, run
from tests.behaviours.test_room_view import INSIDE_FACING_IN, board_in_b


@dataclass
class CoveredBoard(LocalisedBoard):
    """Writes ``/laser`` and ``/points`` itself: with ``covered``, no return within 0.8 rad
    of ahead (someone in front of the laser)."""

    covered: bool = False

    def snapshot(self) -> None:
        walls, self.walls = self.walls, None
        super().snapshot()
        self.walls = walls
        assert self.odom_pose is not None and walls is not None
        laser = laser_at(self.odom_pose, walls, self.time)
        if self.covered:
            laser = covered_ahead(laser)
        self.set(keys.LASER, laser)
        self.set_points(scan_to_points(laser))


def covered_board() -> CoveredBoard:
    plain = board_in_b(INSIDE_FACING_IN)
    board = CoveredBoard(odom_pose=plain.odom_pose, walls=plain.walls, covered=True)
    for key in (keys.WORLD_MODEL, keys.DOOR_STACK, keys.ROOM_ESTIMATE):
        board.set(key, plain.get(key))
    return board


def test_covered_wait_waits_an_episode_out_up_to_its_limit() -> None:
    board = covered_board()
    board.snapshot()
    covered = board.get(keys.LASER)
    board.covered = False
    board.snapshot()
    clear = board.get(keys.LASER)
    w = CoveredWait()
    assert not w.waiting(clear, 0.0) and not w.waiting(None, 0.1)
    assert w.waiting(covered, 1.0) and w.waiting(covered, 1.0 + COVERED_WAIT_S)
    assert not w.waiting(covered, 1.1 + COVERED_WAIT_S)  # given up: go on with what it sees
    assert not w.waiting(clear, 10.0) and w.waiting(covered, 10.1)  # a new episode


def test_gather_takes_no_view_from_a_covered_scan() -> None:
    board = covered_board()
    node = GatherFeatures("Gather")
    run(node, board, 10, move=False)
    assert board.get(keys.ROOM_VIEWS).shape == (0, 3)
    board.covered = False
    run(node, board, 3, move=False)
    assert board.get(keys.ROOM_VIEWS).shape == (3, 3)


def test_turn_to_view_stands_while_the_view_is_covered() -> None:
    board = covered_board()  # no views yet: the far walls are still to see
    ticks = run(TurnToView("Look"), board, int(3 * MAX_STAND / 0.1), move=False)
    assert all(t.status == Status.RUNNING for t in ticks), ticks[-1].feedback
    assert all(t.command.is_stop for t in ticks)
