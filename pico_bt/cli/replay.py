"""``pico-bt replay RUN_LOG``: step through a run, print a tick, write the viewer, or
replay the logged inputs through the tree (``--check``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_FAILED,
    EXIT_OK,
    bad_input,
    behaviour_registry,
    mission_registry,
    read_log,
)
from pico_bt.core.problems import InputError


def cmd_replay(args: argparse.Namespace) -> int:
    """Step through a run log, print one tick, write the HTML viewer, or replay the inputs."""

    try:
        log = read_log(args.log, "reading")
    except InputError as exc:
        return bad_input(exc)
    did = False
    if args.html:
        from pico_bt.review.html_viewer import write_html

        stats = write_html(log, Path(args.html))
        print(f"wrote {args.html} ({stats.html_bytes / 1e6:.1f} MB, {stats.ticks} ticks)")
        did = True
    if args.check:
        from pico_bt.review.replay import replay_inputs

        try:
            report = replay_inputs(
                log,
                behaviour_registry(),
                missions=mission_registry(),
                tree=Path(args.tree) if args.tree else None,
                feedback=args.feedback,
            )
        except InputError as exc:
            return bad_input(exc)
        for warning in report.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        print(report.summary())
        if not report.identical:
            return EXIT_FAILED
        did = True
    if args.tick is not None:
        from pico_bt.review.replay import record_at
        from pico_bt.review.stepper import Stepper

        try:
            pos, _ = record_at(log, args.tick)
        except InputError as exc:
            return bad_input(exc)
        Stepper(log, sys.stdout).show(pos)
        return EXIT_OK
    if did:
        return EXIT_OK
    from pico_bt.review.stepper import PROMPT, Stepper

    stepper = Stepper(log, sys.stdout)
    if sys.stdin.isatty():

        def lines() -> Any:
            while True:
                try:
                    yield input(PROMPT)
                except EOFError:
                    return

        print("h for help, q to quit", file=sys.stderr)
        stepper.run(lines())
    else:
        stepper.run(sys.stdin)
    return EXIT_OK


def add_parser(sub: Any) -> None:
    replay = sub.add_parser(
        "replay", help="step through a run log; --tick N prints one tick, --html writes a viewer"
    )
    replay.add_argument("log", help="the run log (OUT/run.pblog of `pico-bt run`)")
    replay.add_argument(
        "--tick", type=int, default=None, help="print tick N and exit (-1: the last)"
    )
    replay.add_argument("--html", help="write the single-file HTML viewer to this file")
    replay.add_argument(
        "--check",
        action="store_true",
        help="replay the logged inputs through the tree and report the first diverging tick",
    )
    replay.add_argument(
        "--tree", help="with --check: replay this tree file instead of the logged one"
    )
    replay.add_argument(
        "--feedback", action="store_true", help="with --check: compare feedback messages too"
    )
    replay.set_defaults(func=cmd_replay)
