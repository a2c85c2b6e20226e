"""Exploration time over the tour lower bound, and where the time goes, from hospital sweeps.

    python bench/bench_exploration.py SWEEP_DIR [SWEEP_DIR_AFTER] [--worst N]

A sweep's ``bound_ratio`` divides the whole mission's time by the time of the tour lower
bound (``pico_bt.missions.hospital.bound``: from the start into every room and back, at
0.5 m/s); but the bound is a tour of phase 1 only: the search for the object (phase "go to
room") is not in it. This prints, per run kept in the sweep (``--keep all``), the
*exploration ratio*: the time until the "go to room" phase starts (exploring, returning,
parking) over the bound's time, which is the figure issue 13's targets are about (median
<= 1.5, max <= 1.9); then the time per tree leaf (the moving leaf running each tick), mean
over the runs, so the next person sees where the time goes; and the runs where the corridor
drive's net acted (``ExploreCorridor(drive_on_m)``: its farthest stop reached with wall
unseen, the drive went on; a run it failed ends ``walls_unseen``). Given two sweeps (before and
after, the same maps and seeds) it prints both side by side with the ratio of the medians.
``--worst N`` (default 3) prints, per sweep, its N highest exploration ratios with each run's
own leaf table (its seconds beside the median run's), so the run giving the max and where its extra
time went are on the page.
"""

from __future__ import annotations

import collections
import json
import statistics
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.core.io import MAX_TRANSLATION
from pico_bt.review.runlog import read_run_log

SEARCH_PHASE = "go to room"
# leaves RUNNING beside the moving one all along (in a Parallel): ticked after it, they would
# take its seconds (the door stack's watch took 84 % of the default family's)
BACKGROUND = (
    "Localise",
    "TrackRoom",
    "MapOccupancy",
    "MapOccupancyOnceHandedOver",
    "WatchDoorStack",
    "GatherFeatures",
)
# the corridor drive's feedback on the tick its net acts (behaviours/hallway_drive.py)
NET_ACTED = "wall unseen at"


def moving_leaves(nodes: Sequence[Any]) -> set[int]:
    """The indices of the tree's leaves that may move PICO: no children, no safety layer,
    not a ``BACKGROUND`` type."""
    kids: dict[int, int] = collections.Counter(n.parent for n in nodes if n.parent is not None)
    return {
        n.index for n in nodes if not kids[n.index] and not n.is_safety and n.type not in BACKGROUND
    }


def run_times(log_path: Path) -> tuple[float, collections.Counter[str]]:
    """(seconds until the search phase, seconds per moving leaf until then) of one run log."""
    log = read_run_log(log_path)
    nodes = log.nodes
    leaves = moving_leaves(nodes)
    dt = 1.0 / (log.header.tick_hz or 10.0)
    per_leaf: collections.Counter[str] = collections.Counter()
    t = 0.0
    for rec in log.ticks:
        if rec.blackboard.get("/phase") == SEARCH_PHASE:
            break
        key = "(instant leaves only)"
        for i in rec.ticked:
            if i in leaves and rec.statuses[i] == Status.RUNNING:
                key = f"{nodes[i].type}: {nodes[i].name}"
        per_leaf[key] += dt
        t += dt
    return t, per_leaf


def sweep_times(folder: Path) -> dict[str, tuple[float, float, bool, collections.Counter[str]]]:
    """Per run id: (exploration s, bound s, success, seconds per leaf)."""
    out = {}
    for line in (folder / "rows.jsonl").read_text().splitlines():
        row = json.loads(line)
        log = folder / "runs" / row["run_id"] / "run.pblog"
        if not log.is_file() or not row.get("lower_bound_m"):
            continue
        t, leaves = run_times(log)
        key = f"{row['family']} s{row['seed']} {row.get('profile', '')}".rstrip()
        out[key] = (t, row["lower_bound_m"] / MAX_TRANSLATION, bool(row["success"]), leaves)
    return out


def net_acted(folder: Path) -> list[str]:
    """The runs of a sweep whose corridor drive went on past its farthest stop (``NET_ACTED``
    in a node's feedback), with each run's success, how the tree ended and why."""
    out = []
    for line in (folder / "rows.jsonl").read_text().splitlines():
        row = json.loads(line)
        log = folder / "runs" / row["run_id"] / "run.pblog"
        if not log.is_file():
            continue
        if any(NET_ACTED in f for rec in read_run_log(log).ticks for f in rec.feedback):
            ok = "success" if row["success"] else "no success"
            out.append(f"s{row['seed']} {ok}, tree {row.get('end')} ({row.get('failure')})")
    return out


def summary(runs: dict[str, tuple[float, float, bool, collections.Counter[str]]]) -> str:
    ratios = [t / b for t, b, ok, _ in runs.values() if ok]
    if not ratios:
        return "no successful run with a log"
    return (
        f"{len(ratios)} successful runs: exploration ratio median {statistics.median(ratios):.3f},"
        f" max {max(ratios):.3f}, min {min(ratios):.3f}"
    )


def worst_runs(
    runs: dict[str, tuple[float, float, bool, collections.Counter[str]]], n: int
) -> None:
    """The ``n`` successful runs with the highest exploration ratio, each with its leaves'
    seconds beside the median over all successful runs."""
    ok = {k: v for k, v in runs.items() if v[2]}
    if not ok or n <= 0:
        return
    names = set().union(*(v[3] for v in ok.values()))
    median = {k: statistics.median(v[3][k] for v in ok.values()) for k in names}
    for key in sorted(ok, key=lambda k: ok[k][0] / ok[k][1], reverse=True)[:n]:
        t, bound, _, leaves = ok[key]
        print(f"  worst: {key}: ratio {t / bound:.3f} ({t:.1f} s over a bound of {bound:.1f} s)")
        for leaf, v in leaves.most_common(8):
            print(f"      {leaf:68s} {v:6.1f} s  (median run {median[leaf]:5.1f} s)")


def leaf_table(runs: dict[str, tuple[float, float, bool, collections.Counter[str]]]) -> None:
    total: collections.Counter[str] = collections.Counter()
    for _, _, _, leaves in runs.values():
        total.update(leaves)
    n = max(len(runs), 1)
    whole = sum(total.values()) or 1.0
    for k, v in total.most_common(16):
        print(f"    {k:70s} {v / n:6.1f} s  {100 * v / whole:5.1f} %")


def main(argv: list[str]) -> int:
    worst = 3
    if "--worst" in argv:
        i = argv.index("--worst")
        if i + 1 >= len(argv) or not argv[i + 1].isdigit():
            print(f"--worst needs a count of runs (a whole number >= 0), not {argv[i + 1 : i + 2]}")
            return 2
        worst = int(argv[i + 1])
        argv = argv[:i] + argv[i + 2 :]
    if not 1 <= len(argv) <= 2:
        print(__doc__)
        return 2
    sweeps = [sweep_times(Path(a)) for a in argv]
    for name, runs in zip(argv, sweeps, strict=True):
        print(f"{name}: {summary(runs)}")
        leaf_table(runs)
        worst_runs(runs, worst)
        acted = net_acted(Path(name))
        print(f"    the corridor drive's net acted in {len(acted)} run(s): {'; '.join(acted)}")
    if len(sweeps) == 2:
        a, b = sweeps
        print(f"{'run':40s} {'before':>8s} {'after':>8s}  ok before/after")
        for key in sorted(set(a) & set(b)):
            ra, rb = a[key][0] / a[key][1], b[key][0] / b[key][1]
            print(f"{key:40s} {ra:8.3f} {rb:8.3f}  {a[key][2]}/{b[key][2]}")
        both = [k for k in set(a) & set(b) if a[k][2] and b[k][2]]
        if both:
            ma = statistics.median(a[k][0] / a[k][1] for k in both)
            mb = statistics.median(b[k][0] / b[k][1] for k in both)
            print(
                f"median exploration ratio on {len(both)} pairs: {ma:.3f} -> {mb:.3f} "
                f"(after / before {mb / ma:.3f})"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
