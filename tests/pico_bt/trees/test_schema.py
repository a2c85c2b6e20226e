"""The JSON Schema of tree files: generated from the registry, shipped up to date, and in
agreement with the loader on the bundled trees and on the common mistakes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

from pico_bt.behaviours import default_registry
from pico_bt.cli import main
from pico_bt.missions import default_missions
from pico_bt.trees.loader import validate_tree
from pico_bt.trees.schema import tree_schema
from tests.paths import PROJECT

SHIPPED = PROJECT / "trees" / "tree.schema.json"
BUNDLED = sorted((PROJECT / "trees").rglob("*.yaml"))


@pytest.fixture(scope="module")
def schema() -> dict[str, Any]:
    return tree_schema(default_registry(), default_missions().names())


@pytest.fixture(scope="module")
def validator(schema: dict[str, Any]) -> jsonschema.Draft202012Validator:
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def errors(validator: jsonschema.Draft202012Validator, doc: Any) -> list[str]:
    return [e.message for e in validator.iter_errors(doc)]


def test_the_shipped_schema_is_the_generated_one(schema: dict[str, Any]) -> None:
    shipped = json.loads(SHIPPED.read_text(encoding="utf-8"))
    assert shipped == schema, "regenerate it: pico-bt schema trees -o trees/tree.schema.json"


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: str(p.relative_to(PROJECT)))
def test_every_bundled_tree_validates_and_names_the_schema(
    path: Path, validator: jsonschema.Draft202012Validator
) -> None:
    assert errors(validator, yaml.safe_load(path.read_text(encoding="utf-8"))) == []
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# yaml-language-server: $schema=")
    assert (path.parent / first.split("=", 1)[1]).resolve() == SHIPPED.resolve()


def test_every_registered_type_is_in_the_schema(schema: dict[str, Any]) -> None:
    registry = default_registry()
    named = set(schema["$defs"]["node"]["properties"]["type"]["enum"])
    assert named == {t.name for t in registry} - {registry.safety_decorator}
    drive = schema["$defs"]["type.Sequence"]["properties"]["memory"]
    assert drive["default"] is True and "resume" in drive["description"]


GOOD = {"description": "Stop.", "root": {"type": "Sequence", "children": [{"type": "Stop"}]}}
MISTAKES: dict[str, tuple[dict[str, Any], str]] = {
    "unknown type": (
        {"description": "x", "root": {"type": "Sequense", "children": [{"type": "Stop"}]}},
        "is not one of",
    ),
    "unknown parameter": (
        {"description": "x", "root": {"type": "Sequence", "memroy": True, "children": []}},
        "'memroy' was unexpected",
    ),
    "missing description": ({"root": {"type": "Stop"}}, "'description' is a required property"),
    "blank description": ({"description": "  ", "root": {"type": "Stop"}}, "does not match"),
    "wrong type": (
        {
            "description": "x",
            "root": {"type": "Sequence", "memory": "yes", "children": [{"type": "Stop"}]},
        },
        "is not of type 'boolean'",
    ),
    "unknown header key": ({**GOOD, "tick_rate": 10}, "'tick_rate' was unexpected"),
    "unknown mission": ({**GOOD, "mission": "hospitl"}, "is not one of"),
    "a composite without children": (
        {"description": "x", "root": {"type": "Sequence"}},
        "'children' is a required property",
    ),
    "a leaf with children": (
        {"description": "x", "root": {"type": "Stop", "children": [{"type": "Stop"}]}},
        "'children' was unexpected",
    ),
    "a parameter out of range": (
        {
            "description": "x",
            "root": {"type": "Retry", "num_failures": 0, "child": {"type": "Stop"}},
        },
        "less than the minimum",
    ),
}


def test_the_schema_accepts_a_good_tree(validator: jsonschema.Draft202012Validator) -> None:
    assert errors(validator, GOOD) == []


@pytest.mark.parametrize("case", sorted(MISTAKES))
def test_the_schema_refuses_what_the_loader_refuses(
    case: str, validator: jsonschema.Draft202012Validator, tmp_path: Path
) -> None:
    doc, message = MISTAKES[case]
    found = errors(validator, doc)
    assert any(message in e for e in found), found
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert validate_tree(path, default_registry(), missions=default_missions().names())


def test_cli_writes_the_schema(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "tree.schema.json"
    assert main(["schema", "trees", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["title"] == "pico-bt tree file"
    assert main(["schema", "trees", "-o", str(tmp_path / "tree.txt")]) == 2
    assert "must end in .json" in capsys.readouterr().err
