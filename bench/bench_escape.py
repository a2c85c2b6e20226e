"""Benchmark: a whole escape-room run, real-time factor and escape time vs the lower bound.

    python bench/bench_escape.py [--seeds N]

Targets (issue 2): at least 50x faster than real time with the run log off; escape time at
most 2x the lower bound on the default room (the shortest collision-free path to beyond the
finish line at 0.5 m/s, from ``pico_bt.missions.escape_room.bound.escape_lower_bound``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import py_trees
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.missions.escape_room.bound import escape_lower_bound
from pico_bt.runtime.runner import MissionRunner
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.maps import load_map

PROJECT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--map", default=str(PROJECT / "maps" / "escape_room.yaml"))
    args = ap.parse_args()
    world = load_map(args.map)
    length, bound_s = escape_lower_bound(world)
    print(f"map {Path(args.map).name}: lower bound {length:.2f} m = {bound_s:.1f} s at 0.5 m/s")
    registry = default_registry()
    for profile in ("emc2018", "realistic"):
        factors, ratios = [], []
        for seed in range(args.seeds):
            py_trees.blackboard.Blackboard.clear()  # each run starts from a clean blackboard
            loaded = load_tree(PROJECT / "trees" / "escape_room.yaml", registry)
            io = SimIO(world, profile=profile, seed=seed)
            runner = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=seed)
            t0 = time.perf_counter()
            outcome = runner.run()
            wall = time.perf_counter() - t0
            ok = outcome.status == Status.SUCCESS and io.truth.collisions == 0
            factors.append(outcome.sim_time / wall)
            ratios.append(outcome.sim_time / bound_s)
            print(
                f"  {profile:9s} seed {seed}: {'ok  ' if ok else 'FAIL'} sim {outcome.sim_time:5.1f} s "
                f"wall {wall:5.2f} s  real-time x{outcome.sim_time / wall:5.0f}  "
                f"time / lower bound {outcome.sim_time / bound_s:.2f}"
            )
        print(
            f"{profile}: median real-time factor x{statistics.median(factors):.0f} (target >= 50), "
            f"median escape time / lower bound {statistics.median(ratios):.2f} (target <= 2.0)"
        )


if __name__ == "__main__":
    main()
