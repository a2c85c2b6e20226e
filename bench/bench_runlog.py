"""Benchmark of the run log and its viewer: recording overhead, log size, HTML size and open time.

    python bench/bench_runlog.py [--rounds N] [--hospital-rounds N] [--ticks N] [--no-browser]
                                 [--only overhead|escape|hospital|size|pairs] [--pairs N]

1. Recording overhead, on the escape room (trees/escape_room.yaml) and on the hospital
   mission (trees/hospital.yaml on maps/hospital.yaml: ~1040 ticks of a ~370-node tree), seed
   0, realistic profile: the same run with and without the log, as ``pico-bt run`` does it
   (``run_mission`` with the CLI's simulator factory), alternated in one process (which goes
   first alternates too), after one warm-up pair. Per run: the CPU time of the mission loop
   (``time.process_time`` around ``MissionRunner.run``: what this process computed, not the
   time other processes took the cores from it; the figure to trust on a shared machine; the
   log's last sync point, at its close, falls just outside: at most 10 ticks' encoding), its
   wall time (``summary.json``'s ``wall_time_s``, which includes closing the log), medians
   over the rounds, the ratios from those medians, and the log's size per tick. Then one more
   logged run with the recorder's parts timed (``PARTS``: the visitor, reading the tree,
   copying the blackboard, the scan encoding, the sync points' JSON, zlib and write), so the
   next person sees where the recording's time goes, and the recorder's own time a tick from
   the medians of its parts against the loop's CPU a tick without the log (steadier than the
   difference of two runs on a busy machine, but without what the recording costs the rest
   of the tick in caches). The load average is printed before and after. Target: <= 15 %
   added (CPU).
2. Log size of a synthetic hospital-sized run: 6000 ticks (10 min at 10 Hz) of the simulator's
   1000-beam scans, odometry, effort and true pose on maps/hospital.yaml (a scripted drive),
   with a 129-node tree whose running leaf changes its feedback every tick and a blackboard
   with a command, an exit estimate and a pose estimate changing every tick, a world model
   every 100 ticks, 8 phases and a safety take-over every 30 s. Target: <= 20 MB.
3. The HTML viewer of that log: its size (target <= 30 MB), the time from navigation to the
   page being ready in headless Chromium (target < 3 s), and the time to draw one tick
   (slider responsiveness).

``--only pairs``: the recording overhead as pairs of fresh ``pico-bt run`` processes (the
bundled escape room and hospital, seed 0), the run without the log and the run with it
started at the same moment, one process each, so the load of the moment falls on both
(``bench_tick.py --together`` pairs the baseline with this checkout instead, its log-off and
log-on runs at different moments: on a loaded machine its overhead swings by tens of points
from round to round). Per pair: the mission loop's main-thread CPU time a tick of each, their
ratio; the median of the pairs' ratios is the figure.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Status

from pico_bt.core.io import Command
from pico_bt.review.runlog import RunLogWriter, TickRecord, read_run_log, to_jsonable
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.worlds.maps import load_map

PROJECT = Path(__file__).resolve().parents[1]
MB = 1e6
TARGET_OVERHEAD = 0.15  # issue 13: recording overhead <= 15 % on both missions
TARGET_LOG_MB = 20.0
TARGET_HTML_MB = 30.0
TARGET_OPEN_S = 3.0


# --- 1. recording overhead -------------------------------------------------------------------


ESCAPE = (
    "escape run",
    PROJECT / "trees" / "escape_room.yaml",
    PROJECT / "maps" / "escape_room.yaml",
)
HOSPITAL = ("hospital run", PROJECT / "trees" / "hospital.yaml", PROJECT / "maps" / "hospital.yaml")


class LoopClock:
    """The mission loop's CPU time, wrapped around ``MissionRunner.run`` for the benchmark's
    lifetime (the runner itself is not changed): the process's (``time.process_time``, which
    counts numpy's OpenBLAS worker thread too, busy-waiting included) and the main thread's
    (``time.thread_time``: the one the tree, the simulator and the recording run in)."""

    def __init__(self) -> None:
        from pico_bt.runtime import runner

        self.cpu_s = self.thread_s = 0.0
        original = runner.MissionRunner.run
        clock = self

        def run(self: Any) -> Any:
            t0, t1 = time.process_time(), time.thread_time()
            try:
                return original(self)
            finally:
                clock.cpu_s = time.process_time() - t0
                clock.thread_s = time.thread_time() - t1

        runner.MissionRunner.run = run  # type: ignore[method-assign]


# the recorder's parts, timed in one extra logged run: (label, module, owner, attribute,
# clock); an owner of "" is a module function. Nested as indented. The two outer parts by the
# thread's CPU time (``time.thread_time``: a system call of ~3.5 us here, taken off each call;
# what the process waited for the cores is not in it), the inner ones, some of a few
# microseconds a call, by ``time.perf_counter`` (0.1 us; wall time: a call the process was
# descheduled in counts the other processes' milliseconds, so each call is capped at 5x the
# part's median)
PARTS = (
    ("whole observer (record + encoding + sync points)", "writer", "RunLogWriter", "__call__", "cpu"),
    ("  record: tree, events, blackboard", "writer", "TickRecorder", "record", "wall"),
    ("    blackboard copies and diffs", "writer", "TickRecorder", "board_changes", "wall"),
    ("  sync points: JSON, scans, zlib, write", "writer", "RunLogWriter", "sync", "cpu"),
    ("    scan encoding", "writer", "", "encode_scans", "wall"),
    ("    scan encoding", "writer", "", "encode_ranges", "wall"),
    ("    JSON text", "writer", "", "json_text", "wall"),
    ("visitor: each ticked node at its visit", "writer", "_Capture", "run", "wall"),
)  # fmt: skip


OBSERVER, SYNC, VISITOR = PARTS[0][0], PARTS[3][0], PARTS[-1][0]


def _call_cost(clock: Any) -> float:
    """The median time one call of ``clock`` adds to an interval it measures."""
    gaps = []
    for _ in range(201):
        t0 = clock()
        gaps.append(clock() - t0)
    return statistics.median(gaps)


def timed_parts(run: Any, ticks_of: Any) -> list[tuple[str, float, float, int]]:
    """``run()`` with the recorder's parts timed (``PARTS``): per part its label,
    microseconds a tick, median microseconds a call, and calls."""
    import importlib

    calls: dict[str, list[float]] = {}
    undo: list[tuple[Any, str, Any]] = []
    clocks = {"cpu": time.thread_time, "wall": time.perf_counter}
    cost = {name: _call_cost(clock) for name, clock in clocks.items()}
    for label, module_name, owner_name, attr, clock_name in PARTS:
        module = importlib.import_module(f"pico_bt.review.runlog.{module_name}")
        owner = getattr(module, owner_name) if owner_name else module
        original = getattr(owner, attr, None)
        if original is None:
            continue
        spent = calls.setdefault(label, [])

        def wrapped(
            *a: Any,
            _f: Any = original,
            _spent: list[float] = spent,
            _clock: Any = clocks[clock_name],
            _cost: float = cost[clock_name],
            **k: Any,
        ) -> Any:
            t0 = _clock()
            try:
                return _f(*a, **k)
            finally:
                _spent.append(max(_clock() - t0 - _cost, 0.0))

        undo.append((owner, attr, original))
        setattr(owner, attr, wrapped)
    try:
        summary = run()
    finally:
        for owner, attr, original in reversed(undo):
            setattr(owner, attr, original)
    ticks = max(int(ticks_of(summary)), 1)
    out = []
    for label, *_, clock_name in PARTS:
        times = calls.pop(label, None)
        if times:
            median = statistics.median(times)
            total = sum(times) if clock_name == "cpu" else sum(min(t, 5.0 * median) for t in times)
            out.append((label, total / ticks * 1e6, median * 1e6, len(times)))
    return out


CLOCK: LoopClock | None = None


def timed_run(
    tree: Path, map_path: Path, out: Path, log: bool
) -> tuple[float, float, float, dict[str, Any]]:
    """One run as ``pico-bt run TREE --map MAP --out OUT [--no-log] --quiet`` does it: the
    mission loop's wall time, process CPU time and main-thread CPU time, and the summary."""
    from pico_bt.behaviours import default_registry
    from pico_bt.cli.common import make_sim_io as _make_sim_io

    global CLOCK
    if CLOCK is None:
        CLOCK = LoopClock()
    py_trees.blackboard.Blackboard.clear()
    options = RunOptions(tree=tree, map=map_path, out=out, log=log, progress=False)
    summary = run_mission(options, default_registry(), _make_sim_io)
    py_trees.blackboard.Blackboard.clear()
    return float(summary["wall_time_s"]), CLOCK.cpu_s, CLOCK.thread_s, summary


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} ({os.cpu_count()} cores)"


def bench_overhead(
    which: tuple[str, Path, Path], rounds: int, tmp: Path, *, must_succeed: bool = True
) -> float:
    """Median CPU and wall time of the mission loop with and without the log, alternating
    which goes first, in this process; the added fraction (CPU)."""
    label, tree, map_path = which
    base = tmp / tree.stem
    print(f"1. {label}: {load()}")
    timed_run(tree, map_path, base / "warm1", True)  # imports, caches
    timed_run(tree, map_path, base / "warm0", False)
    cpu: dict[bool, list[float]] = {True: [], False: []}
    thread: dict[bool, list[float]] = {True: [], False: []}
    wall: dict[bool, list[float]] = {True: [], False: []}
    outcomes: set[str] = set()
    ticks_seen: set[int] = set()
    for k in range(rounds):
        for log in (k % 2 == 0, k % 2 != 0):  # alternate which goes first
            out = base / f"r{k}{int(log)}"
            w, c, th, summary = timed_run(tree, map_path, out, log)
            if must_succeed:
                assert summary["success"], summary["result"]
            result = str(summary["result"]).replace(str(out), "OUT")
            outcomes.add(f"{'success' if summary['success'] else 'FAILED'}: {result}")
            ticks_seen.add(int(summary["ticks"]))
            cpu[log].append(c)
            thread[log].append(th)
            wall[log].append(w)
    ticks = max(ticks_seen)
    log_path = base / "r01" / "run.pblog"
    run_log = read_run_log(log_path)
    nodes = len(run_log.nodes)
    size = log_path.stat().st_size
    print(f"   {ticks} ticks, {nodes} nodes; median of {rounds} runs each, alternated:")
    if len(ticks_seen) > 1:
        print(f"   TICK COUNTS DIFFER between runs: {sorted(ticks_seen)} (not deterministic?)")
    for line in sorted(outcomes):
        print(f"   {line[:110]}")
    ratio = 0.0
    for clock, values in (("CPU ", cpu), ("main thread CPU", thread), ("wall", wall)):
        on, off = statistics.median(values[True]), statistics.median(values[False])
        added = on / off - 1.0
        if clock == "CPU ":
            ratio = added
        spread = ", ".join(
            f"{'with' if key else 'without'} {min(v) * 1e3:.0f}..{max(v) * 1e3:.0f}"
            for key, v in sorted(values.items(), reverse=True)
        )
        print(
            f"   mission loop {clock:15s}  without log {off * 1e3:7.0f} ms   with log {on * 1e3:7.0f} ms"
            f"   added {added:+.1%} ({(on - off) / ticks * 1e6:.0f} us/tick; spread {spread} ms)"
        )
    # the same-run ratios pair by pair (round k's two runs), for how far the median holds
    for clock, values in (("CPU", cpu), ("main thread CPU", thread)):
        pairs = sorted(a / b - 1.0 for a, b in zip(values[True], values[False], strict=True))
        print(f"   {clock} added, pair by pair: " + ", ".join(f"{p:+.1%}" for p in pairs))
    print(
        f"   log {size / 1e3:.0f} kB = {size / ticks:.0f} B/tick "
        f"({size / ticks * 6000 / MB:.1f} MB for 6000 ticks, 10 min at 10 Hz)"
    )
    parts = timed_parts(
        lambda: timed_run(tree, map_path, base / "parts", True)[3], lambda s: s["ticks"]
    )
    print("   where the recording goes (one more logged run, parts timed; us a tick, a call):")
    for part, us, call, _ in parts:
        print(f"   {us:8.1f} us {call:8.1f} us  {part}")
    # the recorder's own time by medians, steadier than the difference of two runs on a busy
    # machine: the observer on a tick without a sync point (its median call), the sync points
    # (their median, as often as they came), the visitor (its calls); against the loop's CPU
    # a tick without the log (cache effects on the rest of the tick are not in it)
    got = {part: (call, n) for part, _, call, n in parts}
    if OBSERVER in got and SYNC in got and VISITOR in got:
        own = (
            got[OBSERVER][0]
            + (got[SYNC][0] * got[SYNC][1] + got[VISITOR][0] * got[VISITOR][1]) / ticks
        )
        off = statistics.median(cpu[False]) / ticks * 1e6
        print(
            f"   the recorder's own time by medians: {own:.0f} us a tick = {own / off:.1%} of "
            f"the loop's CPU a tick without the log ({off:.0f} us)"
        )
    verdict = "PASS" if ratio <= TARGET_OVERHEAD else "FAIL"
    print(f"   target <= {TARGET_OVERHEAD:.0%} added (CPU): {verdict}; {load()}")
    return ratio


# --- 1b. the recording overhead by pairs of processes run side by side ---------------------

PAIR_CHILD = """
import json, sys, time
from pico_bt.runtime import runner
_run = runner.MissionRunner.run
def run(self):
    t0, t1 = time.thread_time(), time.process_time()
    try:
        return _run(self)
    finally:
        with open({cpu!r}, "w") as f:
            json.dump({{"thread_s": time.thread_time() - t0, "cpu_s": time.process_time() - t1,
                       "ticks": self.ticks}}, f)
runner.MissionRunner.run = run
from pico_bt.cli import main
sys.exit(main({args!r}))
"""


def bench_pairs(which: tuple[str, Path, Path], pairs: int, tmp: Path) -> float:
    """The median over ``pairs`` of (with log / without log - 1) of the mission loop's
    main-thread CPU a tick, the two runs of each pair in two processes started together."""
    import json
    import subprocess
    import sys

    label, tree, map_path = which
    print(f"1b. {label}, {pairs} pairs run side by side: {load()}", flush=True)
    ratios: list[float] = []
    cpu_ratios: list[float] = []
    per_tick: dict[bool, list[float]] = {True: [], False: []}
    for k in range(pairs):
        procs = {}
        for log in (False, True):
            out = tmp / f"pair-{tree.stem}-{k}-{int(log)}"
            args = ["run", str(tree), "--map", str(map_path), "--quiet", "--force"]
            args += ["--out", str(out)] + ([] if log else ["--no-log"])
            code = PAIR_CHILD.format(cpu=str(out) + "-cpu.json", args=args)
            child = subprocess.Popen(
                [sys.executable, "-c", code], cwd=PROJECT, stdout=subprocess.DEVNULL
            )
            procs[log] = (out, child)
        got = {}
        for log, (out, proc) in procs.items():
            if proc.wait(timeout=1800) != 0:
                raise SystemExit(f"{label}: the run {'with' if log else 'without'} log failed")
            got[log] = json.loads(Path(str(out) + "-cpu.json").read_text())
        if got[True]["ticks"] != got[False]["ticks"]:
            print(f"   pair {k}: TICK COUNTS DIFFER {got[False]['ticks']} {got[True]['ticks']}")
        for log in (False, True):
            per_tick[log].append(got[log]["thread_s"] / max(got[log]["ticks"], 1))
        ratios.append(got[True]["thread_s"] / got[False]["thread_s"] - 1.0)
        cpu_ratios.append(got[True]["cpu_s"] / got[False]["cpu_s"] - 1.0)
    ratio = statistics.median(ratios)
    off, on = statistics.median(per_tick[False]), statistics.median(per_tick[True])
    print(f"   main-thread CPU a tick, medians: without log {off * 1e3:.3f} ms, with log "
          f"{on * 1e3:.3f} ms ({got[True]['ticks']} ticks)")  # fmt: skip
    print("   added, pair by pair: " + ", ".join(f"{r:+.1%}" for r in ratios))
    print("   (process CPU, pair by pair: " + ", ".join(f"{r:+.1%}" for r in cpu_ratios) + ")")
    verdict = "PASS" if ratio <= TARGET_OVERHEAD else "FAIL"
    print(f"   median added {ratio:+.1%}; target <= {TARGET_OVERHEAD:.0%}: {verdict}; {load()}")
    return ratio


# --- 2. a synthetic hospital-sized log ---------------------------------------------------------

PHASES = 8
BRANCHES = 3
LEAVES = 4


def synthetic_tree() -> py_trees.behaviour.Behaviour:
    """129 nodes: a sequence of 8 phases, each a selector of 3 sequences of 4 leaves."""
    phases = []
    for p in range(PHASES):
        branches = [
            py_trees.composites.Sequence(
                f"Branch {p}.{b}",
                memory=True,
                children=[
                    py_trees.behaviours.Running(name=f"Leaf {p}.{b}.{k}") for k in range(LEAVES)
                ],
            )
            for b in range(BRANCHES)
        ]
        phases.append(py_trees.composites.Selector(f"Phase {p}", memory=False, children=branches))
    return py_trees.composites.Sequence("Mission", memory=True, children=phases)


def synthetic_statuses(k: int, n_ticks: int) -> tuple[tuple[int, ...], list[Status], int]:
    """Ticked nodes (visiting order), every node's status, and the running leaf, at tick k."""
    per_phase = 1 + BRANCHES * (1 + LEAVES)
    phase = min(PHASES - 1, k * PHASES // n_ticks)
    branch = (k // 60) % BRANCHES
    leaf = (k // 15) % LEAVES
    n = 1 + PHASES * per_phase
    st = [Status.INVALID] * n
    st[0] = Status.RUNNING
    ticked: list[int] = []
    for p in range(phase):
        st[1 + p * per_phase] = Status.SUCCESS
    base = 1 + phase * per_phase
    st[base] = Status.RUNNING
    for b in range(branch + 1):
        seq = base + 1 + b * (1 + LEAVES)
        if b < branch:
            st[seq] = Status.FAILURE
            st[seq + 1] = Status.FAILURE
            ticked += [seq + 1, seq]
        else:
            st[seq] = Status.RUNNING
            for j in range(leaf):
                st[seq + 1 + j] = Status.SUCCESS
            st[seq + 1 + leaf] = Status.RUNNING
            ticked += [seq + 1 + leaf, seq]
            running = seq + 1 + leaf
    ticked += [base, 0]
    return tuple(ticked), st, running


def bench_log_size(n_ticks: int, tmp: Path) -> Path:
    from pico_bt.sim.simio import SimIO

    world = load_map(PROJECT / "maps" / "hospital.yaml")
    io = SimIO(world, profile="realistic", seed=0)
    root = synthetic_tree()
    path = tmp / "hospital.pblog"
    writer = RunLogWriter(
        path,
        root,
        header={"tree": "synthetic hospital", "mission": "hospital", "tick_hz": 10.0,
                "walls": world.walls.tolist(), "start": [world.start.x, world.start.y, world.start.yaw]},
    )  # fmt: skip
    n_nodes = len(writer.recorder.table)
    feedback = [""] * n_nodes
    rooms: dict[str, Any] = {}
    rng = np.random.default_rng(0)
    write_s = 0.0
    prev_odom = prev_effort = None
    for k in range(n_ticks):
        t = io.now()
        laser, odom, effort = (
            io.read_laser_data(),
            io.read_odometry_data(),
            io.read_control_effort(),
        )
        ticked, statuses, running = synthetic_statuses(k, n_ticks)
        feedback[running] = (
            f"to the door: {5 - 0.01 * (k % 500):.2f} m, {rng.integers(-90, 90):+d} deg"
        )
        for i in ticked:
            if i != running and statuses[i] == Status.RUNNING:
                feedback[i] = "running"
        cmd = Command(0.3, 0.05 * math.sin(k / 17), 0.5 * math.sin(k / 30))
        board: dict[str, Any] = {
            "/command": to_jsonable(cmd),
            "/exit": to_jsonable({"centre": rng.normal(size=2), "normal": rng.normal(size=2), "width": 0.8}),
            "/pose_estimate": to_jsonable({"x": io.truth.pose[0] + 0.01, "y": io.truth.pose[1], "yaw": io.truth.pose[2]}),
        }  # fmt: skip
        if k % 100 == 0:
            rooms[f"room {len(rooms)}"] = {"door": rng.normal(size=4), "visited": True}
            board["/world_model"] = to_jsonable(rooms)
        events: list[dict[str, Any]] = []
        if k % (n_ticks // PHASES) == 0:
            board["/phase"] = f"phase {k * PHASES // n_ticks}"
            events.append({"kind": "phase", "phase": board["/phase"]})
        if k % 300 in (150, 158):  # a safety take-over of 0.8 s every 30 s
            on = k % 300 == 150
            board["/safety_active"] = on
            events.append(
                {"kind": "safety", "node": 0, "active": on, "message": "repulsing" if on else ""}
            )
        rec = TickRecord(
            tick=k,
            time=t,
            ticked=ticked,
            statuses=tuple(statuses),
            feedback=tuple(feedback),
            blackboard=board,
            laser=laser,
            odometry=odom if odom is not prev_odom else None,
            effort=effort if effort is not prev_effort else None,
            command=cmd,
            pose=io.truth.pose,
            events=tuple(events),
        )
        prev_odom, prev_effort = odom, effort
        t0 = time.perf_counter()
        writer.write_tick(rec)
        write_s += time.perf_counter() - t0
        io.send_base_reference(cmd.vx, cmd.vy, cmd.va)
        io.sleep(0.1)
    writer.close({"end": "synthetic"})
    size = path.stat().st_size
    t0 = time.perf_counter()
    log = read_run_log(path)
    read_s = time.perf_counter() - t0
    mm = sum(1 for r in log.ticks if r.laser is not None)
    print(
        f"2. synthetic hospital-sized log: {n_ticks} ticks, {n_nodes} nodes, {mm} scans of 1000 beams"
    )
    print(
        f"   size {size / MB:.2f} MB = {size / n_ticks:.0f} B/tick; "
        f"writing {write_s / n_ticks * 1e3:.3f} ms/tick; reading all {read_s:.2f} s"
    )
    scale = 6000 / n_ticks
    verdict = "PASS" if size * scale / MB <= TARGET_LOG_MB else "FAIL"
    print(
        f"   target <= {TARGET_LOG_MB:.0f} MB for 6000 ticks ({size * scale / MB:.2f} MB): {verdict}"
    )
    return path


# --- 3. the viewer -------------------------------------------------------------------------------


def bench_html(log_path: Path, tmp: Path, browser: bool) -> None:
    from pico_bt.review.html_viewer import browser_missing, headless_chromium, write_html

    t0 = time.perf_counter()
    html = tmp / "hospital.html"
    stats = write_html(log_path, html)
    build_s = time.perf_counter() - t0
    print(f"3. HTML viewer: {stats.html_bytes / MB:.2f} MB (built in {build_s:.2f} s)")
    verdict = "PASS" if stats.html_bytes / MB <= TARGET_HTML_MB else "FAIL"
    print(f"   target <= {TARGET_HTML_MB:.0f} MB: {verdict}")
    missing = browser_missing() if browser else "--no-browser"
    if missing:
        print(f"   open time not measured: {missing}")
        return
    from selenium.webdriver.support.ui import WebDriverWait

    opens: list[float] = []
    draws: list[float] = []
    for k in range(3):
        driver = headless_chromium(tmp / f"profile{k}")
        try:
            t0 = time.perf_counter()
            driver.get(html.as_uri())
            WebDriverWait(driver, 30).until(
                lambda d: d.execute_script(
                    "return document.body.dataset.ready || document.body.dataset.error"
                )
            )
            opens.append(time.perf_counter() - t0)
            err = driver.execute_script("return document.body.dataset.error || ''")
            assert not err, err
            ms = driver.execute_script(
                "const v = window.pbViewer, n = v.data.status.length, out = [];"
                "for (let k = 0; k < 60; k++) { const p = (k * 7919) % n;"
                "  const t0 = performance.now(); v.renderNow(p); out.push(performance.now() - t0); }"
                "return out;"
            )
            draws.extend(float(x) for x in ms)
        finally:
            driver.quit()
    print(
        f"   open in headless Chromium (navigation to ready): best {min(opens):.2f} s, "
        f"worst {max(opens):.2f} s of {len(opens)}"
    )
    print(
        f"   one tick drawn (60 random jumps x 3): median {statistics.median(draws):.1f} ms, "
        f"max {max(draws):.1f} ms"
    )
    verdict = "PASS" if max(opens) < TARGET_OPEN_S else "FAIL"
    print(f"   target open < {TARGET_OPEN_S:.0f} s: {verdict}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--rounds",
        type=int,
        default=15,
        help="escape runs with and without the log (short runs: the more the steadier)",
    )
    ap.add_argument(
        "--hospital-rounds", type=int, default=5, help="hospital runs with and without the log"
    )
    ap.add_argument("--ticks", type=int, default=6000, help="ticks of the synthetic hospital log")
    ap.add_argument("--no-browser", action="store_true", help="do not open the viewer")
    ap.add_argument(
        "--only",
        choices=("overhead", "escape", "hospital", "size", "pairs"),
        help="only the recording overhead (both runs, or one), or only the log size and viewer, "
        "or only the overhead by pairs of processes run side by side (--pairs)",
    )
    ap.add_argument(
        "--pairs", type=int, default=8, help="pairs of runs side by side (--only pairs), a mission"
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-runlog-") as name:
        tmp = Path(name)
        if args.only == "pairs":
            bench_pairs(ESCAPE, args.pairs, tmp)
            bench_pairs(HOSPITAL, max(args.pairs // 2, 1), tmp)
            return
        if args.only in (None, "overhead", "escape"):
            bench_overhead(ESCAPE, args.rounds, tmp)
        if args.only in (None, "overhead", "hospital"):
            # the hospital behaviours are work in progress: report a failed mission, time it all the same
            bench_overhead(HOSPITAL, args.hospital_rounds, tmp, must_succeed=False)
        if args.only in (None, "size"):
            log = bench_log_size(args.ticks, tmp)
            bench_html(log, tmp, not args.no_browser)


if __name__ == "__main__":
    main()
