"""What every command shares: exit codes, printing problems, the plug-in registries.

This package is the composition root: the one place in ``pico_bt`` that picks the
behaviours (``pico_bt.behaviours.default_registry``), the missions
(``pico_bt.missions.default_missions``) and the IO (the simulator).
"""

from __future__ import annotations

import os
import sys
from functools import cache
from pathlib import Path
from typing import Any

from pico_bt.core.problems import InputError, Problem

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


@cache
def behaviour_registry() -> Any:
    """Every node type a tree file may name."""
    from pico_bt.behaviours import default_registry

    return default_registry()


@cache
def mission_registry() -> Any:
    """The built-in missions and every installed plug-in (broken plug-ins are reported)."""
    from pico_bt.missions import default_missions

    missions = default_missions()
    for broken in missions.broken:
        print(f"warning: mission plug-in not loaded: {broken}", file=sys.stderr)
    return missions


def print_problems(exc: InputError) -> None:
    for p in exc.problems:
        print(f"error: {p}", file=sys.stderr)
    n = len(exc.problems)
    print(f"{n} problem{'s' if n != 1 else ''} found; nothing was written.", file=sys.stderr)


def bad_input(exc: InputError) -> int:
    print_problems(exc)
    return EXIT_BAD_INPUT


def read_log(path: str, doing: str) -> Any:
    """The run log at ``path`` (``InputError`` as ``read_run_log``); a log cut short (a killed
    run) is said on stderr: "note: PATH is cut short; DOING N whole ticks"."""
    from pico_bt.review.runlog import read_run_log

    log = read_run_log(Path(path))
    if log.truncated:
        print(f"note: {path} is cut short; {doing} {len(log.ticks)} whole ticks", file=sys.stderr)
    return log


def make_sim_io(world: Any, profile: str, seed: int, faults: Any = None) -> Any:
    from pico_bt.sim.simio import SimIO

    return SimIO(world, profile=profile, seed=seed, faults=faults)


def output_problems(out: Path, flag: str, suffix: str | None = None) -> list[Problem]:
    """Why ``out`` cannot be written (checked before any work), or []."""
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


# --- option types: every run option range-checked by argparse (bad input: exit 2) ----------


def number_in(low: float, high: float, unit: str, *, low_open: bool = False) -> Any:
    """An argparse ``type=``: a finite number in ``[low, high]`` (``(low, high]`` when
    ``low_open``); NaN, infinities and out-of-range values are refused with the range."""
    import argparse
    import math

    shown = f"{'(' if low_open else '['}{low:g}, {high:g}] {unit}".rstrip()

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
        below = value <= low if low_open else value < low
        if not math.isfinite(value) or below or value > high:
            raise argparse.ArgumentTypeError(f"{text} is not in {shown}")
        return value

    parse.__name__ = f"number in {shown}"  # argparse names the type in its messages
    return parse


def seed(text: str) -> int:
    """An argparse ``type=``: a seed, a whole number in ``[0, MAX_SEED]``."""
    import argparse

    from pico_bt.core.limits import MAX_SEED

    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"{text} is not in [0, {MAX_SEED}]")
    return value


def out_folder(text: str) -> Path:
    """An argparse ``type=``: an output folder: absent (it is made) or a folder, never a file."""
    import argparse

    path = Path(text)
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty; give a folder")
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"'{text}' is a file, not a folder; give a folder")
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise argparse.ArgumentTypeError(f"'{parent}' (in '{text}') is a file, not a folder")
    return path
