"""The course-style hospital family: drawn, checked on its geometry, written and loaded back."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import numpy as np
import pytest

from pico_bt.missions.generated import check_generated, generate_map
from pico_bt.missions.hospital.course_rules import check_course_hospital
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import load_map

SEEDS = range(40, 52)


@pytest.fixture(scope="module")
def docs() -> dict[int, dict]:
    return {s: generate_map("hospital", s, "course") for s in SEEDS}


def test_every_map_keeps_its_rules(docs: dict[int, dict]) -> None:
    for seed, doc in docs.items():
        assert check_generated(doc) == [], seed


def test_the_family_has_every_feature_the_course_maps_have(docs: dict[int, dict]) -> None:
    shapes, bays, loops, rasters, clutter = set(), 0, 0, 0, 0
    for doc in docs.values():
        m = re.search(
            r"a (\w+) hallway .* \((\d+) open bays\), (\d+) loop.* (\d+) unmapped",
            doc["description"],
        )
        assert m, doc["description"]
        shapes.add(m.group(1))
        bays += int(m.group(2))
        loops += int(m.group(3))
        clutter += int(m.group(4))
        rasters += isinstance(doc.get("image"), np.ndarray)
    assert shapes == {"straight", "L", "T"}
    assert bays and loops and clutter and 0 < rasters < len(docs)


def test_a_seed_repeats_its_map(docs: dict[int, dict]) -> None:
    again = generate_map("hospital", 41, "course")
    first = docs[41]
    assert again["description"] == first["description"]
    if isinstance(first.get("image"), np.ndarray):
        assert np.array_equal(again["image"], first["image"])
    else:
        assert again["walls"] == first["walls"]


def test_vector_and_raster_maps_load_back(tmp_path: Path, docs: dict[int, dict]) -> None:
    kinds = set()
    for seed, doc in docs.items():
        path = write_map(doc, tmp_path / f"h{seed}.yaml")
        world = load_map(path)
        assert len(world.annotations.rooms) >= 3 and world.mission == "hospital"
        kind = "raster" if isinstance(doc.get("image"), np.ndarray) else "vector"
        kinds.add(kind)
        if kind == "raster":
            assert (tmp_path / f"h{seed}.png").is_file()
    assert kinds == {"raster", "vector"}


def _vector(docs: dict[int, dict]) -> dict:
    return copy.deepcopy(next(d for d in docs.values() if "walls" in d))


def test_the_rules_catch_an_object_out_of_the_deepest_room(docs: dict[int, dict]) -> None:
    doc = _vector(docs)
    depths = {}
    from pico_bt.missions.hospital.map_rules import door_depths

    depths = door_depths(doc)
    shallow = min(depths, key=depths.get)
    doc["annotations"]["object_room"] = shallow
    problems = check_course_hospital(doc)
    assert any("doors from the start" in p for p in problems), problems


def test_the_rules_catch_a_room_the_robot_cannot_reach(docs: dict[int, dict]) -> None:
    doc = _vector(docs)
    # wall every doorway shut
    for r in doc["annotations"]["rooms"]:
        for d in r["doors"]:
            doc["walls"].append([list(d[0]), list(d[1])])
    problems = check_course_hospital(doc)
    assert any("reaches only" in p for p in problems), problems
