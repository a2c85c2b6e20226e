"""The odometry-jump tests in plain floats give the numpy formulation's numbers, bit for bit
(issue 13: the same decisions at a cheaper tick)."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.io import MAX_ROTATION, MAX_TRANSLATION, OdometryData
from pico_bt.mapping.localisation import relative
from pico_bt.mapping.odometry_jumps import (
    JUMP_SLACK_M,
    JUMP_SLACK_RAD,
    JUMP_SPEED_FACTOR,
    commanded_jump,
    odometry_jump,
    unexplained_motion,
)


def _numpy_unexplained(step: np.ndarray, dt: float, velocities: list[np.ndarray]) -> np.ndarray:
    # the formulation before the plain-float one (as it was at 998ad6b)
    refs = np.vstack([np.zeros(3), *(np.asarray(v, dtype=float) * dt for v in velocities)])
    a = refs[:, None, :2]
    ab = refs[None, :, :2] - a
    length2 = np.einsum("ijk,ijk->ij", ab, ab)
    along = np.einsum("ijk,ijk->ij", step[None, None, :2] - a, ab)
    t = np.clip(np.divide(along, length2, out=np.zeros_like(along), where=length2 > 0), 0, 1)
    off = (step[None, None, :2] - (a + t[..., None] * ab)).reshape(-1, 2)
    nearest = off[int(np.argmin(np.einsum("ij,ij->i", off, off)))]
    turn = max(float(refs[:, 2].min() - step[2]), float(step[2] - refs[:, 2].max()), 0.0)
    return np.array([abs(nearest[0]), abs(nearest[1]), turn])


def _numpy_odometry_jump(previous: OdometryData, odom: OdometryData) -> np.ndarray | None:
    d = relative(np.array([previous.x, previous.y, previous.a]), np.array([odom.x, odom.y, odom.a]))
    dt = max(0.0, odom.timestamp - previous.timestamp)
    reach = JUMP_SPEED_FACTOR * MAX_TRANSLATION * dt + JUMP_SLACK_M
    turn = JUMP_SPEED_FACTOR * MAX_ROTATION * dt + JUMP_SLACK_RAD
    if math.hypot(d[0], d[1]) <= reach and abs(d[2]) <= turn:
        return None
    return np.abs(d)


def _odom(rng: np.random.Generator, t: float) -> OdometryData:
    x, y = rng.normal(0.0, 3.0, 2)
    return OdometryData(x=float(x), y=float(y), a=float(rng.uniform(-4, 4)), timestamp=t)


def test_unexplained_motion_matches_the_numpy_formulation_bit_for_bit() -> None:
    rng = np.random.default_rng(13)
    for trial in range(3000):
        k = int(rng.integers(0, 6))
        velocities = [rng.normal(0.0, 0.3, 3) for _ in range(k)]
        if trial % 7 == 0 and velocities:
            velocities[0] = np.zeros(3)  # a command to stand still: a zero-length pair
        if trial % 11 == 0 and k >= 2:
            velocities[1] = velocities[0].copy()  # the same command twice
        step = rng.normal(0.0, 0.05, 3)
        if trial % 13 == 0:
            step = np.zeros(3)
        dt = float(rng.choice([0.1, 0.05, 0.2, float(rng.uniform(0.01, 0.5))]))
        got = unexplained_motion(step, dt, velocities)
        want = _numpy_unexplained(step, dt, velocities)
        assert got.tobytes() == want.tobytes(), (trial, got, want)


def test_the_jump_tests_match_the_numpy_formulation() -> None:
    rng = np.random.default_rng(5)
    for trial in range(2000):
        previous = _odom(rng, 1.0)
        near = trial % 2 == 0  # half the steps small, as between two messages
        odom = OdometryData(
            x=previous.x + float(rng.normal(0, 0.02 if near else 0.3)),
            y=previous.y + float(rng.normal(0, 0.02 if near else 0.3)),
            a=previous.a + float(rng.normal(0, 0.02 if near else 1.0)),
            timestamp=1.0 + float(rng.choice([0.1, 0.0, 0.05])),
        )
        got, want = odometry_jump(previous, odom), _numpy_odometry_jump(previous, odom)
        assert (got is None) == (want is None)
        if got is not None and want is not None:
            assert got.tobytes() == want.tobytes()
        velocities = [rng.normal(0.0, 0.3, 3) for _ in range(int(rng.integers(0, 5)))]
        dt = odom.timestamp - previous.timestamp
        cj = commanded_jump(previous, odom, velocities)
        if dt <= 0.0:
            assert cj is None
            continue
        d = relative(
            np.array([previous.x, previous.y, previous.a]), np.array([odom.x, odom.y, odom.a])
        )
        r = _numpy_unexplained(d, dt, velocities)
        expected = None if math.hypot(r[0], r[1]) <= 0.03 and r[2] <= 0.03 else r
        assert (cj is None) == (expected is None)
        if cj is not None and expected is not None:
            assert cj.tobytes() == expected.tobytes()
