"""Map files (specs/map-format.md): what loads, and every refusal with its file and line."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.core.problems import InputError, Problem
from pico_bt.worlds.maps import EMC_RESOLUTION, WorldMap, heightmap_segments, load_map
from tests.paths import PROJECT

MAP_FILES = sorted((PROJECT / "maps").glob("*.yaml"))

BOX = """\
name: box
description: A closed 4 x 3 m room.
mission: escape_room
start: {x: 1.0, y: 1.0, yaw: 0.0}
walls:
  - [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
"""


def write(tmp_path: Path, text: str, name: str = "map.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def refusal(path: Path) -> list[Problem]:
    with pytest.raises(InputError) as info:
        load_map(path)
    problems = info.value.problems
    assert problems
    return problems


def only(problems: list[Problem]) -> Problem:
    assert len(problems) == 1, [str(p) for p in problems]
    return problems[0]


def assert_names(problem: Problem, path: Path, line: int, where: str) -> None:
    """The message names the file, the line and the key path."""
    assert problem.file == str(path)
    assert problem.line == line
    assert problem.where == where
    assert str(problem).startswith(f"{path}:{line}: {where}:")


# --- what loads --------------------------------------------------------------------------------


def test_a_vector_map_loads(tmp_path: Path) -> None:
    m = load_map(write(tmp_path, BOX))
    assert isinstance(m, WorldMap)
    assert (m.name, m.mission) == ("box", "escape_room")
    assert (m.start.x, m.start.y, m.start.yaw) == (1.0, 1.0, 0.0)
    assert m.walls.shape == (4, 4)
    assert m.walls[0].tolist() == [0.0, 0.0, 4.0, 0.0]
    assert m.bounds == (0.0, 0.0, 4.0, 3.0)


@pytest.mark.parametrize("path", MAP_FILES, ids=[p.name for p in MAP_FILES])
def test_every_map_in_maps_loads(path: Path) -> None:
    m = load_map(path)
    assert m.walls.ndim == 2 and m.walls.shape[1] == 4 and len(m.walls) > 0
    assert np.isfinite(m.walls).all()
    assert m.mission in ("hospital", "escape_room")
    assert m.description
    if m.mission == "escape_room":
        assert m.annotations.finish_line is not None


def test_the_maps_folder_is_not_empty() -> None:
    assert len(MAP_FILES) >= 2


# --- refusals -----------------------------------------------------------------------------------


def test_unknown_top_level_key(tmp_path: Path) -> None:
    path = write(tmp_path, BOX + "colour: red\n")
    p = only(refusal(path))
    assert_names(p, path, 7, "colour")
    assert p.message == "unknown key"


def test_unknown_nested_keys_with_their_paths_all_at_once(tmp_path: Path) -> None:
    text = BOX.replace("yaw: 0.0}", "yaw: 0.0, z: 1.0}") + (
        "annotations:\n"
        "  rooms:\n"
        "    - name: A\n"
        "      polygon: [[0, 0], [1, 0], [1, 1]]\n"
        "      colour: blue\n"
    )
    path = write(tmp_path, text)
    problems = refusal(path)
    by_where = {p.where: p for p in problems}
    assert set(by_where) == {"start.z", "annotations.rooms[0].colour"}
    assert_names(by_where["start.z"], path, 4, "start.z")
    assert_names(by_where["annotations.rooms[0].colour"], path, 11, "annotations.rooms[0].colour")
    assert all(p.message == "unknown key" for p in problems)


@pytest.mark.parametrize("key", ["name", "description", "mission", "start", "walls"])
def test_missing_required_key(tmp_path: Path, key: str) -> None:
    lines = [ln for ln in BOX.splitlines(keepends=True) if not ln.startswith(key + ":")]
    if key == "walls":
        lines = lines[:-1]  # its item goes too
    path = write(tmp_path, "".join(lines))
    p = only(refusal(path))
    assert_names(p, path, 1, key)  # a missing key has no line of its own: the document's
    assert p.message == "required key is missing"


def test_polyline_with_one_point(tmp_path: Path) -> None:
    path = write(tmp_path, BOX + "  - [[1.0, 1.5]]\n")
    p = only(refusal(path))
    assert_names(p, path, 7, "walls[1]")
    assert "at least 2" in p.message


def test_polyline_with_two_points_loads(tmp_path: Path) -> None:
    m = load_map(write(tmp_path, BOX + "  - [[2.0, 1.5], [3.0, 1.5]]\n"))
    assert m.walls[-1].tolist() == [2.0, 1.5, 3.0, 1.5]


@pytest.mark.parametrize(
    ("text", "line", "where"),
    [
        (BOX.replace("x: 1.0", "x: .nan"), 4, "start.x"),
        (BOX.replace("yaw: 0.0", "yaw: .inf"), 4, "start.yaw"),
        (BOX + "  - [[1.0, 2.0], [-.inf, 2.0]]\n", 7, "walls[1][1][0]"),
    ],
)
def test_non_finite_numbers(tmp_path: Path, text: str, line: int, where: str) -> None:
    path = write(tmp_path, text)
    p = only(refusal(path))
    assert_names(p, path, line, where)
    assert "finite" in p.message


@pytest.mark.parametrize("x", [ROBOT_RADIUS - 0.01, 0.0])
def test_start_within_the_robot_radius_of_a_wall(tmp_path: Path, x: float) -> None:
    path = write(tmp_path, BOX.replace("x: 1.0", f"x: {x}"))
    p = only(refusal(path))
    assert_names(p, path, 4, "start")
    assert "closer than the robot radius" in p.message


def test_start_just_outside_the_robot_radius_loads(tmp_path: Path) -> None:
    m = load_map(write(tmp_path, BOX.replace("x: 1.0", f"x: {ROBOT_RADIUS + 0.01}")))
    assert m.start.x == pytest.approx(ROBOT_RADIUS + 0.01)


def test_start_within_the_robot_radius_of_an_object(tmp_path: Path) -> None:
    text = (
        BOX
        + "objects:\n  - name: crate\n    polygon: [[1.1, 0.5], [1.5, 0.5], [1.5, 1.5], [1.1, 1.5]]\n"
    )
    path = write(tmp_path, text)
    p = only(refusal(path))
    assert_names(p, path, 4, "start")
    assert "closer than the robot radius" in p.message


@pytest.mark.parametrize(
    "shape",
    [
        "polygon: [[0.5, 0.5], [2.0, 0.5], [2.0, 2.0], [0.5, 2.0]]",
        "circle: {center: [1.2, 1.0], radius: 0.5}",
    ],
)
def test_start_inside_an_object(tmp_path: Path, shape: str) -> None:
    path = write(tmp_path, BOX + f"objects:\n  - name: crate\n    {shape}\n")
    p = only(refusal(path))
    assert_names(p, path, 8, "objects[0]")
    assert p.message == "start pose is inside object 'crate'"


def test_start_inside_an_object_that_appears_later_loads(tmp_path: Path) -> None:
    text = BOX + (
        "objects:\n  - name: crate\n    polygon: [[0.5, 0.5], [2.0, 0.5], [2.0, 2.0], [0.5, 2.0]]\n"
        "    appears: after_parking\n"
    )
    m = load_map(write(tmp_path, text))
    assert [o.name for o in m.objects] == ["crate"]


def test_object_with_no_shape(tmp_path: Path) -> None:
    path = write(tmp_path, BOX + "objects:\n  - name: crate\n")
    p = only(refusal(path))
    assert p.file == str(path) and p.line == 8
    assert "exactly one of 'polygon' or 'circle'" in p.message


def sidecar(image: str) -> str:
    return f"name: er\ndescription: An EMC heightmap.\nmission: escape_room\nimage: {image}\n"


def test_missing_image(tmp_path: Path) -> None:
    path = write(tmp_path, sidecar("nope.png"))
    p = only(refusal(path))
    assert_names(p, path, 4, "image")
    assert "image not found" in p.message
    assert "nope.png" in p.message


def test_an_image_that_is_not_an_image(tmp_path: Path) -> None:
    (tmp_path / "fake.png").write_text("this is not a picture\n", encoding="utf-8")
    path = write(tmp_path, sidecar("fake.png"))
    p = only(refusal(path))
    assert_names(p, path, 4, "image")
    assert "not a readable grayscale picture" in p.message


def test_a_tiny_heightmap_becomes_wall_segments(tmp_path: Path) -> None:
    from PIL import Image

    img = np.full((40, 40), 255, dtype=np.uint8)
    img[:, :2] = 0  # a wall along the image's left edge: +y side of the world
    # the wall/free boundary is the edge left of column 2: y = (20 - 2) * 0.025 = 0.45 m
    assert heightmap_segments(img < 255, 0.025).tolist() == [[0.5, 0.45, -0.5, 0.45]]
    img[:, -2:] = 0  # and the right edge: a corridor along x, open at both ends
    img[:2, :] = img[-2:, :] = 0  # closed at both ends: a box the robot starts in
    Image.fromarray(img).save(tmp_path / "tiny.png")
    m = load_map(write(tmp_path, sidecar("tiny.png")))
    assert sorted(m.walls.tolist()) == sorted(
        [[0.45, 0.45, 0.45, -0.45], [-0.45, 0.45, -0.45, -0.45]]
        + [[0.45, 0.45, -0.45, 0.45], [0.45, -0.45, -0.45, -0.45]]
    )


ANNOTATED = BOX + (
    "annotations:\n"
    "  rooms:\n"
    "    - {name: A, polygon: [[0, 0], [1, 0], [1, 1]]}\n"
    "    - {name: E, polygon: [[2, 0], [3, 0], [3, 1]]}\n"
    "  object_room: {room}\n"
)


def test_object_room_naming_a_room_that_does_not_exist(tmp_path: Path) -> None:
    path = write(tmp_path, ANNOTATED.replace("{room}", "e"))
    p = only(refusal(path))
    assert_names(p, path, 11, "annotations.object_room")
    assert "'e'" in p.message and "not among the rooms" in p.message
    assert p.suggestion == "E"


def test_object_room_without_any_rooms(tmp_path: Path) -> None:
    path = write(tmp_path, BOX + "annotations:\n  object_room: E\n")
    p = only(refusal(path))
    assert_names(p, path, 8, "annotations.object_room")


def test_object_room_naming_a_room_loads(tmp_path: Path) -> None:
    m = load_map(write(tmp_path, ANNOTATED.replace("{room}", "E")))
    assert m.annotations.object_room == "E"


def test_not_yaml(tmp_path: Path) -> None:
    path = write(tmp_path, "name: [unclosed\n")
    p = only(refusal(path))
    assert p.file == str(path) and p.line is not None
    assert "not valid YAML" in p.message


def test_missing_file(tmp_path: Path) -> None:
    p = only(refusal(tmp_path / "absent.yaml"))
    assert p.message == "file not found"


# --- EMC data (../shared/data) ------------------------------------------------------------------


def relative(target: Path, start: Path) -> str:
    """The data file as a sidecar in ``start`` may name it: copied beside it (a map may name
    only files under its own folder, ``pico_bt.core.confine``)."""
    shutil.copy(target, start / target.name)
    return target.name


def test_a_sidecar_may_not_name_a_file_outside_its_folders(
    tmp_path: Path, shared_data: Path
) -> None:
    image = shared_data / "emc" / "ER_small.png"
    path = write(tmp_path, sidecar(os.path.relpath(image, tmp_path)))
    p = only(refusal(path))
    assert_names(p, path, 4, "image")
    assert "outside the folders this file may name" in p.message
    assert str(image.resolve()) in p.message


def test_raster_sidecar_of_the_emc_small_escape_room(tmp_path: Path, shared_data: Path) -> None:
    image = shared_data / "emc" / "ER_small.png"
    path = write(tmp_path, sidecar(relative(image, tmp_path)))
    m = load_map(path)
    w = m.walls
    assert w.shape[1] == 4 and len(w) > 4
    # pixel edges: every segment is axis-aligned, on the 0.025 m grid, inside the 600 px image
    assert np.all((w[:, 0] == w[:, 2]) | (w[:, 1] == w[:, 3]))
    assert np.allclose(w / EMC_RESOLUTION, np.round(w / EMC_RESOLUTION), atol=1e-6)
    assert np.abs(w).max() <= 300 * EMC_RESOLUTION
    assert (m.start.x, m.start.y, m.start.yaw) == (0.0, 0.0, 0.0)
    # the room surrounds the start: walls on both sides and ahead or behind
    xmin, ymin, xmax, ymax = m.bounds
    assert xmin < 0.0 < xmax and ymin < 0.0 < ymax


def test_raster_resolution_scales_the_walls(tmp_path: Path, shared_data: Path) -> None:
    image = relative(shared_data / "emc" / "ER_small.png", tmp_path)
    base = load_map(write(tmp_path, sidecar(image), "a.yaml"))
    double = load_map(write(tmp_path, sidecar(image) + "resolution: 0.05\n", "b.yaml"))
    assert np.allclose(double.walls, 2.0 * base.walls)


def emc_json_segments(doc: dict) -> np.ndarray:
    pts = np.asarray([[p["x"], p["y"]] for p in doc["points"]], dtype=float)
    pairs = [tuple(w) for w in doc["walls"]] + [
        tuple(s) for cab in doc.get("cabinets", []) for s in cab
    ]
    idx = np.asarray(pairs, dtype=int)
    return np.hstack([pts[idx[:, 0]], pts[idx[:, 1]]])


def test_emc_2019_json_map_loads_directly(shared_data: Path) -> None:
    path = shared_data / "emc" / "finalmap.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    m = load_map(path)
    assert m.mission is None  # a bare EMC JSON map names no mission: the tree's applies
    assert m.name == "finalmap"
    assert np.allclose(m.walls, emc_json_segments(doc))  # walls and cabinets
    # (where the robot starts is not asserted: the spec's "at the origin" is this map's
    # outer corner, so a loader must pick a free start, e.g. the file's "start" box)


def test_emc_2019_json_map_through_a_sidecar(tmp_path: Path, shared_data: Path) -> None:
    target = shared_data / "emc" / "finalmap.json"
    doc = json.loads(target.read_text(encoding="utf-8"))
    path = write(
        tmp_path,
        "name: emc-2019-final\n"
        "description: The EMC 2019 final hospital.\n"
        "mission: hospital\n"
        f"emc_json: {relative(target, tmp_path)}\n"
        "start: {x: 5.0, y: 1.0, yaw: 1.5708}\n",
    )
    m = load_map(path)
    assert m.name == "emc-2019-final"
    assert (m.start.x, m.start.y) == (5.0, 1.0)
    assert np.allclose(m.walls, emc_json_segments(doc))


SMALL_EMC_JSON = {
    "points": [
        {"x": -1.0, "y": -1.0},
        {"x": 2.0, "y": -1.0},
        {"x": 2.0, "y": 1.0},
        {"x": -1.0, "y": 1.0},
        {"x": 1.0, "y": 0.2},
        {"x": 1.4, "y": 0.2},
        {"x": 1.4, "y": 0.6},
        {"x": 1.0, "y": 0.6},
    ],
    "walls": [[0, 1], [1, 2], [2, 3], [3, 0]],
    "cabinets": [[[4, 5], [5, 6], [6, 7], [7, 4]]],
}


def test_a_small_emc_json_map_loads_directly(tmp_path: Path) -> None:
    path = write(tmp_path, json.dumps(SMALL_EMC_JSON, indent=2), "small.json")
    m = load_map(path)
    assert m.walls.shape == (8, 4)
    assert m.walls[4].tolist() == [1.0, 0.2, 1.4, 0.2]  # the cabinet's front
    assert m.name == "small"


def test_a_json_map_with_tabs_in_its_whitespace_loads(tmp_path: Path) -> None:
    """Valid JSON may hold tabs between tokens (the EMC 2019 finalmap.json does)."""
    text = json.dumps(SMALL_EMC_JSON, indent="\t")
    json.loads(text)  # valid JSON
    m = load_map(write(tmp_path, text, "tabs.json"))
    assert m.walls.shape == (8, 4)


def test_emc_json_wall_index_out_of_range(tmp_path: Path) -> None:
    doc = dict(SMALL_EMC_JSON, walls=[[0, 1], [1, 99]])
    path = write(tmp_path, json.dumps(doc), "bad.json")
    p = only(refusal(path))
    assert p.file == str(path)
    assert p.where == "walls[1]"
    assert "index out of range" in p.message
