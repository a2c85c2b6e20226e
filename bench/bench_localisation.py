"""Localisation benchmark: time per scan match and accuracy on the CARMEN logs.

    python bench/bench_localisation.py [--repeats N]

1. ``match_scan`` of one synthetic PICO scan (1000 beams, thinned to 500) against
   maps/hospital.yaml's walls from a guess 12 cm / 5 deg off, prepared index vs raw array;
   ``predict`` (odometry only) for scale. Ratios against the 100 ms period of a 10 Hz laser.
2. The CARMEN logs of ../shared/data/carmen (skipped when absent): scan-to-local-map
   matching vs raw odometry, median and maximum position error against the logs'
   SLAM-corrected poses after aligning the first pose, and time per scan.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT))  # for tests.pico_bt.mapping.test_carmen (the log reader)

from pico_bt.mapping.localisation import (  # noqa: E402
    build_wall_index,
    initial_state,
    match_scan,
    pose_difference,
    predict,
)
from pico_bt.sim.laser import cast_rays  # noqa: E402
from pico_bt.worlds.maps import load_map  # noqa: E402
from tests.pico_bt.mapping.test_carmen import CARMEN, LOGS, read_carmen_log, track_log  # noqa: E402

SCAN_PERIOD = 0.1  # s, PICO's laser at 10 Hz


def best_of(fn: Callable[[], object], repeats: int) -> float:
    """Fastest of ``repeats`` calls, s (the least disturbed by the machine)."""
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_matching(repeats: int) -> None:
    world = load_map(PROJECT / "maps" / "hospital.yaml")
    rng = np.random.default_rng(0)
    angles = -2.0 + 4.0 / 999.0 * np.arange(1000)
    true = np.array([3.0, 2.2, 1.2])
    r = cast_rays(true[:2], angles + true[2], world.walls, max_range=10.0)
    ok = np.isfinite(r)
    r = r[ok] + rng.uniform(-0.01, 0.01, int(ok.sum()))
    pts = np.column_stack([r * np.cos(angles[ok]), r * np.sin(angles[ok])])
    guess = true + np.array([0.12, -0.1, math.radians(5.0)])
    prior = np.diag([0.1, 0.1, 0.1]) ** 2
    index = build_wall_index(world.walls)
    m = match_scan(pts, index, guess, prior)
    d = pose_difference(m.pose, true)
    t_index = best_of(lambda: match_scan(pts, index, guess, prior), repeats)
    t_array = best_of(lambda: match_scan(pts, world.walls, guess, prior), repeats)
    st = predict(initial_state(guess), np.zeros(3))
    t_pred = best_of(lambda: predict(st, np.array([0.01, 0.0, 0.001])), repeats * 10)
    print(f"hospital.yaml, {len(pts)} valid beams, {len(world.walls)} walls:")
    print(
        f"  match_scan (prepared index) {t_index * 1e3:7.2f} ms  ({m.iterations} iterations, "
        f"error {math.hypot(d[0], d[1]) * 100:.2f} cm / {math.degrees(abs(d[2])):.3f} deg)"
    )
    print(
        f"  match_scan (wall array)     {t_array * 1e3:7.2f} ms  (x{t_array / t_index:.2f} of prepared)"
    )
    print(
        f"  predict (odometry only)     {t_pred * 1e3:7.3f} ms  (x{t_pred / t_index:.4f} of a match)"
    )
    print(f"  a match takes {t_index / SCAN_PERIOD:.1%} of the 10 Hz scan period")


def bench_carmen() -> None:
    for name in LOGS:
        path = CARMEN / name
        if not path.is_file():
            print(f"{name}: not found under {CARMEN} (needs ../shared): skipped")
            continue
        scans = read_carmen_log(path)
        t = time.perf_counter()
        res = track_log(scans)
        dt = time.perf_counter() - t
        mc, mr = float(np.median(res.corrected_error)), float(np.median(res.raw_error))
        print(
            f"{name}: {len(scans)} scans; median position error corrected {mc:.3f} m vs raw "
            f"odometry {mr:.3f} m (ratio {mc / mr:.3f}); max {res.corrected_error.max():.2f} vs "
            f"{res.raw_error.max():.2f} m; {res.rejected} rejected; "
            f"{dt / len(scans) * 1e3:.1f} ms per scan"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    bench_matching(args.repeats)
    bench_carmen()


if __name__ == "__main__":
    main()
