"""pico_bt.control.detour: the straight way when it is clear, a way around what stands in it."""

from __future__ import annotations

import numpy as np

from pico_bt.control.detour import DetourParams, plan_detour, straight_is_clear
from pico_bt.core.io import ROBOT_RADIUS

P = DetourParams()


def square(cx: float, cy: float, half: float, step: float = 0.01) -> np.ndarray:
    """The outline of a square block as points (robot frame), ``step`` m apart."""
    t = np.arange(-half, half + 1e-9, step)
    return np.vstack([
        np.column_stack([t + cx, np.full_like(t, cy - half)]),
        np.column_stack([t + cx, np.full_like(t, cy + half)]),
        np.column_stack([np.full_like(t, cx - half), t + cy]),
        np.column_stack([np.full_like(t, cx + half), t + cy]),
    ])  # fmt: skip


def distance_to(path: np.ndarray, pts: np.ndarray) -> float:
    return float(np.min(np.hypot(*(path[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))))


def test_a_clear_straight_way_needs_no_detour() -> None:
    block = square(1.0, 1.0, 0.1)  # well off the line to (3, 0)
    goal = np.array([3.0, 0.0])
    assert straight_is_clear(block, goal, P)
    assert plan_detour(block, goal) is None
    assert plan_detour(np.zeros((0, 2)), goal) is None


def test_a_block_in_the_way_is_gone_around() -> None:
    block = square(1.5, 0.05, 0.1)
    goal = np.array([3.0, 0.0])
    assert not straight_is_clear(block, goal, P)
    detour = plan_detour(block, goal)
    assert detour is not None
    assert np.allclose(detour.path[-1], goal)
    assert distance_to(detour.path, block) >= P.hard_clearance - P.resolution
    assert detour.length > 3.0  # longer than the straight way
    # the carrot is ahead, off the straight line, and reached in line of sight
    wp = detour.waypoint
    assert 0.0 < np.hypot(*wp) <= P.lookahead + P.resolution
    line = np.linspace(0.0, 1.0, 50)[:, None] * wp[None, :]
    assert distance_to(line, block) >= P.hard_clearance - P.resolution


def test_the_last_metres_to_a_mouth_need_only_the_disc() -> None:
    """Jambs 0.3 m either side of the goal: closer than the 0.37 m berth, but the goal zone
    only asks for the disc and the noise."""
    jambs = np.array([[3.2, 0.3], [3.2, -0.3]])
    goal = np.array([3.0, 0.0])
    assert np.hypot(*(jambs[0] - goal)) < P.clearance
    assert straight_is_clear(jambs, goal, P)


def test_what_is_already_close_at_the_start_does_not_block() -> None:
    beside = np.array([[-0.05, ROBOT_RADIUS + 0.1]])  # behind-beside the robot, 0.1 m off
    assert straight_is_clear(beside, np.array([2.0, 0.0]), P)


def test_no_way_to_a_walled_in_goal() -> None:
    ring = 0.5 * np.column_stack(
        [np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200))]
    )
    goal = np.array([3.0, 0.0])
    assert plan_detour(ring + goal, goal) is None
