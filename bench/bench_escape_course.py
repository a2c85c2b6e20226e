"""Benchmark: the escape tree on course-style escape rooms (``map generate --style course``).

    python bench/bench_escape_course.py [--seeds A-B] [--profile realistic|emc2018] [--tree T]
        [--style course|default]

Each seed's room is generated, written as PNG + sidecar and loaded back through the
heightmap path (as a user's map would be), then run once under the profile with the same
seed. Prints one line per run and a summary: success rate, collisions, escape time (median
and worst, and the median ratio to the lower bound on the picture), and the failures with
their seeds and why they ended.

Targets (issue 9): realistic >= 99 % on 200 rooms, emc2018 >= 99 % on 50, 0 collisions.
Developed on seeds 0-99; report on seeds the behaviours were not tuned on (1000-1199).
``--style default`` runs today's generated family the same way (it must stay at 100 %).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import py_trees
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.core import keys
from pico_bt.missions.escape_room.course_rules import course_lower_bound
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.missions.generated import generate_map
from pico_bt.runtime.runner import MissionRunner, TickInfo
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.generation import MapGenerationError, write_map
from pico_bt.worlds.maps import load_map

PROJECT = Path(__file__).resolve().parents[1]


class LastLeaf:
    """Remembers the phase and the running leaf's feedback before the run ended."""

    def __init__(self) -> None:
        self.text = ""

    def __call__(self, info: TickInfo) -> None:
        tip = info.tree.tip()
        if tip is not None and tip is not info.tree.root:
            phase = py_trees.blackboard.Blackboard.storage.get(keys.PHASE, "")
            self.text = f"{phase}: {tip.name}: {tip.feedback_message}"


def seed_range(text: str) -> range:
    lo, _, hi = text.partition("-")
    return range(int(lo), int(hi or lo) + 1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000-1199", help="A-B, inclusive (default 1000-1199)")
    ap.add_argument("--profile", default="realistic")
    ap.add_argument("--tree", default=str(PROJECT / "trees" / "escape_room.yaml"))
    ap.add_argument("--style", default="course", choices=("course", "default"))
    ap.add_argument("--bound", action="store_true", help="also the ratio to the lower bound")
    ap.add_argument("--keep", help="write the maps and failed runs' maps to this folder")
    args = ap.parse_args()
    registry = default_registry()
    seeds = seed_range(args.seeds)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-course-") as tmp:
        folder = Path(args.keep) if args.keep else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for seed in seeds:
            try:
                doc = generate_map("escape_room", seed, args.style)
            except MapGenerationError as err:  # counted as a miss, the sweep goes on
                rows.append((seed, False, 0, 0.0, None, f"no map: {err}"))
                print(f"seed {seed:5d}: FAIL no map: {err}", flush=True)
                continue
            path = write_map(doc, folder / f"{args.style}-{seed}.yaml")
            world = load_map(path)
            py_trees.blackboard.Blackboard.clear()  # each run starts from a clean blackboard
            loaded = load_tree(Path(args.tree), registry)
            io = SimIO(world, profile=args.profile, seed=seed)
            runner = MissionRunner(loaded.root, io, time_limit_s=300.0, seed=seed)
            last = LastLeaf()
            runner.add_observer(last)
            t0 = time.perf_counter()
            outcome = runner.run()
            wall = time.perf_counter() - t0
            x, y, _ = io.truth.pose
            escaped = past_finish_line(world, x, y)
            ok = outcome.status == Status.SUCCESS and escaped and io.truth.collisions == 0
            ratio = None
            if args.bound and args.style == "course":
                s = doc["start"]
                bound = course_lower_bound(
                    doc["image"],
                    doc["resolution"],
                    np.array([s["x"], s["y"]]),
                    np.asarray(doc["annotations"]["finish_line"], dtype=float),
                )
                ratio = outcome.sim_time / (bound / 0.5)
            result = outcome.result if ok else f"{outcome.result} [last: {last.text}]"
            rows.append((seed, ok, io.truth.collisions, outcome.sim_time, ratio, result))
            print(
                f"seed {seed:5d}: {'ok  ' if ok else 'FAIL'} sim {outcome.sim_time:6.1f} s "
                f"wall {wall:5.2f} s collisions {io.truth.collisions}"
                + (f" time/bound {ratio:.2f}" if ratio is not None else "")
                + ("" if ok else f"  {result}"),
                flush=True,
            )
    n = len(rows)
    good = [r for r in rows if r[1]]
    times = [r[3] for r in good]
    print(
        f"\n{args.style} style, {args.profile}, seeds {seeds.start}-{seeds.stop - 1}: {len(good)}/{n} escaped "
        f"({100.0 * len(good) / n:.1f} %), collisions {sum(r[2] for r in rows)} "
        f"(in {sum(1 for r in rows if r[2])} runs)"
    )
    if times:
        print(f"escape time: median {statistics.median(times):.1f} s, worst {max(times):.1f} s")
    ratios = [r[4] for r in good if r[4] is not None]
    if ratios:
        print(f"escape time / lower bound: median {statistics.median(ratios):.2f}")
    for seed, ok, coll, sim, _, result in rows:
        if not ok:
            print(f"  FAILED seed {seed}: {result} (collisions {coll}, sim {sim:.1f} s)")
    return 0 if len(good) == n else 1


if __name__ == "__main__":
    sys.exit(main())
