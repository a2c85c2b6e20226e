"""The compiled laser readings (``sensors._readings``) are the numpy form's
(``sensors.readings_numpy``), bit for bit: every profile's draws over true ranges of a box
room from random poses (hits and no hits), and random ranges with the spurious returns and
dropouts made common, half-millimetre ties (round half to even) and signed zeros."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pico_bt.sim import sensors
from pico_bt.sim.laser_effects import apply_drawn_effects
from pico_bt.sim.profiles import PROFILES
from pico_bt.worlds.maps import polygon_segments


def _readings(true: np.ndarray, p: object, draws: sensors.LaserDraws) -> np.ndarray:
    got = sensors.LaserSensor.__new__(sensors.LaserSensor)
    got.profile = p  # type: ignore[assignment]
    got.angles = np.zeros(len(true))
    got.increment = 0.0
    got.true_ranges = lambda x, y, yaw: true  # type: ignore[method-assign]
    return np.asarray(got.compute(0.0, 0.0, 0.0, 0.0, draws).ranges)


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_readings_of_a_room_are_numpys(name: str) -> None:
    p = PROFILES[name]
    room = polygon_segments([(0, 0), (40, 0), (40, 3), (0, 3)])  # far ends: no hit past range
    laser = sensors.LaserSensor(room, np.zeros((0, 3)), p)
    rng = np.random.default_rng(7)
    missed = 0
    for _ in range(60):
        x, y, yaw = rng.uniform(0.1, 39.9), rng.uniform(0.1, 2.9), rng.uniform(-4, 4)
        draws = laser.draw(rng)
        true = laser.true_ranges(x, y, yaw)
        if draws.effects is not None:
            true = apply_drawn_effects(true, laser.angles, p, draws.effects)
        missed += int(np.isinf(true).sum())
        got = laser.compute(x, y, yaw, 0.0, draws).ranges
        want = sensors.readings_numpy(true, p, draws)
        assert np.asarray(got).tobytes() == want.tobytes()
    assert missed > 0


@pytest.mark.parametrize("seed", range(3))
def test_random_readings_are_numpys(seed: int) -> None:
    rng = np.random.default_rng(seed)
    base = PROFILES["realistic"]
    for _ in range(200):
        n = int(rng.integers(1, 1200))
        true = rng.uniform(0.0, 12.0, n)
        true[rng.random(n) < 0.2] = np.inf
        ties = rng.random(n) < 0.2
        true[ties] = (np.round(true[ties] * 1000.0) + 0.5) / 1000.0  # half a millimetre
        true[rng.random(n) < 0.05] = -0.0
        p = dataclasses.replace(
            base,
            laser_spurious_prob=float(rng.choice([0.0, 0.3])),
            laser_dropout_prob=float(rng.choice([0.0, 0.3])),
            laser_no_return_m=float(rng.choice([0.0, 10.0])),
        )
        noise = rng.choice([np.zeros(n), rng.normal(0.0, 0.01, n)])
        spurious = rng.random(n) if p.laser_spurious_prob > 0 else None
        short = rng.uniform(0.1, 3.0, n) if spurious is not None else None
        dropout = rng.random(n) if p.laser_dropout_prob > 0 else None
        draws = sensors.LaserDraws(None, noise, spurious, short, dropout)
        got = _readings(true, p, draws)
        assert got.tobytes() == sensors.readings_numpy(true, p, draws).tobytes()
