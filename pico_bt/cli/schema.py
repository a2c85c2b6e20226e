"""``pico-bt schema trees|maps -o FILE``: the JSON Schema editors use to check tree and map files.

Put ``# yaml-language-server: $schema=PATH`` on a file's first line (PATH relative to the
file) and an editor with the YAML language server completes type names and parameters and
underlines mistakes. The bundled trees and maps carry that line; their schemas ship beside
them (``trees/tree.schema.json``, ``maps/map.schema.json``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_OK,
    bad_input,
    behaviour_registry,
    mission_registry,
    output_problems,
)
from pico_bt.core.files import atomic_write_text
from pico_bt.core.problems import InputError, Problem

KINDS = ("trees", "maps")


def schema_for(kind: str) -> dict[str, Any]:
    """The schema of ``kind`` ("trees" or "maps") for the installed behaviours and missions."""
    missions = mission_registry().names()
    if kind == "trees":
        from pico_bt.trees.schema import tree_schema

        return tree_schema(behaviour_registry(), missions)
    from pico_bt.worlds.schema import map_schema

    return map_schema(missions)


def schema_text(kind: str) -> str:
    return json.dumps(schema_for(kind), indent=2, sort_keys=False) + "\n"


def cmd_schema(args: argparse.Namespace) -> int:
    out = Path(args.output)
    problems = output_problems(out, "-o", ".json")
    if problems:
        return bad_input(InputError(problems))
    try:
        atomic_write_text(out, schema_text(args.kind))
    except OSError as exc:
        return bad_input(InputError([Problem(str(out), None, "", f"cannot write: {exc}")]))
    print(f"wrote {out}")
    return EXIT_OK


def add_parser(sub: Any) -> None:
    schema = sub.add_parser("schema", help="write the JSON Schema of tree or map files")
    schema.add_argument("kind", choices=KINDS, help="trees | maps")
    schema.add_argument("-o", "--output", required=True, help="JSON file to write")
    schema.set_defaults(func=cmd_schema)
