"""The compiled ray caster answers as its numpy form (``laser_numpy``, 9d83169), bit for bit.

Random clutter and axis-aligned rooms (beams through vertices and along walls), poses on
and off the walls' lines, finite and infinite ranges, the bundled maps' walls, the EMC and
the Hokuyo beam fans: every range must have the same bytes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pico_bt.sim.laser import RayCaster, cast_rays
from pico_bt.worlds.maps import load_map, polygon_segments
from tests.sim import laser_numpy

EMC = np.linspace(-2.0, 2.0, 1000)
HOKUYO = np.linspace(-2.356, 2.356, 1081)
MAPS = Path(__file__).resolve().parents[2] / "maps"


def _world(rng: np.random.Generator) -> np.ndarray:
    room = polygon_segments([(0, 0), (5, 0), (5, 4), (0, 4)])
    if rng.random() < 0.5:
        inner = np.round(rng.uniform(0.0, 5.0, (int(rng.integers(0, 40)), 4)), 1)
        flat = rng.random(len(inner)) < 0.5
        inner[flat, 3] = inner[flat, 1]
        inner[~flat, 2] = inner[~flat, 0]
    else:
        inner = rng.uniform(0.2, 4.8, (int(rng.integers(0, 60)), 4))
    segs = np.vstack([room, inner])
    points = rng.random(len(segs)) < 0.03
    segs[points, 2:4] = segs[points, 0:2]  # point segments (dropped by both)
    return segs


def _pose(rng: np.random.Generator, segs: np.ndarray) -> tuple[float, float, float]:
    if rng.random() < 0.3:  # on a wall's line or at a vertex
        s = segs[int(rng.integers(0, len(segs)))]
        t = float(rng.choice([0.0, 1.0, 0.5, rng.random()]))
        x, y = s[0:2] + t * (s[2:4] - s[0:2])
    else:
        x, y = rng.uniform(0.05, 4.95, 2)
    yaw = float(rng.choice([0.0, np.pi / 2, -np.pi, np.pi, rng.uniform(-np.pi, np.pi)]))
    return float(x), float(y), yaw


@pytest.mark.parametrize("seed", range(4))
def test_raycaster_scans_are_the_numpy_ones(seed: int) -> None:
    rng = np.random.default_rng(500 + seed)
    for _ in range(25):
        segs = _world(rng)
        beams = EMC if rng.random() < 0.7 else HOKUYO
        max_range = float(rng.choice([10.0, np.inf, 2.0]))
        got, want = (
            RayCaster(segs, beams, max_range=max_range),
            laser_numpy.RayCaster(segs, beams, max_range=max_range),
        )
        for _ in range(8):
            x, y, yaw = _pose(rng, segs)
            assert got.scan(x, y, yaw).tobytes() == want.scan(x, y, yaw).tobytes(), (x, y, yaw)


@pytest.mark.parametrize("seed", range(2))
def test_cast_rays_are_the_numpy_ones(seed: int) -> None:
    rng = np.random.default_rng(700 + seed)
    for _ in range(40):
        segs = _world(rng)
        x, y, yaw = _pose(rng, segs)
        max_range = float(rng.choice([10.0, np.inf, 1.5]))
        angles = EMC + yaw
        got = cast_rays(np.array([x, y]), angles, segs, max_range=max_range)
        want = laser_numpy.cast_rays(np.array([x, y]), angles, segs, max_range=max_range)
        assert got.tobytes() == want.tobytes(), (x, y, yaw)


@pytest.mark.parametrize("name", ["hospital_large.yaml", "escape_room_crooked.yaml"])
def test_scans_of_bundled_maps_are_the_numpy_ones(name: str) -> None:
    world = load_map(MAPS / name)
    segs = np.vstack([world.walls, world.object_segments()])
    circles = world.object_circles()
    rng = np.random.default_rng(3)
    got = RayCaster(segs, EMC, circles, max_range=10.0)
    want = laser_numpy.RayCaster(segs, EMC, circles, max_range=10.0)
    x0, y0, x1, y1 = world.bounds
    for _ in range(60):
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        yaw = float(rng.uniform(-np.pi, np.pi))
        assert got.scan(x, y, yaw).tobytes() == want.scan(x, y, yaw).tobytes()
