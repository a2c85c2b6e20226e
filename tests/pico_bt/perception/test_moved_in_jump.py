"""An unseen push is nothing moving in (``moving_view.MovedInMemory``, ``pose_jumped``).

The bump fault pushes PICO 0.1 m over 0.2 s and the odometry does not see it (a generated map,
seed 10402, under bump: pushed while driving through a doorway, the jambs in view seemed to
move in, 12-322 places a scan, kept 10 s; the search dropped the sought thing's sighting
under them). The memory compares each scan with the one 0.3 s older too: what it finds there
with the two scans' ranges disagreeing all over is a jump, and nothing from before it is
compared with; a box moving in changes its own beams only.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from pico_bt.perception import moving_view
from pico_bt.perception.moving_view import MovedInMemory, pose_jumped
from tests.behaviours.helpers import scan_at
from tests.behaviours.hospital_helpers import small_hospital
from tests.behaviours.test_find_object_moving import box_at

WALLS = small_hospital()
POSES = (
    (5.5, -1.1, -math.pi / 2),  # in room B (x 4..7, y -3.7..-0.7), looking south
    (2.0, 0.0, 0.0),
    (5.5, -0.9, math.pi / 2),
    (4.4, -1.5, 0.0),
)
Pose = tuple[float, float, float]


def pushed(pose: Pose, bearing: float, by: float) -> Pose:
    """``pose`` moved ``by`` m toward ``bearing`` (world frame), heading kept."""
    return (pose[0] + by * math.cos(bearing), pose[1] + by * math.sin(bearing), pose[2])


def stand_through_a_push(pose: Pose, bearing: float, walls: Callable[[float], np.ndarray]) -> int:
    """PICO stands at ``pose`` (as its odometry says throughout) for 3 s, scanning at 10 Hz,
    pushed 0.1 m toward ``bearing`` over 0.2 s from 1 s (half at 1.0 s, all from 1.1 s);
    the places the memory holds at the end (``walls(t)``: the world at t)."""
    m = MovedInMemory()
    for k in range(31):
        t = round(0.1 * k, 1)
        by = 0.0 if t < 1.0 else 0.05 if t < 1.1 else 0.1
        m.add(scan_at(pushed(pose, bearing, by), walls(t)), pose, t)
    return len(m.places)


def test_an_unseen_push_leaves_nothing_moved_in(monkeypatch: pytest.MonkeyPatch) -> None:
    cases = [(pose, k * math.pi / 4) for pose in POSES for k in range(8)]
    now = [stand_through_a_push(p, b, lambda t: WALLS) for p, b in cases]
    assert now == [0] * len(cases)
    monkeypatch.setattr(moving_view, "JUMP_BASELINE_S", 1e9)  # without the jump check
    before = [stand_through_a_push(p, b, lambda t: WALLS) for p, b in cases]
    assert sum(n > 0 for n in before) >= 16  # the push seemed something moving in (21 of 32)


def test_a_box_stepping_in_after_a_push_is_found() -> None:
    box = np.vstack([WALLS, box_at(5.2, -2.5, side=0.4)])
    for k in range(8):  # the box is there from 2 s on, 1 m after the push
        n = stand_through_a_push(POSES[0], k * math.pi / 4, lambda t: box if t >= 2.0 else WALLS)
        assert n >= 20, k


def test_a_box_stepping_in_is_no_jump() -> None:
    """Stepped in 0.3 s after the earlier scan, the box changes its own beams only: the rest
    of the view agrees (``range_residual``), so something moved in, not the pose."""
    pose = POSES[0]
    box = np.vstack([WALLS, box_at(5.2, -2.5, side=0.4)])
    a, b = scan_at(pose, WALLS), scan_at(pose, box)
    assert moving_view.moved_in(a, pose, b, pose).sum() >= 20
    assert not pose_jumped(a, pose, b, pose)
    assert moving_view.range_residual(a, pose, b, pose) < 0.5 * moving_view.JUMP_RESIDUAL_M
    # and a still world from accurate odometry, driving or standing, is no jump either
    ahead = (5.5, -1.4, -math.pi / 2)
    assert not pose_jumped(a, pose, scan_at(ahead, WALLS), ahead)
    assert not pose_jumped(a, pose, scan_at(pose, WALLS), pose)
