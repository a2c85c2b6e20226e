"""End to end on a rotated course-style escape room (``map generate --mission escape_room
--style course --seed N --rotate random``): the room is generated, turned about the origin
by the angle its seed draws, checked by the mission's rules, written as an EMC heightmap and
loaded back, then escaped under the realistic profile without touching anything.

One short run for CI (seed 11 from the development range, 0-99; turned by
``angle_for_seed(11)``); the sweep over rotated families is ``pico-bt sweep ... --maps
generated:escape_room:course@random``.
"""

from __future__ import annotations

from pathlib import Path

from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.missions.generated import generate_map
from pico_bt.runtime.runner import MissionRunner
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import load_map
from pico_bt.worlds.rotation import RANDOM, angle_for_seed

PROJECT = Path(__file__).resolve().parents[2]
TREE = PROJECT / "trees" / "escape_room.yaml"
SEED = 11


def test_escapes_a_rotated_course_room(tmp_path: Path) -> None:
    doc = generate_map("escape_room", SEED, "course", rotate=RANDOM)
    assert f"rotated {angle_for_seed(SEED):.1f} deg" in doc["description"]
    world = load_map(write_map(doc, tmp_path / "rotated.yaml"))
    loaded = load_tree(TREE, default_registry())
    io = SimIO(world, profile="realistic", seed=SEED)
    outcome = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=SEED).run()
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, f"{doc['description']}: {outcome.result}"
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f})"
    assert io.truth.collisions == 0
