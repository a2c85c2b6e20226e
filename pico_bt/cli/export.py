"""``pico-bt export RUN_LOG (--mcap FILE | --rosbag2 DIR)``: a run for Foxglove and ROS tools."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from pico_bt.cli.common import EXIT_OK, bad_input, output_problems, read_log
from pico_bt.core.problems import InputError, Problem


def cmd_export(args: argparse.Namespace) -> int:
    from pico_bt.export import run_series, write_mcap, write_rosbag2

    problems: list[Problem] = []
    if args.mcap:
        problems += output_problems(Path(args.mcap), "--mcap", ".mcap")
    if args.rosbag2:
        folder = Path(args.rosbag2)
        if folder.exists():
            problems.append(
                Problem(str(folder), None, "--rosbag2", "exists; rosbag2 needs a new folder")
            )
        elif not folder.parent.is_dir():
            problems.append(
                Problem(str(folder), None, "--rosbag2", f"folder '{folder.parent}' does not exist")
            )
    if problems:
        return bad_input(InputError(problems))
    try:
        log = read_log(args.log, "exporting")
    except InputError as exc:
        return bad_input(exc)
    series = run_series(log)
    log_bytes = Path(args.log).stat().st_size
    if args.mcap:
        t0 = time.perf_counter()
        objects = log.header.raw.get("object_segments") or []
        stats = write_mcap(series, Path(args.mcap), objects=objects)
        print(
            f"wrote {args.mcap}: {sum(stats.messages.values())} messages on "
            f"{len(stats.messages)} topics, {stats.bytes / 1e6:.1f} MB "
            f"({stats.bytes / log_bytes:.2f}x the run log) in {time.perf_counter() - t0:.1f} s"
        )
    if args.rosbag2:
        t0 = time.perf_counter()
        bag = write_rosbag2(series, Path(args.rosbag2), storage=args.storage)
        print(
            f"wrote {args.rosbag2} ({args.storage}): {sum(bag.messages.values())} messages on "
            f"{len(bag.messages)} topics, {bag.bytes / 1e6:.1f} MB in {time.perf_counter() - t0:.1f} s"
        )
    return EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "export", help="write a run as MCAP (Foxglove schemas) or as a rosbag2 (ROS 2 messages)"
    )
    p.add_argument("log", help="the run log (OUT/run.pblog of `pico-bt run`)")
    out = p.add_argument_group("outputs (at least one)")
    out.add_argument("--mcap", help="write this .mcap file (Foxglove's message schemas, JSON)")
    out.add_argument("--rosbag2", help="write a rosbag2 recording in this new folder")
    p.add_argument(
        "--storage",
        choices=("sqlite3", "mcap"),
        default="sqlite3",
        help="with --rosbag2: the storage plugin (default sqlite3)",
    )
    p.set_defaults(func=cmd_export)

    def check(args: argparse.Namespace) -> int:
        if not args.mcap and not args.rosbag2:
            p.error("give --mcap FILE or --rosbag2 DIR (or both)")
        return cmd_export(args)

    p.set_defaults(func=check)
