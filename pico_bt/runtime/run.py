"""One ``pico-bt run``: load, simulate, score, and write what a run writes (``specs/cli.md``).

The IO is given by the caller (the CLI picks the simulator), so this module does not
import ``sim``; it needs of the IO only ``RobotIO`` plus a ``GroundTruth`` for scoring.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from pico_bt.core import keys
from pico_bt.core.io import RobotIO
from pico_bt.core.problems import InputError, Problem
from pico_bt.missions.scoring import past_finish_line
from pico_bt.runtime.runner import EndReason, MissionRunner, RunOutcome, TickInfo
from pico_bt.trees.loader import LoadedTree, load_tree
from pico_bt.worlds.maps import WorldMap, load_map

DEFAULT_TIME_LIMIT_S = {"escape_room": 300.0, "hospital": 600.0}
PROGRESS_EVERY_WALL_S = 0.1  # a terminal progress line is redrawn at most this often
PROGRESS_EVERY_SIM_S = 10.0  # without a terminal, one progress line per this much sim time


class GroundTruth(Protocol):
    """What a simulator knows that the robot does not (for scoring)."""

    @property
    def pose(self) -> tuple[float, float, float]: ...
    @property
    def collisions(self) -> int: ...
    @property
    def min_clearance(self) -> float: ...
    @property
    def distance(self) -> float: ...


class SimulatedIO(RobotIO, Protocol):
    @property
    def truth(self) -> GroundTruth: ...


IOFactory = Callable[[WorldMap, str, int], SimulatedIO]


@dataclass(frozen=True)
class RunOptions:
    tree: Path
    map: Path | None = None
    seed: int = 0
    profile: str = "realistic"
    out: Path | None = None
    world_model: Path | None = None
    log: bool = True
    time_limit_s: float | None = None
    tick_hz: float | None = None
    progress: bool = True


@dataclass
class PreparedRun:
    loaded: LoadedTree
    world: WorldMap
    map_path: Path
    mission: str
    time_limit_s: float
    tick_hz: float


def prepare(options: RunOptions, registry: Any) -> PreparedRun:
    """Load and check every input before anything runs or is written."""
    loaded = load_tree(options.tree, registry)
    map_path = options.map or loaded.map_path
    if map_path is None:
        raise InputError(
            [
                Problem(
                    str(options.tree), None, "map", "the tree names no default map; pass --map MAP"
                )
            ]
        )
    world = load_map(map_path)
    mission = loaded.mission or world.mission
    if loaded.mission and world.mission != loaded.mission:
        raise InputError(
            [
                Problem(
                    str(map_path),
                    None,
                    "mission",
                    f"map is for mission '{world.mission}' but tree {options.tree} runs '{loaded.mission}'",
                )
            ]
        )
    time_limit = (
        options.time_limit_s or loaded.time_limit_s or DEFAULT_TIME_LIMIT_S.get(mission, 300.0)
    )
    tick_hz = options.tick_hz or loaded.tick_hz or 10.0
    return PreparedRun(loaded, world, Path(map_path), mission, float(time_limit), float(tick_hz))


def odometry_to_world(world: WorldMap, x: float, y: float, a: float) -> tuple[float, float, float]:
    """Odometry starts at (0, 0, 0) at the start pose: compose with the start."""
    s = world.start
    c, si = math.cos(s.yaw), math.sin(s.yaw)
    return s.x + c * x - si * y, s.y + si * x + c * y, s.yaw + a


class Progress:
    """A live progress line on a terminal (sim time, phase, state), sparse lines elsewhere."""

    def __init__(self, enabled: bool, time_limit: float) -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.time_limit = time_limit
        self.last_wall = 0.0
        self.last_sim = -math.inf

    def __call__(self, info: TickInfo) -> None:
        if not self.enabled:
            return
        if self.tty:
            now = time.monotonic()  # display pacing only, never mission logic
            if now - self.last_wall < PROGRESS_EVERY_WALL_S:
                return
            self.last_wall = now
        elif info.time - self.last_sim < PROGRESS_EVERY_SIM_S:
            return
        self.last_sim = info.time
        line = self.describe(info)
        if self.tty:
            sys.stderr.write("\r\x1b[2K" + line[:160])
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def describe(self, info: TickInfo) -> str:
        from py_trees.blackboard import Blackboard

        phase = Blackboard.storage.get(keys.PHASE, "") or "-"
        tip = info.tree.tip()
        state = f"{tip.name}: {tip.feedback_message}" if tip is not None else "-"
        frac = min(1.0, info.time / self.time_limit) if self.time_limit else 0.0
        bar = "#" * int(frac * 20) + "." * (20 - int(frac * 20))
        return f"[{bar}] t={info.time:6.1f} s  tick {info.tick:5d}  {phase}  |  {state}"

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\r\x1b[2K")
            sys.stderr.flush()


def run_mission(options: RunOptions, registry: Any, make_io: IOFactory) -> dict[str, Any]:
    """Run the mission and write its outputs; returns the summary (also in summary.json)."""
    from pico_bt.mapping.persistence import atomic_write_text
    from pico_bt.worlds.pictures import Track, draw_map

    prep = prepare(options, registry)
    out = options.out or Path("runs") / options.tree.stem
    # --- hospital (pico_bt.missions.hospital_run): world-model files, phase 2 alone ---
    hospital = prep.mission == "hospital"
    io_world = prep.world
    if hospital:
        from pico_bt.missions import hospital_run

        hospital_run.check_world_model_file(options.world_model)
        if options.world_model is not None:
            io_world = hospital_run.phase_two_world(prep.world)
    # --- end hospital ---
    io = make_io(io_world, options.profile, options.seed)
    runner = MissionRunner(
        prep.loaded.root,
        io,
        tick_hz=prep.tick_hz,
        time_limit_s=prep.time_limit_s,
        seed=options.seed,
    )
    estimated: list[tuple[float, float, float]] = []
    true_track: list[tuple[float, float, float]] = []
    localised: list[tuple[float, float, float]] = []
    if hospital:  # --- hospital: the tree reads and writes the world model files ---
        out.mkdir(parents=True, exist_ok=True)
        hospital_run.seed_blackboard(out, options.world_model)

    def record_tracks(info: TickInfo) -> None:
        odom = info.snapshot.odometry
        if odom is not None:
            estimated.append(odometry_to_world(prep.world, odom.x, odom.y, odom.a))
        true_track.append(tuple(io.truth.pose))  # type: ignore[arg-type]
        if hospital:  # --- hospital: the localised pose ---
            pose = hospital_run.localised_pose(prep.world)
            if pose is not None:
                localised.append(pose)

    runner.add_observer(record_tracks)
    # --- run log (pico_bt.review.runlog): streamed per tick from an observer and a visitor ---
    log = None
    if options.log:
        from pico_bt.review.runlog import LOG_NAME, RunLogWriter, run_header

        speech = getattr(io, "speech", None)
        log = RunLogWriter.attached(
            out / LOG_NAME,
            runner,
            sources=prep.loaded.sources,
            header=run_header(
                tree=options.tree,
                loaded=prep.loaded,
                world=prep.world,
                map_path=prep.map_path,
                seed=options.seed,
                profile=options.profile,
                mission=prep.mission,
                tick_hz=prep.tick_hz,
                time_limit_s=prep.time_limit_s,
            ),
            pose=lambda: io.truth.pose,
            speech=(lambda: speech.lines) if speech is not None else None,
            contacts=lambda: getattr(io.truth, "contacts", ()),
        )
    # --- end run log ---
    progress = Progress(options.progress, prep.time_limit_s)
    runner.add_observer(progress)
    wall0 = time.perf_counter()
    try:
        outcome = runner.run()
        if log is not None:
            log.close({"end": outcome.end.value, "result": outcome.result, "ticks": outcome.ticks})
    finally:
        progress.close()
        if log is not None:
            log.close()
    wall = time.perf_counter() - wall0

    summary = summarise(options, prep, outcome, io.truth, wall)
    out.mkdir(parents=True, exist_ok=True)
    tracks = [
        Track(np.asarray(true_track).reshape(-1, 3), (20, 120, 40), "true"),
        Track(np.asarray(estimated).reshape(-1, 3), (200, 80, 20), "estimated (odometry)"),
    ]
    if hospital:  # --- hospital: score, the final world model, the localised track ---
        fields = hospital_run.hospital_fields(prep.world, io.truth, getattr(io, "speech", None))
        summary.update(fields)
        summary["success"] = summary["success"] and hospital_run.succeeded(
            fields, phase_two_alone=options.world_model is not None
        )
        hospital_run.write_world_model(out)
        tracks.append(
            Track(np.asarray(localised).reshape(-1, 3), (40, 60, 200), "estimated (localised)")
        )
    atomic_write_text(out / "summary.json", _json(summary))
    draw_map(
        prep.world,
        out / "trajectory.png",
        tracks=tracks,
        title=f"{prep.world.name}: {summary['result']}",
    )
    return summary


def summarise(
    options: RunOptions, prep: PreparedRun, outcome: RunOutcome, truth: GroundTruth, wall: float
) -> dict[str, Any]:
    x, y, _ = truth.pose
    collisions = int(truth.collisions)
    summary: dict[str, Any] = {
        "success": False,
        "mission": prep.mission,
        "tree": str(options.tree),
        "map": str(prep.map_path),
        "seed": options.seed,
        "profile": options.profile,
        "result": outcome.result,
        "end": outcome.end.value,
        "failure": outcome.failure.value,
        "sim_time_s": round(outcome.sim_time, 3),
        "wall_time_s": round(wall, 3),
        "realtime_factor": round(outcome.sim_time / wall, 1) if wall > 0 else None,
        "ticks": outcome.ticks,
        "collisions": collisions,
        "min_clearance_m": round(float(truth.min_clearance), 4),
        "distance_m": round(float(truth.distance), 3),
    }
    tree_ok = outcome.end == EndReason.SUCCESS
    if prep.mission == "escape_room":
        escaped = past_finish_line(prep.world, x, y)
        summary["escaped"] = escaped
        summary["success"] = tree_ok and escaped and collisions == 0
        if tree_ok and not escaped:
            summary["result"] += " (but the robot is not past the finish line)"
    else:
        summary["success"] = tree_ok and collisions == 0
    if tree_ok and collisions:
        summary["result"] += f" (with {collisions} collision{'s' if collisions != 1 else ''})"
    return summary


def _json(obj: Any) -> str:
    import json

    return json.dumps(obj, indent=2) + "\n"
