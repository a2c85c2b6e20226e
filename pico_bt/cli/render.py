"""``pico-bt render TREE``: the tree as SVG, optionally coloured by one tick of a run log."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pico_bt.cli.common import EXIT_OK, bad_input, behaviour_registry, mission_registry
from pico_bt.core.problems import InputError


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
    statuses = ticked = None
    title = f"{tree_path}: {loaded.description}"
    if args.log is not None:
        try:
            statuses, ticked = statuses_at_tick(Path(args.log), args.tick, loaded)
        except InputError as exc:
            return bad_input(exc)
        title += f" (tick {args.tick} of {args.log})"
    render_tree(loaded.root, out, statuses=statuses, ticked=ticked, title=title)
    print(f"wrote {out}")
    return EXIT_OK


def add_parser(sub: Any) -> None:
    render = sub.add_parser("render", help="draw a tree as SVG")
    render.add_argument("tree", help="a tree file or a bundled tree's name")
    render.add_argument("-o", "--output", help="SVG file to write (default: TREE.svg here)")
    render.add_argument("--log", help="run log: colour the tree by status at --tick")
    render.add_argument("--tick", type=int, default=0)
    render.set_defaults(func=cmd_render)
