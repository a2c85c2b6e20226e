"""Detection benchmark: the per-scan pipelines on realistic 1000-beam scans.

Worlds: maps/escape_room.yaml (a 5 x 4 m room with a 0.8 m exit corridor) and
maps/hospital.yaml (an 11 m hallway with five rooms). Scans: 20 poses per world with random
headings (inside the escape room; in the hospital's rooms and hallway), cast with
``sim.laser.cast_rays`` and given PICO's uniform +-0.01 m noise, 1% dropouts and 5 spurious
short returns each (seeded). Times are per scan, averaged over the 20 scans, best of
``ROUNDS`` rounds (the machine is shared). The target for each whole per-scan pipeline is
1 ms: escape room (points, lines, exits) and hospital (points, lines, corners and doors in
both search directions, ``features.extract_features``).
Run: ``python bench/bench_detection.py``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    LaserData,
)
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.exits import ScanDirection, detect_exits
from pico_bt.perception.features import extract_features
from pico_bt.perception.lines import fit_lines, segment_scan
from pico_bt.sim.laser import cast_rays
from pico_bt.worlds.maps import load_map

MAPS = Path(__file__).resolve().parent.parent / "maps"
ESCAPE_ROOM = MAPS / "escape_room.yaml"
HOSPITAL = MAPS / "hospital.yaml"
TARGET_MS = 1.0  # ms per scan for the whole per-scan pipeline
N_SCANS = 20
ROUNDS = 7  # best of: the machine is shared
REPEATS = 10  # passes over the scans per round
NOISE = 0.01  # m, PICO's simulator noise (uniform)
DROPOUT = 0.01  # fraction of beams lost
SPURIOUS = 5  # spurious short returns per scan


def scans_from(
    walls: np.ndarray, places: list[tuple[float, float, float, float]], seed: int
) -> list[LaserData]:
    """Scans from random poses in boxes ``(x0, x1, y0, y1)``, cycling through them."""
    rng = np.random.default_rng(seed)
    inc = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)
    beams = PICO_ANGLE_MIN + inc * np.arange(PICO_BEAMS)
    scans = []
    for k in range(N_SCANS):
        x0, x1, y0, y1 = places[k % len(places)]
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        yaw = rng.uniform(-np.pi, np.pi)
        r = cast_rays(np.array([x, y]), yaw + beams, walls, max_range=PICO_RANGE_MAX)
        hit = np.isfinite(r)
        r = np.where(hit, r + rng.uniform(-NOISE, NOISE, len(r)), 0.0)
        r[rng.random(len(r)) < DROPOUT] = 0.0
        k_spur = rng.choice(np.flatnonzero(r > 0.5), SPURIOUS, replace=False)
        r[k_spur] *= rng.uniform(0.3, 0.7, SPURIOUS)
        scans.append(
            LaserData(PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, inc, r, 0.0)
        )
    return scans


def escape_scans() -> list[LaserData]:
    return scans_from(load_map(ESCAPE_ROOM).walls, [(0.5, 4.5, 0.5, 3.5)], 2018)


def hospital_scans() -> list[LaserData]:
    # the hallway and the inside of rooms A-E, 0.4 m clear of their walls
    places = [
        (0.5, 10.5, -0.3, 0.3),
        (1.9, 4.1, 1.1, 3.3),
        (4.9, 7.6, 1.1, 3.3),
        (2.4, 5.6, -3.3, -1.1),
        (6.4, 9.6, -3.3, -1.1),
        (6.4, 9.6, -5.8, -4.1),
    ]
    return scans_from(load_map(HOSPITAL).walls, places, 2019)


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


def report(rows: list[tuple[str, float]]) -> None:
    for name, ms in rows:
        print(
            f"{name:40s}: {ms:7.3f} ms/scan   {ms / TARGET_MS:5.2f} x the {TARGET_MS:g} ms target"
        )


def main() -> None:
    scans = escape_scans()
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

    print(
        f"escape room: {N_SCANS} scans of {PICO_BEAMS} beams in {ESCAPE_ROOM.name}, "
        f"{n_lines:.1f} lines and {n_exits:.2f} exits per scan; best of {ROUNDS} rounds"
    )
    report(
        [
            ("scan_to_points", best_ms_per_scan(lambda i: scan_to_points(scans[i]))),
            ("fit_lines", best_ms_per_scan(lambda i: fit_lines(points[i]))),
            (
                "detect_exits (lines given)",
                best_ms_per_scan(lambda i: detect_exits(points[i], lines=segmented[i])),
            ),
            ("points + lines + exits, one way", best_ms_per_scan(stage1)),
            ("points + lines + exits, both ways", best_ms_per_scan(stage1_both)),
        ]
    )

    hscans = hospital_scans()
    feats = [extract_features(scan_to_points(s)) for s in hscans]
    print(
        f"hospital: {N_SCANS} scans in {HOSPITAL.name}, "
        f"{np.mean([len(f.lines) for f in feats]):.1f} lines, "
        f"{np.mean([len(f.corners) for f in feats]):.1f} corners and "
        f"{np.mean([len(f.doors) for f in feats]):.2f} doors per scan"
    )
    report(
        [
            (
                "points + lines + corners + doors (both)",
                best_ms_per_scan(lambda i: extract_features(scan_to_points(hscans[i]))),
            ),
        ]
    )


if __name__ == "__main__":
    main()
