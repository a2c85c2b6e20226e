"""JSON persistence of the world model: versioned, written atomically, validated on load.

The file is ``{"schema": "pico-bt/world-model", "version": 1, "world_model": {...}}``. The
mission writes it every time PICO is back in the hallway (phase 1) and phase 2 loads it, so a
crash mid-write must never leave a half-written or empty file: ``save_world_model`` writes it
atomically (``pico_bt.core.files.atomic_write_text``).

``load_world_model`` only reads: a file that is not JSON, of another schema or version, or
whose content is not a valid world model raises ``InputError`` naming the file and what is
wrong, all problems at once.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from pico_bt.core.files import atomic_write_text
from pico_bt.core.limits import MAX_JSON_BYTES, coordinate_problem, load_json, read_text_bounded
from pico_bt.core.problems import InputError, Problem
from pico_bt.mapping.world_model import WorldModel

SCHEMA = "pico-bt/world-model"
VERSION = 1


def world_model_document(model: WorldModel) -> dict[str, Any]:
    """The JSON document of ``model`` (plain data)."""
    return {"schema": SCHEMA, "version": VERSION, "world_model": model.model_dump(mode="json")}


def save_world_model(model: WorldModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` atomically; returns the path written."""
    target = Path(path)
    text = json.dumps(world_model_document(model), indent=2, allow_nan=False) + "\n"
    atomic_write_text(target, text)
    return target


def load_world_model(path: str | Path) -> WorldModel:
    """Read and validate a world-model file; refusals raise ``InputError`` (nothing is written)."""
    p = Path(path)
    file = str(p)
    text = read_text_bounded(p, MAX_JSON_BYTES, "world-model file")
    try:
        doc = load_json(text, file)
    except InputError as exc:
        raise InputError(
            [
                Problem(q.file, q.line, q.where, q.message.replace("not valid JSON", _CORRUPT))
                for q in exc.problems
            ]
        ) from None
    if not isinstance(doc, dict):
        raise InputError([Problem(file, 1, "", "a world-model file must be a JSON object")])

    problems: list[Problem] = []
    schema = doc.get("schema")
    if schema != SCHEMA:
        problems.append(
            Problem(file, None, "schema", f"foreign schema {schema!r}: expected {SCHEMA!r}")
        )
    version = doc.get("version")
    if schema == SCHEMA and (type(version) is not int or version != VERSION):
        problems.append(
            Problem(
                file,
                None,
                "version",
                f"unsupported version {version!r}: this pico-bt reads {VERSION}",
            )
        )
    extra = sorted(set(doc) - {"schema", "version", "world_model"})
    problems += [Problem(file, None, k, "unknown key") for k in extra]
    if problems:
        raise InputError(problems)
    if "world_model" not in doc:
        raise InputError([Problem(file, None, "world_model", "required key is missing")])
    far = _far_numbers(doc["world_model"], "world_model")
    if far:
        raise InputError([Problem(file, None, where, why) for where, why in far[:5]])
    try:
        model = WorldModel.model_validate(doc["world_model"])
    except ValidationError as exc:
        raise InputError(
            [
                Problem(file, None, ".".join(["world_model", *map(str, e["loc"])]), e["msg"])
                for e in exc.errors()
            ]
        ) from None
    problems = check_world_model(model, file)
    if problems:
        raise InputError(problems)
    return model


_CORRUPT = "not valid JSON (corrupt or truncated file)"


def _far_numbers(value: Any, where: str) -> list[tuple[str, str]]:
    """Numbers beyond the coordinate limit (``MAX_COORD_M``; ids and counts too: none of a
    real world model comes near it), by place."""
    out: list[tuple[str, str]] = []
    stack = [(value, where)]
    while stack:
        v, at = stack.pop()
        if isinstance(v, dict):
            stack += [(x, f"{at}.{k}") for k, x in v.items()]
        elif isinstance(v, list):
            stack += [(x, f"{at}.{i}") for i, x in enumerate(v)]
        elif isinstance(v, int | float) and not isinstance(v, bool):
            why = coordinate_problem(float(v))
            if why is not None:
                out.append((at, why))
    return sorted(out)


def check_world_model(model: WorldModel, file: str = "") -> list[Problem]:
    """Consistency beyond the field types: ids unique, references resolve, a tree of rooms."""
    problems: list[Problem] = []
    room_ids = [r.id for r in model.rooms]
    door_ids = [d.id for d in model.doors]
    if len(set(room_ids)) != len(room_ids):
        problems.append(Problem(file, None, "world_model.rooms", "room ids are not unique"))
    if len(set(door_ids)) != len(door_ids):
        problems.append(Problem(file, None, "world_model.doors", "door ids are not unique"))
    rooms, doors = set(room_ids), set(door_ids)
    if model.current_room not in rooms:
        problems.append(
            Problem(file, None, "world_model.current_room", f"no room {model.current_room}")
        )
    for i, r in enumerate(model.rooms):
        where = f"world_model.rooms.{i}"
        for door_id in r.doors:
            if door_id not in doors:
                problems.append(Problem(file, None, f"{where}.doors", f"no door {door_id}"))
        if r.parent is not None and r.parent not in rooms:
            problems.append(Problem(file, None, f"{where}.parent", f"no room {r.parent}"))
        if r.entrance is not None and r.entrance not in doors:
            problems.append(Problem(file, None, f"{where}.entrance", f"no door {r.entrance}"))
        if (r.parent is None) != (r.kind == "hallway"):
            problems.append(
                Problem(file, None, where, "the hallway, and only it, has no parent room")
            )
    parents = {r.id: r.parent for r in model.rooms}
    for i, r in enumerate(model.rooms):  # the rooms form a tree: every chain ends in the hallway
        seen, at = {r.id}, r.parent
        while at is not None and at in parents:
            if at in seen:
                problems.append(
                    Problem(
                        file,
                        None,
                        f"world_model.rooms.{i}.parent",
                        f"room {r.id}'s parents form a cycle (through room {at}): rooms form a "
                        "tree under the hallway",
                    )
                )
                break
            seen.add(at)
            at = parents[at]
    for i, d in enumerate(model.doors):
        for r_id in d.rooms:
            if r_id not in rooms:
                problems.append(
                    Problem(file, None, f"world_model.doors.{i}.rooms", f"no room {r_id}")
                )
    return problems
