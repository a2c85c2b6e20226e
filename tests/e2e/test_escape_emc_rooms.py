"""End to end on the EMC 2019 escape rooms (real course heightmaps from ../shared/data/emc).

The images are not copied into the project: each test copies the shared image into a
temporary folder and writes a raster sidecar (the map format's ``image:`` form) beside it
(a map names only files under its own folder), with the finish line at the open end of the
room's corridor (read off the heightmap walls).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.runtime.runner import MissionRunner
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.maps import load_map

PROJECT = Path(__file__).resolve().parents[2]

# finish lines across each corridor's open end, world frame (EMC origin), m
EMC_ROOMS = {
    "ER_small": [[-3.775, 0.025], [-3.775, 0.575]],
    "ER_normal": [[-1.8, 3.025], [-1.1, 3.025]],
    "ER_large": [[-4.675, 3.825], [-4.675, 5.25]],
}


def write_sidecar(tmp: Path, image: Path, finish: list[list[float]]) -> Path:
    # a map may name only files under its own folder (pico_bt.core.confine): the image is
    # copied beside the sidecar in the temporary folder
    shutil.copy(image, tmp / image.name)
    doc = {
        "name": f"emc-{image.stem}",
        "description": f"The EMC 2019 escape room {image.name}, started at its origin.",
        "mission": "escape_room",
        "image": image.name,
        "annotations": {"finish_line": finish},
    }
    path = tmp / f"{image.stem}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


@pytest.mark.parametrize("profile", ["realistic", "emc2018"])
@pytest.mark.parametrize("room", sorted(EMC_ROOMS))
def test_escapes_emc_room(room: str, profile: str, shared_data: Path, tmp_path: Path) -> None:
    sidecar = write_sidecar(tmp_path, shared_data / "emc" / f"{room}.png", EMC_ROOMS[room])
    world = load_map(sidecar)
    loaded = load_tree(PROJECT / "trees" / "escape_room.yaml", default_registry())
    io = SimIO(world, profile=profile, seed=3)
    outcome = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=3).run()
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, outcome.result
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f})"
    assert io.truth.collisions == 0
