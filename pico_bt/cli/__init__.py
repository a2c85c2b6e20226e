"""The ``pico-bt`` command line (``specs/cli.md``).

Exit codes: 0 the mission succeeded (or the command did its job); 1 the mission ran and
failed; 2 bad input (tree, map, world model, options), with a message naming the file
and the place, and nothing overwritten.

This module is the composition root: it is the one place in ``pico_bt`` that picks the
behaviours (``behaviours.default_registry``) and the IO (the simulator).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pico_bt.core.problems import InputError, Problem

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


def _registry() -> Any:
    from pico_bt.behaviours import default_registry

    return default_registry()


def _print_problems(exc: InputError) -> None:
    for p in exc.problems:
        print(f"error: {p}", file=sys.stderr)
    n = len(exc.problems)
    print(f"{n} problem{'s' if n != 1 else ''} found; nothing was written.", file=sys.stderr)


def _make_sim_io(world: Any, profile: str, seed: int) -> Any:
    from pico_bt.sim.simio import SimIO

    return SimIO(world, profile=profile, seed=seed)


# --- run ---------------------------------------------------------------------------------


def _default_out_dir(tree: Path, seed: int) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = Path("runs") / f"{tree.stem}-{stamp}-seed{seed}"
    out = base
    k = 1
    while out.exists():
        k += 1
        out = Path(f"{base}-{k}")
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from pico_bt.runtime.run import RunOptions, run_mission
    from pico_bt.sim.profiles import PROFILES

    tree_path = Path(args.tree)
    problems: list[Problem] = []
    if args.profile not in PROFILES:
        from pico_bt.core.problems import closest_name

        problems.append(
            Problem(
                "--profile",
                None,
                "",
                f"unknown profile '{args.profile}'; valid: {', '.join(sorted(PROFILES))}",
                closest_name(args.profile, PROFILES),
            )
        )
    out = Path(args.out) if args.out else _default_out_dir(tree_path, args.seed)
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
        _print_problems(InputError(problems))
        return EXIT_BAD_INPUT
    options = RunOptions(
        tree=tree_path,
        map=Path(args.map) if args.map else None,
        seed=args.seed,
        profile=args.profile,
        out=out,
        world_model=Path(args.world_model) if args.world_model else None,
        log=not args.no_log,
        time_limit_s=args.time_limit,
        tick_hz=args.tick_hz,
        progress=not args.quiet,
    )
    try:
        summary = run_mission(options, _registry(), _make_sim_io)
    except InputError as exc:
        _print_problems(exc)
        return EXIT_BAD_INPUT
    ok = bool(summary["success"])
    word = "SUCCESS" if ok else "FAILED"
    print(
        f"{word}: {summary['result']} (sim {summary['sim_time_s']:.1f} s, wall {summary['wall_time_s']:.2f} s, "
        f"collisions {summary['collisions']}, min clearance {summary['min_clearance_m']:.3f} m) -> {out}"
    )
    return EXIT_OK if ok else EXIT_FAILED


# --- render ------------------------------------------------------------------------------


def cmd_render(args: argparse.Namespace) -> int:
    from pico_bt.trees.loader import load_tree
    from pico_bt.trees.render import render_tree

    tree_path = Path(args.tree)
    try:
        loaded = load_tree(tree_path, _registry())
    except InputError as exc:
        _print_problems(exc)
        return EXIT_BAD_INPUT
    out = Path(args.output) if args.output else tree_path.with_suffix(".svg").name
    out = Path(out)
    statuses = ticked = None
    title = f"{tree_path}: {loaded.description}"
    if args.log is not None:
        try:
            from pico_bt.review.replay import statuses_at_tick
        except ImportError:
            _print_problems(
                InputError([Problem("--log", None, "", "this build has no run-log replay")])
            )
            return EXIT_BAD_INPUT
        try:
            statuses, ticked = statuses_at_tick(Path(args.log), args.tick, loaded)
        except InputError as exc:
            _print_problems(exc)
            return EXIT_BAD_INPUT
        title += f" (tick {args.tick} of {args.log})"
    render_tree(loaded.root, out, statuses=statuses, ticked=ticked, title=title)
    print(f"wrote {out}")
    return EXIT_OK


# --- replay ------------------------------------------------------------------------------


def cmd_replay(args: argparse.Namespace) -> int:
    """Step through a run log, print one tick, write the HTML viewer, or replay the inputs."""
    from pico_bt.review.runlog import read_run_log

    try:
        log = read_run_log(Path(args.log))
    except InputError as exc:
        _print_problems(exc)
        return EXIT_BAD_INPUT
    if log.truncated:
        print(
            f"note: {args.log} is cut short; read up to its last whole tick ({len(log.ticks)} ticks)",
            file=sys.stderr,
        )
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
                _registry(),
                tree=Path(args.tree) if args.tree else None,
                feedback=args.feedback,
            )
        except InputError as exc:
            _print_problems(exc)
            return EXIT_BAD_INPUT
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
            _print_problems(exc)
            return EXIT_BAD_INPUT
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


# --- validate ----------------------------------------------------------------------------


def _validate_file(path: Path, registry: Any) -> list[Problem]:
    from pico_bt.core.yaml_source import load_yaml
    from pico_bt.trees.loader import validate_tree
    from pico_bt.worlds.maps import load_map

    try:
        data, _ = load_yaml(path)
    except InputError as exc:
        return exc.problems
    if isinstance(data, dict) and "root" in data:
        return list(validate_tree(path, registry))
    try:
        load_map(path)
    except InputError as exc:
        return exc.problems
    return []


def cmd_validate(args: argparse.Namespace) -> int:
    registry = _registry()
    files: list[Path] = []
    problems: list[Problem] = []
    for raw in args.paths:
        p = Path(raw)
        if p.is_dir():
            files.extend(sorted(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml", ".json")))
        elif p.exists():
            files.append(p)
        else:
            problems.append(Problem(str(p), None, "", "no such file or directory"))
    for f in files:
        found = _validate_file(f, registry)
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


# --- map: generate, show (pico_bt.worlds.mapgen, pico_bt.worlds.pictures) ------------------------------


def _output_problems(out: Path, flag: str, suffix: str | None = None) -> list[Problem]:
    """Why ``out`` cannot be written (checked before any work), or []."""
    import os

    if suffix is not None and out.suffix.lower() != suffix:
        return [Problem(flag, None, "", f"'{out}' must end in {suffix}")]
    if out.is_dir():
        return [Problem(str(out), None, "", "is a folder; give a file name")]
    folder = out.parent
    if not folder.is_dir():
        return [Problem(str(out), None, "", f"cannot write: folder '{folder}' does not exist")]
    if not os.access(folder, os.W_OK) or (out.exists() and not os.access(out, os.W_OK)):
        return [Problem(str(out), None, "", "cannot write: permission denied")]
    return []


def cmd_map_generate(args: argparse.Namespace) -> int:
    from pico_bt.core.problems import closest_name
    from pico_bt.worlds.mapgen import MISSIONS, generate_map, summarize, write_map

    out = Path(args.output)
    problems: list[Problem] = []
    if args.mission not in MISSIONS:
        problems.append(
            Problem(
                "--mission",
                None,
                "",
                f"unknown mission '{args.mission}'; valid: {' | '.join(MISSIONS)}",
                closest_name(args.mission, MISSIONS),
            )
        )
    if args.seed < 0:
        problems.append(Problem("--seed", None, "", f"must be >= 0, not {args.seed}"))
    problems += _output_problems(out, "-o")
    if problems:
        _print_problems(InputError(problems))
        return EXIT_BAD_INPUT
    doc = generate_map(args.mission, args.seed)
    try:
        write_map(doc, out)
    except InputError as exc:
        _print_problems(exc)
        return EXIT_BAD_INPUT
    except OSError as exc:
        _print_problems(InputError([Problem(str(out), None, "", f"cannot write: {exc}")]))
        return EXIT_BAD_INPUT
    print(f"wrote {out}: {summarize(doc)}")
    return EXIT_OK


def cmd_map_show(args: argparse.Namespace) -> int:
    import os
    import tempfile

    from pico_bt.worlds.maps import load_map
    from pico_bt.worlds.pictures import draw_map

    src = Path(args.map)
    out = Path(args.output) if args.output else Path(src.with_suffix(".png").name)
    problems: list[Problem] = []
    try:
        world = load_map(src)
    except InputError as exc:
        problems += exc.problems
    problems += _output_problems(out, "-o", ".png")
    if problems:
        _print_problems(InputError(problems))
        return EXIT_BAD_INPUT
    fd, tmp = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".png", dir=out.parent)
    os.close(fd)
    try:
        draw_map(world, tmp, title=f"{src.name}: {world.name} ({world.mission})")
        os.replace(tmp, out)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        _print_problems(InputError([Problem(str(out), None, "", f"cannot write: {exc}")]))
        return EXIT_BAD_INPUT
    print(f"wrote {out}")
    return EXIT_OK


def _add_map_parser(sub: Any) -> None:
    maps = sub.add_parser("map", help="generate and draw maps")
    map_sub = maps.add_subparsers(dest="map_command", required=True)
    gen = map_sub.add_parser("generate", help="write a random map that follows the challenge rules")
    gen.add_argument("--mission", required=True, help="hospital | escape_room")
    gen.add_argument("--seed", type=int, default=0, help="random seed; a seed repeats a map")
    gen.add_argument("-o", "--output", required=True, help="map file to write (YAML)")
    gen.set_defaults(func=cmd_map_generate)
    show = map_sub.add_parser("show", help="draw a map as PNG")
    show.add_argument("map", help="map file")
    show.add_argument("-o", "--output", help="PNG file to write (default: MAP.png here)")
    show.set_defaults(func=cmd_map_show)


# --- end of map ---------------------------------------------------------------------------


# --- main --------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pico-bt", description="Behaviour-tree mission executive for PICO."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a mission tree against the simulator")
    run.add_argument("tree", help="the mission tree (YAML)")
    run.add_argument("--map", help="map file (default: the map the tree names)")
    run.add_argument(
        "--seed", type=int, default=0, help="random seed; a seed repeats a run exactly"
    )
    run.add_argument("--out", help="output folder (default: a new folder under runs/)")
    run.add_argument(
        "--profile", default="realistic", help="simulator profile: emc2018 | realistic"
    )
    run.add_argument("--world-model", help="saved world model JSON (hospital phase 2)")
    run.add_argument("--no-log", action="store_true", help="do not write the per-tick run log")
    run.add_argument(
        "--time-limit", type=float, default=None, help="override the tree's time limit, s"
    )
    run.add_argument(
        "--tick-hz", type=float, default=None, help="override the tree's tick rate, Hz"
    )
    run.add_argument("--quiet", action="store_true", help="no progress line")
    run.add_argument("--force", action="store_true", help="overwrite a previous run in --out")
    run.set_defaults(func=cmd_run)

    render = sub.add_parser("render", help="draw a tree as SVG")
    render.add_argument("tree")
    render.add_argument("-o", "--output", help="SVG file to write (default: TREE.svg here)")
    render.add_argument("--log", help="run log: colour the tree by status at --tick")
    render.add_argument("--tick", type=int, default=0)
    render.set_defaults(func=cmd_render)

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

    validate = sub.add_parser("validate", help="check trees and maps; all errors at once")
    validate.add_argument("paths", nargs="+", help="files or folders")
    validate.set_defaults(func=cmd_validate)
    _add_map_parser(sub)  # pico-bt map generate | show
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
