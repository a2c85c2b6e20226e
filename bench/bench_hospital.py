"""Benchmark: the hospital mission's speed, its exploration time against the tour bound, and
its success on generated hospitals.

    python bench/bench_hospital.py [--seeds N] [--generated N] [--first-seed S]
                                   [--style default|course] [--profile NAME] [--tree TREE]
                                   [--bundled] [--maps FILE ...]

Targets (issue 4):

* the whole default mission (``trees/hospital.yaml`` on ``maps/hospital.yaml``) at least 50x
  faster than real time, the run log off (the runner alone, no observers);
* exploration time, from the start to "I am parked!", at most 2x the lower bound: the
  shortest closed tour from the start that enters every room at 0.5 m/s
  (``pico_bt.missions.hospital.bound.hospital_tour_lower_bound``), reported as a ratio;
* success on 100 % of ``--generated`` generated hospitals (seeds S..S+N-1, ``--style``)
  with 0 collisions; the smallest clearance over them is reported (narrow doors leave less
  than the 0.15 m the team kept from walls elsewhere: a 0.6 m door leaves 0.1 m beside a
  0.4 m robot), and every failure with its seed.

Issue 9 (the course-style family, ``--style course``): >= 99 % success and 0 collisions on
200 maps under ``realistic`` and on 50 under ``emc2018``, reported on seeds never tuned on
(``--first-seed 1000``); e.g.

    python bench/bench_hospital.py --seeds 0 --style course --generated 200 --first-seed 1000 \
        --tree trees/hospital_grid.yaml
    python bench/bench_hospital.py --seeds 0 --style course --generated 50 --first-seed 2000 \
        --profile emc2018 --tree trees/hospital_grid.yaml

``--bundled`` adds the other bundled hospitals and ``--maps`` any map files (seed 0 each);
every sweep prints one line a map (success, rooms, parked, object, collisions, clearance,
exploration / tour bound, the failure) and a total with the failed seeds.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import py_trees

from pico_bt.behaviours import default_registry
from pico_bt.missions.base import RunFiles
from pico_bt.missions.generated import generate_map
from pico_bt.missions.hospital import MISSION as HOSPITAL
from pico_bt.missions.hospital.bound import hospital_tour_lower_bound
from pico_bt.missions.hospital.mission import final_world_model, hospital_fields, succeeded
from pico_bt.missions.hospital.scoring import PARKED_PHRASE
from pico_bt.runtime.runner import EndReason, MissionRunner
from pico_bt.session.run import seed_blackboard
from pico_bt.sim.simio import SimIO
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import WorldMap, load_map

PROJECT = Path(__file__).resolve().parents[1]
TREE = PROJECT / "trees" / "hospital.yaml"
TIME_LIMIT_S = 600.0


@dataclass
class Result:
    ok: bool
    sim_s: float
    wall_s: float
    cpu_s: float  # this process's CPU time: the speed when other work shares the machine
    parked_at: float | None
    collisions: int
    clearance: float
    fields: dict[str, object]
    result: str


def run_once(world: WorldMap, profile: str, seed: int, tree: Path = TREE) -> Result:
    py_trees.blackboard.Blackboard.clear()
    loaded = load_tree(tree, default_registry())
    io = SimIO(world, profile=profile, seed=seed)
    runner = MissionRunner(loaded.root, io, time_limit_s=TIME_LIMIT_S, seed=seed)
    with tempfile.TemporaryDirectory() as out:
        seed_blackboard(HOSPITAL.initial_blackboard(RunFiles(Path(out))))
        t0, c0 = time.perf_counter(), time.process_time()
        outcome = runner.run()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    board = py_trees.blackboard.Blackboard.storage
    fields = hospital_fields(world, final_world_model(board), io.truth.trajectory, io.speech.lines)
    parked_at = next((t for t, s in io.speech.lines if s == PARKED_PHRASE), None)
    ok = (
        outcome.end == EndReason.SUCCESS
        and io.truth.collisions == 0
        and succeeded(fields, phase_two_alone=False)
    )
    return Result(
        ok,
        outcome.sim_time,
        wall,
        cpu,
        parked_at,
        io.truth.collisions,
        io.truth.min_clearance,
        fields,
        outcome.result,
    )


def _report(label: str, r: Result, ratio: float) -> str:
    f = r.fields
    return (
        f"  {label}: {'ok  ' if r.ok else 'FAIL'} rooms {f['rooms_found']}/{f['rooms_total']} "
        f"parked {f['parked']} object {f['object_found']} collisions {r.collisions} "
        f"clearance {r.clearance:.3f} m sim {r.sim_s:5.1f} s exploration x{ratio:.2f} the bound"
        + ("" if r.ok else f"  | {r.result}")
    )


def _sweep(name: str, maps: list[tuple[str, WorldMap, int]], profile: str, tree: Path) -> None:
    """Run every (label, map, seed) and print one line each and a total."""
    passed, collisions, clearances, ratios = 0, 0, [], []
    failures: list[str] = []
    for label, g, seed in maps:
        r = run_once(g, profile, seed, tree)
        _, gb = hospital_tour_lower_bound(g, resolution=0.05)
        ratio = (r.parked_at / gb) if r.parked_at is not None else float("nan")
        passed += r.ok
        collisions += r.collisions
        clearances.append(r.clearance)
        ratios.append(ratio)
        if not r.ok:
            failures.append(f"{label}: {r.result}")
        print(_report(label, r, ratio), flush=True)
    finite = [x for x in ratios if x == x]
    print(
        f"{name}: {passed}/{len(maps)} succeeded ({100.0 * passed / max(len(maps), 1):.1f} %), "
        f"{collisions} collisions, smallest clearance {min(clearances):.3f} m, "
        f"exploration / lower bound median "
        f"{statistics.median(finite) if finite else float('nan'):.2f} "
        f"max {max(finite) if finite else float('nan'):.2f}"
    )
    for line in failures:
        print(f"  failed: {line}")


BUNDLED = ("hospital_small", "hospital_chain", "hospital_large")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3, help="simulator seeds on the default map")
    ap.add_argument("--generated", type=int, default=30, help="generated hospitals (N seeds)")
    ap.add_argument("--first-seed", type=int, default=0, help="the first generated seed")
    ap.add_argument("--style", default="default", help="map style: default | course")
    ap.add_argument("--profile", default="realistic")
    ap.add_argument("--tree", type=Path, default=TREE, help="the tree (trees/hospital.yaml)")
    ap.add_argument(
        "--bundled", action="store_true", help="also the other bundled layouts (seed 0)"
    )
    ap.add_argument(
        "--maps", type=Path, nargs="*", default=[], help="also these map files (seed 0)"
    )
    args = ap.parse_args()
    print(f"tree {args.tree}, profile {args.profile}")

    world = load_map(PROJECT / "maps" / "hospital.yaml")
    length, bound_s = hospital_tour_lower_bound(world)
    print(f"maps/hospital.yaml: tour lower bound {length:.2f} m = {bound_s:.1f} s at 0.5 m/s")
    factors: list[float] = []
    cpu_factors: list[float] = []
    ratios: list[float] = []
    for seed in range(args.seeds):
        r = run_once(world, args.profile, seed, args.tree)
        factor, cpu_factor = r.sim_s / r.wall_s, r.sim_s / r.cpu_s
        ratio = (r.parked_at / bound_s) if r.parked_at is not None else float("nan")
        factors.append(factor)
        cpu_factors.append(cpu_factor)
        ratios.append(ratio)
        parked = f"{r.parked_at:.1f} s" if r.parked_at is not None else "never"
        print(
            f"  {args.profile} seed {seed}: {'ok  ' if r.ok else 'FAIL'} sim {r.sim_s:6.1f} s "
            f"wall {r.wall_s:5.2f} s (x{factor:3.0f})  cpu {r.cpu_s:5.2f} s (x{cpu_factor:3.0f})  "
            f"parked at {parked} (x{ratio:.2f} the bound)  min clearance {r.clearance:.3f} m"
            + ("" if r.ok else f"  | {r.result}"),
            flush=True,
        )
    if args.seeds:
        print(
            f"default map: median real-time factor x{statistics.median(factors):.0f} wall, "
            f"x{statistics.median(cpu_factors):.0f} cpu (target >= 50), "
            f"median exploration time / lower bound {statistics.median(ratios):.2f} "
            "(target <= 2.0)"
        )
    files = [(p.name, load_map(p), 0) for p in args.maps]
    if args.bundled:
        files = [(n, load_map(PROJECT / "maps" / f"{n}.yaml"), 0) for n in BUNDLED] + files
    if files:
        _sweep("map files", files, args.profile, args.tree)
    if args.generated:
        seeds = range(args.first_seed, args.first_seed + args.generated)
        with tempfile.TemporaryDirectory() as tmp:
            maps = []
            for seed in seeds:
                path = write_map(
                    generate_map("hospital", seed, args.style), Path(tmp) / f"hospital-{seed}.yaml"
                )
                maps.append((f"generated {seed}", load_map(path), seed))
            _sweep(
                f"generated ({args.style}, {args.profile}, seeds {seeds.start}-{seeds.stop - 1})",
                maps,
                args.profile,
                args.tree,
            )


if __name__ == "__main__":
    main()
