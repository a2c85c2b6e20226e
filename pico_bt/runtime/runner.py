"""The mission loop: gather data, tick the tree once, send one command, wait one period.

``MissionRunner`` owns the loop that ``emc::Rate`` drove in the original C++: at
``tick_hz`` it writes the sensor snapshot, ticks the tree, filters and sends the command
and sleeps on the IO's clock (the simulator advances its world instead of sleeping). It
ends when the root finishes, the IO stops, or the mission time limit passes.

Observers (the run log, the progress line) get a ``TickInfo`` after every tick through
``on_tick``; nothing is recorded from inside behaviours.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.core.io import Command, RobotIO
from pico_bt.runtime.compute import ComputeModel
from pico_bt.runtime.sensing import SensorBridge, Snapshot

DEFAULT_TICK_HZ = 10.0


class EndReason(enum.Enum):
    SUCCESS = "success"
    FAILURE = "failure"
    TIME_LIMIT = "time_limit"
    IO_STOPPED = "io_stopped"
    INTERRUPTED = "interrupted"
    ERROR = "error"  # an exception ended the run (a bug); the base was stopped


@dataclass(frozen=True)
class TickInfo:
    """What happened in one tick, for observers."""

    tick: int
    time: float
    snapshot: Snapshot
    command: Command
    root_status: Status
    tree: py_trees.trees.BehaviourTree


@dataclass(frozen=True)
class RunOutcome:
    end: EndReason
    status: Status
    ticks: int
    sim_time: float
    failure: keys.FailureReason
    result: str  # one line: why it ended


TickObserver = Callable[[TickInfo], None]


def seed_blackboard(values: Mapping[str, Any], name: str = "Mission inputs") -> None:
    """Put initial values (a mission's file paths) on the blackboard before the first tick."""
    if not values:
        return
    client = py_trees.blackboard.Client(name=name)
    for key, value in values.items():
        client.register_key(key, access=Access.WRITE)
        client.set(key, value)


def tick_tree(tree: py_trees.trees.BehaviourTree) -> int:
    """``BehaviourTree.tick()`` without its walk over every node for "full" visitors when the
    tree has none: py_trees walks the whole tree (nested generators, hundreds of nodes in the
    largest bundled tree) after each tick even with no visitor to call, a fifth of such a run's
    time. Handlers, visitors and the tick count behave as in py_trees. Returns how many
    nodes were ticked (what the compute model charges for)."""
    for handler in tree.pre_tick_handlers:
        handler(tree)
    for visitor in tree.visitors:
        visitor.initialise()
    partial = [v for v in tree.visitors if not v.full]
    full = [v for v in tree.visitors if v.full]
    ticked = 0
    for node in tree.root.tick():
        ticked += 1
        for visitor in partial:
            node.visit(visitor)
    if full:
        for node in tree.root.iterate():
            for visitor in full:
                node.visit(visitor)
    for visitor in tree.visitors:
        visitor.finalise()
    for handler in tree.post_tick_handlers:
        handler(tree)
    tree.count += 1
    return ticked


class MissionRunner:
    """Tick a tree against a ``RobotIO`` until it finishes."""

    def __init__(
        self,
        root: py_trees.behaviour.Behaviour,
        io: RobotIO,
        *,
        tick_hz: float = DEFAULT_TICK_HZ,
        time_limit_s: float = 300.0,
        seed: int = 0,
        bridge: SensorBridge | None = None,
        compute: ComputeModel | None = None,
        wait_for_sensors: bool = False,
    ) -> None:
        self.io = io
        self.tick_hz = tick_hz
        self.period = 1.0 / tick_hz
        self.time_limit_s = time_limit_s
        self.tree = py_trees.trees.BehaviourTree(root)
        self.bridge = bridge if bridge is not None else SensorBridge(io)
        self.client = py_trees.blackboard.Client(name="Runner")
        for key in (keys.FAILURE, keys.PHASE, keys.TIME_LIMIT):
            self.client.register_key(key, access=Access.WRITE)
        self.client.set(keys.FAILURE, keys.FailureReason.NONE)
        self.client.set(keys.PHASE, "")
        self.client.set(keys.TIME_LIMIT, float(time_limit_s))  # the mission guard's default
        self.observers: list[TickObserver] = []
        self.ticks = 0
        self.compute = compute  # None: the tree's compute is free (sim time moves in sleep)
        self.charged_s = 0.0  # sim time the last tick's compute took
        # start the tree only once a scan and odometry have arrived (a robot's drivers may
        # come up after the executive; a late laser at start-up): until then stop and wait
        self.wait_for_sensors = wait_for_sensors
        self.start_time = io.now()
        self.tree.setup(rng=np.random.default_rng(seed))

    def add_observer(self, observer: TickObserver) -> None:
        self.observers.append(observer)

    def step(self) -> TickInfo:
        """One tick: snapshot, tick, command; then the IO waits one period."""
        snapshot = self.bridge.before_tick()
        ticked = tick_tree(self.tree)
        if self.compute is not None:
            self.charged_s = self.compute.cost_s(ticked, int(snapshot.new_laser))
            self.io.sleep(self.charged_s)  # the command leaves when the tick is done
            self.bridge.compute_s = self.charged_s  # the next snapshot is carried on by it
        command = self.bridge.after_tick()
        info = TickInfo(
            tick=self.ticks,
            time=snapshot.time,
            snapshot=snapshot,
            command=command,
            root_status=self.tree.root.status,
            tree=self.tree,
        )
        self.ticks += 1
        for obs in self.observers:
            obs(info)
        return info

    def run(self) -> RunOutcome:
        status = Status.RUNNING
        end = EndReason.INTERRUPTED
        finished_at: float | None = None  # IO time the root finished (None: it did not)
        try:
            while self.wait_for_sensors and self.io.ok() and not self.bridge.poll():
                if self.io.now() - self.start_time >= self.time_limit_s:
                    break
                self.io.send_base_reference(0.0, 0.0, 0.0)
                self.io.sleep(self.period)
            while True:
                if not self.io.ok():
                    end = EndReason.IO_STOPPED
                    break
                if self.io.now() - self.start_time >= self.time_limit_s:
                    end = EndReason.TIME_LIMIT
                    self.client.set(keys.FAILURE, keys.FailureReason.TIME_LIMIT)
                    break
                info = self.step()
                status = info.root_status
                if status in (Status.SUCCESS, Status.FAILURE):
                    end = EndReason.SUCCESS if status == Status.SUCCESS else EndReason.FAILURE
                    # the run ended when its last tick did: not whenever a robot's clock
                    # moves on after that tick's command (a lock-step server steps on it and
                    # its /clock may or may not have arrived by the time the clock is read)
                    finished_at = self.io.now() if self.compute is not None else info.time
                    break
                self.io.sleep(max(0.0, self.period - self.charged_s))
        finally:
            self.io.send_base_reference(0.0, 0.0, 0.0)
        if status == Status.RUNNING:
            # stop() (not interrupt(), which only flags tick_tock) so every running
            # behaviour's terminate() runs and the final statuses are honest
            self.tree.root.stop(Status.INVALID)
        failure = self.client.get(keys.FAILURE)
        return RunOutcome(
            end=end,
            status=status,
            ticks=self.ticks,
            sim_time=(finished_at if finished_at is not None else self.io.now()) - self.start_time,
            failure=failure,
            result=self._result_line(end, failure),
        )

    def _result_line(self, end: EndReason, failure: keys.FailureReason) -> str:
        root = self.tree.root
        tip = self.tree.tip()
        message = (tip.feedback_message if tip is not None else "") or root.feedback_message
        if end == EndReason.SUCCESS:
            return f"{root.name} succeeded: {message}" if message else f"{root.name} succeeded"
        if end == EndReason.TIME_LIMIT:
            return f"time limit of {self.time_limit_s:.0f} s reached"
        if end == EndReason.IO_STOPPED:
            return "the robot IO stopped"
        reason = failure.value if failure != keys.FailureReason.NONE else "tree returned FAILURE"
        return (
            f"{root.name} failed ({reason}): {message}"
            if message
            else f"{root.name} failed ({reason})"
        )
