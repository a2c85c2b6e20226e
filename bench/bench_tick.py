"""Per-tick cost of a whole mission run, this checkout against a baseline commit, side by side.

    python bench/bench_tick.py [--baseline fd13b2f] [--rounds 5] [--missions hospital,escape]
                               [--no-profile]

The baseline (default fd13b2f, the commit the speed issue starts from) is checked out into a
temporary git worktree; every round runs each side's own ``pico-bt run`` of the bundled
default mission (seed 0, realistic profile) in a fresh process, alternating which side goes
first, with the run log off and on. Each run reports the mission loop's wall time and its
tick count (``summary.json``: ``wall_time_s``, ``ticks``): the figure is milliseconds per
tick, median over the rounds, and the ratio baseline / this checkout (> 1: this checkout is
faster). The tick counts are printed too: when they differ, the two sides took different
decisions (expected after behaviour changes; the per-tick cost is still comparable).

Then one run of this checkout under cProfile (log off) shows where a tick's time goes, by
part (tree ticking, the localiser, the simulator, the IO layer) and by function, so the next
person starts from numbers, not guesses.

Machines here are small and noisy: read ratios from the same run, not absolute times.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
MISSIONS = {"hospital": "trees/hospital.yaml", "escape": "trees/escape_room.yaml"}
CHILD = """
import sys
sys.path.insert(0, {root!r})
from pico_bt.cli import main
sys.exit(main({args!r}))
"""
# where a profiled tick's time goes: a function belongs to the first part whose marker is in
# its file path (cumulative time of the part's entry points is not additive; own time is)
PARTS = (
    ("simulator (pymunk, laser, sensors)", ("/sim/", "pymunk")),
    ("localiser (ICP, wall index)", ("localise.py", "localisation.py")),
    ("perception (lines, exits, features)", ("/perception/", "detection.py", "features.py")),
    ("IO layer and velocity filter", ("sensing.py", "velocity_filter.py", "/scan.py")),
    ("tree ticking (py_trees machinery)", ("py_trees",)),
    ("behaviours (own code)", ("/behaviours/",)),
)


def run_side(root: Path, tree: str, log: bool, out: Path) -> tuple[float, int]:
    """(ms per tick, ticks) of one ``pico-bt run`` of ``root``'s own ``tree`` in a fresh process."""
    args = ["run", str(root / tree), "--quiet", "--force", "--out", str(out), "--seed", "0"]
    if not log:
        args.append("--no-log")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        [sys.executable, "-c", CHILD.format(root=str(root), args=args)],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    summary_path = out / "summary.json"
    if not summary_path.exists():
        raise SystemExit(f"{root}: run failed (exit {done.returncode}):\n{done.stderr[-2000:]}")
    s = json.loads(summary_path.read_text())
    return 1e3 * float(s["wall_time_s"]) / max(int(s["ticks"]), 1), int(s["ticks"])


def baseline_worktree(rev: str, where: Path) -> Path:
    target = where / f"baseline-{rev}"
    subprocess.run(
        ["git", "-C", str(PROJECT), "worktree", "add", "--detach", "-f", str(target), rev],
        check=True,
        capture_output=True,
    )
    return target


def remove_worktree(path: Path) -> None:
    subprocess.run(
        ["git", "-C", str(PROJECT), "worktree", "remove", "--force", str(path)],
        capture_output=True,
    )


def compare(rev: str, rounds: int, missions: list[str]) -> None:
    with tempfile.TemporaryDirectory(prefix="pico-bt-bench-tick-") as tmp:
        base = baseline_worktree(rev, Path(tmp))
        try:
            for mission in missions:
                tree = MISSIONS[mission]
                for log in (False, True):
                    times: dict[str, list[float]] = {"baseline": [], "current": []}
                    ticks: dict[str, set[int]] = {"baseline": set(), "current": set()}
                    for r in range(rounds):
                        order = [("baseline", base), ("current", PROJECT)]
                        if r % 2:
                            order.reverse()
                        for side, root in order:
                            ms, n = run_side(root, tree, log, Path(tmp) / f"{side}-{mission}-{r}")
                            times[side].append(ms)
                            ticks[side].add(n)
                    b, c = statistics.median(times["baseline"]), statistics.median(times["current"])
                    label = f"{mission:8s} log {'on ' if log else 'off'}"
                    print(
                        f"{label}  baseline {rev}: {b:6.3f} ms/tick  this checkout: {c:6.3f} "
                        f"ms/tick  speed-up x{b / c:4.2f}  (ticks {sorted(ticks['baseline'])} vs "
                        f"{sorted(ticks['current'])}, {rounds} rounds)",
                        flush=True,
                    )
        finally:
            remove_worktree(base)


def profile(mission: str) -> None:
    from pico_bt.cli import main

    with tempfile.TemporaryDirectory(prefix="pico-bt-profile-") as tmp:
        prof = cProfile.Profile()
        args = ["run", str(PROJECT / MISSIONS[mission]), "--quiet", "--no-log", "--out", tmp]
        prof.runcall(main, args)
        stats = pstats.Stats(prof)
        summary = json.loads((Path(tmp) / "summary.json").read_text())
    ticks = int(summary["ticks"])
    own: dict[str, float] = {name: 0.0 for name, _ in PARTS}
    own["other"] = 0.0
    total = 0.0
    for (file, _line, _fn), (_cc, _nc, tt, _ct, _callers) in stats.stats.items():  # type: ignore[attr-defined]
        total += tt
        part = next((name for name, marks in PARTS if any(m in file for m in marks)), "other")
        own[part] += tt
    print(f"\nprofile of this checkout, {mission}, log off: {ticks} ticks, "
          f"{1e3 * total / ticks:.3f} ms/tick under cProfile (own time by part)")  # fmt: skip
    for name, t in sorted(own.items(), key=lambda kv: -kv[1]):
        print(f"  {name:40s} {1e3 * t / ticks:7.3f} ms/tick  {100 * t / total:5.1f} %")
    print("\n  top functions by cumulative time:")
    stats.sort_stats("cumulative")
    rows = []
    for (file, line, fn), (_cc, nc, _tt, ct, _c) in stats.stats.items():  # type: ignore[attr-defined]
        rows.append((ct, nc, f"{Path(file).name}:{line} {fn}"))
    for ct, nc, where in sorted(rows, reverse=True)[6:26]:
        print(f"  {1e3 * ct / ticks:8.3f} ms/tick {nc:9d} calls  {where}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="fd13b2f", help="commit to compare against")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--missions", default="hospital,escape")
    ap.add_argument("--no-profile", action="store_true")
    args = ap.parse_args()
    missions = [m for m in args.missions.split(",") if m]
    compare(args.baseline, args.rounds, missions)
    if not args.no_profile:
        profile(missions[0])


if __name__ == "__main__":
    main()
