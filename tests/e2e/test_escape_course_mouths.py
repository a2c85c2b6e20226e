"""End to end on two held-out course-style escape rooms where PICO stood at the mouth of a
narrow exit flush with a side wall until its moves stalled, three times, gave the exit up
and ran out of time: the velocity filter (and DriveToExit's rule for what it remembers)
refused the drive toward the exit's axis, a jamb's corner in the disc's swept band and the
flush wall within the filter's reach beside it (``behaviours/passable.py``).

* 1430 (0.0125 m/px, a 0.51 m exit): DriveToExit merging onto the axis from the free
  jamb's side, 0.12 m off it;
* 2205 (0.025 m/px, a 0.50 m exit): FollowCorridor setting off 0.07 m off the axis toward
  the free jamb.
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


@pytest.mark.parametrize("seed", [1430, 2205])
def test_escapes_through_a_narrow_flush_exit(seed: int, tmp_path: Path) -> None:
    doc = generate_map("escape_room", seed, "course")
    world = load_map(write_map(doc, tmp_path / f"course-{seed}.yaml"))
    loaded = load_tree(TREE, default_registry())
    io = SimIO(world, profile="realistic", seed=seed)
    outcome = MissionRunner(loaded.root, io, time_limit_s=120.0, seed=seed).run()
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, f"{doc['description']}: {outcome.result}"
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f})"
    assert io.truth.collisions == 0
