"""Maps checked as a whole (specs/map-format.md, "What a loader must refuse") and the hostile
maps of issue 10: each refused with its file, line and place, fast, nothing drawn."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pico_bt.core.limits import MAX_COORD_M, MAX_IMAGE_PIXELS
from pico_bt.core.problems import InputError, Problem
from pico_bt.worlds.map_checks import enclosed_share
from pico_bt.worlds.maps import load_map
from tests.pico_bt.worlds.test_maps import BOX, assert_names, only, write

FAST_S = 2.0


def refusal(path: Path) -> list[Problem]:
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_map(path)
    assert time.perf_counter() - t0 < FAST_S
    return info.value.problems


def box(**changes: str) -> str:
    text = BOX
    for old, new in changes.items():
        text = text.replace(old, new)
    return text


def test_a_zero_length_wall_is_refused_at_its_vertex(tmp_path: Path) -> None:
    path = write(tmp_path, BOX + "  - [[3.0, 0.0], [3.0, 0.0]]\n")
    p = only(refusal(path))
    assert_names(p, path, 7, "walls[1][1]")
    assert "zero-length wall" in p.message and "collide" in p.message


@pytest.mark.parametrize("value", ["1e12", "1e300", "-1e300"])
def test_huge_coordinates_are_refused(tmp_path: Path, value: str) -> None:
    path = write(tmp_path, box(**{"[4.0, 3.0]": f"[{value}, 3.0]"}))
    p = only(refusal(path))
    assert_names(p, path, 6, "walls[0][2][0]")
    assert (
        f"{MAX_COORD_M:g}".replace("+", "") in p.message.replace("+", "") or "100000" in p.message
    )


def test_a_huge_start_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, box(**{"x: 1.0": "x: 1e300"}))
    assert_names(only(refusal(path)), path, 4, "start.x")


def test_a_map_without_walls_is_refused(tmp_path: Path) -> None:
    text = BOX.split("walls:")[0] + "walls: []\n"
    path = write(tmp_path, text)
    p = only(refusal(path))
    assert_names(p, path, 5, "walls")
    assert "no wall at all" in p.message


def test_a_start_outside_the_building_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, box(**{"x: 1.0, y: 1.0": "x: 6.0, y: 1.0"}))
    p = only(refusal(path))
    assert_names(p, path, 4, "start")
    assert "outside the building" in p.message


def test_enclosure_inside_a_room_with_an_exit_and_outside_it() -> None:
    # a 4 x 3 room whose right wall has a 1 m exit into a corridor open at its end
    walls = np.array(
        [
            [0, 0, 4, 0], [4, 0, 4, 1], [4, 2, 4, 3], [4, 3, 0, 3], [0, 3, 0, 0],
            [4, 1, 8, 1], [4, 2, 8, 2],
        ],
        dtype=float,
    )  # fmt: skip
    assert enclosed_share(1.0, 1.5, walls) > 0.9  # in the room
    assert enclosed_share(6.0, 1.5, walls) > 0.5  # in the corridor: open only along it
    for outside in [(-2.0, 1.5), (2.0, 5.0), (10.0, 1.5), (50.0, 50.0)]:
        assert enclosed_share(*outside, walls) <= 0.5, outside


def test_a_huge_resolution_is_refused(tmp_path: Path) -> None:
    Image.new("L", (10, 10), 255).save(tmp_path / "r.png")
    path = write(
        tmp_path,
        "name: r\ndescription: d\nmission: escape_room\nimage: r.png\nresolution: 1e300\n",
    )
    assert_names(only(refusal(path)), path, 5, "resolution")


def test_a_decompression_bomb_png_is_refused_from_its_header(tmp_path: Path) -> None:
    # a 20000 x 20000 PNG of one colour is ~0.4 MB; decoding it would take 400 MB
    Image.new("1", (20000, 20000), 1).save(tmp_path / "bomb.png", optimize=True)
    path = write(tmp_path, "name: b\ndescription: d\nmission: escape_room\nimage: bomb.png\n")
    p = only(refusal(path))
    assert_names(p, path, 4, "image")
    assert "too large" in p.message or f"{MAX_IMAGE_PIXELS:,}" in p.message


def test_an_image_just_over_the_pixel_limit_is_refused(tmp_path: Path) -> None:
    Image.new("L", (4097, 4096), 255).save(tmp_path / "big.png")
    path = write(tmp_path, "name: b\ndescription: d\nmission: escape_room\nimage: big.png\n")
    p = only(refusal(path))
    assert f"4097 x 4096 = {4097 * 4096:,} pixels" in p.message


def test_an_image_with_no_free_pixel_is_refused(tmp_path: Path) -> None:
    Image.new("L", (20, 20), 0).save(tmp_path / "wall.png")
    path = write(tmp_path, "name: w\ndescription: d\nmission: escape_room\nimage: wall.png\n")
    p = only(refusal(path))
    assert_names(p, path, 4, "image")
    assert "no free pixel" in p.message


def room_pgm(path: Path, free: int = 254, unknown_box: bool = True) -> np.ndarray:
    """A map_saver-style image: 100 x 80 px, a 3-px wall round it, free cells ``free``."""
    a = np.full((80, 100), free, dtype=np.uint8)
    a[:3, :] = a[-3:, :] = a[:, :3] = a[:, -3:] = 0
    if unknown_box:
        a[30:40, 60:70] = 205  # unknown: a wall for pico-bt
    Image.fromarray(a).save(path)
    return a


def test_a_map_server_pgm_through_an_emc_image_sidecar_is_refused_with_a_hint(
    tmp_path: Path,
) -> None:
    room_pgm(tmp_path / "room.pgm")
    path = write(tmp_path, "name: r\ndescription: d\nmission: escape_room\nimage: room.pgm\n")
    p = only(refusal(path))
    assert "no free pixel" in p.message and "ros_map:" in p.message


ROS_YAML = (
    "image: room.pgm\nresolution: 0.05\norigin: [-2.0, -1.5, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def test_a_map_server_map_loads_directly(tmp_path: Path) -> None:
    room_pgm(tmp_path / "room.pgm")
    m = load_map(write(tmp_path, ROS_YAML, "room.yaml"))
    assert m.mission is None and (m.start.x, m.start.y) == (0.0, 0.0)
    xmin, ymin, xmax, ymax = m.bounds
    # image 100 x 80 px at 0.05 m from the lower-left corner (-2, -1.5): the inner free area
    # runs 3 px in from each edge
    assert (xmin, ymin, xmax, ymax) == pytest.approx((-1.85, -1.35, 2.85, 2.35))
    # the unknown box (rows 30..39 from the top, columns 60..69) is a wall: x 1.0..1.5,
    # y from (80 - 40) * 0.05 - 1.5 = 0.5 to 1.0
    box_walls = m.walls[
        (m.walls[:, [0, 2]] >= 0.99).all(axis=1) & (m.walls[:, [0, 2]] <= 1.51).all(axis=1)
    ]
    assert len(box_walls) == 4
    assert box_walls[:, [1, 3]].min() == pytest.approx(0.5) and box_walls[
        :, [1, 3]
    ].max() == pytest.approx(1.0)


def test_map_server_negate_thresholds_and_origin_yaw(tmp_path: Path) -> None:
    a = room_pgm(tmp_path / "room.pgm", unknown_box=False)
    Image.fromarray(255 - a).save(tmp_path / "neg.pgm")  # walls white, free black
    neg = ROS_YAML.replace("room.pgm", "neg.pgm").replace("negate: 0", "negate: 1")
    plain = load_map(write(tmp_path, ROS_YAML, "a.yaml"))
    negated = load_map(write(tmp_path, neg, "b.yaml"))
    assert np.allclose(np.sort(plain.walls, axis=0), np.sort(negated.walls, axis=0))
    # free_thresh above the free cells' occupancy (1 - 254/255 = 0.004): all wall
    tight = ROS_YAML.replace("free_thresh: 0.196", "free_thresh: 0.001")
    p = only(refusal(write(tmp_path, tight, "c.yaml")))
    assert "no free pixel" in p.message
    # origin yaw: the map turns about the origin
    # (image-right, the map's +x, becomes world +y; image-up becomes world -x)
    turned = ROS_YAML.replace("[-2.0, -1.5, 0.0]", "[2.0, -2.0, 1.5707963267948966]")
    t = load_map(write(tmp_path, turned, "d.yaml"))
    xmin, ymin, xmax, ymax = t.bounds
    assert (xmin, ymin, xmax, ymax) == pytest.approx((-1.85, -1.85, 1.85, 2.85))


def test_map_server_raw_and_scale_modes(tmp_path: Path) -> None:
    a = np.full((40, 40), 0, dtype=np.uint8)  # raw: 0 = 0 % occupied (free)
    a[:2, :] = a[-2:, :] = a[:, :2] = a[:, -2:] = 100  # 100 % occupied
    a[10:12, 10:12] = 255  # above 100: unknown, a wall
    Image.fromarray(a).save(tmp_path / "raw.png")
    raw = ROS_YAML.replace("room.pgm", "raw.png") + "mode: raw\n"
    m = load_map(write(tmp_path, raw.replace("[-2.0, -1.5, 0.0]", "[-1.0, -1.0, 0.0]"), "raw.yaml"))
    assert len(m.walls) == 8  # the outer boundary and the unknown square
    scale = ROS_YAML + "mode: scale\n"
    room_pgm(tmp_path / "room.pgm")
    assert len(load_map(write(tmp_path, scale, "s.yaml")).walls) == 8


def test_map_server_file_problems(tmp_path: Path) -> None:
    room_pgm(tmp_path / "room.pgm")
    bad = ROS_YAML.replace("free_thresh: 0.196", "free_thresh: 0.9") + "colour: red\n"
    problems = refusal(write(tmp_path, bad, "bad.yaml"))
    assert [(p.line, p.where) for p in problems] == [(7, "colour")]
    swapped = ROS_YAML.replace("free_thresh: 0.196", "free_thresh: 0.9")
    p = only(refusal(write(tmp_path, swapped, "swap.yaml")))
    assert p.where == "free_thresh" and "above occupied_thresh" in p.message
    outside = ROS_YAML.replace("room.pgm", "/etc/passwd")
    assert "outside the folders" in only(refusal(write(tmp_path, outside, "o.yaml"))).message


def test_a_ros_map_sidecar_adds_the_mission_fields(tmp_path: Path) -> None:
    room_pgm(tmp_path / "room.pgm")
    write(tmp_path, ROS_YAML, "room.yaml")
    side = write(
        tmp_path,
        "name: lab\ndescription: The lab.\nmission: escape_room\nros_map: room.yaml\n"
        "start: {x: 0.5, y: 0.5, yaw: 0.0}\nannotations:\n  finish_line: [[2, -1], [2, 2]]\n",
        "lab.yaml",
    )
    m = load_map(side)
    assert m.mission == "escape_room" and m.start.x == 0.5
    assert m.annotations.finish_line is not None
    assert np.allclose(m.walls, load_map(tmp_path / "room.yaml").walls)
    not_ros = write(tmp_path, BOX, "box.yaml")
    side2 = write(tmp_path, side.read_text().replace("room.yaml", not_ros.name), "lab2.yaml")
    assert "not a map_server YAML" in only(refusal(side2)).message


def test_an_emc_json_point_without_x(tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"points": [{"y": 1.0}, {"x": 1, "y": 2}], "walls": [[0, 1]]}))
    p = only(refusal(path))
    assert p.file == str(path) and p.where == "points[0].x" and p.line == 1


def test_an_emc_json_sidecar_outside_its_folder(tmp_path: Path) -> None:
    (tmp_path / "in").mkdir()
    (tmp_path / "m.json").write_text("{}")
    path = write(
        tmp_path / "in", "name: j\ndescription: d\nmission: hospital\nemc_json: ../m.json\n"
    )
    p = only(refusal(path))
    assert_names(p, path, 4, "emc_json")
    assert "outside the folders" in p.message
