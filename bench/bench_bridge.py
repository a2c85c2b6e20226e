"""What the rosbridge costs per tick: the same runs direct on the simulator and over the bridge.

Each bundled mission's default run (seed 0, the realistic profile) two ways:

* direct: ``pico-bt run TREE`` (``SimIO`` in the process);
* over the bridge: ``pico-bt sim serve --lockstep`` in its own process (as a user runs it)
  and the tree through ``BridgeIO`` on loopback, as ``pico-bt run TREE --robot pico
  --bridge ws://127.0.0.1:PORT`` does.

It prints, side by side, wall time per tick (the run loop, from the summary) and CPU time
per tick (both processes, setup included), what the bridge adds to each (target: <= 2 ms of
wall time per tick) and the ratio to the direct run, and whether each run succeeded. Each
figure is the best of ``REPEATS`` runs: the machine may be shared, and noise only adds.
Run: ``python bench/bench_bridge.py`` (a few minutes; Linux, for the server's CPU time).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees

from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
from pico_bt.cli.sim import resolve_map
from pico_bt.robots.bridge import BridgeIO
from pico_bt.robots.profiles import load_profile
from pico_bt.session.run import RunOptions, run_mission

ROOT = Path(__file__).resolve().parent.parent
TREES = ("escape_room", "hospital")
ROBOT = "pico"
TARGET_MS = 2.0
REPEATS = 3


def run(tree: str, make_io: Callable[..., Any]) -> dict[str, Any]:
    py_trees.blackboard.Blackboard.clear()
    with tempfile.TemporaryDirectory() as out:
        options = RunOptions(tree=ROOT / "trees" / f"{tree}.yaml", out=Path(out), progress=False)
        return run_mission(options, behaviour_registry(), make_io, mission_registry())


def bridge_factory(url: str, opened: list[BridgeIO]) -> Callable[..., Any]:
    def make_io(world: Any, profile: str, seed: int) -> BridgeIO:
        io = BridgeIO.open(url, load_profile(ROBOT))
        opened.append(io)
        return io

    return make_io


def over_bridge(url: str, tree: str) -> dict[str, Any]:
    opened: list[BridgeIO] = []
    try:
        return run(tree, bridge_factory(url, opened))
    finally:
        for io in opened:
            io.close()


def cpu_s(pid: int) -> float:
    """User + system CPU time of a process so far (Linux ``/proc``), s."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def direct(tree: str) -> Measured:
    c0 = time.process_time()
    summary = run(tree, make_sim_io)
    return Measured(summary, time.process_time() - c0)


def with_server_process(tree: str) -> Measured:
    map_path = resolve_map(tree)
    cmd = [sys.executable, "-m", "pico_bt", "sim", "serve", "--lockstep", "--port", "0"]
    cmd += ["--robot", ROBOT, "--map", str(map_path), "--seed", "0"]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert server.stdout is not None
        line = server.stdout.readline()  # "serving ... on ws://127.0.0.1:PORT (...)"
        url = next(w for w in line.split() if w.startswith("ws://"))
        c0, s0 = time.process_time(), cpu_s(server.pid)
        summary = over_bridge(url, tree)
        return Measured(summary, time.process_time() - c0, cpu_s(server.pid) - s0)
    finally:
        server.terminate()
        server.wait(10)


@dataclass(frozen=True)
class Measured:
    summary: dict[str, Any]
    client_cpu_s: float  # the whole run_mission call, setup included
    server_cpu_s: float = 0.0

    @property
    def ticks(self) -> int:
        return max(1, int(self.summary["ticks"]))

    @property
    def wall_ms(self) -> float:
        return 1e3 * self.summary["wall_time_s"] / self.ticks

    @property
    def cpu_ms(self) -> float:
        return 1e3 * (self.client_cpu_s + self.server_cpu_s) / self.ticks


def best(runs: list[Measured]) -> Measured:
    """The run with the least wall time per tick: the machine is shared, noise only adds."""
    return min(runs, key=lambda m: m.wall_ms)


def main() -> None:
    print(
        f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; best of {REPEATS}"
    )
    print(
        f"{'run':30} {'ticks':>6} {'sim s':>6} {'wall ms/tick':>13} {'+wall':>6} {'x':>5} "
        f"{'cpu ms/tick':>12} {'+cpu':>6} {'x':>5}  result"
    )
    worst = 0.0
    for tree in TREES:
        base = best([direct(tree) for _ in range(REPEATS)])
        bridged = best([with_server_process(tree) for _ in range(REPEATS)])
        for name, m in ((f"{tree} direct", base), (f"{tree} over the bridge", bridged)):
            s = m.summary
            print(
                f"{name:30} {m.ticks:6d} {s['sim_time_s']:6.1f} {m.wall_ms:13.2f} "
                f"{m.wall_ms - base.wall_ms:6.2f} {m.wall_ms / base.wall_ms:5.2f} "
                f"{m.cpu_ms:12.2f} {m.cpu_ms - base.cpu_ms:6.2f} {m.cpu_ms / base.cpu_ms:5.2f}  "
                f"{'SUCCESS' if s['success'] else 'FAILED'}: {s['result'][:50]}"
            )
        worst = max(worst, bridged.wall_ms - base.wall_ms)
    verdict = "meets" if worst <= TARGET_MS else "misses"
    print(
        f"\nadded wall time per tick over loopback (worst tree, best of {REPEATS}): {worst:.2f} ms; "
        f"{verdict} the {TARGET_MS:g} ms target (load average now {os.getloadavg()[0]:.1f})"
    )


if __name__ == "__main__":
    main()
