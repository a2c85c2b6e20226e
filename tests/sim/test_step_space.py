"""``SimWorld.step`` steps its space without pymunk's ``Space.step`` wrapper (issue 13): the
same trajectory, contacts and drive load, bit for bit, as stepping through ``Space.step``,
into a wall and sliding along it; a callback's queued work is still done after the step."""

from __future__ import annotations

import math

import pymunk
import pytest

import pico_bt.sim.world as world
from pico_bt.sim.world import SimWorld, _step_space
from tests.sim.worlds import box_map

# (vx, vy, va) for a number of steps: into the x = 0 wall, sliding along it while turning,
# away from it
PLAN = [((0.5, 0.0, 0.0), 250), ((0.3, 0.3, 0.8), 150), ((-0.4, -0.2, -1.0), 100)]


def _drive(w: SimWorld) -> list[tuple[float, ...]]:
    out = []
    for cmd, n in PLAN:
        for _ in range(n):
            x, y, yaw = w.step(*cmd)
            out.append((x, y, yaw, *w.load, *w.robot_velocity()))
    return out


def test_the_direct_step_gives_the_wrappers_trajectory_bit_for_bit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    start = (1.0, 1.5, math.pi)
    fast = SimWorld(box_map(start=start), 0.01)
    got = _drive(fast)
    monkeypatch.setattr(world, "_step_space", lambda space, dt: space.step(dt))
    slow = SimWorld(box_map(start=start), 0.01)
    want = _drive(slow)
    assert got == want  # floats compared exactly
    assert fast.truth.collisions == slow.truth.collisions >= 1
    assert [(c.time, c.x, c.y) for c in fast.truth.contacts] == [
        (c.time, c.x, c.y) for c in slow.truth.contacts
    ]


def test_what_a_callback_queues_is_added_after_the_step() -> None:
    space = pymunk.Space()
    ball = pymunk.Body(1.0, 1.0)
    space.add(ball, pymunk.Circle(ball, 0.1))
    _step_space(space, 0.01)  # the new body's check: through Space.step
    late = pymunk.Body(1.0, 1.0)
    calls: list[str] = []

    def queue_during_step() -> None:
        space._locked = True  # as a callback inside the step sees the space
        space.add(late, pymunk.Circle(late, 0.1))
        space.add_post_step_callback(lambda s, key: calls.append(key), "after")
        space._locked = False

    queue_during_step()  # queued as if a callback had done it during the last step
    assert late not in space.bodies
    _step_space(space, 0.01)
    assert late in space.bodies and calls == ["after"]
