"""The IO layer (SensorBridge) and the mission loop (MissionRunner) on a tiny fake robot."""

from __future__ import annotations

import math

import numpy as np
import py_trees
import pytest
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData, RobotIO
from pico_bt.runtime.runner import EndReason, MissionRunner, TickInfo
from pico_bt.runtime.sensing import SensorBridge
from tests.behaviours.helpers import Scripted, laser_from_ranges


class FakeIO:
    """A deterministic RobotIO: a clock advanced by ``sleep``, scripted sensor messages.

    ``scans`` / ``odometry`` map a time (rounded to ms) to the message that "arrives" then;
    at any other time ``read_*`` returns None (nothing new), as ``emc::IO`` does.
    """

    def __init__(
        self,
        scans: dict[float, LaserData] | None = None,
        odometry: dict[float, OdometryData] | None = None,
        stop_after: float = math.inf,
    ) -> None:
        self.t = 0.0
        self.scans = scans or {}
        self.odom = odometry or {}
        self.stop_after = stop_after
        self.sent: list[tuple[float, float, float]] = []
        self.spoken: list[str] = []
        self.sleeps: list[float] = []

    def _key(self) -> float:
        return round(self.t, 3)

    def read_laser_data(self) -> LaserData | None:
        return self.scans.pop(self._key(), None)

    def read_odometry_data(self) -> OdometryData | None:
        return self.odom.pop(self._key(), None)

    def read_control_effort(self) -> ControlEffort | None:
        return None

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        self.sent.append((vx, vy, va))

    def speak(self, text: str) -> None:
        self.spoken.append(text)

    def ok(self) -> bool:
        return self.t < self.stop_after

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.t += seconds


def tree_client() -> py_trees.blackboard.Client:
    """What a behaviour would use: write access to the command and the speech queue."""
    c = py_trees.blackboard.Client(name="tree")
    for key in (keys.COMMAND, keys.SPEECH, keys.FAILURE):
        c.register_key(key, access=Access.WRITE)
    return c


def storage(key: str) -> object:
    return py_trees.blackboard.Blackboard.storage.get(key)


def free_scan(t: float) -> LaserData:
    return laser_from_ranges(np.full(1000, 5.0), timestamp=t)


def test_fake_io_is_a_robot_io() -> None:
    assert isinstance(FakeIO(), RobotIO)


# --- SensorBridge ---------------------------------------------------------------------------


def test_bridge_keeps_the_last_scan_and_its_age() -> None:
    scan = free_scan(0.0)
    io = FakeIO(scans={0.0: scan})
    bridge = SensorBridge(io)
    snap = bridge.before_tick()
    assert snap.new_laser
    assert storage(keys.LASER) is scan
    assert storage(keys.LASER_AGE) == 0.0
    points = storage(keys.POINTS)
    assert len(points) == 1000

    io.t = 0.25  # no new scan
    snap = bridge.before_tick()
    assert not snap.new_laser
    assert storage(keys.LASER) is scan
    assert storage(keys.POINTS) is points
    assert storage(keys.LASER_AGE) == pytest.approx(0.25)
    assert snap.laser_age == pytest.approx(0.25)
    assert storage(keys.TIME) == 0.25


def test_bridge_before_any_scan() -> None:
    bridge = SensorBridge(FakeIO())
    snap = bridge.before_tick()
    assert storage(keys.LASER) is None
    assert storage(keys.LASER_AGE) == math.inf
    assert len(storage(keys.POINTS)) == 0
    assert storage(keys.ODOMETRY) is None
    assert not snap.new_laser


def test_bridge_keeps_the_last_odometry() -> None:
    odom = OdometryData(1.0, 2.0, 0.5, 0.0)
    io = FakeIO(odometry={0.0: odom})
    bridge = SensorBridge(io)
    bridge.before_tick()
    io.t = 0.1
    bridge.before_tick()
    assert storage(keys.ODOMETRY) == odom


def test_bridge_resets_the_command_to_stop_before_each_tick() -> None:
    io = FakeIO()
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(0.3, 0.0, 0.4))
    bridge.after_tick()
    assert io.sent == [(0.3, 0.0, 0.4)]
    bridge.before_tick()
    assert storage(keys.COMMAND) == Command()
    bridge.after_tick()  # a tree that commands nothing stops the base
    assert io.sent == [(0.3, 0.0, 0.4), (0.0, 0.0, 0.0)]


def test_bridge_sends_one_filtered_command_per_tick() -> None:
    io = FakeIO(scans={0.0: free_scan(0.0)})
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(2.0, 0.0, -3.0))
    sent = bridge.after_tick()
    assert io.sent == [(0.5, 0.0, -1.2)]  # clamped to PICO's limits
    assert sent == Command(0.5, 0.0, -1.2)
    assert storage(keys.COMMAND_SENT) == Command(0.5, 0.0, -1.2)
    assert bridge.last_filtered is not None and bridge.last_filtered.clamped


def test_bridge_filters_a_command_into_a_wall() -> None:
    ranges = np.full(1000, 5.0)
    ranges[450:550] = 0.3  # a wall just ahead
    io = FakeIO(scans={0.0: laser_from_ranges(ranges)})
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(0.4, 0.0, 0.0))
    bridge.after_tick()
    [(vx, vy, va)] = io.sent
    assert vx == pytest.approx(0.0, abs=1e-9)
    assert bridge.last_filtered is not None and bridge.last_filtered.blocked


def test_bridge_speaks_the_queue_and_clears_it() -> None:
    io = FakeIO()
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.SPEECH, ["I am parked!", "bye"])
    bridge.after_tick()
    assert io.spoken == ["I am parked!", "bye"]
    assert storage(keys.SPEECH) == []
    bridge.before_tick()
    bridge.after_tick()
    assert io.spoken == ["I am parked!", "bye"]  # said once


# --- MissionRunner --------------------------------------------------------------------------


class Commanding(Scripted):
    """A scripted leaf that also commands a forward speed and writes a failure reason."""

    def __init__(self, *statuses: Status, failure: keys.FailureReason | None = None) -> None:
        super().__init__(*statuses, name="root")
        self.bb = self.attach_blackboard_client(name="root")
        self.bb.register_key(keys.COMMAND, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.failure = failure
        self.terminated: list[Status] = []

    def terminate(self, new_status: Status) -> None:
        self.terminated.append(new_status)

    def update(self) -> Status:
        status = super().update()
        self.bb.set(keys.COMMAND, Command(0.2))
        if status == Status.FAILURE and self.failure is not None:
            self.bb.set(keys.FAILURE, self.failure)
        return status


def test_runner_ends_on_success() -> None:
    io = FakeIO()
    root = Commanding(Status.RUNNING, Status.RUNNING, Status.SUCCESS)
    runner = MissionRunner(root, io, tick_hz=4.0, time_limit_s=100.0)
    seen: list[TickInfo] = []
    runner.add_observer(seen.append)
    outcome = runner.run()
    assert outcome.end == EndReason.SUCCESS
    assert outcome.status == Status.SUCCESS
    assert outcome.ticks == 3
    assert outcome.sim_time == pytest.approx(0.5)  # two sleeps of 0.25 s
    assert io.sleeps == [0.25, 0.25]
    assert outcome.failure == keys.FailureReason.NONE
    assert outcome.result.startswith("root succeeded")
    # one command per tick, and a final stop
    assert io.sent == [(0.2, 0.0, 0.0)] * 3 + [(0.0, 0.0, 0.0)]
    assert [i.tick for i in seen] == [0, 1, 2]
    assert [i.time for i in seen] == [0.0, 0.25, 0.5]
    assert [i.root_status for i in seen] == [Status.RUNNING, Status.RUNNING, Status.SUCCESS]


def test_runner_ends_on_failure_with_the_reason() -> None:
    io = FakeIO()
    root = Commanding(Status.RUNNING, Status.FAILURE, failure=keys.FailureReason.EXIT_LOST)
    outcome = MissionRunner(root, io, tick_hz=4.0).run()
    assert outcome.end == EndReason.FAILURE
    assert outcome.status == Status.FAILURE
    assert outcome.ticks == 2
    assert outcome.failure == keys.FailureReason.EXIT_LOST
    assert "exit_lost" in outcome.result
    assert io.sent[-1] == (0.0, 0.0, 0.0)


def test_runner_failure_without_a_reason() -> None:
    outcome = MissionRunner(Commanding(Status.FAILURE), FakeIO(), tick_hz=4.0).run()
    assert outcome.end == EndReason.FAILURE
    assert outcome.failure == keys.FailureReason.NONE
    assert "tree returned FAILURE" in outcome.result


def test_runner_ends_at_the_time_limit() -> None:
    io = FakeIO()
    root = Commanding(Status.RUNNING)
    outcome = MissionRunner(root, io, tick_hz=4.0, time_limit_s=1.0).run()
    assert outcome.end == EndReason.TIME_LIMIT
    assert outcome.status == Status.RUNNING
    assert outcome.ticks == 4  # at 0, 0.25, 0.5, 0.75 s; at 1.0 s the limit is reached
    assert outcome.sim_time == pytest.approx(1.0)
    assert outcome.failure == keys.FailureReason.TIME_LIMIT
    assert outcome.result == "time limit of 1 s reached"
    assert io.sent == [(0.2, 0.0, 0.0)] * 4 + [(0.0, 0.0, 0.0)]


@pytest.mark.parametrize("stop", ["time_limit", "io_stopped"])
def test_runner_stops_the_tree_still_running_at_the_end(stop: str) -> None:
    """A tree still RUNNING when the run ends is stopped: its behaviours terminate."""
    io = FakeIO(stop_after=0.6 if stop == "io_stopped" else math.inf)
    root = Commanding(Status.RUNNING)
    outcome = MissionRunner(root, io, tick_hz=4.0, time_limit_s=1.0).run()
    assert outcome.end.value == stop
    assert root.terminated == [Status.INVALID]
    assert root.status == Status.INVALID


def test_runner_ends_when_the_io_stops() -> None:
    io = FakeIO(stop_after=0.6)
    outcome = MissionRunner(Commanding(Status.RUNNING), io, tick_hz=4.0).run()
    assert outcome.end == EndReason.IO_STOPPED
    assert outcome.ticks == 3
    assert outcome.result == "the robot IO stopped"


def test_runner_writes_the_snapshot_before_each_tick() -> None:
    """The tree sees the time of its tick and the command sent on the tick before."""
    io = FakeIO(odometry={0.0: OdometryData(0.0, 0.0, 0.0, 0.0)})
    seen: list[tuple[float, Command]] = []

    class Probe(py_trees.behaviour.Behaviour):
        def __init__(self) -> None:
            super().__init__(name="probe")
            self.bb = self.attach_blackboard_client(name="probe")
            self.bb.register_key(keys.TIME, access=Access.READ)
            self.bb.register_key(keys.COMMAND_SENT, access=Access.READ)
            self.bb.register_key(keys.COMMAND, access=Access.WRITE)

        def update(self) -> Status:
            seen.append((self.bb.get(keys.TIME), self.bb.get(keys.COMMAND_SENT)))
            self.bb.set(keys.COMMAND, Command(0.1 * len(seen)))
            return Status.SUCCESS if len(seen) == 3 else Status.RUNNING

    MissionRunner(Probe(), io, tick_hz=4.0).run()
    assert [t for t, _ in seen] == [0.0, 0.25, 0.5]
    assert [c.vx for _, c in seen] == pytest.approx([0.0, 0.1, 0.2])


def test_tick_tree_matches_py_trees_tick() -> None:
    """The runner's tick skips py_trees' idle walk over all nodes but must change nothing else."""
    import py_trees as pt

    from pico_bt.runtime.runner import tick_tree

    def build() -> tuple[pt.trees.BehaviourTree, list[str], list[str]]:
        root = pt.composites.Selector(
            "root",
            memory=False,
            children=[
                pt.behaviours.StatusQueue(
                    "flaky",
                    queue=[pt.common.Status.FAILURE, pt.common.Status.SUCCESS],
                    eventually=pt.common.Status.FAILURE,
                ),
                pt.behaviours.Running("busy"),
            ],
        )
        tree = pt.trees.BehaviourTree(root)
        seen: list[str] = []
        full_seen: list[str] = []

        class Partial(pt.visitors.VisitorBase):
            def run(self, behaviour: pt.behaviour.Behaviour) -> None:
                seen.append(f"{behaviour.name}:{behaviour.status.value}")

        class Full(pt.visitors.VisitorBase):
            def __init__(self) -> None:
                super().__init__(full=True)

            def run(self, behaviour: pt.behaviour.Behaviour) -> None:
                full_seen.append(f"{behaviour.name}:{behaviour.status.value}")

        tree.add_visitor(Partial())
        tree.add_visitor(Full())
        return tree, seen, full_seen

    ours, ours_seen, ours_full = build()
    theirs, theirs_seen, theirs_full = build()
    for _ in range(4):
        tick_tree(ours)
        theirs.tick()
        assert [n.status for n in ours.root.iterate()] == [n.status for n in theirs.root.iterate()]
    assert ours.count == theirs.count == 4
    assert ours_seen == theirs_seen and ours_seen
    assert ours_full == theirs_full and ours_full
