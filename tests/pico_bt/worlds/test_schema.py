"""The JSON Schema of map files: shipped up to date, valid for every bundled map, and
refusing what the map loader refuses."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

from pico_bt.missions import default_missions
from pico_bt.worlds.schema import map_schema
from tests.paths import PROJECT

SHIPPED = PROJECT / "maps" / "map.schema.json"
BUNDLED = sorted((PROJECT / "maps").rglob("*.yaml"))


@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft202012Validator:
    schema = map_schema(default_missions().names())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def errors(validator: jsonschema.Draft202012Validator, doc: Any) -> list[str]:
    return [e.message for e in validator.iter_errors(doc)]


def test_the_shipped_schema_is_the_generated_one() -> None:
    shipped = json.loads(SHIPPED.read_text(encoding="utf-8"))
    assert shipped == map_schema(default_missions().names()), (
        "regenerate it: pico-bt schema maps -o maps/map.schema.json"
    )


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.name)
def test_every_bundled_map_validates_and_names_the_schema(
    path: Path, validator: jsonschema.Draft202012Validator
) -> None:
    assert errors(validator, yaml.safe_load(path.read_text(encoding="utf-8"))) == []
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert (path.parent / first.split("$schema=", 1)[1]).resolve() == SHIPPED.resolve()


def _escape() -> dict[str, Any]:
    return copy.deepcopy(yaml.safe_load((PROJECT / "maps" / "escape_room.yaml").read_text()))


def test_the_schema_tells_the_forms_apart(validator: jsonschema.Draft202012Validator) -> None:
    raster = {"name": "r", "description": "d", "mission": "escape_room", "image": "r.png"}
    assert errors(validator, raster) == []
    no_name = {k: v for k, v in raster.items() if k != "name"}
    assert "'name' is a required property" in errors(validator, no_name)
    bare = {"points": [{"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 0.0}], "walls": [[0, 1]]}
    assert errors(validator, bare) == []
    sidecar = {"name": "h", "description": "d", "mission": "hospital", "emc_json": "h.json"}
    assert errors(validator, sidecar) == []
    both = {**sidecar, "image": "h.png"}  # image wins, as in the loader: a raster sidecar
    assert any("'emc_json' was unexpected" in e for e in errors(validator, both))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(wals=[]), "'wals' was unexpected"),
        (lambda d: d.pop("description"), "'description' is a required property"),
        (lambda d: d.update(mission="escape"), "is not one of"),
        (lambda d: d["start"].update(x="a"), "is not of type 'number'"),
        (lambda d: d.pop("walls"), "'walls' is a required property"),
        (lambda d: d["walls"].append([[0.0, 0.0]]), "is too short"),
    ],
    ids=[
        "unknown key",
        "no description",
        "unknown mission",
        "wrong type",
        "no walls",
        "short wall",
    ],
)
def test_the_schema_refuses_common_mistakes(
    change: Any, message: str, validator: jsonschema.Draft202012Validator
) -> None:
    doc = _escape()
    change(doc)
    found = errors(validator, doc)
    assert any(message in e for e in found), found
