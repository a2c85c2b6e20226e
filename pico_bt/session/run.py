"""One ``pico-bt run``: load, simulate, score, and write what a run writes (``specs/cli.md``).

The IO is given by the caller (the CLI picks the simulator or a robot), so this module
does not import ``sim``; it needs of the IO only ``RobotIO``, and its ``truth`` (a
``GroundTruth``) for scoring when it has one: a robot has none (``truth`` absent or None),
and its ground-truth summary fields are ``null``, never invented.
What differs between missions (files, blackboard seeding, scoring, success, tracks) comes
from the run's ``Mission`` plug-in (``pico_bt.missions``), found by name in the registry the
caller passes; this module names none.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import py_trees

from pico_bt.core.faults import FaultSet
from pico_bt.core.geometry import compose
from pico_bt.core.io import RobotIO
from pico_bt.core.problems import InputError, Problem
from pico_bt.core.truth import GroundTruth
from pico_bt.missions.base import Mission, RunFiles, RunResult
from pico_bt.missions.registry import MissionRegistry, default_missions
from pico_bt.runtime.compute import ComputeModel
from pico_bt.runtime.runner import (
    DEFAULT_TICK_HZ,
    EndReason,
    MissionRunner,
    RunOutcome,
    TickInfo,
    seed_blackboard,
)
from pico_bt.session.progress import Progress
from pico_bt.trees.loader import load_tree
from pico_bt.trees.shapes import LoadedTree
from pico_bt.worlds.maps import WorldMap, load_map, without_rooms

# (world, profile, seed) -> IO; its ``truth``, if any, is for scoring. A run with faults
# calls it with the ``FaultSet`` as a fourth argument (an IO that cannot apply faults refuses)
IOFactory = Callable[..., RobotIO]
NO_TRUTH_NOTE = "(no ground truth: the tree's own verdict)"


def truth_of(io: RobotIO) -> GroundTruth | None:
    """The IO's ground truth (a simulator's), or None (a robot)."""
    return getattr(io, "truth", None)


@dataclass(frozen=True)
class RunOptions:
    tree: Path
    map: Path | None = None
    seed: int = 0
    profile: str = "realistic"
    out: Path | None = None
    inputs: Mapping[str, Path | None] = field(default_factory=dict)  # mission input files
    log: bool = True
    time_limit_s: float | None = None
    tick_hz: float | None = None
    progress: bool = True
    unscored: bool = False  # run on a map the mission cannot score (``Mission.check_map``)
    faults: FaultSet = field(default_factory=FaultSet)  # pico_bt.core.faults; none by default


@dataclass
class PreparedRun:
    loaded: LoadedTree
    world: WorldMap
    map_path: Path
    mission: Mission
    time_limit_s: float
    tick_hz: float
    scored: bool = True  # the mission can score the map (``Mission.check_map`` found nothing)


def prepare(
    options: RunOptions, registry: Any, missions: MissionRegistry | None = None
) -> PreparedRun:
    """Load and check every input before anything runs or is written.

    ``missions``: the installed missions (default: ``pico_bt.missions.default_missions()``)."""
    missions = missions if missions is not None else default_missions()
    loaded = load_tree(options.tree, registry, missions=missions.names())
    map_path = options.map or loaded.map_path
    if map_path is None:
        raise InputError(
            [
                Problem(
                    str(options.tree), None, "map", "the tree names no default map; pass --map MAP"
                )
            ]
        )
    world = load_map(map_path, missions=missions.names())
    if loaded.mission and world.mission and world.mission != loaded.mission:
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
    name = loaded.mission or world.mission
    if name is None:
        raise InputError(
            [
                Problem(
                    str(options.tree),
                    None,
                    "mission",
                    f"neither the tree nor the map {map_path} names a mission; "
                    f"add 'mission:' to the tree (installed: {', '.join(missions.names())})",
                )
            ]
        )
    mission = missions.get(name, where=str(options.tree))
    _check_tree_inputs(options, loaded, mission)
    scored = True
    if world.mission is None:
        scored = False  # a bare map (EMC JSON, map_server) carries no annotations to score
    else:
        unscorable = mission.check_map(world)
        if unscorable and not options.unscored:
            raise InputError(
                [
                    Problem(
                        str(map_path),
                        None,
                        "annotations",
                        f"mission '{mission.name}' cannot score this map: {why}; add it, or "
                        "pass --unscored to run without a score",
                    )
                    for why in unscorable
                ]
            )
        scored = not unscorable
    time_limit = options.time_limit_s or loaded.time_limit_s or mission.time_limit_s
    tick_hz = options.tick_hz or loaded.tick_hz or DEFAULT_TICK_HZ
    return PreparedRun(
        loaded, world, Path(map_path), mission, float(time_limit), float(tick_hz), scored
    )


def _check_tree_inputs(options: RunOptions, loaded: LoadedTree, mission: Mission) -> None:
    """The mission inputs the tree says it needs (``inputs:``) must be given."""
    known = {i.option: i for i in mission.inputs}
    problems = []
    for option in loaded.inputs:
        flag = f"--{option.replace('_', '-')}"
        if option not in known:
            problems.append(
                Problem(
                    str(options.tree),
                    loaded.inputs_line,
                    "inputs",
                    f"mission '{mission.name}' reads no input '{option}'"
                    + (f"; it reads: {', '.join(sorted(known))}" if known else ""),
                )
            )
        elif options.inputs.get(option) is None:
            problems.append(
                Problem(
                    str(options.tree),
                    loaded.inputs_line,
                    "inputs",
                    f"this tree needs {flag} FILE ({known[option].help or option}); pass it",
                )
            )
    if problems:
        raise InputError(problems)


def run_mission(
    options: RunOptions,
    registry: Any,
    make_io: IOFactory,
    missions: MissionRegistry | None = None,
) -> dict[str, Any]:
    """Run the mission and write its outputs; returns the summary (also in summary.json)."""
    from pico_bt.core.files import atomic_write_text
    from pico_bt.worlds.pictures import draw_map

    # py_trees' blackboard is process-global: a run starts on an empty one, as its replay does
    # (two runs in one process, a test suite or a notebook, must not see each other's keys)
    py_trees.blackboard.Blackboard.clear()
    prep = prepare(options, registry, missions)
    mission = prep.mission
    out = options.out or Path("runs") / options.tree.stem
    files = RunFiles(out=out, inputs=dict(options.inputs))
    mission.check_inputs(files)
    world = mission.world_for_run(prep.world, files)
    if options.faults:
        io = make_io(world, options.profile, options.seed, options.faults)
    else:
        io = make_io(world, options.profile, options.seed)
    overrun = options.faults.get("tick_overrun")
    runner = MissionRunner(
        prep.loaded.root,
        io,
        tick_hz=prep.tick_hz,
        time_limit_s=prep.time_limit_s,
        seed=options.seed,
        compute=ComputeModel(overrun["cpu"]) if overrun is not None else None,
        # a late laser at start-up is a fault's (scan_latency); without faults nothing changes
        wait_for_sensors=bool(options.faults),
    )
    estimated: list[tuple[float, float, float]] = []
    true_track: list[tuple[float, float, float]] = []
    extra: list[list[tuple[float, float, float]]] = [[] for _ in mission.tracks]
    initial = mission.initial_blackboard(files)
    # every input is checked: from here on the run starts and writes its folder; what an
    # earlier run left there (--force) goes first, so no file of it stays beside the new ones
    out.mkdir(parents=True, exist_ok=True)
    _remove_previous_run(out, mission)
    if initial:  # the tree reads and writes files in the run folder
        seed_blackboard(initial)
    storage = py_trees.blackboard.Blackboard.storage
    start = (prep.world.start.x, prep.world.start.y, prep.world.start.yaw)

    def record_tracks(info: TickInfo) -> None:
        odom = info.snapshot.odometry
        if odom is not None:
            estimated.append(compose(start, (odom.x, odom.y, odom.a)))  # start frame -> map
        truth = truth_of(io)
        if truth is not None:
            true_track.append(tuple(truth.pose))  # type: ignore[arg-type]
        for track, points in zip(mission.tracks, extra, strict=True):
            pose = storage.get(track.key)
            if pose is not None:
                points.append(compose(start, (pose.x, pose.y, pose.yaw)))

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
                mission=mission.name,
                tick_hz=prep.tick_hz,
                time_limit_s=prep.time_limit_s,
                tracks=mission.tracks,
            )
            | ({"faults": str(options.faults)} if options.faults else {}),
            pose=lambda: truth.pose if (truth := truth_of(io)) is not None else None,
            speech=(lambda: speech.lines) if speech is not None else None,
            contacts=lambda: getattr(truth_of(io), "contacts", ()),
        )
    # --- end run log ---
    progress = Progress(options.progress, prep.time_limit_s, mission.progress)
    runner.add_observer(progress)
    wall0 = time.perf_counter()
    outcome: RunOutcome | None = None
    try:
        outcome = runner.run()
        if log is not None:
            log.close({"end": outcome.end.value, "result": outcome.result, "ticks": outcome.ticks})
    except BaseException as exc:  # a bug in a behaviour, Ctrl-C: the run folder stays whole
        try:
            aborted = _aborted_outcome(runner, exc)
            summary = summarise(options, prep, aborted, truth_of(io), time.perf_counter() - wall0)
            summary["scored"] = prep.scored
            atomic_write_text(out / "summary.json", summary_json(summary))
            draw_map(
                prep.world,
                out / "trajectory.png",
                tracks=_tracks(mission, true_track, estimated, extra),
                title=f"{prep.world.name}: {summary['result']}",
            )
        except Exception as failed:  # the original error is the one to see
            exc.add_note(f"(and the run's summary could not be written: {failed!r})")
        raise
    finally:
        progress.close(success=outcome is not None and outcome.end == EndReason.SUCCESS)
        if log is not None:
            log.close()
    wall = time.perf_counter() - wall0

    board = dict(storage)
    speech_record = getattr(io, "speech", None)
    truth = truth_of(io)
    summary = summarise(options, prep, outcome, truth, wall)
    if options.faults:
        summary["faults"] = str(options.faults)
        summary["fault_events"] = len(getattr(io, "fault_events", ()))
    sealed = list(getattr(truth, "sealed_rooms", ()))  # closed by a fault before PICO came
    score = mission.score(
        RunResult(
            world=without_rooms(prep.world, sealed) if sealed else prep.world,
            files=files,
            tree_succeeded=outcome.end == EndReason.SUCCESS,
            collisions=summary["collisions"],
            truth=truth,
            speech=list(getattr(speech_record, "lines", []) or []),
            blackboard=board,
        )
    )
    summary.update(score.fields)
    collisions = summary["collisions"]
    success = bool(score.success) if prep.scored else outcome.end == EndReason.SUCCESS
    summary["success"] = success and (prep.scored or not collisions)  # None: no truth
    summary["scored"] = prep.scored
    if outcome.end == EndReason.SUCCESS and not summary["success"]:
        # the tree finished, the mission did not: say so, never "end: success ... succeeded"
        why = [score.note] if score.note else []
        if collisions:
            why.append(f"{collisions} collision{'s' if collisions != 1 else ''}")
        summary["end"] = MISSION_FAILED
        if summary["failure"] == "none":  # no branch failed: the mission's rules did
            summary["failure"] = MISSION_FAILED
        summary["result"] = f"{prep.loaded.root.name} finished, but the mission failed: " + (
            "; ".join(why) or "its rules were not met"
        )
    elif score.note:
        summary["result"] += f" {score.note}"
    if not prep.scored:
        summary["result"] += " (unscored: the mission cannot score this map)"
    if truth is None:
        summary["result"] += f" {NO_TRUTH_NOTE}"
    mission.finish(files, board)
    tracks = _tracks(mission, true_track, estimated, extra)
    atomic_write_text(out / "summary.json", summary_json(summary))
    draw_map(
        prep.world,
        out / "trajectory.png",
        tracks=tracks,
        title=f"{prep.world.name}: {summary['result']}",
    )
    return summary


Pose = tuple[float, float, float]


def _tracks(
    mission: Mission, true_track: list[Pose], estimated: list[Pose], extra: list[list[Pose]]
) -> list[Any]:
    """The picture's tracks: the truth, the odometry's estimate and the mission's own."""
    from pico_bt.worlds.pictures import Track

    tracks = [
        Track(np.asarray(true_track).reshape(-1, 3), (20, 120, 40), "true"),
        Track(np.asarray(estimated).reshape(-1, 3), (200, 80, 20), "estimated (odometry)"),
    ]
    tracks += [
        Track(np.asarray(points).reshape(-1, 3), track.colour, track.label)
        for track, points in zip(mission.tracks, extra, strict=True)
    ]
    return tracks


def _aborted_outcome(runner: MissionRunner, exc: BaseException) -> RunOutcome:
    """How a run that raised ended, for its summary: ``interrupted`` (Ctrl-C) or ``error``."""
    from pico_bt.core.keys import FailureReason

    try:
        sim_time = runner.io.now() - runner.start_time
    except Exception:  # the IO itself may be what broke
        sim_time = float("nan")
    if isinstance(exc, KeyboardInterrupt):
        end, result = EndReason.INTERRUPTED, "interrupted (Ctrl-C): the base was stopped"
    else:
        first = (str(exc).strip().splitlines() or [""])[0]
        end = EndReason.ERROR
        result = (
            f"error: {type(exc).__name__}: {first}".rstrip(": ") + " (a bug: the base was stopped)"
        )
    return RunOutcome(
        end=end,
        status=py_trees.common.Status.INVALID,
        ticks=runner.ticks,
        sim_time=sim_time,
        failure=FailureReason.NONE,
        result=result,
    )


def summarise(
    options: RunOptions,
    prep: PreparedRun,
    outcome: RunOutcome,
    truth: GroundTruth | None,
    wall: float,
) -> dict[str, Any]:
    """The summary fields every run has (``specs/cli.md``); the mission adds its own. Without
    ground truth (a robot) its fields are None."""
    return {
        "success": False,
        "mission": prep.mission.name,
        "tree": str(options.tree),
        "map": str(prep.map_path),
        "seed": options.seed,
        "profile": options.profile,
        "result": outcome.result,
        "end": outcome.end.value,
        # the reason the run failed; a run that succeeded failed for no reason, whatever a
        # recovery overcame on the way (that is ``recovered_failure``: the last one)
        "failure": "none" if outcome.end == EndReason.SUCCESS else outcome.failure.value,
        "recovered_failure": outcome.failure.value if outcome.end == EndReason.SUCCESS else "none",
        "sim_time_s": round(outcome.sim_time, 3),
        "wall_time_s": round(wall, 3),
        "realtime_factor": round(outcome.sim_time / wall, 1) if wall > 0 else None,
        "ticks": outcome.ticks,
        "collisions": int(truth.collisions) if truth is not None else None,
        "min_clearance_m": round(float(truth.min_clearance), 4) if truth is not None else None,
        "distance_m": round(float(truth.distance), 3) if truth is not None else None,
    }


MISSION_FAILED = "mission_failed"  # summary ``end``: the tree succeeded, the mission's rules not


def finite(value: Any) -> Any:
    """``value`` with every non-finite float made ``None`` (JSON has no Infinity or NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite(v) for v in value]
    return value


def summary_json(summary: dict[str, Any]) -> str:
    """``summary.json``'s text: valid JSON (``null`` where a number is not finite)."""
    import json

    return json.dumps(finite(summary), indent=2, allow_nan=False) + "\n"


PREVIOUS_RUN_FILES = ("summary.json", "trajectory.png")  # besides the run log and the mission's


def _remove_previous_run(out: Path, mission: Mission) -> None:
    from pico_bt.review.runlog import LOG_NAME

    for name in (*PREVIOUS_RUN_FILES, LOG_NAME, *(o.name for o in mission.outputs)):
        (out / name).unlink(missing_ok=True)
