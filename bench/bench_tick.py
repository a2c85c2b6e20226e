"""Per-tick cost of a whole mission run, this checkout against a baseline commit, side by side.

    python bench/bench_tick.py [--baseline fd13b2f] [--rounds 5] [--missions hospital,escape]
                               [--no-profile] [--profile-log] [--sample] [--only-profile]
                               [--split]

The baseline (default fd13b2f, the commit the speed issue starts from) is checked out into a
temporary git worktree; every round runs each side's own ``pico-bt run`` of the bundled
default mission (seed 0, realistic profile) in a fresh process, with the run log off and on,
both inside every round (log off and on, and the two sides within each, in an order reversed
every other round, so a change of load during the bench falls on both sides of each ratio). Each run reports the mission loop's wall time and its
tick count (``summary.json``: ``wall_time_s``, ``ticks``): the figure is milliseconds per
tick, median over the rounds, and the ratio baseline / this checkout (> 1: this checkout is
faster), by the wall clock and by the CPU time the run's process spent in the mission loop
(``time.process_time``; on a machine shared with other work the CPU figure is the steadier
one). The tick counts are printed too: when they differ, the two sides took different
decisions (expected after behaviour changes; the per-tick cost is still comparable).

Then the recording overhead of each side (log on / log off - 1, per mission, from the same
medians) and the issue's targets (default hospital: log off >= 2x, log on >= 1.8x; recording
<= 15 % on both missions), PASS or FAIL. The load average (``os.getloadavg``) is printed
before and after: on a shared machine it says how far to trust the figures.

Then one run of this checkout under cProfile (log off, and once with the log: ``--profile-log``;
the mission loop only, not the imports before it) shows where a tick's time goes, by part (tree ticking, blackboard, the localiser, the
simulator, the IO layer, the run log) and by function, so the next person starts from
numbers, not guesses. cProfile inflates Python-heavy parts (py_trees' generators, the
blackboard) against numpy-heavy ones: a sampling profiler (py-spy) gives the honest split.

With ``--sample`` (py-spy on PATH: ``pip install py-spy``, a measuring tool, not a dependency),
the same runs are sampled instead (``py-spy record``, 250 Hz, in a child process): each sample
of the mission loop goes to the part of its innermost frame that has one (numpy called from
the localiser is the localiser's), which is the split to trust between Python-heavy and
numpy-heavy parts.

With ``--split``, one run of this checkout with named entry points (the tree's tick, the
localiser, ICP, the IO layer, the simulator's physics and laser, ...) timed in CPU seconds
(``time.process_time``, inclusive): the split that stays put when the machine is loaded.

With ``--together``, the two sides of each round run at the same time, one process each,
instead of one after the other: on a machine whose load changes from minute to minute the
load of the moment then falls on both sides of each ratio (tenth sitting, loads 13-20: CPU
ratios of such pairs within ~1 % of each other, where alternating rounds swung ~20 %). Each
run then shares the cores with the other, so read the CPU figures, not the wall.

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
# the child also times the mission loop in CPU seconds (``time.process_time``: what this
# process computed, not the time other processes took the cores from it), around
# ``MissionRunner.run`` (``pico_bt.runner`` before the house's subpackages)
CHILD = """
import importlib, importlib.util, json, sys, time
sys.path.insert(0, {root!r})
# behaviours/ and sim/ install as pico_bt.behaviours and pico_bt.sim: an editable install of
# this checkout maps those names to ITS folders, so a baseline of that layout loads its own
for _name, _folder in {mapped!r}:
    _spec = importlib.util.spec_from_file_location(
        _name, {root!r} + "/" + _folder + "/__init__.py",
        submodule_search_locations=[{root!r} + "/" + _folder],
    )
    _mod = importlib.util.module_from_spec(_spec)
    sys.modules[_name] = _mod
    _spec.loader.exec_module(_mod)
_runner = importlib.import_module({runner!r})
_run = _runner.MissionRunner.run
def run(self):
    t0 = time.process_time()
    try:
        return _run(self)
    finally:
        with open({cpu!r}, "w") as f:
            json.dump({{"cpu_s": time.process_time() - t0, "ticks": self.ticks}}, f)
_runner.MissionRunner.run = run
from pico_bt.cli import main
sys.exit(main({args!r}))
"""
# where a profiled tick's time goes: a function belongs to the first part whose marker is in
# its file path (cumulative time of the part's entry points is not additive; own time is)
PARTS = (
    ("run log (recording)", ("/runlog/",)),
    ("simulator (pymunk, laser, sensors)", ("/sim/", "pymunk")),
    ("localiser (ICP, wall index)", ("localise.py", "localisation.py")),
    ("perception (lines, exits, features)", ("/perception/", "detection.py", "features.py")),
    ("IO layer and velocity filter", ("sensing.py", "velocity_filter.py", "/scan.py")),
    ("safety layers (behaviours/safety.py)", ("behaviours/safety.py",)),
    ("blackboard (py_trees clients)", ("py_trees/blackboard.py", "/trees/board.py")),
    ("tree ticking (py_trees machinery)", ("py_trees",)),
    ("behaviours (own code, others)", ("/behaviours/",)),
    ("mapping (world model, grids)", ("/mapping/",)),
    ("control (drive, paths, detours)", ("/control/",)),
)


def start_side(root: Path, tree: str, log: bool, out: Path) -> subprocess.Popen[str]:
    """One ``pico-bt run`` of ``root``'s own ``tree`` started in a fresh process."""
    args = ["run", str(root / tree), "--quiet", "--force", "--out", str(out), "--seed", "0"]
    if not log:
        args.append("--no-log")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    cpu_path = out.with_name(out.name + "-cpu.json")
    # (by the file: an editable install of this checkout would lend the baseline its modules)
    new_layout = (root / "pico_bt" / "runtime" / "runner.py").exists()
    runner = "pico_bt.runtime.runner" if new_layout else "pico_bt.runner"
    mapped = [("pico_bt.behaviours", "behaviours"), ("pico_bt.sim", "sim")] if new_layout else []
    return subprocess.Popen(
        [
            sys.executable,
            "-c",
            CHILD.format(
                root=str(root), args=args, cpu=str(cpu_path), runner=runner, mapped=mapped
            ),
        ],
        cwd=root,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def finish_side(root: Path, out: Path, proc: subprocess.Popen[str]) -> tuple[float, float, int]:
    """(wall ms per tick, CPU ms per tick, ticks) of a run ``start_side`` started."""
    _, stderr = proc.communicate(timeout=1800)
    summary_path = out / "summary.json"
    if not summary_path.exists():
        raise SystemExit(f"{root}: run failed (exit {proc.returncode}):\n{stderr[-2000:]}")
    s = json.loads(summary_path.read_text())
    ticks = max(int(s["ticks"]), 1)
    cpu = json.loads(out.with_name(out.name + "-cpu.json").read_text())
    return 1e3 * float(s["wall_time_s"]) / ticks, 1e3 * float(cpu["cpu_s"]) / ticks, int(s["ticks"])


def run_side(root: Path, tree: str, log: bool, out: Path) -> tuple[float, float, int]:
    """(wall ms per tick, CPU ms per tick, ticks) of one ``pico-bt run`` of ``root``'s own
    ``tree`` in a fresh process."""
    return finish_side(root, out, start_side(root, tree, log, out))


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


TARGET_OFF = 2.0  # default hospital, log off: this checkout at least this much faster
TARGET_ON = 1.8  # log on
TARGET_OVERHEAD = 0.15  # recording: log on / log off - 1, on both missions


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f}, {five:.2f}, {fifteen:.2f} ({os.cpu_count()} CPUs)"


def compare(rev: str, rounds: int, missions: list[str], together: bool = False) -> None:
    # (mission, log, side, clock) -> median ms per tick; clock "wall" or "cpu"
    medians: dict[tuple[str, bool, str, str], float] = {}
    paired: dict[tuple[str, str, str], list[float]] = {}  # (mission, side, clock) -> per round
    print(f"before: {load()}", flush=True)
    with tempfile.TemporaryDirectory(prefix="pico-bt-bench-tick-") as tmp:
        base = baseline_worktree(rev, Path(tmp))
        try:
            for mission in missions:
                tree = MISSIONS[mission]
                # log off and log on alternate inside every round (and the two checkouts
                # inside every log setting), each order reversed every other round: a load
                # change during the bench then falls on both sides of every ratio alike
                times: dict[tuple[bool, str, str], list[float]] = {}
                ticks: dict[tuple[bool, str], set[int]] = {}
                for r in range(rounds):
                    logs = (False, True) if r % 2 == 0 else (True, False)
                    for log in logs:
                        order = [("baseline", base), ("current", PROJECT)]
                        if r % 2:
                            order.reverse()
                        outs = {side: Path(tmp) / f"{side}-{mission}-{int(log)}-{r}"
                                for side, _ in order}  # fmt: skip
                        if together:  # both at once: the load of the moment falls on both
                            procs = {s: start_side(root, tree, log, outs[s]) for s, root in order}
                            got = {s: finish_side(root, outs[s], procs[s]) for s, root in order}
                        else:
                            got = {s: run_side(root, tree, log, outs[s]) for s, root in order}
                        for side, (wall, cpu, n) in got.items():
                            times.setdefault((log, side, "wall"), []).append(wall)
                            times.setdefault((log, side, "cpu"), []).append(cpu)
                            ticks.setdefault((log, side), set()).add(n)
                for (log, side, clock), values in times.items():
                    medians[(mission, log, side, clock)] = statistics.median(values)
                # the recording overhead round by round (log on against log off of the same
                # round and side, run next to each other): what a load change between
                # rounds does not move
                for side in ("baseline", "current"):
                    for clock in ("wall", "cpu"):
                        on, off = times[(True, side, clock)], times[(False, side, clock)]
                        paired[(mission, side, clock)] = [
                            a / b - 1.0 for a, b in zip(on, off, strict=True)
                        ]
                for log in (False, True):
                    label = f"{mission:8s} log {'on ' if log else 'off'}"
                    for clock in ("wall", "cpu"):
                        b = medians[(mission, log, "baseline", clock)]
                        c = medians[(mission, log, "current", clock)]
                        print(
                            f"{label} {clock:4s}  baseline {rev}: {b:6.3f} ms/tick  this "
                            f"checkout: {c:6.3f} ms/tick  speed-up x{b / c:4.2f}  (ticks "
                            f"{sorted(ticks[(log, 'baseline')])} vs "
                            f"{sorted(ticks[(log, 'current')])}, {rounds} rounds)",
                            flush=True,
                        )
        finally:
            remove_worktree(base)
    print(f"after: {load()}")
    for clock in ("wall", "cpu"):
        print(f"\nrecording overhead, {clock} (log on / log off - 1, medians above):")
        for mission in missions:
            over = {
                side: medians[(mission, True, side, clock)] / medians[(mission, False, side, clock)]
                - 1.0
                for side in ("baseline", "current")
            }
            verdict = "PASS" if over["current"] <= TARGET_OVERHEAD else "FAIL"
            print(
                f"  {mission:8s} baseline {rev}: {100 * over['baseline']:+5.1f} %  this "
                f"checkout: {100 * over['current']:+5.1f} %  "
                f"(target <= {100 * TARGET_OVERHEAD:.0f} %: {verdict})"
            )
            rounds_text = {
                side: ", ".join(f"{100 * x:+.1f}" for x in paired[(mission, side, clock)])
                for side in ("baseline", "current")
            }
            print(
                f"  {'':8s} round by round (on/off of one round): baseline "
                f"{rounds_text['baseline']} %; this checkout {rounds_text['current']} %"
            )
        if "hospital" in missions:
            print(f"targets, default hospital per tick, {clock}:")
            for log, target in ((False, TARGET_OFF), (True, TARGET_ON)):
                b = medians[("hospital", log, "baseline", clock)]
                x = b / medians[("hospital", log, "current", clock)]
                verdict = "PASS" if x >= target else "FAIL"
                print(
                    f"  log {'on ' if log else 'off'}: x{x:4.2f} (target >= x{target}: {verdict})"
                )


def profile(mission: str, log: bool = False) -> None:
    """One run of this checkout with cProfile on for the mission loop only
    (``MissionRunner.run``: not the imports, the tree's loading or the scoring after)."""
    from pico_bt.cli import main
    from pico_bt.runtime import runner

    prof = cProfile.Profile()
    loop = runner.MissionRunner.run

    def profiled(self: runner.MissionRunner) -> runner.RunOutcome:
        prof.enable()
        try:
            return loop(self)
        finally:
            prof.disable()

    with tempfile.TemporaryDirectory(prefix="pico-bt-profile-") as tmp:
        args = ["run", str(PROJECT / MISSIONS[mission]), "--quiet", "--out", tmp]
        if not log:
            args.append("--no-log")
        runner.MissionRunner.run = profiled  # type: ignore[method-assign]
        try:
            main(args)
        finally:
            runner.MissionRunner.run = loop  # type: ignore[method-assign]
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
    print(f"\nprofile of this checkout, {mission}, log {'on' if log else 'off'}: {ticks} ticks, "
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


# the sampled split (``--sample``): a sample belongs to the part of its innermost frame that
# has one; py-spy names frames ``function (path:line)`` with paths cut to the package
SAMPLE_PARTS = (
    ("run log (recording)", ("/runlog/",)),
    ("simulator (pymunk, laser, sensors)", ("sim/", "pymunk/")),
    ("localiser (ICP, wall index)", ("localise.py", "localisation.py")),
    ("perception (lines, exits, features)", ("perception/",)),
    ("IO layer and velocity filter", ("sensing.py", "velocity_filter.py", "core/scan.py")),
    ("safety layers (behaviours/safety.py)", ("behaviours/safety.py",)),
    ("behaviours (own code, others)", ("behaviours/",)),
    ("mapping (world model, grids)", ("mapping/",)),
    ("control (drive, paths, detours)", ("control/",)),
    ("blackboard (py_trees clients)", ("py_trees/blackboard.py", "trees/board.py")),
    ("tree ticking (py_trees machinery)", ("py_trees/",)),
    ("run observers (tracks, progress)", ("session/",)),
)
LOOP_FRAME = "runtime/runner.py"  # a sample inside ``MissionRunner.run``


def sample(mission: str, log: bool) -> None:
    """One run of this checkout under py-spy; the mission loop's samples by part."""
    import shutil

    spy = shutil.which("py-spy")
    if spy is None:
        print("\n--sample: py-spy is not on PATH (pip install py-spy); no sampled profile")
        return
    with tempfile.TemporaryDirectory(prefix="pico-bt-sample-") as tmp:
        raw = Path(tmp) / "samples.txt"
        args = ["run", str(PROJECT / MISSIONS[mission]), "--quiet", "--out", f"{tmp}/run"]
        if not log:
            args.append("--no-log")
        code = f"import sys; from pico_bt.cli import main; sys.exit(main({args!r}))"
        cmd = [spy, "record", "-r", "250", "-f", "raw", "-o", str(raw), "--"]
        subprocess.run(
            [*cmd, sys.executable, "-c", code], cwd=PROJECT, capture_output=True, check=True
        )
        lines = raw.read_text().splitlines()
    parts: dict[str, int] = {name: 0 for name, _ in SAMPLE_PARTS}
    parts["other"] = 0
    total = 0
    for line in lines:
        stack, _, count = line.rpartition(" ")
        if LOOP_FRAME not in stack:
            continue
        n = int(count)
        total += n
        for frame in reversed(stack.split(";")):
            part = next(
                (name for name, marks in SAMPLE_PARTS if any(m in frame for m in marks)), None
            )
            if part is not None:
                parts[part] += n
                break
        else:
            parts["other"] += n
    print(f"\nsampled profile of this checkout, {mission}, log {'on' if log else 'off'}: "
          f"{total} samples of the mission loop (py-spy, 250 Hz), by innermost part")  # fmt: skip
    for name, n in sorted(parts.items(), key=lambda kv: -kv[1]):
        print(f"  {name:40s} {100 * n / max(total, 1):5.1f} %")


# the CPU split (``--split``): inclusive CPU seconds (``time.process_time``) of named entry
# points, wrapped in one run of this checkout; nested ones overlap (match_scan is inside
# Localise.update). Unlike a sampler's split it does not drift with the machine's load (on
# a loaded machine py-spy gave ``np.allclose`` in ``move_to`` 2.7 % of a run: its calls
# measured 0.5 %).
SPLIT = (
    ("pico_bt.runtime.runner", "tick_tree"),
    ("pico_bt.behaviours.localise", "Localise.update"),
    ("pico_bt.mapping.localisation", "match_scan"),
    ("pico_bt.mapping.localisation", "nearest_walls"),
    ("pico_bt.mapping.localisation", "predict"),
    ("pico_bt.perception.lines", "segment_scan"),
    ("pico_bt.behaviours.localise", "TrackRoom.update"),
    ("pico_bt.behaviours.exploration", "ExploreCorridor.update"),
    ("pico_bt.behaviours.safety", "assess_walls"),
    ("pico_bt.runtime.sensing", "SensorBridge.before_tick"),
    ("pico_bt.runtime.sensing", "SensorBridge.after_tick"),
    ("pico_bt.control.velocity_filter", "filter_command"),
    ("pico_bt.core.scan", "scan_to_points"),
    ("pico_bt.sim.simio", "SimIO.sleep"),
    ("pico_bt.sim.simio", "SimIO._cast_pending"),
    ("pico_bt.sim.laser", "RayCaster.scan"),
    # the escape tree's own (issue 13: the escape tick nearly doubled since fd13b2f)
    ("pico_bt.behaviours.escape", "IsExitVisible.update"),
    ("pico_bt.behaviours.escape", "DriveToExit.update"),
    ("pico_bt.behaviours.corridor", "FollowCorridor.update"),
    ("pico_bt.behaviours.motion", "TurnBy.update"),
    ("pico_bt.behaviours.motion", "DriveTowardFurthestPoint.update"),
    ("pico_bt.behaviours.escape", "sightings"),
    ("pico_bt.perception.exits", "detect_exits"),
    ("pico_bt.perception.openings", "opening_depth"),
    ("pico_bt.behaviours.motion", "RecentPoints.within"),
    ("pico_bt.behaviours.motion", "RememberingMove.remember"),
    ("pico_bt.control.detour", "plan_detour"),
    ("pico_bt.runtime.sensing", "SensorBridge._remember"),
    ("pico_bt.runtime.sensing", "SensorBridge.rear_points"),
    ("pico_bt.perception.moving_view", "MovedInMemory.add"),
    ("pico_bt.core.scan", "supported_mask"),
    # the localiser's own bookkeeping around the match, and the simulator's parts
    ("pico_bt.mapping.localisation", "build_wall_index"),
    ("pico_bt.mapping.wall_merge", "merge_walls"),
    ("pico_bt.behaviours.localise", "Localise._on_mapped_walls"),
    ("pico_bt.behaviours.localise", "Localise._map"),
    ("pico_bt.behaviours.localise", "Localise._jump"),
    ("pico_bt.behaviours.localise", "Localise._quality"),
    ("pico_bt.sim.world", "SimWorld.step"),
    ("pico_bt.sim.sensors", "LaserSensor.compute"),
    ("pico_bt.sim.sensors", "LaserSensor.draw"),
    # the thirteenth sitting's compiled passes (``control.compiled``, ``sensors._readings``),
    # the simulator's loop of steps, and what the hospital tick spends most in outside them
    ("pico_bt.control.compiled", "remember"),
    ("pico_bt.control.compiled", "rear_local"),
    ("pico_bt.control.compiled", "closest_supported"),
    ("pico_bt.sim.sensors", "_readings"),
    ("pico_bt.sim.simio", "SimIO._steps_unfaulted"),
    ("pico_bt.perception.moving_view", "moved_in"),
    ("pico_bt.mapping.world_model", "move_to"),
    ("pico_bt.behaviours.handover", "WatchDoorStack.update"),
    ("pico_bt.behaviours.navigation", "FollowRoute.update"),
    # the fourteenth sitting's compiled passes (the moving view's, the scan's points)
    ("pico_bt.perception.kernels", "moved_in_pass"),
    ("pico_bt.core.scan", "_valid_points"),
)


def cpu_split(mission: str) -> None:
    """One run of this checkout with the ``SPLIT`` entry points timed in CPU seconds."""
    import importlib
    import time
    from typing import Any

    from pico_bt.cli import main
    from pico_bt.runtime import runner

    spent: dict[str, list[float]] = {}
    undo: list[tuple[Any, str, Any]] = []
    for module_name, qual in SPLIT:
        module = importlib.import_module(module_name)
        *outer, name = qual.split(".")
        owner: Any = module
        for part in outer:
            owner = getattr(owner, part, None)
        fn = getattr(owner, name, None)
        if fn is None:
            continue  # not in this checkout
        cell = spent.setdefault(qual, [0.0, 0.0])

        def timed(*a: Any, _fn: Any = fn, _cell: list[float] = cell, **k: Any) -> Any:
            t0 = time.process_time()
            try:
                return _fn(*a, **k)
            finally:
                _cell[0] += 1
                _cell[1] += time.process_time() - t0

        # module functions are also imported by name elsewhere: patch those names too
        holders = [owner] if outer else [m for m in list(sys.modules.values()) if m is not None
                                         and getattr(m, name, None) is fn]  # fmt: skip
        for holder in holders:
            undo.append((holder, name, fn))
            setattr(holder, name, timed)
    loop = runner.MissionRunner.run
    total = [0.0, 0.0]

    def run(self: runner.MissionRunner) -> runner.RunOutcome:
        t0 = time.process_time()
        try:
            return loop(self)
        finally:
            total[0], total[1] = time.process_time() - t0, float(self.ticks)

    runner.MissionRunner.run = run  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory(prefix="pico-bt-split-") as tmp:
            main(["run", str(PROJECT / MISSIONS[mission]), "--quiet", "--no-log", "--out", tmp])
    finally:
        runner.MissionRunner.run = loop  # type: ignore[method-assign]
        for holder, name, fn in reversed(undo):
            setattr(holder, name, fn)
    cpu, ticks = total[0], max(total[1], 1.0)
    print(f"\nCPU split of this checkout, {mission}, log off: {1e3 * cpu / ticks:.3f} ms/tick "
          f"CPU in the mission loop ({int(ticks)} ticks); inclusive, nested entries overlap")  # fmt: skip
    for qual, (calls, t) in sorted(spent.items(), key=lambda kv: -kv[1][1]):
        print(f"  {qual:32s} {int(calls):6d} calls {1e3 * t / ticks:7.3f} ms/tick "
              f"{100 * t / max(cpu, 1e-9):5.1f} %")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="fd13b2f", help="commit to compare against")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--missions", default="hospital,escape")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--profile-log", action="store_true", help="profile a logged run too")
    ap.add_argument("--sample", action="store_true", help="sampled profiles too (py-spy)")
    ap.add_argument("--only-profile", action="store_true", help="no comparison, profiles only")
    ap.add_argument("--split", action="store_true", help="the CPU split by entry point too")
    ap.add_argument(
        "--together",
        action="store_true",
        help="run the two sides at the same time (one process each) instead of one after the "
        "other: on a loaded machine the load of the moment falls on both (read the CPU figures)",
    )
    args = ap.parse_args()
    missions = [m for m in args.missions.split(",") if m]
    if not args.only_profile:
        compare(args.baseline, args.rounds, missions, args.together)
    if args.sample:
        sample(missions[0], log=False)
        sample(missions[0], log=True)
    if args.split:
        cpu_split(missions[0])
    if not args.no_profile:
        profile(missions[0])
        if args.profile_log:
            profile(missions[0], log=True)


if __name__ == "__main__":
    main()
