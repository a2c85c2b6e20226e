"""``pico-bt render TREE``: the tree as SVG, optionally coloured by one tick of a run log."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_OK,
    bad_input,
    behaviour_registry,
    mission_registry,
    output_problems,
)
from pico_bt.core.problems import InputError, Problem

DOT = "dot"  # Graphviz's layout program, which the graphviz package runs


def dot_missing() -> Problem | None:
    """Why ``render`` cannot draw here: Graphviz's ``dot`` is not on the PATH (or None)."""
    import shutil

    if shutil.which(DOT) is not None:
        return None
    return Problem(
        DOT,
        None,
        "",
        "Graphviz's 'dot' program is not installed (or not on PATH): render needs it; install "
        "the OS package 'graphviz' (apt-get install graphviz, brew install graphviz)",
    )


def cmd_render(args: argparse.Namespace) -> int:
    from pico_bt.cli.run import resolve_tree
    from pico_bt.review.replay import statuses_at_tick
    from pico_bt.trees.loader import load_tree
    from pico_bt.trees.render import render_tree

    missions = mission_registry()
    try:
        tree_path = resolve_tree(args.tree, missions)
        loaded = load_tree(tree_path, behaviour_registry(), missions=missions.names())
    except InputError as exc:
        return bad_input(exc)
    out = Path(args.output) if args.output else Path(tree_path.with_suffix(".svg").name)
    problems = output_problems(out, "-o")
    missing = dot_missing()
    if missing is not None:
        problems.append(missing)
    if problems:
        return bad_input(InputError(problems))
    statuses = ticked = None
    title = f"{tree_path}: {loaded.description}"
    if args.log is not None:
        try:
            statuses, ticked = statuses_at_tick(Path(args.log), args.tick, loaded)
        except InputError as exc:
            return bad_input(exc)
        title += f" (tick {args.tick} of {args.log})"
    import graphviz

    try:
        render_tree(loaded.root, out, statuses=statuses, ticked=ticked, title=title)
    except graphviz.ExecutableNotFound:
        return bad_input(InputError([dot_missing() or Problem(DOT, None, "", "not found")]))
    print(f"wrote {out}")
    return EXIT_OK


def add_parser(sub: Any) -> None:
    render = sub.add_parser("render", help="draw a tree as SVG")
    render.add_argument("tree", help="a tree file or a bundled tree's name")
    render.add_argument("-o", "--output", help="SVG file to write (default: TREE.svg here)")
    render.add_argument("--log", help="run log: colour the tree by status at --tick")
    render.add_argument("--tick", type=int, default=0)
    render.set_defaults(func=cmd_render)
