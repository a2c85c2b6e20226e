"""Replay of a run log: the tree's inputs fed back tick by tick, and statuses at a tick.

Input replay (``replay_inputs``) rebuilds the logged tree from its file, gives it the
logged inputs with the logged clock through ``ReplayIO`` (a ``pico_bt.core.io.RobotIO`` whose
``read_*`` return the logged messages on the ticks they were new), ticks it with the same
``MissionRunner`` and seed, and checks that every tick takes the same decisions: the nodes
ticked and their statuses (first in visiting order, so the first node reported is the one
that decided differently, not the parents that followed it) and the command sent. This is
what makes a bug seen in a log reproducible in a debugger: break on the tick reported.

It needs a deterministic tree given its inputs: time comes from ``/time`` (the IO clock),
randomness from the ``rng`` the runner gives ``setup()`` from the seed; nothing reads the
wall clock (``conventions.md``).

``statuses_at_tick`` gives ``pico_bt.trees.render.render_tree`` the colours of one tick.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from uuid import UUID

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from pico_bt.core.faults import FaultSet
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData
from pico_bt.core.problems import InputError, Problem
from pico_bt.missions.registry import MissionRegistry, default_missions
from pico_bt.review.runlog import NodeInfo, RunLog, TickRecord, TickRecorder, read_run_log
from pico_bt.runtime.compute import ComputeModel
from pico_bt.runtime.runner import DEFAULT_TICK_HZ, MissionRunner, seed_blackboard
from pico_bt.trees.loader import load_tree
from pico_bt.trees.shapes import LoadedTree

NodeKey = Behaviour | UUID | str


class ReplayIO:
    """A ``RobotIO`` playing back a log: load a tick's record before the runner steps.

    ``read_*`` return the record's messages once (the log holds them only on the ticks they
    were new), ``now()`` is the record's time, ``sleep`` does nothing (the next ``load``
    moves the clock). What the tree sends and says is kept in ``sent`` and ``spoken``.
    """

    def __init__(self, start_time: float = 0.0) -> None:
        self.time = start_time
        self._laser: LaserData | None = None
        self._odom: OdometryData | None = None
        self._effort: ControlEffort | None = None
        self.sent: list[tuple[float, float, float]] = []
        self.spoken: list[tuple[float, str]] = []
        self._ok = True

    def load(self, rec: TickRecord) -> None:
        self.time = rec.time
        self._laser, self._odom, self._effort = rec.laser, rec.odometry, rec.effort

    def read_laser_data(self) -> LaserData | None:
        msg, self._laser = self._laser, None
        return msg

    def read_odometry_data(self) -> OdometryData | None:
        msg, self._odom = self._odom, None
        return msg

    def read_control_effort(self) -> ControlEffort | None:
        msg, self._effort = self._effort, None
        return msg

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        self.sent.append((vx, vy, va))

    def speak(self, text: str) -> None:
        self.spoken.append((self.time, text))

    def ok(self) -> bool:
        return self._ok

    def now(self) -> float:
        return self.time

    def sleep(self, seconds: float) -> None:
        """The log's clock moves on ``load``."""

    def shutdown(self) -> None:
        self._ok = False


def _logged_overrun(faults: object) -> float | None:
    """The CPU factor of the run's ``tick_overrun`` fault (its header's ``faults``), if any:
    the replay charges the same compute, so the IO layer sees each command leave as late."""
    if not isinstance(faults, str) or not faults:
        return None
    try:
        fault = FaultSet.parse(faults).get("tick_overrun")
    except InputError:
        return None
    return None if fault is None else float(fault["cpu"])


@dataclass(frozen=True)
class Divergence:
    """Where the replay first decided differently from the log."""

    tick: int
    time: float
    node: NodeInfo | None  # for a command: the replayed tree's tip (None: no tip)
    what: str  # "status", "ticked", "ended", "command", "feedback", "speech"
    recorded: str
    replayed: str

    def __str__(self) -> str:
        where = f"node {self.node.path} ({self.node.type})" if self.node else "the tree"
        return (
            f"tick {self.tick} (t={self.time:.2f} s): {where} {self.what}: "
            f"logged {self.recorded}, replayed {self.replayed}"
        )


@dataclass
class ReplayReport:
    """What an input replay found."""

    log: Path
    tree: Path
    ticks_logged: int
    ticks_replayed: int
    divergence: Divergence | None
    truncated: bool  # the log was cut short (replayed up to its last whole tick)
    warnings: list[str] = field(default_factory=list)

    @property
    def identical(self) -> bool:
        return self.divergence is None and self.ticks_replayed == self.ticks_logged

    def summary(self) -> str:
        if self.divergence is not None:
            return f"DIVERGED at {self.divergence}"
        cut = " (log cut short)" if self.truncated else ""
        return f"IDENTICAL: {self.ticks_replayed} ticks take the same decisions{cut}"


def _status_name(s: Status) -> str:
    return s.name


def _command_text(c: Command) -> str:
    rev = ", blind reverse" if c.blind_reverse else ""
    return f"({c.vx!r}, {c.vy!r}, {c.va!r}{rev})"  # every digit: replays are bit for bit


def _same_command(a: Command, b: Command) -> bool:
    """Exactly the same numbers (a replay is bit for bit), NaN equal to NaN."""

    def eq(x: float, y: float) -> bool:
        return x == y or (math.isnan(x) and math.isnan(y))

    return (
        eq(a.vx, b.vx) and eq(a.vy, b.vy) and eq(a.va, b.va) and a.blind_reverse == b.blind_reverse
    )


def compare_ticks(
    logged: TickRecord,
    replayed: TickRecord,
    nodes: tuple[NodeInfo, ...],
    *,
    feedback: bool = False,
    tip: int | None = None,
) -> Divergence | None:
    """The first difference in decisions between two records of the same tick.

    In the replay's visiting order: a node visited instead of another, or with another
    status; then the statuses of the nodes not ticked, the statuses changed after their
    visit, the command (blamed on ``tip``, the replayed tree's tip: the running leaf that
    commanded it); with ``feedback`` also the feedback messages.
    """

    def div(node: int | None, what: str, a: str, b: str) -> Divergence:
        return Divergence(
            logged.tick, logged.time, nodes[node] if node is not None else None, what, a, b
        )

    a, b = logged.ticked, replayed.ticked
    for pos in range(max(len(a), len(b))):
        na = a[pos] if pos < len(a) else None
        nb = b[pos] if pos < len(b) else None
        if na != nb:
            node = nb if nb is not None else na
            said_a = nodes[na].path if na is not None else "nothing more"
            said_b = nodes[nb].path if nb is not None else "nothing more"
            return div(node, "ticked", f"next ticked {said_a}", f"next ticked {said_b}")
        assert na is not None
        sa, sb = logged.statuses[na], replayed.statuses[na]
        if sa != sb:
            return div(na, "status", _status_name(sa), _status_name(sb))
        if feedback and logged.feedback[na] != replayed.feedback[na]:
            return div(na, "feedback", repr(logged.feedback[na]), repr(replayed.feedback[na]))
    for i, (sa, sb) in enumerate(zip(logged.statuses, replayed.statuses, strict=True)):
        if sa != sb:
            return div(i, "status", _status_name(sa), _status_name(sb))
    if logged.ended != replayed.ended:
        for i in sorted(set(logged.ended) | set(replayed.ended)):
            ea, eb = logged.ended.get(i), replayed.ended.get(i)
            if ea != eb:
                return div(
                    i,
                    "ended",
                    ea.name if ea else "unchanged",
                    eb.name if eb else "unchanged",
                )
    if not _same_command(logged.command, replayed.command):
        a_text, b_text = _command_text(logged.command), _command_text(replayed.command)
        return div(tip, "command", a_text, b_text)
    if feedback:
        for i, (fa, fb) in enumerate(zip(logged.feedback, replayed.feedback, strict=True)):
            if fa != fb:
                return div(i, "feedback", repr(fa), repr(fb))
    return None


def tree_file_of(log: RunLog) -> Path:
    """The logged tree's file: as resolved when it ran, else as given (from here, then
    from the log's folder)."""
    for candidate in (log.header.tree_resolved, log.header.tree):
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    given = Path(log.header.tree)
    beside = log.path.parent / given
    if beside.is_file():
        return beside
    raise InputError(
        [
            Problem(
                str(log.path),
                None,
                "header.tree",
                f"the logged tree file {log.header.tree} is not found; pass --tree TREE",
            )
        ]
    )


def changed_files(log: RunLog) -> list[str]:
    """Tree files whose content differs from when the run was logged."""
    import hashlib

    out: list[str] = []
    for f in log.header.raw.get("files", ()):
        path, digest = Path(f["path"]), f.get("sha256")
        try:
            now = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError:
            out.append(f"{path} (missing)")
            continue
        if digest is not None and now != digest:
            out.append(str(path))
    return out


def _check_same_tree(log: RunLog, loaded: LoadedTree, tree_path: Path) -> None:
    logged = [n.path for n in log.nodes]
    built = [s.path for s in loaded.sources.values()]
    if logged == built:
        return
    missing = [p for p in logged if p not in set(built)]
    extra = [p for p in built if p not in set(logged)]
    detail = []
    if missing:
        detail.append(f"nodes logged but not in the tree: {', '.join(missing[:3])}")
    if extra:
        detail.append(f"nodes in the tree but not logged: {', '.join(extra[:3])}")
    if not detail:
        detail.append("the same nodes in another order")
    raise InputError(
        [
            Problem(
                str(tree_path),
                None,
                "",
                f"this tree is not the one logged in {log.path}: {'; '.join(detail)}",
            )
        ]
    )


def replay_runner(log: RunLog, loaded: LoadedTree) -> tuple[ReplayIO, MissionRunner]:
    """The logged run's runner again over a ``ReplayIO`` (its tick rate, time limit, seed and
    logged tick overrun), for ``loaded`` (the tree on an empty blackboard); load each logged
    record into the IO before ``runner.step()``."""
    io = ReplayIO(log.ticks[0].time if log.ticks else 0.0)
    head = log.header
    overrun = _logged_overrun(head.raw.get("faults"))
    runner = MissionRunner(
        loaded.root,
        io,
        tick_hz=head.tick_hz or DEFAULT_TICK_HZ,
        time_limit_s=head.time_limit_s or math.inf,
        seed=head.seed,
        compute=ComputeModel(overrun) if overrun is not None else None,
    )
    return io, runner


def replay_inputs(
    log_path: str | Path | RunLog,
    registry: Any,
    *,
    missions: MissionRegistry | None = None,
    tree: str | Path | None = None,
    feedback: bool = False,
    stop_at_divergence: bool = True,
    on_tick: Callable[[TickRecord, TickRecord], None] | None = None,
) -> ReplayReport:
    """Re-run the logged tree on the logged inputs and compare its decisions tick by tick.

    ``registry``: the behaviours (``behaviours.default_registry()``); ``missions``: the
    installed missions, whose plug-in gives the tree the run's files again (reads from the same
    file, writes to a scratch folder); ``tree``: another tree
    file than the logged one (it must have the same nodes). ``feedback=True`` also compares
    feedback messages. ``on_tick(logged, replayed)`` sees every pair of records.
    """
    log = log_path if isinstance(log_path, RunLog) else read_run_log(log_path)
    tree_path = Path(tree) if tree is not None else tree_file_of(log)
    name = log.header.raw.get("mission")
    mission = None
    if isinstance(name, str):
        missions = missions if missions is not None else default_missions()
        mission = missions.get(name, where=f"{log.path}: header 'mission'")
    # The run started on an empty blackboard; so must its replay (it is process-global).
    py_trees.blackboard.Blackboard.clear()
    loaded = load_tree(tree_path, registry)
    _check_same_tree(log, loaded, tree_path)
    warnings = [f"changed since the run: {f}" for f in changed_files(log)] if tree is None else []

    io, runner = replay_runner(log, loaded)
    head = log.header
    recorder = TickRecorder(loaded.root, sources=loaded.sources)
    recorder.attach(runner.tree)
    divergence: Divergence | None = None
    replayed = 0
    # Files are inputs too: the run told the tree where to read a saved world model and where
    # to write its own. Reads go to the same file; writes go to a scratch folder, so a replay
    # never overwrites what the run left.
    scratch = tempfile.TemporaryDirectory(prefix="pico-bt-replay-")
    if mission is not None:
        initial = head.raw.get("initial_blackboard", {})
        files = mission.files_from_blackboard(initial, Path(scratch.name))
        seed_blackboard(mission.initial_blackboard(files))
    try:
        divergence, replayed = _replay_ticks(
            log, io, runner, recorder, feedback, stop_at_divergence, on_tick
        )
    finally:
        scratch.cleanup()
    return ReplayReport(
        log=log.path,
        tree=tree_path,
        ticks_logged=len(log.ticks),
        ticks_replayed=replayed,
        divergence=divergence,
        truncated=log.truncated,
        warnings=warnings,
    )


def _replay_ticks(
    log: RunLog,
    io: ReplayIO,
    runner: MissionRunner,
    recorder: TickRecorder,
    feedback: bool,
    stop_at_divergence: bool,
    on_tick: Callable[[TickRecord, TickRecord], None] | None,
) -> tuple[Divergence | None, int]:
    divergence: Divergence | None = None
    replayed = 0
    for rec in log.ticks:
        io.load(rec)
        info = runner.step()
        got = recorder.from_info(info)
        replayed += 1
        if on_tick is not None:
            on_tick(rec, got)
        tip = runner.tree.tip()
        tip_index = recorder.index.get(tip.id) if tip is not None else None
        found = compare_ticks(rec, got, log.nodes, feedback=feedback, tip=tip_index)
        if found is None:
            said = [e["text"] for e in rec.events if e.get("kind") == "speech"]
            now_said = [t for tt, t in io.spoken if tt == rec.time]
            if said and said != now_said:
                found = Divergence(rec.tick, rec.time, None, "speech", repr(said), repr(now_said))
        if found is not None and divergence is None:
            divergence = found
            if stop_at_divergence:
                break
        io.sleep(runner.period)
    return divergence, replayed


# --- one tick for pictures ------------------------------------------------------------------


def _tick_problem(log: RunLog, tick: int) -> InputError:
    if not log.ticks:
        span = "it has no ticks"
    else:
        span = f"it holds ticks {log.ticks[0].tick}..{log.ticks[-1].tick}"
    return InputError([Problem("--tick", None, "", f"no tick {tick} in {log.path}: {span}")])


def record_at(log: RunLog, tick: int) -> tuple[int, TickRecord]:
    """The list position and record of tick ``tick`` (``InputError`` if absent).

    A negative ``tick`` counts from the end (-1: the last tick)."""
    if tick < 0 and log.ticks:
        tick = log.ticks[-1].tick + 1 + tick
    try:
        pos = log.position(tick)
    except KeyError:
        raise _tick_problem(log, tick) from None
    return pos, log.ticks[pos]


def statuses_at_tick(
    log_path: str | Path | RunLog, tick: int, loaded: LoadedTree
) -> tuple[dict[NodeKey, Status], set[NodeKey]]:
    """Every node's status during tick ``tick`` and the nodes ticked, keyed by the nodes of
    ``loaded`` (the logged tree, loaded again), for ``pico_bt.trees.render.render_tree``."""
    log = log_path if isinstance(log_path, RunLog) else read_run_log(log_path)
    _check_same_tree(log, loaded, Path(loaded.path))
    _, rec = record_at(log, tick)
    by_path = loaded.nodes
    statuses: dict[NodeKey, Status] = {}
    for info, status in zip(log.nodes, rec.statuses, strict=True):
        statuses[by_path[info.path]] = status
    ticked: set[NodeKey] = {by_path[log.nodes[i].path] for i in rec.ticked}
    return statuses, ticked
