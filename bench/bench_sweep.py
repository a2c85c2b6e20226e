"""Benchmark: what ``pico-bt sweep`` costs over the runs themselves, how it scales with local
workers, and how long a 1000-row report takes.

1. The same runs three ways, each timed end to end on the wall clock: in this process, one
   ``run_mission`` after another (the runs themselves: load, simulate, score, write); a sweep
   with one local worker; a sweep with two. Overhead = sweep(1) / in-process - 1 (target
   <= 5 %); scaling = sweep(1) / sweep(2) (target >= 1.8 on a 2-core machine). Also printed:
   the sum of the runs' own ``wall_time_s`` (the simulation loop alone), the CPU time of
   each, and the CPU time of a sweep without its fixed start-up (each process that imports
   pico-bt pays about 2 s of CPU on this machine: the coordinator always, a worker only when
   spawned; on Linux the local workers are forked from the coordinator and import nothing,
   ``pico_bt.sweeps.executors``).
2. A 1000-row report: the rows of sweep(1) (run with ``--keep all``) repeated to 1000, a
   tenth of them marked failed so the report groups them and embeds their real pictures (at
   most 12 per reason, as always), built and written (target < 10 s).

    python bench/bench_sweep.py [--escape 20] [--hospital 4]

The machine is shared: other jobs running at the same time slow the two-worker sweep most (it
needs both cores); the script prints the load average before and after so a reader can judge.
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


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def sweep(args: list[str], out: Path) -> tuple[float, float]:
    """Wall and CPU seconds of one ``pico-bt sweep`` (the CPU of its workers included: the
    coordinator waits for them, so they count among this process's children)."""
    t0, c0 = time.perf_counter(), _children_cpu()
    subprocess.run(
        [sys.executable, "-m", "pico_bt", "sweep", *args, "--out", str(out), "--quiet"],
        check=False,
        capture_output=True,
    )
    return time.perf_counter() - t0, _children_cpu() - c0


def startup_cpu() -> float:
    """CPU seconds one process takes to start and import what a sweep's worker (or its
    coordinator) imports: the fixed cost of each process a sweep starts, whatever its size."""
    c0 = _children_cpu()
    subprocess.run(
        [sys.executable, "-c", "from pico_bt.cli.sweep import _toolkit; t = _toolkit(); "
         "t.registry(); t.missions(); import pico_bt.sweeps.worker, pico_bt.session.run, "
         "pico_bt.sim.simio"],
        check=True,
    )  # fmt: skip
    return _children_cpu() - c0


def in_process(jobs: list[tuple[str, str, int]], scratch: Path) -> tuple[float, float]:
    """The same runs one after another in this process (maps generated as the sweep does)."""
    import py_trees

    from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
    from pico_bt.missions.generated import generate_map
    from pico_bt.session.run import RunOptions, run_mission
    from pico_bt.worlds.generation import write_map

    registry, missions = behaviour_registry(), mission_registry()
    t0, c0 = time.perf_counter(), time.process_time()
    for k, (tree, mission, seed) in enumerate(jobs):
        py_trees.blackboard.Blackboard.clear()
        folder = scratch / f"r{k}"
        folder.mkdir(parents=True)
        map_path = write_map(generate_map(mission, seed, "default", missions), folder / "map.yaml")
        options = RunOptions(
            tree=Path(tree), map=map_path, seed=seed, out=folder / "out", progress=False
        )
        run_mission(options, registry, make_sim_io, missions)
    return time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--escape", type=int, default=20, help="generated escape rooms (seeds 0..)")
    ap.add_argument("--hospital", type=int, default=4, help="generated hospitals (seeds 0..)")
    a = ap.parse_args()
    from pico_bt.sweeps.executors import start_method
    from pico_bt.sweeps.report import build_report
    from pico_bt.sweeps.table import read_table, write_table

    esc_tree = str(ROOT / "trees" / "escape_room.yaml")
    hosp_tree = str(ROOT / "trees" / "hospital.yaml")
    jobs = [(esc_tree, "escape_room", s) for s in range(a.escape)]
    jobs += [(hosp_tree, "hospital", s) for s in range(a.hospital)]
    print(f"load average before: {os.getloadavg()}")
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        t = Path(tmp)
        base, base_cpu = in_process(jobs, t / "inproc")
        walls: dict[int, float] = {}
        cpus: dict[int, float] = {}
        for n in (1, 2):
            walls[n] = cpus[n] = 0.0
            for tree, fam, count in (
                (esc_tree, "escape_room", a.escape),
                (hosp_tree, "hospital", a.hospital),
            ):
                if count:
                    wall, cpu = sweep(
                        [tree, "--maps", f"generated:{fam}", "--seeds", f"0-{count - 1}",
                         "--workers", str(n), "--no-bounds", "--keep", "all"],
                        t / f"w{n}-{fam}",
                    )  # fmt: skip
                    walls[n] += wall
                    cpus[n] += cpu
        rows = read_table(t / "w1-escape_room") + (
            read_table(t / "w1-hospital") if a.hospital else []
        )
        inner = sum(float(r["wall_time_s"]) for r in rows)
        print(
            f"{len(jobs)} runs ({a.escape} escape rooms, {a.hospital} hospitals, generated, seeds from 0)"
        )
        print(
            f"  in one process, one after another: {base:7.1f} s  (their simulation loops: {inner:.1f} s)"
        )
        print(
            f"  sweep, 1 local worker:             {walls[1]:7.1f} s  overhead {walls[1] / base - 1:+.1%} (target <= +5 %)"
        )
        print(
            f"  sweep, 2 local workers:            {walls[2]:7.1f} s  throughput x{walls[1] / walls[2]:.2f} one worker's (target >= 1.8)"
        )
        print(
            f"  CPU time: in one process {base_cpu:.1f} s, sweep(1) {cpus[1]:.1f} s "
            f"({cpus[1] / base_cpu - 1:+.1%}), sweep(2) {cpus[2]:.1f} s ({cpus[2] / base_cpu - 1:+.1%})"
        )
        # the fixed start-up: a coordinator and n workers per sweep, one sweep per family
        start = startup_cpu()
        sweeps = (1 if a.escape else 0) + (1 if a.hospital else 0)
        method = start_method()
        print(f"  local workers are started by {method}")
        for n in (1, 2):
            importing = sweeps * (1 + (n if method == "spawn" else 0))
            fixed = importing * start
            print(
                f"  sweep({n}) without its start-up ({importing} processes x {start:.1f} s "
                f"CPU): {cpus[n] - fixed:.1f} s CPU ({(cpus[n] - fixed) / base_cpu - 1:+.1%} over "
                f"the runs in one process; the start-up is paid once per sweep, not per run)"
            )
        # a 1000-row report from these rows, their kept runs' pictures included
        big = t / "big"
        shutil.copytree(t / "w1-escape_room", big)
        many = []
        for k in range(1000):
            r = dict(rows[k % len(rows)])
            r["seed"] = 10_000 + k
            if k % 10 == 0:  # a tenth shown as failures, with their real kept pictures
                r["success"] = False
            many.append(r)
        if a.hospital and (t / "w1-hospital" / "runs").is_dir():
            shutil.copytree(t / "w1-hospital" / "runs", big / "runs", dirs_exist_ok=True)
        write_table(big, many)
        (big / "rows.jsonl").unlink(missing_ok=True)
        t0 = time.perf_counter()
        page, n = build_report(big)
        (t / "report.html").write_text(page)
        dt = time.perf_counter() - t0
        print(f"  report of {n} rows: {dt:.2f} s, {len(page) / 1e6:.1f} MB (target < 10 s)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
