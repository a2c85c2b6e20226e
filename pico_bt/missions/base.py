"""The mission plug-in contract: what differs between course challenges, in one object.

The engine (runner, CLI, replay, viewer) names no mission. What a challenge adds to a run
lives in a ``Mission``, registered by name like a behaviour (``pico_bt.missions.registry``),
as Nav2 loads its behaviour-tree nodes and planners as plug-ins by name:

* its name, one sentence of what it is, its bundled default tree and time limit;
* the files it reads and writes: run inputs given on the command line (``FileInput``:
  ``--world-model FILE`` becomes a blackboard key holding the path, checked before the run)
  and outputs in the run folder (blackboard keys holding the path the tree writes to);
* what it puts on the blackboard before the first tick (by default: those paths);
* the world the IO simulates (phase 2 of the hospital starts with the hidden object placed);
* its summary fields, success rule and scoring against the map's annotations, from ground
  truth only (``RunResult``); a run on a robot has none (``truth`` is None): its fields are
  then None, never guessed, and success is the tree's own verdict;
* extra pose tracks for the run picture and the viewer (a blackboard key holding a pose in
  the start frame; the run log's header records them);
* how far a run is, for the progress display (``progress``);
* optionally a map generator (``pico-bt map generate --mission NAME``) and a lower bound on
  the mission's path length (benchmarks report the ratio to it).

Every method has a neutral default, so a new mission overrides only what it needs.
A third-party mission is a ``Mission`` instance (or subclass) exposed through the entry-point
group ``pico_bt.missions``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from pico_bt.core.problems import InputError, Problem
from pico_bt.core.truth import GroundTruth
from pico_bt.worlds.maps import WorldMap

RGB = tuple[int, int, int]


@dataclass(frozen=True)
class FileInput:
    """A file a mission reads, given on the command line and passed to the tree by path."""

    option: str  # the run option that names it, e.g. "world_model" (``--world-model``)
    key: str  # the blackboard key the tree reads the path from (None when not given)
    help: str = ""


@dataclass(frozen=True)
class FileOutput:
    """A file the tree writes into the run folder; its path is put on the blackboard."""

    key: str  # the blackboard key holding the path
    name: str  # the file name in the run folder


@dataclass(frozen=True)
class PoseTrack:
    """A pose the tree keeps on the blackboard, drawn as a trajectory in the run picture.

    The value under ``key`` has ``x``, ``y``, ``yaw`` attributes in the start frame (the
    robot's start pose is the origin), as odometry and localisation report it."""

    key: str
    label: str
    colour: RGB


@dataclass(frozen=True)
class RunFiles:
    """The run's output folder and the mission's input files (by ``FileInput.option``)."""

    out: Path
    inputs: Mapping[str, Path | None] = field(default_factory=dict)

    def given(self, option: str) -> Path | None:
        return self.inputs.get(option)


@dataclass(frozen=True)
class RunResult:
    """What a finished run gives a mission to score (ground truth and what the robot said)."""

    world: WorldMap  # the map as loaded (annotations included)
    files: RunFiles
    tree_succeeded: bool  # the root ended with SUCCESS
    collisions: int | None  # None without ground truth
    truth: GroundTruth | None  # None: a robot, no ground truth (score fields are then None)
    speech: Sequence[tuple[float, str]]  # (IO time, text)
    blackboard: Mapping[str, Any]  # the final blackboard (key -> value)


@dataclass(frozen=True)
class Score:
    """A mission's verdict: its summary fields, its success and a note for the result line."""

    fields: dict[str, Any]
    success: bool
    note: str | None = None  # appended to the run's one-line result, e.g. why it does not count


class Mission:
    """A course challenge as a plug-in (see the module docstring); subclass and override."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    default_tree: ClassVar[str | None] = None  # a bundled tree's name (``pico-bt run NAME``)
    time_limit_s: ClassVar[float] = 300.0  # when the tree sets none, s
    summary_fields: ClassVar[tuple[str, ...]] = ()  # the fields ``score`` adds to summary.json
    inputs: ClassVar[tuple[FileInput, ...]] = ()
    outputs: ClassVar[tuple[FileOutput, ...]] = ()
    tracks: ClassVar[tuple[PoseTrack, ...]] = ()
    map_styles: ClassVar[tuple[str, ...]] = ()  # styles of ``generate_map``; () = no generator

    # --- before the run -------------------------------------------------------------------

    def check_inputs(self, files: RunFiles) -> None:
        """Refuse bad input files before anything runs or is written (``InputError``).

        The default refuses an input this mission does not read."""
        known = {i.option for i in self.inputs}
        problems = [
            Problem(
                f"--{option.replace('_', '-')}",
                None,
                "",
                f"mission '{self.name}' reads no such file"
                + (f"; it reads: {', '.join(sorted(known))}" if known else ""),
            )
            for option, path in files.inputs.items()
            if path is not None and option not in known
        ]
        if problems:
            raise InputError(problems)

    def world_for_run(self, world: WorldMap, files: RunFiles) -> WorldMap:
        """The world the IO simulates (default: the map as it is)."""
        return world

    def initial_blackboard(self, files: RunFiles) -> dict[str, Any]:
        """What goes on the blackboard before the first tick (default: the file paths)."""
        board: dict[str, Any] = {}
        for i in self.inputs:
            path = files.given(i.option)
            board[i.key] = str(path) if path is not None else None
        for o in self.outputs:
            board[o.key] = str(files.out / o.name)
        return board

    def files_from_blackboard(self, board: Mapping[str, Any], out: Path) -> RunFiles:
        """The run's input files recovered from its initial blackboard (for replay), with
        outputs redirected to ``out``."""
        inputs = {i.option: Path(board[i.key]) if board.get(i.key) else None for i in self.inputs}
        return RunFiles(out=out, inputs=inputs)

    # --- during the run -------------------------------------------------------------------

    def progress(self, blackboard: Mapping[str, Any]) -> tuple[float | None, str]:
        """How far the mission is, for the progress display: a fraction in [0, 1] (None: not
        known) and a few words; the blackboard is read, never written (default: unknown)."""
        return None, ""

    # --- after the run --------------------------------------------------------------------

    def score(self, result: RunResult) -> Score:
        """Summary fields and success from ground truth (default: the tree succeeded without
        a collision; without truth, the tree succeeded)."""
        return Score({}, result.tree_succeeded and not result.collisions)

    def finish(self, files: RunFiles, board: Mapping[str, Any]) -> None:
        """Write the mission's final files into the run folder (default: nothing)."""

    # --- maps -----------------------------------------------------------------------------

    def check_map(self, world: WorldMap) -> list[str]:
        """Why ``world`` cannot be scored for this mission (default: nothing)."""
        return []

    def generate_map(self, seed: int, style: str) -> dict[str, Any]:
        """A random map document of this mission that follows its rules, drawn from ``seed``
        in one of ``map_styles``, checked (``check_generated``) and validated against the map
        file model before it is returned (``pico_bt.worlds.generation.checked_map``)."""
        raise NotImplementedError(f"mission '{self.name}' has no map generator")

    def check_generated(self, doc: dict[str, Any]) -> list[str]:
        """Every way a map document breaks this mission's rules, as sentences; [] if none."""
        return []

    def summarize_map(self, doc: dict[str, Any]) -> str:
        """One line about a generated map."""
        return f"{self.name} map {doc.get('name', '')}"

    def lower_bound_m(self, world: WorldMap) -> float | None:
        """A lower bound on the path the mission needs on ``world`` (m), or None."""
        return None
