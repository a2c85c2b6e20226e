"""Course-style escape rooms (``map generate --style course``): the rules hold on many seeds,
the family varies within them, a seed repeats its picture, the checker catches what it is
for, and the files load through the heightmap path."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from pico_bt.cli import main
from pico_bt.missions.escape_room.course import START_CLEARANCE_M
from pico_bt.missions.escape_room.course_rules import Picture, check_course_room, free_path
from pico_bt.missions.generated import check_generated, generate_map
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.layout_checks import interior_angles, side_lengths
from pico_bt.worlds.maps import load_map
from pico_bt.worlds.raster import FREE, WALL, disc_mask

SEEDS = range(40)


@pytest.fixture(scope="module")
def rooms() -> list[dict[str, Any]]:
    return [generate_map("escape_room", s, "course") for s in SEEDS]


def _ann(doc: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    ann = doc["annotations"]
    return (
        np.asarray(ann["rooms"][0]["polygon"], dtype=float),
        np.asarray(ann["rooms"][0]["doors"][0], dtype=float),
        np.asarray(ann["corridor"], dtype=float),
        np.asarray(ann["finish_line"], dtype=float),
    )


def test_every_course_room_follows_the_rules(rooms: list[dict[str, Any]]) -> None:
    failures = {s: p for s, doc in zip(SEEDS, rooms, strict=True) if (p := check_generated(doc))}
    assert failures == {}


def test_course_rooms_vary_within_the_rules(rooms: list[dict[str, Any]]) -> None:
    descriptions = [d["description"] for d in rooms]
    assert {d["resolution"] for d in rooms} == {0.025, 0.0125}
    assert any("flush with a side wall" in t for t in descriptions)
    assert any("away from the corners" in t for t in descriptions)
    sides = {t.split(" wall, ")[0].split(" in its ")[1] for t in descriptions}
    assert sides == {"north", "south", "east", "west"}
    assert any(not t.split("wall, ")[1].startswith("0 small block") for t in descriptions)
    assert any("0 cabinet(s)" not in t for t in descriptions)
    widths, lengths, bends = [], [], []
    for doc in rooms:
        poly, _, cor, _ = _ann(doc)
        d = (cor[1] - cor[0]) / np.linalg.norm(cor[1] - cor[0])
        widths.append(abs(float((cor[3] - cor[0]) @ np.array([-d[1], d[0]]))))
        lengths += side_lengths(poly).tolist()
        bends.append(float(np.abs(interior_angles(poly) - math.pi / 2).max()))
    assert 0.5 <= min(widths) < 0.6 and 0.9 < max(widths) <= 1.0
    assert 3.0 <= min(lengths) < 4.0 and 7.0 < max(lengths) <= 8.0
    assert max(bends) > math.radians(3.0)  # non-right corners occur
    assert min(bends) < math.radians(0.5)  # and square rooms too


def test_some_starts_face_a_wall_close_ahead(rooms: list[dict[str, Any]]) -> None:
    facing = 0
    for doc in rooms:
        pic = Picture.of(doc["image"], doc["resolution"])
        s = doc["start"]
        ahead = np.array([s["x"], s["y"]]) + 0.75 * np.array(
            [math.cos(s["yaw"]), math.sin(s["yaw"])]
        )
        r, c = pic.at(ahead)
        facing += bool(pic.clearance[r[0], c[0]] < 0.1)
    assert facing >= 3


def test_a_seed_repeats_its_picture() -> None:
    a, b = generate_map("escape_room", 11, "course"), generate_map("escape_room", 11, "course")
    assert np.array_equal(a.pop("image"), b.pop("image"))
    assert a == b
    other = generate_map("escape_room", 12, "course")
    assert other["image"].shape != a["resolution"] or other["annotations"] != a["annotations"]


def test_the_default_style_is_untouched_by_the_course_style() -> None:
    assert generate_map("escape_room", 5) == generate_map("escape_room", 5, "default")
    assert "image" not in generate_map("escape_room", 5)


# --- the checker catches what it is for ----------------------------------------------------


def _pixel(doc: dict[str, Any], pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return Picture.of(doc["image"], doc["resolution"]).at(pts)


def _broken(doc: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy({k: v for k, v in doc.items() if k != "image"})
    out["image"] = doc["image"].copy()
    return out


@pytest.fixture(scope="module")
def room() -> dict[str, Any]:
    return generate_map("escape_room", 3, "course")


def test_a_wall_across_the_corridor_is_caught(room: dict[str, Any]) -> None:
    bad = _broken(room)
    _, _, cor, _ = _ann(bad)
    a, b = (cor[0] + cor[1]) / 2, (cor[3] + cor[2]) / 2  # across the corridor's middle
    line = a + (b - a) * np.linspace(0, 1, 200)[:, None]
    r, c = _pixel(bad, line)
    bad["image"][r, c] = WALL
    problems = check_course_room(bad)
    assert any("wall inside the corridor" in p for p in problems)
    assert any("no free path" in p for p in problems)


def test_a_hole_in_the_room_wall_is_caught(room: dict[str, Any]) -> None:
    bad = _broken(room)
    poly, door, _, _ = _ann(bad)
    # the middle of a wall that holds no exit, cleared through its thickness
    k = next(
        i
        for i in range(4)
        if not np.allclose(poly[i], door[0]) and not np.allclose(poly[(i + 1) % 4], door[1])
    )
    mid = (poly[k] + poly[(k + 1) % 4]) / 2
    out = mid - poly.mean(axis=0)
    out /= np.linalg.norm(out)
    r, c = _pixel(bad, mid + out * np.linspace(-0.1, 0.3, 60)[:, None])
    for dr in range(-8, 9):
        for dc in range(-8, 9):
            bad["image"][np.clip(r + dr, 0, None), np.clip(c + dc, 0, None)] = FREE
    assert any(
        "open somewhere other than through its corridor" in p for p in check_course_room(bad)
    )


def test_a_start_next_to_a_wall_is_caught(room: dict[str, Any]) -> None:
    bad = _broken(room)
    poly, _, _, _ = _ann(bad)
    p = poly[0] + 0.3 * (poly.mean(axis=0) - poly[0]) / np.linalg.norm(poly.mean(axis=0) - poly[0])
    bad["start"] = {"x": float(p[0]), "y": float(p[1]), "yaw": 0.0}
    assert any("from a wall pixel, less than 0.5 m" in p for p in check_course_room(bad))


def test_a_start_walled_in_is_unsolvable(room: dict[str, Any]) -> None:
    bad = _broken(room)
    s = bad["start"]
    pic = Picture.of(bad["image"], bad["resolution"])
    ring = disc_mask(pic.frame, s["x"], s["y"], 1.0) & ~disc_mask(pic.frame, s["x"], s["y"], 0.95)
    bad["image"][ring] = WALL
    problems = check_course_room(bad)
    assert any("no free path" in p for p in problems)
    assert any("clutter in the room is" in p for p in problems)


def test_the_exit_width_rule_is_checked(room: dict[str, Any]) -> None:
    bad = _broken(room)
    _, _, cor, _ = _ann(bad)
    squeeze = (cor[3] - cor[0]) * 0.5  # the corridor's far side moved in: too narrow
    ann = bad["annotations"]
    ann["corridor"][2] = (np.asarray(ann["corridor"][2]) - squeeze).tolist()
    ann["corridor"][3] = (np.asarray(ann["corridor"][3]) - squeeze).tolist()
    ann["rooms"][0]["doors"][0][1] = ann["corridor"][3]
    assert any("wide, outside 0.5-1.0 m" in p for p in check_course_room(bad))


def test_free_path_needs_the_safety_margin_in_the_room(room: dict[str, Any]) -> None:
    pic = Picture.of(room["image"], room["resolution"])
    s = room["start"]
    start = np.array([s["x"], s["y"]])
    finish = np.asarray(room["annotations"]["finish_line"], dtype=float)
    relaxed = np.ones_like(pic.wall)
    assert free_path(pic, start, finish, relaxed)
    assert not free_path(pic, start, finish, np.zeros_like(pic.wall), safety=5.0)


# --- files ---------------------------------------------------------------------------------


def test_map_generate_course_writes_a_picture_and_its_sidecar(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    out = tmp_path / "room.yaml"
    code = main(["map", "generate", "--mission", "escape_room", "--style", "course",
                 "--seed", "7", "-o", str(out)])  # fmt: skip
    assert code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["room.png", "room.yaml"]
    assert "Course-style escape room (seed 7)" in capsys.readouterr().out
    world = load_map(out)
    assert world.mission == "escape_room" and len(world.walls) > 50
    assert world.annotations.finish_line is not None
    # the picture as written is the picture as checked
    doc = generate_map("escape_room", 7, "course")
    written = np.asarray(Image.open(tmp_path / "room.png"))
    assert np.array_equal(written, doc["image"])
    assert check_course_room({**doc, "image": written}) == []


def test_map_generate_refuses_an_unknown_style(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    code = main(["map", "generate", "--mission", "escape_room", "--style", "cours",
                 "--seed", "7", "-o", str(tmp_path / "x.yaml")])  # fmt: skip
    assert code == 2
    assert "course" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_written_course_room_loads_back(tmp_path: Path) -> None:
    for seed in (0, 1, 2):
        path = write_map(generate_map("escape_room", seed, "course"), tmp_path / f"r{seed}.yaml")
        world = load_map(path)
        assert world.start.x == generate_map("escape_room", seed, "course")["start"]["x"]


def test_imperfections_keep_clear_of_the_start() -> None:
    """Seed 1112 drew a jagged bump exactly 0.5 m from the start (the edge of the disc kept
    free), 0.47 m as the picture measures it, and the map was refused: the kept disc now
    has room to spare."""
    doc = generate_map("escape_room", 1112, "course")  # raised MapGenerationError before
    pic = Picture.of(doc["image"], doc["resolution"])
    s = doc["start"]
    r, c = pic.at(np.array([s["x"], s["y"]]))
    assert pic.clearance[r[0], c[0]] >= START_CLEARANCE_M - doc["resolution"]


def test_a_refused_draw_is_drawn_again() -> None:
    """Seed 3037's first draw put a cabinet before the mouth of a 0.54 m exit flush with a
    side wall and closed the way; the checker refuses it and the seed's generator draws
    again (``map generate`` raised MapGenerationError before). A seed whose first draw
    passes keeps it."""
    from pico_bt.missions.escape_room.course import draw_course_room

    first = draw_course_room(np.random.default_rng(3037), 3037)
    assert any("no free path" in p for p in check_course_room(first))
    doc = generate_map("escape_room", 3037, "course")
    assert check_course_room(doc) == [] and doc["description"] != first["description"]
    again = draw_course_room(np.random.default_rng(3), 3)
    assert np.array_equal(generate_map("escape_room", 3, "course")["image"], again["image"])
