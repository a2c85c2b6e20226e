"""pico_bt.missions.generated, the missions' generators, pico_bt.worlds.generation and ``pico-bt map``: generated maps follow the challenge rules, load, repeat."""

from __future__ import annotations

import copy
import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from pico_bt.cli import main
from pico_bt.core.problems import InputError
from pico_bt.missions.generated import (
    check_generated,
    generate_map,
    generating_missions,
    summarize,
)
from pico_bt.worlds.generation import map_yaml, write_map
from pico_bt.worlds.maps import load_map
from tests.paths import PROJECT

MISSIONS = generating_missions()
SWEEP = range(200)  # seeds every rule is checked on
LOAD_QUICK = range(20)  # seeds loaded through load_map in the quick suite (YAML parsing is slow)


@pytest.fixture(scope="module")
def hospitals() -> list[dict[str, Any]]:
    return [generate_map("hospital", s) for s in SWEEP]


@pytest.fixture(scope="module")
def escape_rooms() -> list[dict[str, Any]]:
    return [generate_map("escape_room", s) for s in SWEEP]


def _depths(doc: dict[str, Any]) -> dict[str, int]:
    from pico_bt.missions.hospital.map_rules import door_depths

    return door_depths(doc)


# --- the rules, on many seeds --------------------------------------------------------------


def test_every_generated_hospital_follows_the_rules(hospitals: list[dict[str, Any]]) -> None:
    failures = {
        s: p for s, doc in zip(SWEEP, hospitals, strict=True) if (p := check_generated(doc))
    }
    assert failures == {}


def test_every_generated_escape_room_follows_the_rules(escape_rooms: list[dict[str, Any]]) -> None:
    failures = {
        s: p for s, doc in zip(SWEEP, escape_rooms, strict=True) if (p := check_generated(doc))
    }
    assert failures == {}


def test_hospitals_vary_within_the_rules(hospitals: list[dict[str, Any]]) -> None:
    counts = Counter(len(d["annotations"]["rooms"]) for d in hospitals)
    assert set(counts) == {3, 4, 5, 6}
    deepest = Counter(max(_depths(d).values()) for d in hospitals)
    assert min(deepest) >= 2 and 3 in deepest  # always nesting, sometimes two levels of it
    widths = {
        round(math.dist(a, b), 2)
        for d in hospitals
        for r in d["annotations"]["rooms"]
        for a, b in r["doors"]
    }
    assert min(widths) >= 0.6 and max(widths) <= 1.5 and len(widths) >= 10
    shapes = Counter("circle" if "circle" in d["objects"][0] else "box" for d in hospitals)
    assert shapes["circle"] > 20 and shapes["box"] > 20
    assert any("tied deepest" in d["description"] for d in hospitals)
    # rooms with more than one door (a room leading on to two others) occur
    assert any(len(r["doors"]) >= 3 for d in hospitals for r in d["annotations"]["rooms"])


def test_hospital_object_room_is_the_deepest(hospitals: list[dict[str, Any]]) -> None:
    for d in hospitals:
        depths = _depths(d)
        assert depths[d["annotations"]["object_room"]] == max(depths.values())
        assert d["objects"][0]["appears"] == "after_parking"


def test_escape_rooms_vary_within_the_rules(escape_rooms: list[dict[str, Any]]) -> None:
    crooked = Counter("crooked" in d["description"] for d in escape_rooms)
    assert crooked[True] > 30 and crooked[False] > 30
    sides = Counter(
        d["description"].split(" exit corridor in its ")[1].split()[0] for d in escape_rooms
    )
    assert set(sides) == {"north", "south", "east", "west"}
    widths = [math.dist(*d["annotations"]["rooms"][0]["doors"][0]) for d in escape_rooms]
    assert 0.6 <= min(widths) < 0.7 and 1.4 < max(widths) <= 1.5
    yaws = [d["start"]["yaw"] for d in escape_rooms]
    assert min(yaws) < -2.5 and max(yaws) > 2.5  # random headings, not facing the exit


@pytest.mark.parametrize("mission", MISSIONS)
def test_generated_maps_load_quick(mission: str, tmp_path: Path) -> None:
    for seed in LOAD_QUICK:
        path = write_map(generate_map(mission, seed), tmp_path / f"{mission}-{seed}.yaml")
        world = load_map(path)
        assert world.mission == mission and len(world.walls) > 0


@pytest.mark.slow
@pytest.mark.parametrize("mission", MISSIONS)
def test_generated_maps_load(mission: str, tmp_path: Path) -> None:
    path = tmp_path / "map.yaml"
    for seed in SWEEP:
        doc = generate_map(mission, seed)
        path.write_text(map_yaml(doc), encoding="utf-8")
        world = load_map(path)
        assert world.name == doc["name"]
        assert len(world.walls) == sum(len(w) - 1 for w in doc["walls"])


@pytest.mark.parametrize("style", ["default", "course"])
def test_a_json_name_gets_the_same_map_as_json(style: str, tmp_path: Path) -> None:
    # a .json file is read as JSON (the map format): YAML under that name was written and then
    # refused by every loader ("not valid JSON")
    code = main(["map", "generate", "--mission", "hospital", "--style", style, "--seed", "3",
                 "-o", str(tmp_path / "m.json")])  # fmt: skip
    assert code == 0
    assert (tmp_path / "m.json").read_text(encoding="utf-8").lstrip().startswith("{")
    assert main(["map", "generate", "--mission", "hospital", "--style", style, "--seed", "3",
                 "-o", str(tmp_path / "m.yaml")]) == 0  # fmt: skip
    as_json, as_yaml = load_map(tmp_path / "m.json"), load_map(tmp_path / "m.yaml")
    assert np.array_equal(as_json.walls, as_yaml.walls)
    assert as_json.start == as_yaml.start and as_json.name == as_yaml.name


# --- determinism ---------------------------------------------------------------------------


@pytest.mark.parametrize("mission", MISSIONS)
def test_a_seed_repeats_its_map(mission: str, tmp_path: Path) -> None:
    for seed in (0, 1, 17, 12345):
        assert generate_map(mission, seed) == generate_map(mission, seed)
    a = write_map(generate_map(mission, 7), tmp_path / "a.yaml").read_bytes()
    b = write_map(generate_map(mission, 7), tmp_path / "b.yaml").read_bytes()
    assert a == b


@pytest.mark.parametrize("mission", MISSIONS)
def test_different_seeds_give_different_maps(mission: str) -> None:
    texts = {map_yaml(generate_map(mission, s)).split("\n", 3)[3] for s in range(50)}
    assert len(texts) == 50  # (the first lines name the seed; compare the geometry)


def test_generate_refuses_bad_arguments() -> None:
    with pytest.raises(ValueError, match="unknown mission"):
        generate_map("maze", 1)
    with pytest.raises(ValueError, match="non-negative"):
        generate_map("hospital", -1)


# --- the checker catches what it is for (so the sweep above means something) ---------------


def _hospital() -> dict[str, Any]:
    return copy.deepcopy(generate_map("hospital", 0))


def _escape() -> dict[str, Any]:
    return copy.deepcopy(generate_map("escape_room", 0))


def _room(doc: dict[str, Any], name: str) -> dict[str, Any]:
    return next(r for r in doc["annotations"]["rooms"] if r["name"] == name)


def test_checker_accepts_the_untouched_maps() -> None:
    assert check_generated(_hospital()) == [] and check_generated(_escape()) == []


def test_checker_catches_a_start_too_far_from_the_parking_wall() -> None:
    doc = _hospital()
    doc["start"]["x"] = 1.2
    assert any("from the parking wall" in p for p in check_generated(doc))
    doc["start"]["x"] = 0.99
    assert not any("from the parking wall" in p for p in check_generated(doc))


def test_checker_catches_a_start_turned_more_than_10_degrees() -> None:
    doc = _hospital()
    doc["start"]["yaw"] = math.radians(10.5)
    assert any("more than 10 deg" in p for p in check_generated(doc))
    doc["start"]["yaw"] = math.radians(-9.9)
    assert check_generated(doc) == []


def test_checker_catches_the_object_outside_the_deepest_room() -> None:
    doc = _hospital()  # seed 0: E is the only room three doors deep
    doc["annotations"]["object_room"] = "A"
    problems = check_generated(doc)
    assert any("deepest room is 3" in p for p in problems)
    assert any("not inside the object room A" in p for p in problems)


def test_checker_catches_an_object_in_front_of_a_door_or_near_a_wall() -> None:
    doc = _hospital()
    e = _room(doc, "E")
    (ax, ay), (bx, by) = e["doors"][0]  # a door in E's west wall (x = 11)
    circle = {"center": [ax + 0.7, (ay + by) / 2], "radius": 0.15}
    doc["objects"] = [{"name": "object", "circle": circle, "appears": "after_parking"}]
    assert any("in front of door" in p for p in check_generated(doc))
    circle["center"] = [13.8 - 0.6, 6.0]  # 0.45 m from E's east wall
    assert any("from a wall, less than 0.5 m" in p for p in check_generated(doc))


def test_checker_catches_a_blocked_door_a_missing_wall_and_a_double_wall() -> None:
    doc = _hospital()
    (x1, y1), (x2, y2) = _room(doc, "A")["doors"][0]
    doc["walls"].append([[x1, y1], [x2 - 0.4, y2]])  # A's door narrowed to 0.4 m by a stub
    doc["walls"].append([[20.0, 0.0], [21.0, 0.0]])
    doc["walls"].append([[20.0, 0.1], [21.0, 0.1]])  # 0.1 m beside the previous one
    problems = check_generated(doc)
    assert any("are 0.100 m apart" in p for p in problems)
    assert any("blocked by a wall" in p for p in problems)
    doc = _hospital()
    doc["walls"].pop(0)  # B's south wall (seed 0)
    assert any("room B is open at" in p for p in check_generated(doc))


def test_checker_catches_overlapping_rooms_and_a_loop_in_the_door_graph() -> None:
    doc = _hospital()
    b = _room(doc, "B")
    b["polygon"] = [[x, y + 0.5] for x, y in b["polygon"]]
    assert any("overlap" in p for p in check_generated(doc))
    doc = _hospital()  # seed 0: D is reached through a door in the wall x = 7.15 it shares with C
    c, d = _room(doc, "C"), _room(doc, "D")
    extra = [[7.15, 3.05], [7.15, 3.55]]  # a second door between them
    c["doors"].append(extra)
    d["doors"].append(extra)
    doc["walls"].remove([[7.15, 2.925], [7.15, 4.575]])
    doc["walls"] += [[[7.15, 2.925], [7.15, 3.05]], [[7.15, 3.55], [7.15, 4.575]]]
    assert any("not a tree" in p for p in check_generated(doc))


def test_checker_catches_a_hospital_without_nesting() -> None:
    doc = generate_map("hospital", 1)  # C is reached only through B
    doc = copy.deepcopy(doc)
    rooms = doc["annotations"]["rooms"]
    doc["annotations"]["rooms"] = [r for r in rooms if r["name"] != "C"]
    for r in doc["annotations"]["rooms"]:
        r["doors"] = r["doors"][:1]
    doc["annotations"]["object_room"] = "A"
    assert any("no nested room" in p for p in check_generated(doc))


def test_checker_catches_escape_room_rule_breaks() -> None:
    doc = _escape()
    fl = np.asarray(doc["annotations"]["finish_line"], dtype=float)
    g = np.asarray(doc["annotations"]["rooms"][0]["doors"][0], dtype=float)
    into = (fl.mean(axis=0) - g.mean(axis=0)) / np.linalg.norm(fl.mean(axis=0) - g.mean(axis=0))
    depth = float(np.linalg.norm(fl.mean(axis=0) - g.mean(axis=0)))
    doc["annotations"]["finish_line"] = (fl - into * (depth - 2.9)).round(4).tolist()
    problems = check_generated(doc)
    assert any("not more than 3 m" in p for p in problems)
    doc = _escape()
    doc["start"] = {"x": 0.3, "y": 1.0, "yaw": 0.0}
    assert any("less than 0.5 m" in p for p in check_generated(doc))
    doc = _escape()
    doc["walls"] = doc["walls"][:1]  # no corridor walls
    assert any("corridor side" in p for p in check_generated(doc))


def test_checker_reports_a_malformed_document() -> None:
    doc = _hospital()
    del doc["annotations"]["corridor"]
    assert check_generated(doc)[0].startswith("malformed document")
    assert check_generated({"mission": "maze"}) == ["unknown mission 'maze'"]


# --- writing ----------------------------------------------------------------------------------


def test_write_map_replaces_a_file_atomically(tmp_path: Path) -> None:
    out = tmp_path / "m.yaml"
    out.write_text("old", encoding="utf-8")
    write_map(generate_map("escape_room", 3), out)
    assert load_map(out).name == "escape-room-seed3"
    assert [p.name for p in tmp_path.iterdir()] == ["m.yaml"]  # no temp file left


def test_write_map_leaves_nothing_when_the_loader_refuses(tmp_path: Path) -> None:
    doc = copy.deepcopy(generate_map("escape_room", 3))
    doc["unknown_key"] = 1
    out = tmp_path / "m.yaml"
    out.write_text("old", encoding="utf-8")
    with pytest.raises(InputError) as err:
        write_map(doc, out)
    assert err.value.problems[0].file == str(out) and "unknown key" in str(err.value)
    assert out.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["m.yaml"]


def test_write_map_into_a_missing_folder_raises(tmp_path: Path) -> None:
    with pytest.raises(OSError):
        write_map(generate_map("hospital", 3), tmp_path / "nope" / "m.yaml")
    assert list(tmp_path.iterdir()) == []


def test_map_yaml_is_readable() -> None:
    text = map_yaml(generate_map("hospital", 0))
    assert text.startswith("# Generated by pico-bt map generate")
    assert "\n- [[0.0, -0.625], [0.0, 0.625]]\n" in text  # one wall per line
    assert "start: {x: " in text


# --- the command line -------------------------------------------------------------------------


def test_cli_map_generate_writes_a_valid_map(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "h.yaml"
    assert main(["map", "generate", "--mission", "hospital", "--seed", "4", "-o", str(out)]) == 0
    said = capsys.readouterr().out
    doc = generate_map("hospital", 4)
    assert said.strip() == f"wrote {out}: {summarize(doc)}"
    assert "rooms" in said and "doors" in said and "deepest" in said
    assert out.read_text(encoding="utf-8") == map_yaml(doc)
    assert load_map(out).mission == "hospital"
    assert main(["validate", str(out)]) == 0


def test_cli_map_generate_escape_room(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "e.yaml"
    assert main(["map", "generate", "--mission", "escape_room", "--seed", "9", "-o", str(out)]) == 0
    assert "exit" in capsys.readouterr().out
    assert load_map(out).annotations.finish_line is not None


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--mission", "hospitl", "--seed", "1"], "did you mean 'hospital'"),
        (["--mission", "hospital", "--seed", "-3"], "must be >= 0"),
    ],
)
def test_cli_map_generate_refuses_bad_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    out = tmp_path / "m.yaml"
    assert main(["map", "generate", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "nothing was written" in err
    assert list(tmp_path.iterdir()) == []


def test_cli_map_generate_refuses_an_unwritable_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "no" / "m.yaml"
    assert main(["map", "generate", "--mission", "hospital", "-o", str(missing)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["map", "generate", "--mission", "hospital", "-o", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_map_generate_needs_an_integer_seed(tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exc:  # argparse's own refusal
        main(["map", "generate", "--mission", "hospital", "--seed", "x", "-o", str(tmp_path / "m")])
    assert exc.value.code == 2
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("mission", MISSIONS)
def test_cli_map_show_draws_a_png(
    mission: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = write_map(generate_map(mission, 2), tmp_path / "m.yaml")
    png = tmp_path / "m.png"
    assert main(["map", "show", str(src), "-o", str(png)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {png}"
    with Image.open(png) as im:
        assert im.format == "PNG" and im.width > 200 and im.height > 200
        im.verify()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.png", "m.yaml"]


def test_cli_map_show_draws_the_shipped_maps(tmp_path: Path) -> None:
    maps = PROJECT / "maps"
    for src in sorted(maps.glob("*.yaml")):
        assert main(["map", "show", str(src), "-o", str(tmp_path / f"{src.stem}.png")]) == 0


def test_cli_map_show_refuses_a_bad_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "bad.yaml"
    src.write_text(map_yaml(generate_map("escape_room", 1)) + "colour: red\n", encoding="utf-8")
    png = tmp_path / "bad.png"
    assert main(["map", "show", str(src), "-o", str(png)]) == 2
    err = capsys.readouterr().err
    assert f"{src}:" in err and "colour: unknown key" in err
    assert not png.exists()
    assert main(["map", "show", str(tmp_path / "none.yaml"), "-o", str(png)]) == 2
    assert "file not found" in capsys.readouterr().err
    assert not png.exists()


def test_cli_map_show_refuses_a_non_png_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = write_map(generate_map("hospital", 2), tmp_path / "m.yaml")
    assert main(["map", "show", str(src), "-o", str(tmp_path / "m.jpg")]) == 2
    assert "must end in .png" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["m.yaml"]
