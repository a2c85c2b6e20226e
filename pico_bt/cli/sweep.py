"""``pico-bt sweep``: many runs of one tree, their report, and the A/B comparison of two sweeps.

    pico-bt sweep TREE --maps SPEC --seeds A-B [--profiles P,..] [--faults F,..]...
                  [--workers N | --scheduler tcp://HOST:PORT] [--keep failures|all|none] --out DIR
    pico-bt sweep report DIR -o FILE.html
    pico-bt sweep compare DIR_A DIR_B

A sweep of several fault sets ends with a line per fault set: its runs, success with its
Wilson 95 % interval, the runs that collided, the least clearance kept and the seeds that failed.

Exit codes: a sweep 0 when every run succeeded, 1 when some failed, 2 bad input, 130 when
interrupted by Ctrl-C or SIGTERM (the workers are stopped, what finished is kept: run the same
command again to resume); ``report`` 0;
``compare`` 1 when B is significantly worse than A in success (so CI can gate a tree change).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import os
import signal
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pico_bt.cli.common import (
    EXIT_FAILED,
    EXIT_OK,
    bad_input,
    behaviour_registry,
    make_sim_io,
    mission_registry,
    output_problems,
)
from pico_bt.core.problems import InputError, Problem, closest_name

EXIT_INTERRUPTED = 130


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (``kill``, a CI job's timeout) stops a sweep as Ctrl-C does: the workers are
    stopped and the table of what finished is written (SIGTERM's default would end this
    process alone and leave local workers running their jobs)."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers can be set only in the main thread
        return

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class _Uncollected:
    """No garbage collection while a sweep starts (from here to ``end``): its imports and the
    tree make about 144,000 objects of which some 500 are garbage, and collecting as they come
    costs 0.1 s of CPU here, before any run can start. ``end`` restores the collector as it was,
    before local workers are forked (they inherit it)."""

    def __init__(self) -> None:
        self.was = gc.isenabled()
        gc.disable()

    def end(self) -> None:
        if self.was:
            gc.enable()
            self.was = False


def _exit_uncollected() -> None:
    """At this process's exit (not before: a caller that ran the sweep in its own process goes
    on with its heap as it was), freeze the heap first: the interpreter's last collections then
    skip every object pico-bt and its libraries made (0.3 s of CPU at the end of a sweep here,
    after its last run; the objects are still freed as their modules are cleared)."""
    atexit.unregister(gc.freeze)  # once, however many sweeps this process runs
    atexit.register(gc.freeze)


SWEEP_ONLY = ("maps", "seeds", "profiles", "faults", "workers", "scheduler", "keep")


# what a run imports beyond the tree's behaviours (loaded by ``prepare_sweep``): imported once
# by the coordinator before it forks its local workers, so none of them imports it again (the
# localiser with its compiled nearest-wall kernels: 0.155 s a worker, as numba loads them)
RUN_MODULES = (
    "pico_bt.session.run",
    "pico_bt.mapping.localisation",
    "pico_bt.sim.simio",
    "pico_bt.missions.generated",
    "pico_bt.worlds.generation",
)


def _toolkit() -> Any:
    from pico_bt.sweeps.worker import Toolkit

    return Toolkit(registry=behaviour_registry, missions=mission_registry, make_io=make_sim_io)


def _fault_help() -> str:
    from pico_bt.core.faults import KINDS

    lines = ["faults (NAME[:VALUE][:KEY=VALUE]..., defaults in brackets):"]
    for kind in KINDS.values():
        params = ", ".join(f"{p.name} [{p.default:.4g}{p.unit}]" for p in kind.params)
        lines.append(f"  {kind.name}: {kind.doc} ({params})")
    return "\n".join(lines)


def cmd_sweep(args: argparse.Namespace) -> int:
    words = list(args.target)
    if words and words[0] in ("report", "compare"):
        given = [f"--{k}" for k in SWEEP_ONLY if getattr(args, k) not in (None, [], False)]
        if given:
            return bad_input(
                InputError(
                    [Problem(f"sweep {words[0]}", None, "", f"does not take {', '.join(given)}")]
                )
            )
        return _report(args, words[1:]) if words[0] == "report" else _compare(args, words[1:])
    if len(words) != 1:
        return bad_input(
            InputError(
                [
                    Problem(
                        "sweep", None, "", "give one TREE (or: sweep report DIR, sweep compare A B)"
                    )
                ]
            )
        )
    starting = _Uncollected()
    try:
        return _sweep(args, words[0], starting)
    finally:
        starting.end()


def _sweep(args: argparse.Namespace, tree_name: str, starting: _Uncollected) -> int:
    from pico_bt.cli.run import resolve_tree
    from pico_bt.missions.generated import generating_missions
    from pico_bt.sim.profiles import PROFILES
    from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds
    from pico_bt.sweeps.worker import KEEP_CHOICES

    missions = mission_registry()
    problems: list[Problem] = []

    def collect(fn: Any, *a: Any) -> Any:
        try:
            return fn(*a)
        except InputError as exc:
            problems.extend(exc.problems)
            return None

    tree = collect(resolve_tree, tree_name, missions)
    for flag in ("maps", "seeds", "out"):
        if getattr(args, flag) is None:
            problems.append(Problem(f"--{flag}", None, "", "is required for a sweep"))
    styles = {m: missions.get(m).map_styles for m in generating_missions(missions)}
    maps: Any = collect(parse_maps, args.maps, styles) if args.maps else None
    seeds: Any = collect(parse_seeds, args.seeds) if args.seeds else None
    profiles = tuple(p.strip() for p in (args.profiles or "realistic").split(",") if p.strip())
    for p in profiles:
        if p not in PROFILES:
            problems.append(
                Problem(
                    "--profiles",
                    None,
                    p,
                    f"unknown profile; valid: {', '.join(sorted(PROFILES))}",
                    closest_name(p, PROFILES),
                )
            )
    fault_sets = collect(parse_fault_sets, args.faults)
    keep = args.keep or "failures"
    if keep not in KEEP_CHOICES:
        problems.append(Problem("--keep", None, keep, f"valid: {', '.join(KEEP_CHOICES)}"))
    if args.workers is not None and args.scheduler:
        problems.append(Problem("--workers", None, "", "give --workers or --scheduler, not both"))
    workers = args.workers if args.workers is not None else min(2, os.cpu_count() or 1)
    if workers < 1:
        problems.append(Problem("--workers", None, str(workers), "must be at least 1"))
    if problems:
        return bad_input(InputError(problems))
    spec = SweepSpec(str(tree), maps, seeds, profiles, fault_sets)
    return _execute(args, spec, keep, workers, starting)


def _execute(
    args: argparse.Namespace, spec: Any, keep: str, workers: int, starting: _Uncollected
) -> int:
    from pico_bt.sweeps.engine import prepare_sweep, run_sweep
    from pico_bt.sweeps.executors import DaskExecutor, LocalExecutor
    from pico_bt.sweeps.progress import SweepProgress

    toolkit = _toolkit()
    _exit_uncollected()
    try:
        inputs = prepare_sweep(spec, toolkit, keep, bounds=not args.no_bounds)
        starting.end()
        executor: Any = (
            DaskExecutor(args.scheduler)
            if args.scheduler
            else LocalExecutor(workers, preload=RUN_MODULES)
        )
    except InputError as exc:
        return bad_input(exc)
    out = Path(args.out)
    where = args.scheduler or f"{workers} local worker{'s' if workers != 1 else ''}"
    progress = SweepProgress(enabled=not args.quiet)
    try:
        with _terminate_as_interrupt():
            outcome = run_sweep(
                spec,
                inputs,
                executor,
                out,
                force=args.force,
                on_start=lambda total, skipped: progress.start(
                    total, skipped, executor.workers, where
                ),
                on_row=progress.advance,
            )
    except InputError as exc:
        return bad_input(exc)
    finally:
        progress.close()
        executor.close()  # also when the sweep was refused before it ran (local workers too)
    finished = outcome.finished
    ok = finished - outcome.failed
    others = len(outcome.rows) - finished
    print(
        f"{'INTERRUPTED' if outcome.interrupted else 'DONE'}: {finished} of {outcome.total} runs "
        f"in {out} ({outcome.skipped} from before), {ok} succeeded, {outcome.failed} failed"
        + (
            f"; the table also holds {others} rows of other runs swept into this folder before"
            if others
            else ""
        )
        + ("; run the same command again to finish" if outcome.interrupted else ""),
        file=sys.stderr if outcome.interrupted else sys.stdout,
    )
    if len(spec.fault_sets) > 1:  # the outcome under each fault set, of this sweep's runs
        _print_fault_table(spec, outcome.rows, sys.stderr if outcome.interrupted else sys.stdout)
    if outcome.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_OK if outcome.failed == 0 else EXIT_FAILED


def _print_fault_table(spec: Any, rows: list[dict[str, Any]], stream: Any) -> None:
    from pico_bt.sweeps.by_fault import fault_lines, format_fault_table

    keys = {j.key for j in spec.jobs()}
    own = [r for r in rows if (r["map"], r["seed"], r["profile"], r["faults"]) in keys]
    lines = fault_lines(own, [str(f) for f in spec.fault_sets])
    print(format_fault_table(lines), file=stream)


def _report(args: argparse.Namespace, words: list[str]) -> int:
    from pico_bt.sweeps.report import write_report

    problems: list[Problem] = []
    if len(words) != 1:
        problems.append(
            Problem(
                "sweep report", None, "", "give one sweep folder: sweep report DIR -o FILE.html"
            )
        )
    if args.o is None:
        problems.append(Problem("-o", None, "", "is required: the HTML file to write"))
    else:
        problems += output_problems(Path(args.o), "-o", ".html")
    if problems:
        return bad_input(InputError(problems))
    try:
        n = write_report(Path(words[0]), Path(args.o))
    except InputError as exc:
        return bad_input(exc)
    print(f"wrote {args.o}: {n} runs")
    return EXIT_OK


def _compare(args: argparse.Namespace, words: list[str]) -> int:
    from pico_bt.sweeps.compare import compare_sweeps, format_comparison

    if len(words) != 2:
        return bad_input(
            InputError(
                [
                    Problem(
                        "sweep compare",
                        None,
                        "",
                        "give two sweep folders: sweep compare DIR_A DIR_B",
                    )
                ]
            )
        )
    try:
        result = compare_sweeps(Path(words[0]), Path(words[1]), alpha=args.alpha)
    except InputError as exc:
        return bad_input(exc)
    print(format_comparison(result))
    return EXIT_FAILED if result.b_worse else EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="many runs of a tree (and: sweep report DIR, sweep compare A B)",
        description=__doc__,
        epilog=_fault_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("target", nargs="+", metavar="TREE | report DIR | compare A B")
    p.add_argument(
        "--maps",
        help="map files, globs or generated:MISSION[:STYLE][@DEG|@random] (rotated), comma-separated",
    )
    p.add_argument("--seeds", help="seeds: A-B (inclusive) and single seeds, comma-separated")
    p.add_argument("--profiles", help="simulator profiles, comma-separated (default: realistic)")
    p.add_argument(
        "--faults",
        action="append",
        help="one fault set (faults composed with commas; 'none' for none); give it several "
        "times to repeat every run under each",
    )
    p.add_argument("--workers", type=int, help="local worker processes (default: 2 or the cores)")
    p.add_argument(
        "--scheduler", help="a Dask scheduler, tcp://HOST:PORT, instead of local workers"
    )
    p.add_argument("--keep", help="run folders to keep: failures (default), all or none")
    p.add_argument("--no-bounds", action="store_true", help="skip each map's lower bound")
    p.add_argument("--out", help="the sweep folder (resumed when it holds the same sweep)")
    p.add_argument("--force", action="store_true", help="start the folder's sweep afresh")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("-o", help="report: the HTML file to write")
    p.add_argument(
        "--alpha", type=float, default=0.05, help="compare: significance level (default 0.05)"
    )
    p.set_defaults(func=cmd_sweep)
