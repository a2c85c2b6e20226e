"""``pico-bt run TREE``: a mission against the simulator, or a robot over rosbridge with
``--robot NAME|FILE --bridge ws://HOST:PORT`` (``specs/cli.md``)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_FAILED,
    EXIT_OK,
    bad_input,
    behaviour_registry,
    make_sim_io,
    mission_registry,
    number_in,
    out_folder,
    seed,
)
from pico_bt.core.limits import MAX_TICK_HZ, MAX_TIME_LIMIT_S, MIN_TICK_HZ
from pico_bt.core.problems import InputError, Problem, closest_name


def default_out_dir(tree: Path, seed: int) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = Path("runs") / f"{tree.stem}-{stamp}-seed{seed}"
    out = base
    k = 1
    while out.exists():
        k += 1
        out = Path(f"{base}-{k}")
    return out


def resolve_tree(name: str, missions: Any) -> Path:
    """A tree file from what the user typed: a path, a bundled tree's name (its file name
    under ``trees/`` without ``.yaml``) or a mission's name (its default tree); ``InputError`` with the closest names otherwise."""
    from pico_bt.core.bundled import bundled_file, bundled_names

    path = Path(name)
    if path.exists() or path.suffix in (".yaml", ".yml", ".json"):
        return path  # the loader refuses a missing file with its own message
    found = bundled_file("trees", name)
    if found is None and name in missions:
        default = missions.get(name).default_tree
        if default:
            found = Path(default) if Path(default).is_file() else bundled_file("trees", default)
    if found is not None:
        return found
    names = bundled_names("trees")
    raise InputError(
        [
            Problem(
                name,
                None,
                "",
                "no such tree file, bundled tree or mission; bundled trees: "
                + ", ".join(n for n in names if "/" not in n),
                closest_name(name, names + missions.names()),
            )
        ]
    )


def cmd_run(args: argparse.Namespace) -> int:
    from pico_bt.session.run import RunOptions, run_mission
    from pico_bt.sim.profiles import PROFILES

    missions = mission_registry()
    problems: list[Problem] = []
    try:
        tree_path = resolve_tree(args.tree, missions)
        robot = robot_profile(args)
    except InputError as exc:
        return bad_input(exc)
    if robot is None and args.profile not in PROFILES:
        problems.append(
            Problem(
                "--profile",
                None,
                "",
                f"unknown profile '{args.profile}'; valid: {', '.join(sorted(PROFILES))}",
                closest_name(args.profile, PROFILES),
            )
        )
    from pico_bt.core.faults import FaultSet

    try:
        faults = FaultSet.parse(args.faults)
    except InputError as exc:
        problems.extend(exc.problems)
        faults = FaultSet()
    if faults and robot is not None:
        problems.append(
            Problem(
                "--faults", None, "", "faults are the simulator's; a robot run cannot take them"
            )
        )
    out = args.out if args.out else default_out_dir(tree_path, args.seed)
    if out.exists() and (out / "summary.json").exists() and not args.force:
        problems.append(
            Problem(
                str(out),
                None,
                "",
                "holds a previous run (summary.json); choose another --out or pass --force",
            )
        )
    if problems:
        return bad_input(InputError(problems))
    options = RunOptions(
        tree=tree_path,
        map=Path(args.map) if args.map else None,
        seed=args.seed,
        profile=args.profile if robot is None else f"robot:{robot.name}",
        out=out,
        inputs={"world_model": Path(args.world_model)} if args.world_model else {},
        log=not args.no_log,
        time_limit_s=args.time_limit,
        tick_hz=args.tick_hz,
        progress=not args.quiet,
        unscored=args.unscored,
        faults=faults,
    )
    opened: list[Any] = []
    make_io = make_sim_io if robot is None else robot_io_factory(args, robot, opened)
    try:
        summary = run_mission(options, behaviour_registry(), make_io, missions)
    except InputError as exc:
        return bad_input(exc)
    finally:
        for io in opened:  # zero velocity, then close: at the end, on an error and on Ctrl-C
            io.close()
    ok = bool(summary["success"])
    word = "SUCCESS" if ok else "FAILED"
    clearance = summary["min_clearance_m"]
    print(
        f"{word}: {summary['result']} (sim {summary['sim_time_s']:.1f} s, wall {summary['wall_time_s']:.2f} s, "
        f"collisions {summary['collisions']}, min clearance "
        f"{'-' if clearance is None else f'{clearance:.3f}'} m) -> {out}"
    )
    return EXIT_OK if ok else EXIT_FAILED


def robot_profile(args: argparse.Namespace) -> Any:
    """The robot profile of ``--robot`` (None: the simulator); both or neither of
    ``--robot`` and ``--bridge``."""
    if args.robot is None and args.bridge is None:
        return None
    if args.robot is None or args.bridge is None:
        given, missing = (
            ("--robot", "--bridge ws://HOST:9090")
            if args.bridge is None
            else ("--bridge", "--robot NAME|FILE")
        )
        raise InputError([Problem(given, None, "", f"a robot run needs {missing} too")])
    from pico_bt.robots.bridge import parse_bridge_url
    from pico_bt.robots.profiles import load_profile

    parse_bridge_url(args.bridge)  # refused before anything else happens
    return load_profile(args.robot)


def robot_io_factory(args: argparse.Namespace, robot: Any, opened: list[Any]) -> Any:
    """An IO factory that connects to the robot (the map, profile and seed are the
    simulator's business); what it opens goes into ``opened`` for the caller to close."""
    from pico_bt.robots.bridge import BridgeIO

    def make_io(world: Any, profile: str, seed: int) -> Any:
        io = BridgeIO.open(args.bridge, robot, ready_timeout_s=args.ready_timeout)
        opened.append(io)
        return io

    return make_io


def add_parser(sub: Any) -> None:
    run = sub.add_parser("run", help="run a mission tree against the simulator or a robot")
    run.add_argument(
        "tree", help="the mission tree: a YAML file, a bundled tree's name or a mission's name"
    )
    run.add_argument("--map", help="map file (default: the map the tree names)")
    run.add_argument(
        "--seed", type=seed, default=0, help="random seed (>= 0); a seed repeats a run exactly"
    )
    run.add_argument(
        "--out", type=out_folder, help="output folder (default: a new folder under runs/)"
    )
    run.add_argument(
        "--profile",
        default="realistic",
        help="simulator profile: emc2018 | realistic | hokuyo (the real PICO laser)",
    )
    run.add_argument(
        "--world-model", help="saved world model JSON, for missions that read one (phase 2)"
    )
    run.add_argument(
        "--faults",
        help="faults to put the run through, composed with commas, e.g. "
        "laser_outage:2s,wheel_slip (pico-bt sweep --help lists them)",
    )
    run.add_argument("--no-log", action="store_true", help="do not write the per-tick run log")
    run.add_argument(
        "--time-limit",
        type=number_in(0.0, MAX_TIME_LIMIT_S, "s", low_open=True),
        default=None,
        help=f"override the tree's time limit, s (0 < s <= {MAX_TIME_LIMIT_S:g})",
    )
    run.add_argument(
        "--tick-hz",
        type=number_in(MIN_TICK_HZ, MAX_TICK_HZ, "Hz"),
        default=None,
        help=f"override the tree's tick rate, Hz ({MIN_TICK_HZ:g}..{MAX_TICK_HZ:g})",
    )
    run.add_argument(
        "--unscored",
        action="store_true",
        help="run on a map its mission cannot score (no finish line, no annotations)",
    )
    run.add_argument(
        "--robot",
        help="run on a robot: a bundled robot profile (pico, hero, rosbot) or a profile file",
    )
    run.add_argument("--bridge", help="with --robot: the robot's rosbridge, ws://HOST:9090")
    run.add_argument(
        "--ready-timeout",
        type=float,
        default=None,
        help="with --robot: wait this long for a fresh scan and odometry, s (default: the profile's)",
    )
    run.add_argument("--quiet", action="store_true", help="no progress line")
    run.add_argument("--force", action="store_true", help="overwrite a previous run in --out")
    run.set_defaults(func=cmd_run)
