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
