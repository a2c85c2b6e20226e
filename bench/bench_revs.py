"""Per-tick cost of one mission's run at several commits, side by side (for bisecting a
slow-down).

    python bench/bench_revs.py REV [REV ...] [--mission escape|hospital] [--rounds 3] [--log]

Each REV is checked out into a temporary git worktree (removed at the end); every round runs
each commit's own ``pico-bt run`` of its bundled default mission tree (seed 0, log off unless
``--log``) in a fresh process, the commits in an order reversed every other round, so a load
change during the bench falls on all of them alike. Printed per commit: the median wall and CPU
milliseconds per tick (``bench_tick.run_side``: the mission loop only) and the tick count
(different counts: the commits took different decisions; the per-tick cost still compares),
and the CPU ratio to the first REV. Read ratios from one run, not absolute times.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_tick import MISSIONS, PROJECT, baseline_worktree, load, remove_worktree, run_side


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("revs", nargs="+", help="commits (the first is the reference)")
    ap.add_argument("--mission", choices=sorted(MISSIONS), default="escape")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--log", action="store_true", help="with the run log on")
    a = ap.parse_args()
    names = [
        subprocess.run(
            ["git", "-C", str(PROJECT), "rev-parse", "--short", rev],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
        for rev in a.revs
    ]
    print(f"before: {load()}", flush=True)
    wall: dict[str, list[float]] = {n: [] for n in names}
    cpu: dict[str, list[float]] = {n: [] for n in names}
    ticks: dict[str, set[int]] = {n: set() for n in names}
    with tempfile.TemporaryDirectory(prefix="pico-bt-bench-revs-") as tmp:
        roots = {n: baseline_worktree(n, Path(tmp)) for n in names}
        try:
            for r in range(a.rounds):
                order = names if r % 2 == 0 else names[::-1]
                for n in order:
                    out = Path(tmp) / f"{n}-{r}"
                    w, c, t = run_side(roots[n], MISSIONS[a.mission], a.log, out)
                    wall[n].append(w)
                    cpu[n].append(c)
                    ticks[n].add(t)
        finally:
            for root in roots.values():
                remove_worktree(root)
    print(f"after: {load()}")
    ref = statistics.median(cpu[names[0]])
    for n in names:
        c = statistics.median(cpu[n])
        print(
            f"{n}  wall {statistics.median(wall[n]):6.3f}  cpu {c:6.3f} ms/tick  "
            f"cpu x{ref / c:4.2f} of {names[0]}  ticks {sorted(ticks[n])}",
            flush=True,
        )


if __name__ == "__main__":
    main()
