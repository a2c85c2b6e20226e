"""End to end on course-style escape rooms (``map generate --mission escape_room --style
course``): each room is generated, written as an EMC heightmap with its sidecar and loaded
back through the heightmap path, as a user's map would be, then escaped under both
simulator profiles without touching anything.

A small sample for CI; the sweep over 200 + 50 rooms is ``bench/bench_escape_course.py``.
The seeds come from the development range (0-99; the benchmark reports on 1000-1199 and
2000-2049) and cover both resolutions, centred and flush exits, cabinets and blocks.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.missions.generated import generate_map
from pico_bt.runtime.runner import MissionRunner
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import load_map

PROJECT = Path(__file__).resolve().parents[2]
TREE = PROJECT / "trees" / "escape_room.yaml"
# realistic: a 0.52 m exit with a block and a cabinet; 0.0125 m/px, a 0.64 m exit flush with
# a side wall, two blocks and two cabinets; a 0.54 m exit flush with a side wall, two cabinets.
# emc2018: 0.0125 m/px with a cabinet; two small blocks; a 0.97 m exit flush, one block.
SEEDS = {"realistic": (0, 11, 20), "emc2018": (3, 8, 15)}
CASES = [(profile, seed) for profile, seeds in SEEDS.items() for seed in seeds]


@pytest.mark.parametrize(("profile", "seed"), CASES, ids=[f"{p}-{s}" for p, s in CASES])
def test_escapes_course_room(profile: str, seed: int, tmp_path: Path) -> None:
    doc = generate_map("escape_room", seed, "course")
    world = load_map(write_map(doc, tmp_path / f"course-{seed}.yaml"))
    loaded = load_tree(TREE, default_registry())
    io = SimIO(world, profile=profile, seed=seed)
    outcome = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=seed).run()
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, f"{doc['description']}: {outcome.result}"
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f})"
    assert io.truth.collisions == 0
