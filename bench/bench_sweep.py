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
   Inside: the wall and CPU seconds spent in the runs themselves (a sweep's rows:
   ``job_wall_s``, ``job_cpu_s``; the fresh process times its runs the same way and prints
   them), so the wall a side lost waiting (for a core, on a shared machine: wall - CPU) and
   its time around the runs (start-up, dispatch, table) are told apart; with two workers each
   worker's busy time (what one worker idles at the end, a run being indivisible) and the
   scaling while the runs go (start-up and table left out: what a long sweep approaches).
   Each round also times a bare start-up per tree (a fresh process that imports what a run
   needs and exits), so the time around the runs splits into what any process pays and what
   is a side's own.
2. A 1000-row report: the rows of the last sweep(1) repeated to 1000, a tenth of them marked
   failed over six reasons so the report groups them and embeds their real pictures (12 per
   reason, the most it embeds), each row with its map's real lower bound so all three plots
   are drawn; timed as the command ``pico-bt sweep report`` end to end (start-up included)
   and as ``build_report`` in-process (target < 10 s).

The machine is shared: other jobs slow the two-worker sweep most (it needs both cores); the
load average is printed before and after so a reader can judge.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TREES = {"escape_room": ROOT / "trees" / "escape_room.yaml", "hospital": ROOT / "trees" / "hospital.yaml"}  # fmt: skip
METHODS = ("runs", "sweep1", "sweep2", "warm")


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _timed(cmd: list[str]) -> tuple[float, float, str]:
    """Wall and CPU seconds of a child process (its own children's CPU included), its output."""
    t0, c0 = time.perf_counter(), _children_cpu()
    done = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: some run failed, which is a result, not an error
        raise SystemExit(f"{' '.join(cmd)} exited {done.returncode}:\n{done.stderr[-3000:]}")
    return time.perf_counter() - t0, _children_cpu() - c0, done.stdout


def sweep(family: str, count: int, workers: int, out: Path) -> tuple[float, float, str]:
    return _timed(
        [sys.executable, "-m", "pico_bt", "sweep", str(TREES[family]), "--maps",
         f"generated:{family}", "--seeds", f"0-{count - 1}", "--workers", str(workers),
         "--no-bounds", "--keep", "all", "--out", str(out), "--quiet"]
    )  # fmt: skip


# what any process that runs a tree imports first (the sweep's coordinator the same, before it
# forks its workers): the behaviours, the missions, the session and the simulator
STARTUP = (
    "from pico_bt.cli.common import behaviour_registry, mission_registry; "
    "import pico_bt.session.run, pico_bt.sim.simio, pico_bt.missions.generated, "
    "pico_bt.worlds.generation, pico_bt.trees.loader; behaviour_registry(); mission_registry()"
)


def startup() -> tuple[float, float]:
    """Wall and CPU seconds of a fresh process that imports what a run needs and exits: the
    start-up every side pays per tree, whatever it then does."""
    wall, cpu, _ = _timed([sys.executable, "-c", STARTUP])
    return wall, cpu


def runs(family: str, count: int, out: Path) -> tuple[float, float, str]:
    return _timed([sys.executable, __file__, "--runs-only", family, str(count), str(out)])


def run_all(family: str, count: int, scratch: Path) -> tuple[float, float]:
    """The runs themselves, one after another in this process (maps generated as a sweep
    generates them); the wall and CPU seconds spent in them (as a sweep's rows count a job's:
    ``job_wall_s``, ``job_cpu_s``)."""
    import py_trees

    from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
    from pico_bt.missions.generated import generate_map
    from pico_bt.session.run import RunOptions, run_mission
    from pico_bt.worlds.generation import write_map

    registry, missions = behaviour_registry(), mission_registry()
    in_wall = in_cpu = 0.0
    for seed in range(count):
        t0, c0 = time.perf_counter(), time.thread_time()
        py_trees.blackboard.Blackboard.clear()
        folder = scratch / f"r{seed}"
        folder.mkdir(parents=True)
        map_path = write_map(generate_map(family, seed, "default", missions), folder / "map.yaml")
        options = RunOptions(
            tree=TREES[family], map=map_path, seed=seed, out=folder / "out", progress=False
        )
        run_mission(options, registry, make_sim_io, missions)
        in_wall, in_cpu = in_wall + time.perf_counter() - t0, in_cpu + time.thread_time() - c0
    return in_wall, in_cpu


def warm(family: str, count: int, out: Path) -> tuple[float, float, tuple[float, float]]:
    t0, c0 = time.perf_counter(), time.process_time()
    inside = run_all(family, count, out)
    return time.perf_counter() - t0, time.process_time() - c0, inside


def measure(
    method: str, family: str, count: int, out: Path
) -> tuple[float, float, tuple[float, float]]:
    """Wall and CPU seconds of the method end to end, and the wall and CPU spent in the runs."""
    if method == "warm":
        return warm(family, count, out)
    if method == "runs":
        wall, cpu, printed = runs(family, count, out)
        inside = json.loads(printed.strip().splitlines()[-1])
        return wall, cpu, (float(inside[0]), float(inside[1]))
    wall, cpu, _ = sweep(family, count, int(method.removeprefix("sweep")), out)
    rows = read_rows(out)
    return wall, cpu, (sum(r["job_wall_s"] for r in rows), sum(r["job_cpu_s"] for r in rows))


def read_rows(folder: Path) -> list[dict[str, Any]]:
    from pico_bt.sweeps.table import read_table

    return read_table(folder)


def busy(folder: Path) -> dict[str, float]:
    """The rows' job time by worker."""
    by: dict[str, float] = {}
    for r in read_rows(folder):
        by[str(r["worker"])] = by.get(str(r["worker"]), 0.0) + float(r["job_wall_s"])
    return by


REASONS = 6  # failure reasons the 1000-row report's failures are spread over


def report_1000(folders: list[Path], t: Path) -> None:
    """The report ``pico-bt sweep report`` builds, of 1000 rows, timed as a user waits for it.

    The rows of the sweep(1) folders are repeated to 1000; a tenth are marked failed and
    spread over ``REASONS`` failure reasons (so the report embeds 12 real kept pictures per
    reason, the most it ever embeds: 72), and every row carries its map's real lower bound
    (the sweeps ran with ``--no-bounds``; computed here from the kept maps, outside the
    clock) so the three histograms are all drawn. Timed twice: ``build_report`` in this
    process, and the command itself (``python -m pico_bt sweep report DIR -o FILE``: its
    start-up and imports too, which is what the target is about); the page is checked for
    the pictures and plots it must hold."""
    from pico_bt.cli.sweep import _toolkit
    from pico_bt.sweeps.report import MAX_PICTURES, build_report
    from pico_bt.sweeps.table import read_table, write_table
    from pico_bt.sweeps.worker import _bound_fields

    big = t / "big"
    shutil.copytree(folders[0], big)
    for f in folders[1:]:
        if (f / "runs").is_dir():
            shutil.copytree(f / "runs", big / "runs", dirs_exist_ok=True)
    toolkit = _toolkit()
    rows = []
    for r in (r for f in folders for r in read_table(f)):
        kept_map = big / "runs" / str(r["run_id"]) / "map.yaml"
        rows.append({**r, **_bound_fields(kept_map, r, toolkit)} if kept_map.is_file() else r)
    many = []
    for k in range(1000):
        r = dict(rows[k % len(rows)])
        r["seed"] = 10_000 + k
        if k % 10 == 0:  # a tenth shown as failures, with their real kept pictures
            r.update(success=False, end="failure", failure=f"reason_{(k // 10) % REASONS}")
        many.append(r)
    write_table(big, many)
    (big / "rows.jsonl").unlink(missing_ok=True)
    t0 = time.perf_counter()
    page, n = build_report(big)
    (t / "report.html").write_text(page)
    dt = time.perf_counter() - t0
    html = t / "report-cli.html"
    wall, _, _ = _timed(
        [sys.executable, "-m", "pico_bt", "sweep", "report", str(big), "-o", str(html)]
    )
    cli = html.read_text(encoding="utf-8")
    pictures, plots = cli.count("<img "), cli.count('<svg class="plot')
    empty = cli.count(">no values</text>")
    want = min(MAX_PICTURES, 100 // REASONS) * REASONS
    print(
        f"report of {n} rows: `pico-bt sweep report` {wall:.2f} s end to end (target < 10 s), "
        f"build_report {dt:.2f} s in this process; {len(cli) / 1e6:.1f} MB, {pictures} pictures "
        f"embedded (of {want} expected: {MAX_PICTURES} per reason x {REASONS} reasons), "
        f"{plots} histograms ({empty} without values)"
    )
    if cli != page:
        print("  the command's page differs from build_report's: the bench measures another page")


def main() -> None:
    if len(sys.argv) == 5 and sys.argv[1] == "--runs-only":
        print(json.dumps(run_all(sys.argv[2], int(sys.argv[3]), Path(sys.argv[4]))))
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
    inside: dict[str, list[tuple[float, float]]] = {m: [] for m in METHODS}
    idle2: list[float] = []
    longest2: list[float] = []  # a two-worker sweep's busier worker: its phase of runs
    bare: list[tuple[float, float]] = []  # a bare start-up, once a tree a round
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        t = Path(tmp)
        for k in range(a.rounds):
            order = METHODS[k % len(METHODS) :] + METHODS[: k % len(METHODS)]
            for method in order:
                w = c = 0.0
                for family, n in counts.items():
                    out = t / f"{method}-{family}"
                    shutil.rmtree(out, ignore_errors=True)
                    dw, dc, di = measure(method, family, n, out)
                    w, c = w + dw, c + dc
                    inside[method].append(di)
                    if method == "sweep2":  # the worker that finished first waits
                        by = busy(out)
                        longest2.append(max(by.values()))
                        idle2.append(
                            max(by.values()) - min(by.values())
                            if len(by) == 2
                            else max(by.values())
                        )
                wall[method].append(w)
                cpu[method].append(c)
            bare.extend(startup() for _ in counts)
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
        iw = {m: sum(x[0] for x in v) for m, v in inside.items()}
        ic = {m: sum(x[1] for x in v) for m, v in inside.items()}
        print("  in the runs themselves (wall, CPU, waited = wall - CPU) and around them:")
        for m, label in (("runs", "runs"), ("sweep1", "sweep(1)")):
            print(
                f"    {label:9s} runs {iw[m]:6.1f} s  CPU {ic[m]:6.1f} s  waited "
                f"{iw[m] - ic[m]:5.1f} s;  around them {s[m] - iw[m]:5.1f} s (start-up, "
                f"dispatch, table)"
            )
        print(
            f"    the runs' CPU in the sweep's worker over a fresh process's: "
            f"{ic['sweep1'] / ic['runs'] - 1:+.1%}"
        )
        print(
            f"  sweep(2): its workers in jobs {iw['sweep2']:.1f} s (CPU {ic['sweep2']:.1f} s), "
            f"the worker that finished first then waited {sum(idle2):.1f} s (a run is indivisible)"
        )
        print(
            f"  scaling while the runs go (the sweep(1) worker's time in jobs over the busier "
            f"sweep(2) worker's, start-up and table left out): x{iw['sweep1'] / sum(longest2):.2f}"
        )
        # where the two-worker sweep's seconds go: around its runs (start-up, dispatch, table,
        # exit: paid once, whatever the workers), the busier worker's runs (the other worker
        # idles the tail), and what each costs the scaling
        around1, around2 = s["sweep1"] - iw["sweep1"], s["sweep2"] - sum(longest2)
        tail = sum(idle2) / 2  # what the tail adds to the busier worker's time over an even split
        even = iw["sweep2"] / 2
        print(
            f"  sweep(2) {s['sweep2']:.1f} s = around its runs {around2:.1f} s (sweep(1): "
            f"{around1:.1f} s) + its busier worker's runs {sum(longest2):.1f} s (an even split "
            f"{even:.1f} s + the tail {tail:.1f} s); the runs' CPU in two workers over one: "
            f"{ic['sweep2'] / ic['sweep1'] - 1:+.1%}; scaling without the tail "
            f"x{s['sweep1'] / (s['sweep2'] - tail):.2f}, without the tail and the time around "
            f"the runs (in both) x{iw['sweep1'] / even:.2f}"
        )
        bw, bc = sum(x[0] for x in bare), sum(x[1] for x in bare)
        print(
            f"  a bare start-up (a fresh process importing what a run needs, then exiting; once "
            f"a tree a round): {bw:.1f} s, CPU {bc:.1f} s; the time around the runs beyond it: "
            f"runs {s['runs'] - iw['runs'] - bw:+.1f} s, sweep(1) {around1 - bw:+.1f} s, "
            f"sweep(2) {around2 - bw:+.1f} s; in CPU (less hit by the load), around the runs "
            f"{sc['runs'] - ic['runs']:.1f} s, {sc['sweep1'] - ic['sweep1']:.1f} s and "
            f"{sc['sweep2'] - ic['sweep2']:.1f} s against the bare start-up's {bc:.1f} s"
        )
        report_1000([t / f"sweep1-{f}" for f in counts], t)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
