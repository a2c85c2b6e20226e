"""Detection benchmark: the per-scan pipeline on realistic 1000-beam room scans.

World: maps/escape_room.yaml (a 5 x 4 m room with a 0.8 m exit corridor). Scans: 20 poses
inside the room with random headings, cast with ``sim.laser.cast_rays`` and given PICO's
uniform +-0.01 m noise, 1% dropouts and 5 spurious short returns each (seeded). Times are
per scan, averaged over the 20 scans, best of ``ROUNDS`` rounds (the machine is shared);
the target for the whole per-scan pipeline is 1 ms. Run: ``python bench/bench_detection.py``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pico_bt.detection import ScanDirection, detect_exits, fit_lines, segment_scan
from pico_bt.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    LaserData,
)
from pico_bt.maps import load_map
from pico_bt.scan import scan_to_points
from sim.laser import cast_rays

MAP = Path(__file__).resolve().parent.parent / "maps" / "escape_room.yaml"
TARGET_MS = 1.0  # ms per scan for the whole per-scan pipeline
N_SCANS = 20
ROUNDS = 7  # best of: the machine is shared
REPEATS = 10  # passes over the scans per round
NOISE = 0.01  # m, PICO's simulator noise (uniform)
DROPOUT = 0.01  # fraction of beams lost
SPURIOUS = 5  # spurious short returns per scan


def room_scans() -> list[LaserData]:
    m = load_map(MAP)
    rng = np.random.default_rng(2018)
    inc = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)
    beams = PICO_ANGLE_MIN + inc * np.arange(PICO_BEAMS)
    scans = []
    for _ in range(N_SCANS):
        x, y = rng.uniform(0.5, 4.5), rng.uniform(0.5, 3.5)
        yaw = rng.uniform(-np.pi, np.pi)
        r = cast_rays(np.array([x, y]), yaw + beams, m.walls, max_range=PICO_RANGE_MAX)
        hit = np.isfinite(r)
        r = np.where(hit, r + rng.uniform(-NOISE, NOISE, len(r)), 0.0)
        r[rng.random(len(r)) < DROPOUT] = 0.0
        k = rng.choice(np.flatnonzero(r > 0.5), SPURIOUS, replace=False)
        r[k] *= rng.uniform(0.3, 0.7, SPURIOUS)
        scans.append(
            LaserData(PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, inc, r, 0.0)
        )
    return scans


def best_ms_per_scan(fn: Callable[[int], object]) -> float:
    for i in range(N_SCANS):
        fn(i)  # warm up
    best = np.inf
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        for _ in range(REPEATS):
            for i in range(N_SCANS):
                fn(i)
        best = min(best, (time.perf_counter() - t0) / (REPEATS * N_SCANS))
    return best * 1e3


def main() -> None:
    scans = room_scans()
    points = [scan_to_points(s) for s in scans]
    segmented = [segment_scan(p) for p in points]
    n_lines = np.mean([len(s.lines) for s in segmented])
    n_exits = np.mean(
        [len(detect_exits(p, lines=s)) for p, s in zip(points, segmented, strict=True)]
    )

    def stage1(i: int) -> object:
        p = scan_to_points(scans[i])
        lines = segment_scan(p)
        return detect_exits(p, lines=lines)

    def stage1_both(i: int) -> object:
        p = scan_to_points(scans[i])
        lines = segment_scan(p)
        return [detect_exits(p, lines=lines, direction=d) for d in ScanDirection]

    rows = [
        ("scan_to_points", best_ms_per_scan(lambda i: scan_to_points(scans[i]))),
        ("fit_lines", best_ms_per_scan(lambda i: fit_lines(points[i]))),
        (
            "detect_exits (lines given)",
            best_ms_per_scan(lambda i: detect_exits(points[i], lines=segmented[i])),
        ),
        ("points + lines + exits, one way", best_ms_per_scan(stage1)),
        ("points + lines + exits, both ways", best_ms_per_scan(stage1_both)),
    ]
    print(
        f"{N_SCANS} scans of {PICO_BEAMS} beams in {MAP.name}: {n_lines:.1f} lines and "
        f"{n_exits:.2f} exits per scan; best of {ROUNDS} rounds"
    )
    for name, ms in rows:
        print(
            f"{name:36s}: {ms:7.3f} ms/scan   {ms / TARGET_MS:5.2f} x the {TARGET_MS:g} ms target"
        )


if __name__ == "__main__":
    main()
