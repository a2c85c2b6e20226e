"""``pico-bt map generate | show | export``: random maps that follow a mission's rules; map
pictures; any map as a ROS map_server map (``--ros DIR``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_OK,
    bad_input,
    mission_registry,
    number_in,
    output_problems,
)
from pico_bt.core.files import atomic_path
from pico_bt.core.problems import InputError, Problem, closest_name
from pico_bt.worlds.ros_maps import EXPORT_RESOLUTION, MAX_RESOLUTION
from pico_bt.worlds.rotation import Rotation, parse_rotation, resolve_rotation


def cmd_map_generate(args: argparse.Namespace) -> int:
    from pico_bt.missions.generated import generate_map, generating_missions, summarize
    from pico_bt.worlds.generation import MapGenerationError, write_map

    missions = mission_registry()
    names = generating_missions(missions)
    out = Path(args.output)
    problems: list[Problem] = []
    if args.mission not in names:
        problems.append(
            Problem(
                "--mission",
                None,
                "",
                f"unknown mission '{args.mission}'; valid: {' | '.join(names)}",
                closest_name(args.mission, names),
            )
        )
    else:
        styles = missions.get(args.mission).map_styles
        if args.style not in styles:
            problems.append(
                Problem(
                    "--style",
                    None,
                    "",
                    f"mission '{args.mission}' has no map style '{args.style}'; valid: "
                    + " | ".join(styles),
                    closest_name(args.style, styles),
                )
            )
    if args.seed < 0:
        problems.append(Problem("--seed", None, "", f"must be >= 0, not {args.seed}"))
    problems += output_problems(out, "-o")
    if problems:
        return bad_input(InputError(problems))
    try:
        doc = generate_map(args.mission, args.seed, args.style, missions, rotate=args.rotate)
    except MapGenerationError as exc:
        if args.rotate is None:
            raise  # a generator bug, not bad input
        # the mission's rules refuse the map at this angle (e.g. an exit narrowed below them)
        return bad_input(
            InputError([Problem("--rotate", None, "", f"{exc}; try another angle or seed")])
        )
    try:
        write_map(doc, out)
    except InputError as exc:
        return bad_input(exc)
    except OSError as exc:
        return bad_input(InputError([Problem(str(out), None, "", f"cannot write: {exc}")]))
    summary = summarize(doc, missions)
    if args.rotate is not None and "rotated" not in summary:
        summary += f"; rotated {resolve_rotation(args.rotate, args.seed):.1f} deg"
    print(f"wrote {out}: {summary}")
    return EXIT_OK


def cmd_map_show(args: argparse.Namespace) -> int:
    from pico_bt.worlds.maps import load_map
    from pico_bt.worlds.pictures import draw_map

    src = Path(args.map)
    out = Path(args.output) if args.output else Path(src.with_suffix(".png").name)
    problems: list[Problem] = []
    try:
        world = load_map(src, missions=mission_registry().names())
    except InputError as exc:
        problems += exc.problems
    problems += output_problems(out, "-o", ".png")
    if problems:
        return bad_input(InputError(problems))
    try:
        with atomic_path(out, suffix=".png") as tmp:
            title = f"{src.name}: {world.name} ({world.mission or 'no mission named'})"
            draw_map(world, tmp, title=title)
    except OSError as exc:
        return bad_input(InputError([Problem(str(out), None, "", f"cannot write: {exc}")]))
    print(f"wrote {out}")
    return EXIT_OK


def cmd_map_export(args: argparse.Namespace) -> int:
    """Write a map in ROS map_server format (YAML + PGM), plus a pico-bt sidecar."""
    from pico_bt.worlds.maps import load_map
    from pico_bt.worlds.ros_maps import write_ros_map

    src = Path(args.map)
    folder = Path(args.ros)
    problems: list[Problem] = []
    try:
        world = load_map(src, missions=mission_registry().names())
    except InputError as exc:
        problems += exc.problems
    if folder.exists() and not folder.is_dir():
        problems.append(Problem(str(folder), None, "", "is a file; --ros names a folder"))
    if problems:
        return bad_input(InputError(problems))
    try:
        written = write_ros_map(world, folder, args.resolution)
    except OSError as exc:
        return bad_input(InputError([Problem(str(folder), None, "", f"cannot write: {exc}")]))
    print("wrote " + ", ".join(str(p) for p in written))
    return EXIT_OK


def _rotation(text: str) -> Rotation:
    """An argparse ``type=``: ``DEG`` or ``random`` (``pico_bt.worlds.rotation``)."""
    try:
        return parse_rotation(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


_rotation.__name__ = "rotation"  # argparse names the type in its messages


def add_parser(sub: Any) -> None:
    maps = sub.add_parser("map", help="generate and draw maps")
    map_sub = maps.add_subparsers(dest="map_command", required=True)
    gen = map_sub.add_parser("generate", help="write a random map that follows a mission's rules")
    gen.add_argument(
        "--mission",
        required=True,
        help="a mission that generates maps (an installed mission's name)",
    )
    gen.add_argument("--style", default="default", help="the mission's map style (default)")
    gen.add_argument("--seed", type=int, default=0, help="random seed; a seed repeats a map")
    gen.add_argument(
        "--rotate",
        type=_rotation,
        default=None,
        metavar="DEG|random",
        help="turn the map about the world origin by DEG degrees counter-clockwise, or by an "
        "angle in [0, 360) drawn from the seed ('random'); checked again by the mission's rules",
    )
    gen.add_argument(
        "-o", "--output", required=True, help="map file to write (YAML; JSON when it ends in .json)"
    )
    gen.set_defaults(func=cmd_map_generate)
    show = map_sub.add_parser("show", help="draw a map as PNG")
    show.add_argument("map", help="map file")
    show.add_argument("-o", "--output", help="PNG file to write (default: MAP.png here)")
    show.set_defaults(func=cmd_map_show)
    export = map_sub.add_parser(
        "export", help="write a map as a ROS map_server map (YAML + PGM) for Stage, Gazebo, Nav2"
    )
    export.add_argument("map", help="map file (any format pico-bt reads)")
    export.add_argument("--ros", required=True, help="folder to write NAME.yaml and NAME.pgm to")
    export.add_argument(
        "--resolution",
        type=number_in(0.005, MAX_RESOLUTION, "m/px"),
        default=EXPORT_RESOLUTION,
        help=f"metres per pixel (default {EXPORT_RESOLUTION})",
    )
    export.set_defaults(func=cmd_map_export)
