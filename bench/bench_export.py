"""``export`` benchmark: a 10-minute run to MCAP (target < 5 s and < 2x the run log's size).

    python bench/bench_export.py [--ticks N] [--rounds N]

1. The synthetic 10-minute hospital run of ``bench_runlog.py`` (6000 ticks at 10 Hz of the
   simulator's 1000-beam scans, odometry, true pose, a 129-node tree, a pose estimate
   changing every tick): the whole ``pico-bt export --mcap`` (reading the log, the series,
   writing), best of ``--rounds``; the file's size against the run log's. The same with
   ``--rosbag2`` (sqlite3) for comparison (no target).
2. A real run, for the mix of a full tree: the default hospital (seed 0) under the
   ``realistic`` and the ``hokuyo`` profiles (1081 beams), time and size ratio.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT / "bench"))

from bench_runlog import bench_log_size  # noqa: E402

from pico_bt.cli import main as cli  # noqa: E402

TARGET_S = 5.0  # s for a 10-minute run
TARGET_RATIO = 2.0  # MCAP size / run log size


def timed(argv: list[str], rounds: int, cleanup: Path) -> float:
    best = math.inf
    for _ in range(rounds):
        if cleanup.is_dir():
            shutil.rmtree(cleanup)
        elif cleanup.exists():
            cleanup.unlink()
        t0 = time.perf_counter()
        assert cli(argv) == 0
        best = min(best, time.perf_counter() - t0)
    return best


def report(name: str, log: Path, rounds: int, tmp: Path, ticks: int) -> None:
    mcap = tmp / f"{name}.mcap"
    bag = tmp / f"{name}_bag"
    t_mcap = timed(["export", str(log), "--mcap", str(mcap)], rounds, mcap)
    t_bag = timed(["export", str(log), "--rosbag2", str(bag)], rounds, bag)
    size, log_size = mcap.stat().st_size, log.stat().st_size
    bag_size = sum(f.stat().st_size for f in bag.rglob("*") if f.is_file())
    scale = 6000 / ticks
    print(
        f"{name}: {ticks} ticks, run log {log_size / 1e6:.2f} MB\n"
        f"  --mcap    {t_mcap:5.2f} s ({t_mcap * scale:.2f} s per 6000 ticks; target < {TARGET_S:.0f}: "
        f"{'PASS' if t_mcap * scale < TARGET_S else 'FAIL'}), {size / 1e6:.2f} MB = "
        f"{size / log_size:.2f}x the run log (target < {TARGET_RATIO:.0f}: "
        f"{'PASS' if size / log_size < TARGET_RATIO else 'FAIL'})\n"
        f"  --rosbag2 {t_bag:5.2f} s, {bag_size / 1e6:.2f} MB = {bag_size / log_size:.2f}x"
    )


def real_run(profile: str, tmp: Path) -> tuple[Path, int]:
    out = tmp / f"hospital-{profile}"
    code = cli(
        ["run", "trees/hospital.yaml", "--seed", "0", "--profile", profile, "--out", str(out)]
    )
    assert code in (0, 1)
    from pico_bt.review.runlog import read_run_log

    return out / "run.pblog", len(read_run_log(out / "run.pblog").ticks)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=6000)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        print("1. synthetic 10-minute run (bench_runlog.py):")
        log = bench_log_size(args.ticks, tmp)
        report("synthetic", log, args.rounds, tmp, args.ticks)
        print("2. real runs:")
        for profile in ("realistic", "hokuyo"):
            path, ticks = real_run(profile, tmp)
            report(f"hospital-{profile}", path, args.rounds, tmp, ticks)


if __name__ == "__main__":
    main()
