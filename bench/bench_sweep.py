"""Benchmark: what ``pico-bt sweep`` costs over the runs themselves, how it scales with local
workers, and how long a 1000-row report takes.

    python bench/bench_sweep.py [--escape 20] [--hospital 4] [--rounds 3]

1. The same runs (generated escape rooms and hospitals, seeds from 0; one sweep per tree, as
   a sweep runs one tree) four ways, each timed end to end on the wall clock from this
   process:

   * **runs**: a fresh process per tree (``python bench/bench_sweep.py --runs-only ...``) that
     imports what the runs need and runs them one after another with ``run_mission`` (map
     generated, loaded, simulated, scored, written): the runs themselves, start-up included,
     as any one process that runs them pays it;
   * **sweep(1)** and **sweep(2)**: ``pico-bt sweep ... --workers 1|2 --no-bounds --keep all``
     (all kept, since the runs write all their files too);
   * **warm**: the runs in this bench's own process, its imports paid before the clock starts
     (the baseline this bench used up to the seventh sitting: it charged the sweep with the
     interpreter's start and pico-bt's imports, 1.2-1.3 s of CPU a tree here (load 11), that the
     runs it was compared with did not pay; printed for continuity).

   Overhead = sweep(1) / runs - 1 (target <= 5 %); scaling = sweep(1) / sweep(2) (target >=
   1.8 on a 2-core machine). Every round measures all four, in an order rotated from round to
   round (as ``bench_tick.py`` alternates its sides), so a change of load during the bench
   falls on every side; the figures are the sums over the rounds, each round's printed too.
   From the sweep's own rows: the time its workers spent in their jobs (``job_wall_s``) and
   the rest (start-up, dispatch, table), and with two workers each worker's busy time (what
   one worker idles at the end, a run being indivisible).
2. A 1000-row report: the rows of the last sweep(1) repeated to 1000, a tenth of them marked
   failed so the report groups them and embeds their real pictures (at most 12 per reason, as
   always), built and written (target < 10 s).

The machine is shared: other jobs slow the two-worker sweep most (it needs both cores); the
load average is printed before and after so a reader can judge.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TREES = {"escape_room": ROOT / "trees" / "escape_room.yaml", "hospital": ROOT / "trees" / "hospital.yaml"}  # fmt: skip
METHODS = ("runs", "sweep1", "sweep2", "warm")


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _timed(cmd: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of a child process (its own children's CPU included)."""
    t0, c0 = time.perf_counter(), _children_cpu()
    done = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: some run failed, which is a result, not an error
        raise SystemExit(f"{' '.join(cmd)} exited {done.returncode}:\n{done.stderr[-3000:]}")
    return time.perf_counter() - t0, _children_cpu() - c0


def sweep(family: str, count: int, workers: int, out: Path) -> tuple[float, float]:
    return _timed(
        [sys.executable, "-m", "pico_bt", "sweep", str(TREES[family]), "--maps",
         f"generated:{family}", "--seeds", f"0-{count - 1}", "--workers", str(workers),
         "--no-bounds", "--keep", "all", "--out", str(out), "--quiet"]
    )  # fmt: skip


def runs(family: str, count: int, out: Path) -> tuple[float, float]:
    return _timed([sys.executable, __file__, "--runs-only", family, str(count), str(out)])


def run_all(family: str, count: int, scratch: Path) -> None:
    """The runs themselves, one after another in this process (maps generated as a sweep
    generates them)."""
    import py_trees

    from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
    from pico_bt.missions.generated import generate_map
    from pico_bt.session.run import RunOptions, run_mission
    from pico_bt.worlds.generation import write_map

    registry, missions = behaviour_registry(), mission_registry()
    for seed in range(count):
        py_trees.blackboard.Blackboard.clear()
        folder = scratch / f"r{seed}"
        folder.mkdir(parents=True)
        map_path = write_map(generate_map(family, seed, "default", missions), folder / "map.yaml")
        options = RunOptions(
            tree=TREES[family], map=map_path, seed=seed, out=folder / "out", progress=False
        )
        run_mission(options, registry, make_sim_io, missions)


def warm(family: str, count: int, out: Path) -> tuple[float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    run_all(family, count, out)
    return time.perf_counter() - t0, time.process_time() - c0


def measure(method: str, family: str, count: int, out: Path) -> tuple[float, float]:
    if method == "runs":
        return runs(family, count, out)
    if method == "warm":
        return warm(family, count, out)
    return sweep(family, count, int(method.removeprefix("sweep")), out)


def busy(folder: Path) -> tuple[float, dict[str, float]]:
    """The rows' job time in all and by worker."""
    from pico_bt.sweeps.table import read_table

    by: dict[str, float] = {}
    for r in read_table(folder):
        by[str(r["worker"])] = by.get(str(r["worker"]), 0.0) + float(r["job_wall_s"])
    return sum(by.values()), by


def report_1000(folders: list[Path], t: Path) -> None:
    from pico_bt.sweeps.report import build_report
    from pico_bt.sweeps.table import read_table, write_table

    rows = [r for f in folders for r in read_table(f)]
    big = t / "big"
    shutil.copytree(folders[0], big)
    for f in folders[1:]:
        if (f / "runs").is_dir():
            shutil.copytree(f / "runs", big / "runs", dirs_exist_ok=True)
    many = []
    for k in range(1000):
        r = dict(rows[k % len(rows)])
        r["seed"] = 10_000 + k
        if k % 10 == 0:  # a tenth shown as failures, with their real kept pictures
            r["success"] = False
        many.append(r)
    write_table(big, many)
    (big / "rows.jsonl").unlink(missing_ok=True)
    t0 = time.perf_counter()
    page, n = build_report(big)
    (t / "report.html").write_text(page)
    dt = time.perf_counter() - t0
    print(f"report of {n} rows: {dt:.2f} s, {len(page) / 1e6:.1f} MB (target < 10 s)")


def main() -> None:
    if len(sys.argv) == 5 and sys.argv[1] == "--runs-only":
        run_all(sys.argv[2], int(sys.argv[3]), Path(sys.argv[4]))
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--escape", type=int, default=20, help="generated escape rooms (seeds 0..)")
    ap.add_argument("--hospital", type=int, default=4, help="generated hospitals (seeds 0..)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds, each measuring all four")
    a = ap.parse_args()
    counts = {f: n for f, n in (("escape_room", a.escape), ("hospital", a.hospital)) if n > 0}
    print(f"load average before: {os.getloadavg()}")
    wall: dict[str, list[float]] = {m: [] for m in METHODS}
    cpu: dict[str, list[float]] = {m: [] for m in METHODS}
    jobs: dict[str, list[float]] = {"sweep1": [], "sweep2": []}
    idle2: list[float] = []
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        t = Path(tmp)
        for k in range(a.rounds):
            order = METHODS[k % len(METHODS) :] + METHODS[: k % len(METHODS)]
            for method in order:
                w = c = 0.0
                for family, n in counts.items():
                    out = t / f"{method}-{family}"
                    shutil.rmtree(out, ignore_errors=True)
                    dw, dc = measure(method, family, n, out)
                    w, c = w + dw, c + dc
                    if method in jobs:
                        total, by = busy(out)
                        jobs[method].append(total)
                        if method == "sweep2":  # the worker that finished first waits
                            idle2.append(
                                max(by.values()) - min(by.values())
                                if len(by) == 2
                                else max(by.values())
                            )
                wall[method].append(w)
                cpu[method].append(c)
            print(
                f"round {k + 1} ({' '.join(order)}): runs {wall['runs'][-1]:.1f} s, sweep(1) "
                f"{wall['sweep1'][-1]:.1f} s ({wall['sweep1'][-1] / wall['runs'][-1] - 1:+.1%}), "
                f"sweep(2) {wall['sweep2'][-1]:.1f} s (x{wall['sweep1'][-1] / wall['sweep2'][-1]:.2f}), "
                f"warm {wall['warm'][-1]:.1f} s; load {os.getloadavg()[0]:.2f}"
            )  # fmt: skip
        s = {m: sum(v) for m, v in wall.items()}
        sc = {m: sum(v) for m, v in cpu.items()}
        names = ", ".join(f"{n} {f}" for f, n in counts.items())
        print(
            f"{sum(counts.values())} runs ({names}, generated, seeds from 0), {a.rounds} rounds, summed:"
        )
        print(f"  runs, a fresh process a tree:  {s['runs']:7.1f} s  CPU {sc['runs']:.1f} s")
        print(
            f"  sweep, 1 local worker:         {s['sweep1']:7.1f} s  CPU {sc['sweep1']:.1f} s  "
            f"overhead {s['sweep1'] / s['runs'] - 1:+.1%} (target <= +5 %), CPU "
            f"{sc['sweep1'] / sc['runs'] - 1:+.1%}"
        )
        print(
            f"  sweep, 2 local workers:        {s['sweep2']:7.1f} s  CPU {sc['sweep2']:.1f} s  "
            f"throughput x{s['sweep1'] / s['sweep2']:.2f} one worker's (target >= 1.8)"
        )
        print(
            f"  warm, in this process:         {s['warm']:7.1f} s  CPU {sc['warm']:.1f} s  "
            f"(the old baseline: sweep(1) {s['sweep1'] / s['warm'] - 1:+.1%} over it)"
        )
        j1 = sum(jobs["sweep1"])
        print(
            f"  sweep(1): its worker in jobs {j1:.1f} s, the rest (start-up, dispatch, table) "
            f"{s['sweep1'] - j1:.1f} s over {a.rounds * len(counts)} sweeps"
        )
        print(
            f"  sweep(2): its workers in jobs {sum(jobs['sweep2']):.1f} s, the worker that "
            f"finished first then waited {sum(idle2):.1f} s (a run is indivisible)"
        )
        report_1000([t / f"sweep1-{f}" for f in counts], t)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
