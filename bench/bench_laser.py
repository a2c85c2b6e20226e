"""Laser ray-casting benchmark: vectorised numpy casts vs one pymunk query per beam.

World: maps/escape_room.yaml's 7 wall segments plus 13 square boxes (52 segments) on a grid
inside the room, 59 segments in all; one PICO scan (1000 beams, -2..+2 rad) from the start
pose. Prints ms per scan for ``RayCaster.scan`` (prepared once per world), for the
stand-alone ``cast_rays`` and for pymunk ``segment_query_first`` per beam, their ratios,
and the largest disagreement in range. Run: ``python bench/bench_laser.py``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pymunk

from pico_bt.core.io import PICO_ANGLE_MAX, PICO_ANGLE_MIN, PICO_BEAMS, PICO_RANGE_MAX
from pico_bt.sim.laser import RayCaster, cast_rays
from pico_bt.worlds.maps import load_map, polygon_segments

MAP = Path(__file__).resolve().parent.parent / "maps" / "escape_room.yaml"
BOX_HALF_M = 0.1
REPEATS = 2000
ROUNDS = 5  # best of: the machine is shared


def clutter_world() -> tuple[np.ndarray, tuple[float, float, float]]:
    m = load_map(MAP)
    sx, sy = m.start.x, m.start.y
    centres = [(x, y) for x in np.arange(0.6, 4.6, 0.9) for y in np.arange(0.6, 3.6, 0.9)]
    centres = [c for c in centres if np.hypot(c[0] - sx, c[1] - sy) > 0.5][:13]
    boxes = [
        polygon_segments(
            [
                (cx - BOX_HALF_M, cy - BOX_HALF_M),
                (cx + BOX_HALF_M, cy - BOX_HALF_M),
                (cx + BOX_HALF_M, cy + BOX_HALF_M),
                (cx - BOX_HALF_M, cy + BOX_HALF_M),
            ]
        )
        for cx, cy in centres
    ]
    return np.vstack([m.walls, *boxes]), (sx, sy, m.start.yaw)


def best_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()
    best = np.inf
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best * 1e3


def main() -> None:
    segs, (x, y, yaw) = clutter_world()
    beams = np.linspace(PICO_ANGLE_MIN, PICO_ANGLE_MAX, PICO_BEAMS)
    caster = RayCaster(segs, beams, max_range=PICO_RANGE_MAX)
    origin = np.array([x, y])
    world_angles = beams + yaw

    space = pymunk.Space()
    space.add(*[pymunk.Segment(space.static_body, (s[0], s[1]), (s[2], s[3]), 0.0) for s in segs])
    everything = pymunk.ShapeFilter()
    ends = [(x + PICO_RANGE_MAX * np.cos(a), y + PICO_RANGE_MAX * np.sin(a)) for a in world_angles]

    def pymunk_scan() -> np.ndarray:
        out = np.full(len(ends), np.inf)
        for i, end in enumerate(ends):
            hit = space.segment_query_first((x, y), end, 0.0, everything)
            if hit is not None:
                out[i] = hit.alpha * PICO_RANGE_MAX
        return out

    r_caster = caster.scan(x, y, yaw)
    r_cast = cast_rays(origin, world_angles, segs, max_range=PICO_RANGE_MAX)
    r_pymunk = pymunk_scan()
    finite = np.isfinite(r_pymunk)
    agree = all(bool((finite == np.isfinite(r)).all()) for r in (r_caster, r_cast))
    worst = max(float(np.abs(r[finite] - r_pymunk[finite]).max()) for r in (r_caster, r_cast))

    t_caster = best_ms(lambda: caster.scan(x, y, yaw), REPEATS)
    t_cast = best_ms(
        lambda: cast_rays(origin, world_angles, segs, max_range=PICO_RANGE_MAX), REPEATS
    )
    t_pymunk = best_ms(pymunk_scan, max(REPEATS // 100, 5))

    print(f"world: {len(segs)} segments, {PICO_BEAMS} beams, best of {ROUNDS} rounds")
    print(f"RayCaster.scan (vectorised, prepared) : {t_caster:8.3f} ms/scan")
    print(f"cast_rays      (vectorised, one-shot) : {t_cast:8.3f} ms/scan")
    print(f"pymunk segment_query_first per beam   : {t_pymunk:8.3f} ms/scan")
    print(f"ratio pymunk / RayCaster.scan         : {t_pymunk / t_caster:8.1f} x")
    print(f"ratio pymunk / cast_rays              : {t_pymunk / t_cast:8.1f} x")
    print(f"hit/miss agree with pymunk: {agree}; max |range difference| = {worst * 1e3:.4f} mm")


if __name__ == "__main__":
    main()
