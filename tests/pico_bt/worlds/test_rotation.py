"""pico_bt.worlds.rotation: map documents turned about the world origin, widths kept."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import ndimage

from pico_bt.missions.generated import check_generated, generate_map
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import load_map
from pico_bt.worlds.rotation import (
    RANDOM,
    angle_for_seed,
    parse_rotation,
    rotate_document,
    rotate_image,
    rotation_text,
)

RES = 0.025
ANGLES = (7.0, 30.0, 45.0, 63.0, 90.0, 137.0, 211.0, 299.5)


def _corridor(width_px: int, wall_px: int = 3) -> tuple[np.ndarray, int]:
    """A 401 x 401 heightmap with a corridor along world x (image columns ``c .. c+width``)."""
    img = np.full((401, 401), 255, dtype=np.uint8)
    c = 200 - width_px // 2
    img[:, c - wall_px : c] = 0
    img[:, c + width_px : c + width_px + wall_px] = 0
    return img, c


def _widths(rot: np.ndarray, deg: float, axis_y: float) -> np.ndarray:
    """Free widths (px) across the rotated corridor, at 241 places 3 m either side of the
    origin along it: the free run through its axis, sampled every 0.05 px on the normal."""
    h, w = rot.shape
    th = math.radians(deg)
    ax = np.array([math.cos(th), math.sin(th)])
    nrm = np.array([-ax[1], ax[0]])
    step = SAMPLE_PX
    ts = np.arange(-1.0, 1.0, step * RES)  # +-1 m along the normal
    out = []
    for s in np.linspace(-3.0, 3.0, 241):
        pts = (s * ax + axis_y * nrm)[None, :] + ts[:, None] * nrm[None, :]
        rr = np.floor(h / 2 - pts[:, 0] / RES).astype(int)
        cc = np.floor(w / 2 - pts[:, 1] / RES).astype(int)
        free = rot[rr, cc] == 255
        mid = len(ts) // 2
        assert free[mid], "the corridor's axis is on a wall"
        lo, hi = mid, mid
        while free[lo]:
            lo -= 1
        while free[hi]:
            hi += 1
        out.append((hi - lo - 1) * step)
    return np.asarray(out)


EDGE_PX = math.sqrt(0.5)  # px: how far point sampling may move one edge (half a diagonal)
SAMPLE_PX = 0.05  # px: the step of the width measurement


@pytest.mark.parametrize("width_px", [20, 27])
def test_a_corridor_keeps_its_width_within_a_pixel(width_px: int) -> None:
    """On average within a pixel (seen: at most 0.6 px, at 45 deg, where the staircase has the
    same phase all along); each edge within half a pixel's diagonal, so every cross-section
    within 1.42 px (seen: 1.25 px)."""
    img, c = _corridor(width_px)
    axis_y = (401 / 2 - (c + width_px / 2)) * RES  # world y of the corridor's axis
    assert np.allclose(_widths(img, 0.0, axis_y), width_px)
    for deg in ANGLES:
        wd = _widths(rotate_image(img, RES, math.radians(deg)), deg, axis_y)
        assert abs(wd.mean() - width_px) <= 1.0, (deg, wd.mean())
        worst = float(np.abs(wd - width_px).max())
        assert worst <= 2 * EDGE_PX + SAMPLE_PX, (deg, worst)


def test_a_thin_jagged_wall_stays_closed_to_a_flood() -> None:
    """A one-pixel ring drawn with diagonal steps and sideways jogs (8-connected: closed to a
    4-connected flood of free space, as the mission rules test) stays closed at any angle."""
    img = np.full((300, 300), 255, dtype=np.uint8)
    t = np.linspace(0.0, 2 * math.pi, 4000, endpoint=False)
    r = 100 + 6 * np.sin(7 * t)  # wavy: slopes of every kind
    rr = np.round(150 + r * np.sin(t)).astype(int)
    cc = np.round(150 + r * np.cos(t)).astype(int)
    img[rr, cc] = 0
    img[150, 150 + 40 : 150 + 60] = 0  # a stray piece inside
    labels, _ = ndimage.label(img == 255)
    assert labels[150, 150] != labels[0, 0]  # closed before
    for deg in (*ANGLES, 1.0, 22.5, 359.0):
        rot = rotate_image(img, RES, math.radians(deg))
        labels, _ = ndimage.label(rot == 255)
        h, w = rot.shape
        assert labels[h // 2, w // 2] != labels[0, 0], deg


def test_the_picture_turns_about_the_world_origin() -> None:
    """A wall pixel at world (1, 0) goes to (0, 1) under 90 deg and the grey levels stay."""
    img = np.full((201, 161), 255, dtype=np.uint8)
    r, c = int(math.floor(201 / 2 - 1.0 / RES)), int(math.floor(161 / 2))
    img[r, c] = 64
    rot = rotate_image(img, RES, math.pi / 2)
    assert set(np.unique(rot)) == {64, 255}
    h, w = rot.shape
    assert (h, w) == (161, 201)
    rows, cols = np.nonzero(rot < 255)
    x = (h / 2 - rows - 0.5) * RES
    y = (w / 2 - cols - 0.5) * RES
    assert np.allclose(x, 0.0, atol=RES) and np.allclose(y, 1.0, atol=RES)


def _vector_doc() -> dict[str, Any]:
    return {
        "name": "box",
        "description": "A box.",
        "mission": "escape_room",
        "start": {"x": 1.0, "y": 0.0, "yaw": 0.0},
        "walls": [[[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0]]],
        "objects": [
            {"name": "o", "polygon": [[2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]},
            {
                "name": "ball",
                "circle": {"center": [0.0, 2.0], "radius": 0.2},
                "moves": {"to": [2.0, 0.0], "speed": 0.3},
            },
        ],
        "annotations": {
            "corridor": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            "rooms": [
                {"name": "A", "polygon": [[0, 0], [1, 0], [1, 1]], "doors": [[[0, 0], [1, 0]]]}
            ],
            "finish_line": [[1.0, 0.0], [2.0, 0.0]],
            "parking_wall": [[0.0, 1.0], [0.0, 2.0]],
        },
    }


def test_every_point_of_a_document_turns_and_the_input_is_kept() -> None:
    doc = _vector_doc()
    out = rotate_document(doc, 90.0)
    assert doc == _vector_doc()  # not changed in place
    assert out["start"] == pytest.approx({"x": 0.0, "y": 1.0, "yaw": math.pi / 2})
    assert np.allclose(out["walls"][0], [[3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]])
    assert np.allclose(out["objects"][0]["polygon"], [[0.0, 2.0], [-1.0, 2.0], [-1.0, 1.0]])
    assert np.allclose(out["objects"][1]["circle"]["center"], [-2.0, 0.0])
    assert out["objects"][1]["circle"]["radius"] == 0.2
    assert np.allclose(out["objects"][1]["moves"]["to"], [0.0, 2.0])
    ann = out["annotations"]
    assert np.allclose(ann["finish_line"], [[0.0, 1.0], [0.0, 2.0]])
    assert np.allclose(ann["parking_wall"], [[-1.0, 0.0], [-2.0, 0.0]])
    assert np.allclose(ann["rooms"][0]["doors"][0], [[0.0, 0.0], [0.0, 1.0]])
    assert np.allclose(ann["corridor"], [[0.0, 0.0], [0.0, 1.0], [-1.0, 1.0]])
    assert out["name"] == "box-rot90" and "rotated 90.0 deg" in out["description"]
    assert list(out) == list(doc)
    back = rotate_document(out, -90.0)
    assert np.allclose(back["walls"][0], doc["walls"][0])
    assert back["start"] == pytest.approx(doc["start"])


def test_a_document_that_names_files_is_refused() -> None:
    for extra in ({"image": "room.png"}, {"emc_json": "h.json"}, {"ros_map": "m.yaml"}):
        with pytest.raises(ValueError):
            rotate_document({**_vector_doc(), **extra}, 10.0)
    with pytest.raises(ValueError):
        rotate_document(_vector_doc(), math.inf)


def test_rotations_are_read_and_random_comes_from_the_seed() -> None:
    assert parse_rotation("30") == 30.0 and parse_rotation(" -12.5 ") == -12.5
    assert parse_rotation("Random") == RANDOM
    for bad in ("abc", "nan", "inf", "", "30deg"):
        with pytest.raises(ValueError):
            parse_rotation(bad)
    assert rotation_text(30.0) == "30" and rotation_text(RANDOM) == "random"
    angles = [angle_for_seed(s) for s in range(50)]
    assert angles == [angle_for_seed(s) for s in range(50)]
    assert all(0.0 <= a < 360.0 for a in angles) and len(set(angles)) == 50


# 7228 (escape, course): a 0.75 m cabinet turned 198 deg spanned 1.06 m of image rows and
# columns, and the clutter rule refused it; 7109 (hospital, course) and 7101 (default): a
# 2.5 m bay and a door 0.3 m from a corner measured on mm-rounded door keys. All failed
# before the rules measured the way they do now.
@pytest.mark.parametrize(
    ("mission", "style", "seed"),
    [
        ("escape_room", "default", 3),
        ("hospital", "default", 3),
        ("escape_room", "course", 5),
        ("escape_room", "course", 7228),
        ("hospital", "course", 7109),
        ("hospital", "default", 7101),
    ],
)
def test_a_rotated_generated_map_follows_the_rules_and_loads(
    mission: str, style: str, seed: int, tmp_path: Path
) -> None:
    plain = generate_map(mission, seed, style)
    doc = generate_map(mission, seed, style, rotate=RANDOM)
    deg = angle_for_seed(seed)
    assert f"rotated {deg:.1f} deg" in doc["description"]
    assert check_generated(doc) == []
    world = load_map(write_map(doc, tmp_path / "map.yaml"))
    base = load_map(write_map(plain, tmp_path / "plain.yaml"))
    th = math.radians(deg)
    sx, sy = base.start.x, base.start.y
    expect = (sx * math.cos(th) - sy * math.sin(th), sx * math.sin(th) + sy * math.cos(th))
    assert (world.start.x, world.start.y) == pytest.approx(expect, abs=1e-6)
    if "walls" in plain:  # vector: the same walls, turned
        w = base.walls.reshape(-1, 2)
        turned = np.stack(
            [w[:, 0] * math.cos(th) - w[:, 1] * math.sin(th),
             w[:, 0] * math.sin(th) + w[:, 1] * math.cos(th)], axis=1
        ).reshape(-1, 4)  # fmt: skip
        assert np.allclose(world.walls, turned, atol=1e-6)
