"""What the rosbridge costs per tick: the same runs direct on the simulator and over the bridge.

Each bundled tree's default run (seed 0, the realistic profile) three ways:

* direct: ``pico-bt run TREE`` (``SimIO`` in the process);
* over the bridge, server in its own process: ``pico-bt sim serve --lockstep`` (as a user
  runs it) and the tree through ``BridgeIO`` on loopback, as ``pico-bt run TREE --robot
  pico --bridge ws://127.0.0.1:PORT`` does;
* over the bridge, server on a thread of the same process (what the tests do).

It prints wall time per tick, the time the bridge adds per tick (target <= 2 ms) and the
ratio to the direct run, whether each run succeeded, and the bridge run's end against the
direct one. Run: ``python bench/bench_bridge.py`` (about a minute).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import py_trees

from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
from pico_bt.cli.sim import resolve_map, served_topics
from pico_bt.robots.bridge import BridgeIO
from pico_bt.robots.profiles import load_profile
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.sim.server import SimServer
from pico_bt.sim.simio import SimIO
from pico_bt.worlds.maps import load_map

ROOT = Path(__file__).resolve().parent.parent
TREES = ("escape_room", "hospital")
ROBOT = "pico"
TARGET_MS = 2.0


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


def with_server_process(tree: str) -> dict[str, Any]:
    map_path = resolve_map(tree)
    cmd = [sys.executable, "-m", "pico_bt", "sim", "serve", "--lockstep", "--port", "0"]
    cmd += ["--robot", ROBOT, "--map", str(map_path), "--seed", "0"]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert server.stdout is not None
        line = server.stdout.readline()  # "serving ... on ws://127.0.0.1:PORT (...)"
        url = next(w for w in line.split() if w.startswith("ws://"))
        return over_bridge(url, tree)
    finally:
        server.terminate()
        server.wait(10)


def with_server_thread(tree: str) -> dict[str, Any]:
    world = load_map(resolve_map(tree))
    sim = SimIO(world, "realistic", 0)
    with SimServer(sim, served_topics(load_profile(ROBOT)), port=0, lockstep=True) as server:
        return over_bridge(server.url, tree)


def per_tick_ms(summary: dict[str, Any]) -> float:
    return 1e3 * summary["wall_time_s"] / max(1, summary["ticks"])


def main() -> None:
    print(
        f"{'run':34} {'ticks':>6} {'sim s':>7} {'wall s':>7} {'ms/tick':>8} {'+ms/tick':>9} {'x direct':>9}  result"
    )
    worst = 0.0
    for tree in TREES:
        direct = run(tree, make_sim_io)
        base = per_tick_ms(direct)
        rows = {
            f"{tree} direct": direct,
            f"{tree} bridge (server process)": with_server_process(tree),
            f"{tree} bridge (server thread)": with_server_thread(tree),
        }
        for name, s in rows.items():
            ms = per_tick_ms(s)
            added = ms - base
            if "process" in name:
                worst = max(worst, added)
            print(
                f"{name:34} {s['ticks']:6d} {s['sim_time_s']:7.1f} {s['wall_time_s']:7.2f} "
                f"{ms:8.2f} {added:9.2f} {ms / base:9.2f}  "
                f"{'SUCCESS' if s['success'] else 'FAILED'}: {s['result'][:60]}"
            )
    verdict = "meets" if worst <= TARGET_MS else "misses"
    print(
        f"\nadded per tick over loopback (server process, worst): {worst:.2f} ms; {verdict} the {TARGET_MS:g} ms target"
    )


if __name__ == "__main__":
    main()
