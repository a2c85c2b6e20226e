"""End to end: the hospital on the course's own maps and on the course-style family.

The EMC 2019 hospital maps (``../shared/data/emc/``: ``finalmap.json`` and
``Hospital.png``) run through sidecars in ``tests/e2e/emc/`` that start PICO in the
hallway and carry annotations drawn from the geometry; they are skipped when ``../shared``
is absent (a plain clone). A small sample of the course-style family (generated, vector
and raster) runs under both profiles; the benchmark (``bench/bench_hospital.py --style
course``) sweeps 200 and 50 of them.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pico_bt.missions.generated import generate_map
from pico_bt.worlds.generation import write_map

from .test_hospital import assert_whole_mission, run

EMC = Path(__file__).resolve().parent / "emc"
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "emc"
needs_shared = pytest.mark.skipif(
    not (SHARED / "finalmap.json").is_file() or not (SHARED / "Hospital.png").is_file(),
    reason=f"the course's maps are not here ({SHARED} is absent: a plain clone has no ../shared)",
)
# seeds of the course family run in CI: one vector and one raster map under each profile
COURSE_SAMPLE = [(5, "realistic"), (3, "realistic"), (7, "emc2018"), (10, "emc2018")]


@needs_shared
@pytest.mark.parametrize("sidecar", ["finalmap.yaml", "hospital_png.yaml"])
def test_the_emc_2019_hospitals_end_to_end(tmp_path: Path, sidecar: str) -> None:
    s = run(tmp_path, map_path=EMC / sidecar)
    assert_whole_mission(s)


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "profile"), COURSE_SAMPLE)
def test_course_style_hospitals(tmp_path: Path, seed: int, profile: str) -> None:
    map_path = write_map(generate_map("hospital", seed, "course"), tmp_path / f"h{seed}.yaml")
    assert_whole_mission(run(tmp_path / "run", map_path=map_path, seed=seed, profile=profile))
