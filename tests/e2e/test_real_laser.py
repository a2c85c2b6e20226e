"""End to end under the real PICO laser (the ``hokuyo`` profile: 1081 beams over +-135 degrees
at 35.7 Hz, sparse returns at grazing incidence, mixed returns at depth jumps, self-returns,
no-return readings at range_max, the realistic errors): both missions pass, a few seeds each.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from py_trees.common import Status

from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.worlds.maps import load_map
from tests.e2e.test_escape import ROOMS, random_starts, run_escape
from tests.e2e.test_hospital import assert_whole_mission, run

PROJECT = Path(__file__).resolve().parents[2]
PROFILE = "hokuyo"
HOSPITAL_SEEDS = [0, 1, 2]
STARTS_PER_ROOM = 2


@pytest.mark.parametrize("seed", HOSPITAL_SEEDS)
def test_the_default_hospital_under_the_real_laser(tmp_path: Path, seed: int) -> None:
    s = run(tmp_path, profile=PROFILE, seed=seed)
    assert_whole_mission(s)
    assert s["profile"] == PROFILE


@pytest.mark.parametrize(
    ("room", "k"), [(r, k) for r in ROOMS for k in range(STARTS_PER_ROOM)], ids=str
)
def test_escapes_under_the_real_laser(room: str, k: int) -> None:
    world = load_map(PROJECT / "maps" / f"{room}.yaml")
    start = random_starts(world, 6, seed=1000 + ROOMS.index(room))[k]
    outcome, io = run_escape(world, PROFILE, seed=k, start=start)
    x, y, _ = io.truth.pose
    assert outcome.status == Status.SUCCESS, f"{outcome.result} from {start}"
    assert past_finish_line(world, x, y), f"stopped at ({x:.2f}, {y:.2f}) from {start}"
    assert io.truth.collisions == 0
