"""The order a sweep hands out its runs in: the longest expected first, by map family.

A run is indivisible: a worker that takes a long run last goes on alone while the others
idle (the sweep's tail). So the runs go out longest expected first and the short ones fill
in at the end. A run is expected to take as long as its map has walls to see: the total
length of the map's walls (m; the bundled maps of the two missions: 25-26 m against 38-82 m,
and their runs about 10x apart). The expectation is the family's, never a seed's own map: a
file map's walls, a generated family's mean over the members of ``REFERENCE_SEEDS`` (the same
whatever seeds the sweep runs, and unrotated: a turn changes no length), so no seed is
ordered by its own numbers. Within a family, and between families expected alike, the runs
keep their key order. A sweep of one family keeps its order and pays nothing (no map is
generated for it); a sweep of several pays one map generated per reference seed and family
(0.01-0.5 s of CPU here, before its runs: paid back by a tail one long run shorter).
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pico_bt.sweeps.spec import Job, MapSource

REFERENCE_SEEDS = (0, 1, 2)  # a generated family's expectation: the mean over these members


def wall_length(world: Any) -> float:
    """The total length of a map's walls (m): what a run has to see."""
    w = np.asarray(world.walls, dtype=float).reshape(-1, 4)
    return float(np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1]).sum())


def family_costs(
    maps: Sequence[MapSource], file_walls: Mapping[str, float], missions: Any
) -> dict[str, float]:
    """Each family's expected cost (``wall_length`` of its map, a generated family's mean over
    ``REFERENCE_SEEDS``); {} for a sweep of one family (nothing to order)."""
    families = {m.family for m in maps if m.generated} | {str(m.path) for m in maps if m.path}
    if len(families) < 2:
        return {}
    from pico_bt.missions.generated import generate_map
    from pico_bt.worlds.generation import write_map
    from pico_bt.worlds.maps import load_map

    costs: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="pico-bt-order-") as tmp:
        for source in maps:
            if source.path is not None:
                costs[str(source.path)] = file_walls[str(source.path)]
                continue
            if source.family in costs:
                continue
            assert source.mission is not None and source.style is not None
            lengths = []
            for seed in REFERENCE_SEEDS:
                doc = generate_map(source.mission, seed, source.style, missions)
                path = write_map(doc, Path(tmp) / f"{len(costs)}-{seed}.yaml")
                lengths.append(wall_length(load_map(path)))
            costs[source.family] = float(np.mean(lengths))
    return costs


def family_of(job: Job) -> str:
    """The key of ``family_costs`` for ``job``: its file map, or its generated family."""
    return job.family if job.source.generated else str(job.source.path)


def dispatch_order(jobs: Sequence[Job], costs: Mapping[str, float]) -> list[Job]:
    """``jobs`` longest expected first (``costs`` by ``family_of``), key order kept among
    equals; as given without costs."""
    if not costs:
        return list(jobs)
    return sorted(jobs, key=lambda j: -costs.get(family_of(j), 0.0))
