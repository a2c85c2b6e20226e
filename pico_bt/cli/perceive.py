"""``pico-bt perceive RECORDING``: the perception pipeline (and, with odometry, the
localisation) on every scan of a ROS 1 bag, a rosbag2 recording or a CARMEN log; one JSON
line a scan, a picture and a summary in ``--out``."""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Any

from pico_bt.cli.common import EXIT_OK, bad_input
from pico_bt.core.problems import InputError, Problem


def _default_out(recording: Path) -> Path:
    name = recording.name.split(".")[0] or "recording"
    return Path("runs") / f"perceive-{name}"


def _out_problem(out: Path) -> str | None:
    """Why ``out`` cannot be the output folder (checked before any work), or None."""
    if out.exists() and not out.is_dir():
        return "is a file; give a folder"
    folder = out if out.is_dir() else out.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent  # the nearest existing folder: the rest is created
    if not folder.is_dir():
        return f"cannot write: '{folder}' is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"cannot write: permission denied in '{folder}'"
    return None


def cmd_perceive(args: argparse.Namespace) -> int:
    from pico_bt.recordings import open_recording
    from pico_bt.recordings.perceive import perceive_recording

    out = Path(args.out) if args.out else _default_out(Path(args.recording))
    problem = _out_problem(out)
    if problem is not None:
        return bad_input(InputError([Problem(str(out), None, "--out", problem)]))
    try:
        rec = open_recording(args.recording, args.topic, args.odom_topic)
    except InputError as exc:
        return bad_input(exc)
    t0 = time.perf_counter()
    summary = perceive_recording(rec, out)
    dt = time.perf_counter() - t0
    beams = "/".join(str(b) for b in sorted(summary.beams or ()))
    line = (
        f"{summary.scans} scans ({beams} beams) of {rec.laser_topic} in {dt:.1f} s: "
        f"{summary.lines} lines, {summary.corners} corners, {summary.doors} doors"
    )
    if rec.has_odometry:
        line += f"; localised with {rec.odometry_topic} ({summary.rejected} matches rejected)"
    else:
        line += "; no odometry: not localised"
    if summary.localised_error_m is not None:
        line += (
            f"; median error {summary.localised_error_m:.2f} m vs raw odometry "
            f"{summary.odometry_error_m:.2f} m"
        )
    print(f"{line} -> {out}")
    return EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "perceive",
        help="lines, corners, doors, furthest point and localisation on every scan of a recording",
    )
    p.add_argument(
        "recording",
        help="a ROS 1 bag (.bag), a rosbag2 folder or file (.db3, .mcap) or a CARMEN log (.log[.gz])",
    )
    p.add_argument("--topic", help="the sensor_msgs/LaserScan topic (default: the only one)")
    p.add_argument("--odom-topic", help="the nav_msgs/Odometry topic (default: the only one)")
    p.add_argument(
        "--out",
        help="output folder: scans.jsonl, recording.png, summary.json "
        "(default runs/perceive-<name>)",
    )
    p.set_defaults(func=cmd_perceive)
