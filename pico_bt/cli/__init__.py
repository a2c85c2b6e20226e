"""The ``pico-bt`` command line (``specs/cli.md``): one module per command.

Exit codes: 0 the mission succeeded (or the command did its job); 1 the mission ran and
failed; 2 bad input (tree, map, world model, options), with a message naming the file
and the place, and nothing overwritten.

This package is the composition root, the top of the house: the one place that picks the
behaviours, the missions and the IO (the simulator or a robot). It may import everything; nothing
imports it. A new command is a module with ``add_parser(subparsers)`` listed in ``COMMANDS``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib import import_module

from pico_bt.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_OK", "build_parser", "main"]

# one module per command, in the order ``pico-bt --help`` lists them
COMMANDS = (
    "run",
    "render",
    "replay",
    "validate",
    "maps",
    "schema",
    "sim",
    "perceive",
    "export",
    "sweep",
)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pico-bt")
    except PackageNotFoundError:  # a checkout that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pico-bt", description="Behaviour-tree mission executive for PICO."
    )
    parser.add_argument("--version", action="version", version=f"pico-bt {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        import_module(f"pico_bt.cli.{name}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
