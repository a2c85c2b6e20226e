"""``pico-bt validate PATH...``: every tree and map, all problems at once."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pico_bt.cli.common import EXIT_BAD_INPUT, EXIT_OK, behaviour_registry, mission_registry
from pico_bt.core.problems import InputError, Problem

SCHEMA_SUFFIX = ".schema.json"  # the editors' schemas beside the bundled files (pico-bt schema)


def validate_file(
    path: Path, registry: Any, missions: list[str], *, unscored: bool = False
) -> list[Problem]:
    """Every problem of one tree or map file (a file with ``root:`` is a tree).

    A map is also checked the way ``run`` checks it: its mission must be able to score it
    (``Mission.check_map``), unless ``unscored``; so ``validate`` never says ok to a map that
    ``run`` would refuse."""
    from pico_bt.core.yaml_source import load_yaml
    from pico_bt.trees.loader import validate_tree
    from pico_bt.worlds.maps import load_map

    try:
        data, _ = load_yaml(path)
    except InputError as exc:
        return exc.problems
    if isinstance(data, dict) and "root" in data:
        return list(validate_tree(path, registry, missions=missions))
    try:
        world = load_map(path, missions=missions)
    except InputError as exc:
        return exc.problems
    if unscored or world.mission is None:
        return []
    mission = mission_registry().get(world.mission)
    return [
        Problem(
            str(path),
            None,
            "annotations",
            f"mission '{mission.name}' cannot score this map: {why} (pico-bt run refuses it "
            "without --unscored)",
        )
        for why in mission.check_map(world)
    ]


def cmd_validate(args: argparse.Namespace) -> int:
    registry = behaviour_registry()
    missions = mission_registry().names()
    files: list[Path] = []
    problems: list[Problem] = []
    for raw in args.paths:
        p = Path(raw)
        if p.is_dir():
            files.extend(
                sorted(
                    q
                    for q in p.rglob("*")
                    if q.suffix in (".yaml", ".yml", ".json") and not q.name.endswith(SCHEMA_SUFFIX)
                )
            )
        elif p.exists():
            files.append(p)
        else:
            problems.append(Problem(str(p), None, "", "no such file or directory"))
    for f in files:
        found = validate_file(f, registry, missions, unscored=args.unscored)
        problems.extend(found)
        if not found:
            print(f"ok  {f}")
    if problems:
        for problem in problems:
            print(f"error: {problem}", file=sys.stderr)
        print(f"{len(problems)} problem(s) in {len(files)} file(s)", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"{len(files)} file(s) valid")
    return EXIT_OK


def add_parser(sub: Any) -> None:
    validate = sub.add_parser("validate", help="check trees and maps; all errors at once")
    validate.add_argument("paths", nargs="+", help="files or folders")
    validate.add_argument(
        "--unscored",
        action="store_true",
        help="accept maps their mission cannot score (as run --unscored does)",
    )
    validate.set_defaults(func=cmd_validate)
