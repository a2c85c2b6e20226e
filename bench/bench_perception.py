"""Perception benchmark: corners and doors against simulator ground truth, and per-scan time.

    python bench/bench_perception.py [--rounds N]

1. Accuracy, per profile and map (the poses and ground truth of
   ``tests/e2e/test_perception.py``: every room's centre and a seeded offset, five hallway
   points facing along and across; 10 stationary ``SimIO`` scans each, matched with the true
   pose): median and p95 corner and door-endpoint errors, false corners and doors per
   single scan and after ``average_features``, miss rates. Targets (issue 3): after
   averaging under ``emc2018``, median corner error <= 3 cm and door-endpoint error <= 5 cm;
   no false doors under either profile.
2. Time of the whole per-scan pipeline (``scan_to_points`` then ``extract_features``:
   points, lines, corners, doors searched in both directions) on the 1000-beam scans of
   those poses (the first scan of each, both profiles), mean per scan, best of ``--rounds``
   rounds (the machine is shared); its ratio to the 1 ms target.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT))  # for tests.e2e.test_perception (poses, ground truth)

from pico_bt.core.io import LaserData  # noqa: E402
from pico_bt.core.scan import scan_to_points  # noqa: E402
from pico_bt.perception.features import extract_features  # noqa: E402
from pico_bt.sim.simio import SimIO  # noqa: E402
from pico_bt.worlds.maps import load_map  # noqa: E402
from tests.e2e.test_perception import (  # noqa: E402
    MAPS,
    MAX_MEDIAN_CORNER_ERROR,
    MAX_MEDIAN_DOOR_ERROR,
    PROFILES,
    SEED,
    Result,
    Tally,
    evaluate,
    median,
    p95,
    perception_poses,
    rate,
)

TARGET_MS = 1.0  # ms per 1000-beam scan for the whole per-scan pipeline
REPEATS = 5  # passes over the scans per round


def row(profile: str, map_name: str, single: Tally, averaged: Tally) -> str:
    def cm(v: float) -> str:
        return f"{100 * v:6.2f}"

    return (
        f"{profile:9s} {map_name:14s} {len(averaged.corner_errors):4d} "
        f"{cm(median(averaged.corner_errors))} {cm(p95(averaged.corner_errors))} "
        f"{len(averaged.door_errors):4d} "
        f"{cm(median(averaged.door_errors))} {cm(p95(averaged.door_errors))} | "
        f"{single.false_corners / max(single.evaluations, 1):6.3f} "
        f"{single.false_doors / max(single.evaluations, 1):6.3f} "
        f"{averaged.false_corners:4d} {averaged.false_doors:4d} | "
        f"{100 * rate(averaged.missed_corners, averaged.visible_corners):5.1f} "
        f"{100 * rate(averaged.missed_doors, averaged.visible_doors):5.1f}"
    )


def accuracy() -> dict[str, Result]:
    print("accuracy after averaging 10 scans (errors in cm); false features per single scan")
    print("and in total after averaging; miss rates (%) of the visible features after averaging")
    print(
        f"{'profile':9s} {'map':14s} {'nC':>4s} {'C med':>6s} {'C p95':>6s} {'nJ':>4s} "
        f"{'J med':>6s} {'J p95':>6s} | {'fC/sc':>6s} {'fD/sc':>6s} {'fC':>4s} {'fD':>4s} | "
        f"{'mC%':>5s} {'mD%':>5s}"
    )
    totals: dict[str, Result] = {}
    for profile in PROFILES:
        total = Result()
        for m in MAPS:
            r = evaluate(m, profile)
            total.single.add(r.single)
            total.averaged.add(r.averaged)
            print(row(profile, m, r.single, r.averaged))
        print(row(profile, "all maps", total.single, total.averaged))
        totals[profile] = total
    emc = totals["emc2018"].averaged
    print(
        f"targets: emc2018 median corner {100 * median(emc.corner_errors):.2f} cm "
        f"(<= {100 * MAX_MEDIAN_CORNER_ERROR:.0f}), median door endpoint "
        f"{100 * median(emc.door_errors):.2f} cm (<= {100 * MAX_MEDIAN_DOOR_ERROR:.0f}), "
        "false doors after averaging "
        + ", ".join(f"{p} {totals[p].averaged.false_doors}" for p in PROFILES)
        + " (0)"
    )
    for p in PROFILES:
        for site in totals[p].averaged.false_door_sites:
            print(f"  false door: {site}")
    return totals


def scans() -> list[LaserData]:
    """The first scan at every test pose of every map, under both profiles."""
    out: list[LaserData] = []
    for m in MAPS:
        world = load_map(PROJECT / "maps" / f"{m}.yaml")
        for k, (_, pose) in enumerate(perception_poses(world)):
            for profile in PROFILES:
                scan = SimIO(world, profile=profile, seed=SEED + k, start=pose).read_laser_data()
                assert scan is not None
                out.append(scan)
    return out


def timing(rounds: int) -> None:
    data = scans()
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(REPEATS):
            for scan in data:
                extract_features(scan_to_points(scan))
        best = min(best, (time.perf_counter() - t0) / (REPEATS * len(data)))
    ms = 1000.0 * best
    beams = {len(s.ranges) for s in data}
    print(
        f"\nper-scan pipeline (points, lines, corners, doors both directions), "
        f"{'/'.join(map(str, sorted(beams)))} beams, {len(data)} scans, best of {rounds}: "
        f"{ms:.3f} ms = {ms / TARGET_MS:.2f} x the {TARGET_MS:.0f} ms target"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="timing rounds (best of)")
    args = ap.parse_args()
    accuracy()
    timing(args.rounds)


if __name__ == "__main__":
    main()
