"""End to end: the escape tree escapes every bundled room from random start poses.

Start poses are drawn (seeded) inside the room, at least 0.5 m from every wall, with any
heading; each run must escape (whole robot past the finish line), end with SUCCESS and
touch nothing, under both simulator profiles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.runtime.runner import MissionRunner
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.maps import WorldMap, load_map, point_in_polygon, point_segment_distance

PROJECT = Path(__file__).resolve().parents[2]
TREE = PROJECT / "trees" / "escape_room.yaml"
ROOMS = ["escape_room", "escape_room_narrow", "escape_room_behind", "escape_room_crooked"]
STARTS_PER_ROOM = 6  # 4 rooms x 6 = 24 random starts per profile
START_CLEARANCE = 0.5  # m from any wall


def room_outline(world: WorldMap) -> np.ndarray:
    """The room polygon: the vertices of the first wall polyline (the room, open at its exit)."""
    walls = world.walls
    # consecutive segments of the first polyline share endpoints
    pts = [walls[0, :2]]
    for seg in walls:
        if not np.allclose(seg[:2], pts[-1]):
            break
        pts.append(seg[2:])
    return np.asarray(pts)


def random_starts(world: WorldMap, n: int, seed: int) -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(seed)
    poly = room_outline(world)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    starts: list[tuple[float, float, float]] = []
    while len(starts) < n:
        p = rng.uniform(lo, hi)
        if not point_in_polygon(p, poly):
            continue
        if point_segment_distance(p, world.walls).min() < START_CLEARANCE:
            continue
        starts.append((float(p[0]), float(p[1]), float(rng.uniform(-np.pi, np.pi))))
    return starts


def run_escape(world: WorldMap, profile: str, seed: int, start: tuple[float, float, float] | None):
    loaded = load_tree(TREE, default_registry())
    io = SimIO(world, profile=profile, seed=seed, start=start)
    runner = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=seed)
    outcome = runner.run()
    return outcome, io


CASES = [
    (room, profile, k)
    for profile in ("realistic", "emc2018")
    for room in ROOMS
    for k in range(STARTS_PER_ROOM)
]


@pytest.mark.parametrize(("room", "profile", "k"), CASES, ids=[f"{r}-{p}-{k}" for r, p, k in CASES])
def test_escapes_from_random_start(room: str, profile: str, k: int) -> None:
    world = load_map(PROJECT / "maps" / f"{room}.yaml")
    start = random_starts(world, STARTS_PER_ROOM, seed=1000 + ROOMS.index(room))[k]
    outcome, io = run_escape(world, profile, seed=k, start=start)
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, f"{outcome.result} from {start}"
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f}) from {start}"
    assert io.truth.collisions == 0, f"{io.truth.collisions} collisions from {start}"
    assert outcome.sim_time < 300.0


@pytest.mark.parametrize("room", ROOMS)
def test_default_start_escapes(room: str) -> None:
    world = load_map(PROJECT / "maps" / f"{room}.yaml")
    outcome, io = run_escape(world, "realistic", seed=0, start=None)
    assert outcome.status == Status.SUCCESS, outcome.result
    assert io.speech.said("I escaped!")  # type: ignore[attr-defined]
