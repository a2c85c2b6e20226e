"""Benchmark: the missions under each single fault at its default strength.

For each mission, one sweep over generated maps (one per seed, default seeds 0-99) with every
fault of ``pico_bt.core.faults.KINDS`` as a fault set of its own, plus ``none`` as the
baseline and (``--extra``) the two latencies at 0.2 s, on two local workers; then a table per fault: runs, success with its Wilson 95 %
interval, runs with a collision, and the seeds that failed. Target: >= 95 % success and no
collision under each fault.

    python bench/bench_faults.py [--seeds 0-99] [--missions escape_room,hospital] [--out DIR]

The sweep folders stay in ``--out`` (default ``runs/bench-faults``): a re-run resumes them,
and ``pico-bt sweep report DIR/MISSION -o report.html`` shows the failures with pictures.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = 0.95


def main() -> None:
    from pico_bt.core.faults import KINDS, FaultSet
    from pico_bt.sweeps.stats import wilson
    from pico_bt.sweeps.table import read_table

    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="0-99")
    ap.add_argument("--missions", default="escape_room,hospital")
    ap.add_argument("--faults", default=",".join(KINDS), help="fault names, comma-separated")
    ap.add_argument("--out", default=str(ROOT / "runs" / "bench-faults"))
    ap.add_argument("--workers", default="2")
    ap.add_argument(
        "--extra",
        action="append",
        default=None,
        help="more fault sets (stronger strengths); default: both latencies at 0.2 s",
    )
    a = ap.parse_args()
    extra = a.extra if a.extra is not None else [
        "scan_latency:0.2s:jitter=0.1s", "command_latency:0.2s:jitter=0.05s"
    ]  # fmt: skip
    faults = [str(FaultSet.parse(f)) for f in ["none", *a.faults.split(","), *extra]]
    for mission in a.missions.split(","):
        out = Path(a.out) / mission
        cmd = [sys.executable, "-m", "pico_bt", "sweep", str(ROOT / "trees" / f"{mission}.yaml"),
               "--maps", f"generated:{mission}", "--seeds", a.seeds, "--workers", a.workers,
               "--no-bounds", "--quiet", "--out", str(out)]  # fmt: skip
        for f in faults:
            cmd += ["--faults", f]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=False)
        rows = read_table(out)
        print(
            f"\n{mission}: generated maps, seeds {a.seeds}, {len(rows)} runs in {time.perf_counter() - t0:.0f} s"
        )
        print(
            f"{'fault':40} {'runs':>5} {'success':>8} {'95 % interval':>15} {'collided':>8}  failed seeds"
        )
        for f in faults:
            group = [r for r in rows if r["faults"] == f]
            n = len(group)
            if n == 0:
                continue
            ok = sum(1 for r in group if r["success"])
            lo, hi = wilson(ok, n)
            coll = [r for r in group if int(r.get("collisions") or 0) > 0]
            failed = sorted(int(r["seed"]) for r in group if not r["success"])
            meets = ok / n >= TARGET and not coll
            print(
                f"{f:40} {n:>5} {ok / n:>8.1%} {lo:>7.1%}-{hi:<7.1%} {len(coll):>8}  "
                f"{' '.join(map(str, failed)) or '-'}{'' if meets else '   <- below target'}"
            )


if __name__ == "__main__":
    main()
