"""What the rosbridge costs per tick: the simulator direct and served over rosbridge, side by side.

1. The cost per tick (the target: <= 2 ms added). A control loop without a tree (read the
   scan, odometry and effort; send a command; wait one 0.1 s period, as ``MissionRunner``
   does) runs against ``SimIO`` in the process and against ``pico-bt sim serve --lockstep``
   in its own process through ``BridgeIO`` on loopback, in ``BLOCKS`` alternating blocks of
   ``TICKS`` ticks, so both see the same load on a shared machine. It prints the median
   wall time and CPU time (both processes) per tick of each, what the bridge adds and the
   ratio. Wall time is what the target is about; CPU time is what the bridge costs whatever
   else runs on the machine (each tick hands over between processes and threads four
   times, and a loaded machine makes each handover wait for a core). The 10th percentile
   of single ticks shows the least disturbed ones.
2. The missions end to end: each bundled mission's default run (seed 0) direct and over the
   bridge, as ``pico-bt run TREE --robot pico --bridge ws://127.0.0.1:PORT`` does: ticks,
   sim time, wall time per tick, the ratio, and whether it succeeded (scored on the ground
   truth the server publishes).

Run: ``python bench/bench_bridge.py`` (a few minutes; Linux, for the server's CPU time).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import py_trees

from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
from pico_bt.cli.sim import resolve_map
from pico_bt.core.io import RobotIO
from pico_bt.robots.bridge import BridgeIO
from pico_bt.robots.profiles import load_profile
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.sim.simio import SimIO
from pico_bt.worlds.maps import load_map

ROOT = Path(__file__).resolve().parent.parent
TREES = ("escape_room", "hospital")
ROBOT = "pico"
TARGET_MS = 2.0
TICKS = 300  # per block
BLOCKS = 5  # per side, alternating
PERIOD_S = 0.1


def cpu_s(pid: int) -> float:
    """User + system CPU time of a process so far (Linux ``/proc``), s."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@contextmanager
def server_process(map_path: Path) -> Iterator[tuple[str, int]]:
    cmd = [sys.executable, "-m", "pico_bt", "sim", "serve", "--lockstep", "--port", "0"]
    cmd += ["--robot", ROBOT, "--map", str(map_path), "--seed", "0"]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert server.stdout is not None
        line = server.stdout.readline()  # "serving ... on ws://127.0.0.1:PORT (...)"
        yield next(w for w in line.split() if w.startswith("ws://")), server.pid
    finally:
        server.terminate()
        server.wait(10)


def block(
    io: RobotIO, server_pid: int | None, ticks: list[float] | None = None
) -> tuple[float, float]:
    """Wall and CPU seconds per tick of ``TICKS`` ticks of a tree-less control loop; each
    tick's wall time is appended to ``ticks``."""
    c0, w0 = time.process_time(), time.perf_counter()
    s0 = cpu_s(server_pid) if server_pid else 0.0
    for k in range(TICKS):
        t0 = time.perf_counter()
        io.read_laser_data()
        io.read_odometry_data()
        io.read_control_effort()
        io.send_base_reference(0.0, 0.0, 0.3 if k % 40 < 20 else -0.3)  # turn in place
        io.sleep(PERIOD_S)
        if ticks is not None:
            ticks.append(time.perf_counter() - t0)
    wall = time.perf_counter() - w0
    cpu = time.process_time() - c0 + ((cpu_s(server_pid) - s0) if server_pid else 0.0)
    return wall / TICKS, cpu / TICKS


def per_tick() -> None:
    map_path = resolve_map("escape_room")
    direct_io = SimIO(load_map(map_path), "realistic", 0)
    direct: list[tuple[float, float]] = []
    bridged: list[tuple[float, float]] = []
    direct_ticks: list[float] = []
    bridged_ticks: list[float] = []
    with server_process(map_path) as (url, pid), BridgeIO.open(url, load_profile(ROBOT)) as io:
        block(direct_io, None), block(io, pid)  # warm-up
        for _ in range(BLOCKS):
            direct.append(block(direct_io, None, direct_ticks))
            bridged.append(block(io, pid, bridged_ticks))
    print(f"1. per tick, {BLOCKS} alternating blocks of {TICKS} ticks (medians), ms:")
    print(f"   {'':28} {'wall':>7} {'+wall':>7} {'x':>5} {'cpu':>7} {'+cpu':>7} {'x':>5}")
    base_w = statistics.median(w for w, _ in direct)
    base_c = statistics.median(c for _, c in direct)
    for name, rows in (("direct (SimIO)", direct), ("over the bridge (loopback)", bridged)):
        w = statistics.median(r[0] for r in rows)
        c = statistics.median(r[1] for r in rows)
        print(
            f"   {name:28} {1e3 * w:7.2f} {1e3 * (w - base_w):7.2f} {w / base_w:5.2f} "
            f"{1e3 * c:7.2f} {1e3 * (c - base_c):7.2f} {c / base_c:5.2f}"
        )
    added = 1e3 * (statistics.median(r[0] for r in bridged) - base_w)
    verdict = "meets" if added <= TARGET_MS else "misses"
    print(f"   added wall time per tick: {added:.2f} ms; {verdict} the {TARGET_MS:g} ms target")
    # the least disturbed ticks: what a machine nobody else uses would see, roughly
    q = [statistics.quantiles(t, n=10)[0] for t in (direct_ticks, bridged_ticks)]
    print(
        f"   10th percentile of single ticks: direct {1e3 * q[0]:.2f}, bridge {1e3 * q[1]:.2f}, "
        f"added {1e3 * (q[1] - q[0]):.2f} ms"
    )


def run(tree: str, make_io: Callable[..., Any]) -> dict[str, Any]:
    py_trees.blackboard.Blackboard.clear()
    with tempfile.TemporaryDirectory() as out:
        options = RunOptions(tree=ROOT / "trees" / f"{tree}.yaml", out=Path(out), progress=False)
        return run_mission(options, behaviour_registry(), make_io, mission_registry())


def over_bridge(tree: str) -> dict[str, Any]:
    opened: list[BridgeIO] = []

    def make_io(world: Any, profile: str, seed: int) -> BridgeIO:
        opened.append(BridgeIO.open(url, load_profile(ROBOT)))
        return opened[-1]

    with server_process(resolve_map(tree)) as (url, _):
        try:
            return run(tree, make_io)
        finally:
            for io in opened:
                io.close()


def missions() -> None:
    print("\n2. the missions' default runs (seed 0):")
    print(f"   {'run':28} {'ticks':>6} {'sim s':>6} {'wall s':>7} {'ms/tick':>8} {'x':>5}  result")
    for tree in TREES:
        base = run(tree, make_sim_io)
        for name, s in ((f"{tree} direct", base), (f"{tree} over the bridge", over_bridge(tree))):
            ms = 1e3 * s["wall_time_s"] / s["ticks"]
            ratio = s["wall_time_s"] / base["wall_time_s"]
            print(
                f"   {name:28} {s['ticks']:6d} {s['sim_time_s']:6.1f} {s['wall_time_s']:7.2f} "
                f"{ms:8.2f} {ratio:5.2f}  {'SUCCESS' if s['success'] else 'FAILED'}: "
                f"{s['result'][:50]}"
            )


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    per_tick()
    missions()
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
