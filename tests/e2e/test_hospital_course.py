"""End to end: the hospital on the course's own maps and on the course-style family.

The EMC 2019 hospital maps (``../shared/data/emc/``: ``finalmap.json`` and
``Hospital.png``) run through sidecars in ``tests/e2e/emc/`` that start PICO in the
hallway and carry annotations drawn from the geometry; they are skipped when ``../shared``
is absent (a plain clone). A small sample of the course-style family (generated, vector
and raster) runs under both profiles; the benchmark (``bench/bench_hospital.py --style
course``) sweeps 200 and 50 of them.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pico_bt.missions.generated import generate_map
from pico_bt.worlds.generation import write_map

from .test_hospital import PROJECT, assert_whole_mission, run

GRID_TREE = PROJECT / "trees" / "hospital_grid.yaml"

EMC = Path(__file__).resolve().parent / "emc"
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "emc"
needs_shared = pytest.mark.skipif(
    not (SHARED / "finalmap.json").is_file() or not (SHARED / "Hospital.png").is_file(),
    reason=f"the course's maps are not here ({SHARED} is absent: a plain clone has no ../shared)",
)
# seeds of the course family run in CI: a vector and a raster map under the realistic
# profile, two vector maps under emc2018 (seen to pass; the raster maps do not all pass yet:
# the benchmark reports them), and the course seeds that failed before a fix (below).
COURSE_SAMPLE = [
    (1008, "realistic"),
    (1011, "realistic"),
    # 1005 (realistic, raster): room F (the object's) is seen first only through the
    # 0.65 m loop door from room E at a grazing angle; the nearest view of its frontier
    # stood beside the door, the jamb between, and the frontier was given up
    # (frontier_unreachable at 143 s): a view now sees the unknown beyond the frontier
    (1005, "realistic"),
    # 3223 (realistic, raster): a triangle hides the object from the room's door, and the
    # object itself (not there in phase 1) stands on the way to the view behind the
    # triangle: the search looks from as near that view as PICO got (it drove on to the
    # next room before: object_not_found)
    (3223, "realistic"),
    (1002, "emc2018"),
    (1003, "emc2018"),
]


def _beside_its_map(tmp_path: Path, sidecar: str, data: str) -> Path:
    """The sidecar and the course's map file it names, together in ``tmp_path`` (a map may
    name only files beside it or under the project's own folders)."""
    shutil.copy(SHARED / data, tmp_path / data)
    shutil.copy(EMC / sidecar, tmp_path / sidecar)
    return tmp_path / sidecar


@needs_shared
def test_the_emc_2019_json_hospital_end_to_end(tmp_path: Path) -> None:
    s = run(
        tmp_path / "run",
        tree=GRID_TREE,
        map_path=_beside_its_map(tmp_path, "finalmap.yaml", "finalmap.json"),
    )
    assert_whole_mission(s)


@needs_shared
def test_the_emc_2019_heightmap_hospital_end_to_end(tmp_path: Path) -> None:
    # the default tree: its corridor drive fails walls_unseen at the open bay (about 6 s)
    # and hands over to the grid, which finds the three rooms (2 of 3 and not parked before)
    s = run(
        tmp_path / "run", map_path=_beside_its_map(tmp_path, "hospital_png.yaml", "Hospital.png")
    )
    assert_whole_mission(s)


@pytest.mark.slow
def test_the_default_tree_claims_no_room_it_never_entered(tmp_path: Path) -> None:
    # course seed 4305 (realistic, raster): a T hallway; the door stack took the second
    # arm for a room, found room A's door in it, never saw the open bay C across it as a
    # door, ran out of doors and claimed success with 3 of 4 rooms (the scorer's false
    # success). Its end is now checked against the walls mapped (C's lay beyond every room
    # it held): it hands over to the grid, which finds all four
    map_path = write_map(generate_map("hospital", 4305, "course"), tmp_path / "h4305.yaml")
    assert_whole_mission(run(tmp_path / "run", map_path=map_path, seed=4305))


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "profile"), COURSE_SAMPLE)
def test_course_style_hospitals(tmp_path: Path, seed: int, profile: str) -> None:
    map_path = write_map(generate_map("hospital", seed, "course"), tmp_path / f"h{seed}.yaml")
    assert_whole_mission(
        run(tmp_path / "run", tree=GRID_TREE, map_path=map_path, seed=seed, profile=profile)
    )
