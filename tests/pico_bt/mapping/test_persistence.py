"""World-model JSON files: round trip, atomic writes under a crash, refusals of bad files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from pico_bt.core import files
from pico_bt.core.problems import InputError
from pico_bt.mapping import persistence
from pico_bt.mapping.persistence import SCHEMA, VERSION, load_world_model, save_world_model
from pico_bt.mapping.world_model import (
    CornerSighting,
    DoorSighting,
    Pose2D,
    WorldModel,
    add_corner_sightings,
    add_door_sightings,
    mark_explored,
    move_to,
    new_world_model,
)


def explored_model() -> WorldModel:
    m = new_world_model(Pose2D(x=1.0, y=0.0, yaw=0.0))
    m = add_door_sightings(m, [DoorSighting((1.6, 0.7), (2.4, 0.7), 0.01)])  # at x 2.6..3.4
    m = move_to(move_to(m, Pose2D(x=3.0, y=0.2)), Pose2D(x=3.0, y=1.5, yaw=1.5))
    m = add_corner_sightings(m, [CornerSighting((1.5, 1.0), 0.02)])
    assert len(m.rooms) == 2 and m.current_room == 1
    return mark_explored(m, m.current_room)


def snapshot(directory: Path) -> dict[str, bytes]:
    """Every file of ``directory`` with its bytes (to show nothing changed on disk)."""
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


def test_round_trip_keeps_the_model_exactly(tmp_path: Path) -> None:
    m = explored_model()
    path = save_world_model(m, tmp_path / "world.json")
    doc = json.loads(path.read_text())
    assert (doc["schema"], doc["version"]) == (SCHEMA, VERSION)
    assert load_world_model(path) == m
    assert snapshot(tmp_path).keys() == {"world.json"}  # no temporary file left
    assert path.stat().st_mode & 0o777 == 0o644


def test_overwriting_keeps_the_file_mode(tmp_path: Path) -> None:
    path = tmp_path / "world.json"
    save_world_model(new_world_model(), path)
    path.chmod(0o600)
    save_world_model(explored_model(), path)
    assert path.stat().st_mode & 0o777 == 0o600
    assert load_world_model(path) == explored_model()


@pytest.mark.parametrize("where", ["replace", "write"])
def test_a_crash_mid_write_leaves_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    path = tmp_path / "world.json"
    old = new_world_model(Pose2D(x=0.5))
    save_world_model(old, path)
    before = snapshot(tmp_path)

    class Crash(RuntimeError):
        pass

    if where == "replace":

        def boom(*_: object) -> None:
            raise Crash("power cut before the rename")

        monkeypatch.setattr(files.os, "replace", boom)  # the atomic write (core.files)
    else:
        real_fsync = os.fsync

        def half_written(fd: int) -> None:  # the data reached the temp file, then the crash
            real_fsync(fd)
            raise Crash("power cut after half the write")

        monkeypatch.setattr(files.os, "fsync", half_written)
    with pytest.raises(Crash):
        save_world_model(explored_model(), path)
    assert snapshot(tmp_path) == before
    assert load_world_model(path) == old


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def good_document() -> dict[str, object]:
    return persistence.world_model_document(explored_model())


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ('{"schema": "pico-bt/world-model", "version": 1, "world_mo', "not valid JSON"),
        ("", "not valid JSON"),
        ("[1, 2]", "must be a JSON object"),
        (json.dumps({**good_document(), "version": 2}), "unsupported version 2"),
        (
            json.dumps({**good_document(), "schema": "emc/semantic-map"}),
            "foreign schema 'emc/semantic-map'",
        ),
        (json.dumps({"schema": SCHEMA, "version": VERSION}), "required key is missing"),
        (json.dumps({**good_document(), "extra": 1}), "unknown key"),
    ],
    ids=["truncated", "empty", "not-object", "version", "schema", "no-model", "extra-key"],
)
def test_bad_files_are_refused_with_the_file_name_and_nothing_changes(
    tmp_path: Path, content: str, expected: str
) -> None:
    path = write(tmp_path / "world.json", content)
    before = snapshot(tmp_path)
    with pytest.raises(InputError) as exc:
        load_world_model(path)
    assert str(path) in str(exc.value) and expected in str(exc.value)
    assert snapshot(tmp_path) == before


def test_invalid_content_names_the_key_path(tmp_path: Path) -> None:
    doc = good_document()
    wm = doc["world_model"]
    assert isinstance(wm, dict)
    wm["rooms"][0]["depth"] = -1
    wm["rooms"][1]["colour"] = "blue"
    path = write(tmp_path / "world.json", json.dumps(doc))
    with pytest.raises(InputError) as exc:
        load_world_model(path)
    wheres = {p.where for p in exc.value.problems}
    assert {"world_model.rooms.0.depth", "world_model.rooms.1.colour"} <= wheres
    assert all(p.file == str(path) for p in exc.value.problems)


def test_dangling_references_are_refused(tmp_path: Path) -> None:
    doc = good_document()
    wm = doc["world_model"]
    assert isinstance(wm, dict)
    wm["rooms"][1]["doors"] = [0, 9]
    wm["current_room"] = 5
    path = write(tmp_path / "world.json", json.dumps(doc))
    with pytest.raises(InputError, match="no door 9") as exc:
        load_world_model(path)
    assert "no room 5" in str(exc.value)


def test_a_missing_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        load_world_model(tmp_path / "absent.json")
    assert list(tmp_path.iterdir()) == []


# --- hostile world models (issue 10): refused with the file and the place, fast ------------


def hostile(tmp_path: Path, text: str) -> list[str]:
    import time

    path = tmp_path / "wm.json"
    path.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_world_model(path)
    assert time.perf_counter() - t0 < 1.0
    assert all(p.file == str(path) for p in info.value.problems)
    return [str(p) for p in info.value.problems]


def document(tmp_path: Path) -> dict:
    save_world_model(explored_model(), tmp_path / "ok.json")
    return json.loads((tmp_path / "ok.json").read_text())


def test_a_world_model_nested_100000_deep(tmp_path: Path) -> None:
    (msg,) = hostile(tmp_path, '{"world_model": ' + "[" * 100_000 + "]" * 100_000 + "}")
    assert "nested" in msg and "limit of 64" in msg and "wm.json:1:" in msg


def test_a_world_model_with_a_5000_digit_integer(tmp_path: Path) -> None:
    doc = json.dumps(document(tmp_path), indent=1).replace(
        '"version": 1', '"version": ' + "1" * 5000
    )
    (msg,) = hostile(tmp_path, doc)
    assert "5000 digits" in msg


def test_a_world_model_with_walls_at_1e308(tmp_path: Path) -> None:
    doc = document(tmp_path)
    doc["world_model"]["walls"] = [[-1e308, 0.0, 1e308, 0.0]]
    msgs = hostile(tmp_path, json.dumps(doc))
    assert any("world_model.walls.0.0" in m and "coordinate limit" in m for m in msgs)


def test_a_world_model_with_nan(tmp_path: Path) -> None:
    import re

    doc = re.sub(r'"x": [-0-9.e]+', '"x": NaN', json.dumps(document(tmp_path)), count=1)
    assert "NaN" in doc
    assert "NaN is not a JSON number" in hostile(tmp_path, doc)[0]


def test_a_world_model_whose_version_is_true(tmp_path: Path) -> None:
    doc = document(tmp_path)
    doc["version"] = True  # True == 1 in Python: it was accepted
    (msg,) = hostile(tmp_path, json.dumps(doc))
    assert "unsupported version True" in msg


def test_a_world_model_whose_rooms_form_a_cycle(tmp_path: Path) -> None:
    doc = document(tmp_path)
    rooms = doc["world_model"]["rooms"]
    (a,) = (r for r in rooms if r["kind"] == "room")
    b = {**a, "id": a["id"] + 1, "name": "copy"}  # a second room: each the other's parent
    rooms.append(b)
    a["parent"], b["parent"] = b["id"], a["id"]
    msgs = hostile(tmp_path, json.dumps(doc))
    assert any("form a cycle" in m for m in msgs)


def test_a_world_model_that_is_a_folder_or_huge(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not a regular file"):
        load_world_model(tmp_path)
    big = tmp_path / "big.json"
    big.write_text(" " * (8 * 1024 * 1024 + 1))
    with pytest.raises(InputError, match="more than the limit"):
        load_world_model(big)
