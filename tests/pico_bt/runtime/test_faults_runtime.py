"""The runner's side of faults: the tick's compute charged in sim time (tick_overrun), the IO
layer stopping the base while the laser is silent and keeping clearance for a scan's age."""

from __future__ import annotations

from typing import Any

import numpy as np
import py_trees
import pytest
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.core.geometry import relative
from pico_bt.core.io import Command, LaserData, OdometryData
from pico_bt.runtime.compute import NODE_COST_S, SCAN_COST_S, ComputeModel
from pico_bt.runtime.runner import MissionRunner
from pico_bt.runtime.sensing import BLIND_AFTER_S, SensorBridge
from tests.behaviours.helpers import laser_from_ranges
from tests.pico_bt.runtime.test_runner import FakeIO, free_scan, tree_client


class Commanding(py_trees.behaviour.Behaviour):
    """Writes a forward command every tick and stays RUNNING."""

    def __init__(self, vx: float = 0.3) -> None:
        super().__init__("commanding")
        self.vx = vx
        self.bb = self.attach_blackboard_client(name="commanding")
        self.bb.register_key(keys.COMMAND, access=Access.WRITE)

    def update(self) -> Status:
        self.bb.set(keys.COMMAND, Command(self.vx, 0.0, 0.0))
        return Status.RUNNING


def test_the_compute_model_is_a_line_through_nodes_and_scans() -> None:
    m = ComputeModel(cpu=0.5)
    assert m.cost_s(10, 1) == pytest.approx((10 * NODE_COST_S + SCAN_COST_S) / 0.5)
    assert m.cost_s(0, 0) == 0.0
    with pytest.raises(ValueError):
        ComputeModel(cpu=0.0)


def test_the_runner_charges_the_tick_before_sending_and_sleeps_the_rest() -> None:
    scans = {round(0.1 * k, 3): free_scan(0.1 * k) for k in range(20)}
    io = FakeIO(scans=scans)
    cost = ComputeModel(cpu=0.1).cost_s(1, 1)  # one node, one scan: 16 ms
    runner = MissionRunner(
        Commanding(), io, tick_hz=10.0, time_limit_s=0.35, compute=ComputeModel(cpu=0.1)
    )
    runner.run()
    assert io.sleeps[:4] == pytest.approx([cost, 0.1 - cost, cost, 0.1 - cost])


def test_an_overrunning_tick_does_not_sleep_at_all() -> None:
    io = FakeIO(scans={0.0: free_scan(0.0)})
    runner = MissionRunner(
        Commanding(), io, tick_hz=10.0, time_limit_s=1.0, compute=ComputeModel(cpu=0.001)
    )  # 1.6 s per tick
    runner.step()
    assert io.sleeps == [pytest.approx(1.6)]
    assert runner.charged_s > runner.period  # the loop's next sleep is max(0, negative) = 0


def test_without_a_compute_model_nothing_is_charged() -> None:
    io = FakeIO(scans={0.0: free_scan(0.0)})
    MissionRunner(Commanding(), io, tick_hz=10.0, time_limit_s=0.3).run()
    assert io.sleeps == [0.1, 0.1, 0.1]


def test_the_bridge_stops_the_base_once_the_laser_has_been_silent() -> None:
    io = FakeIO(scans={0.0: free_scan(0.0)})
    bridge = SensorBridge(io)
    tree = tree_client()
    for t in (0.0, 0.2, round(BLIND_AFTER_S, 3), 0.4):
        io.t = t
        bridge.before_tick()
        tree.set(keys.COMMAND, Command(0.3, 0.0, 0.5))
        bridge.after_tick()
    assert io.sent[:3] == [(0.3, 0.0, 0.5)] * 3  # up to BLIND_AFTER_S the scan still counts
    assert io.sent[3] == (0.0, 0.0, 0.0) and bridge.blind  # past it: blind, stop everything
    io.scans[0.5] = free_scan(0.5)
    io.t = 0.5
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(0.3, 0.0, 0.5))
    bridge.after_tick()
    assert io.sent[4] == (0.3, 0.0, 0.5) and not bridge.blind  # a new scan: go on


def test_an_old_scan_keeps_more_clearance_ahead() -> None:
    # a wall 0.5 m ahead of the centre: the filter blocks within 0.2 + 0.15 m (+ 0.5 m/s x age)
    ranges = np.full(1000, 5.0)
    ranges[450:550] = 0.5
    for age, expect_blocked in ((0.0, False), (0.25, False), (0.34, True)):
        py_trees.blackboard.Blackboard.clear()
        io = FakeIO(scans={0.0: laser_from_ranges(ranges, timestamp=0.0)})
        bridge = SensorBridge(io)
        tree = tree_client()
        bridge.before_tick()
        io.t = age  # the tick's compute took this long before the command left
        tree.set(keys.COMMAND, Command(0.5, 0.0, 0.0))
        bridge.after_tick()
        assert bridge.last_filtered is not None
        # blocked once 0.35 + 0.5 x age reaches the wall at 0.5 m: age > 0.3 s
        assert bridge.last_filtered.blocked == expect_blocked, age


def test_the_runner_can_wait_for_the_first_scan_before_the_first_tick() -> None:
    odom = {round(0.1 * k, 3): OdometryData(0.0, 0.0, 0.0, 0.1 * k) for k in range(10)}
    io = FakeIO(scans={0.3: free_scan(0.3)}, odometry=odom)  # the laser comes up late
    runner = MissionRunner(Commanding(), io, tick_hz=10.0, time_limit_s=0.55, wait_for_sensors=True)
    seen: list[Any] = []
    runner.add_observer(seen.append)
    runner.run()
    assert [round(i.time, 3) for i in seen] == [0.3, 0.4, 0.5]  # no tick before the scan
    assert seen[0].snapshot.new_laser and not seen[1].snapshot.new_laser
    assert io.sent[:3] == [(0.0, 0.0, 0.0)] * 3  # stopped while waiting
    assert io.sent[3] == (0.3, 0.0, 0.0)


def test_waiting_for_sensors_changes_nothing_when_they_are_there() -> None:
    def ticks(wait: bool) -> list[tuple[float, bool]]:
        py_trees.blackboard.Blackboard.clear()
        io = FakeIO(
            scans={round(0.1 * k, 3): free_scan(0.1 * k) for k in range(5)},
            odometry={0.0: OdometryData(0.0, 0.0, 0.0, 0.0)},
        )
        runner = MissionRunner(
            Commanding(), io, tick_hz=10.0, time_limit_s=0.45, wait_for_sensors=wait
        )
        seen: list[Any] = []
        runner.add_observer(seen.append)
        runner.run()
        return [(i.time, i.snapshot.new_laser) for i in seen]

    assert ticks(True) == ticks(False)


def test_a_late_scan_comes_moved_to_the_newest_odometry() -> None:
    """The tree sees the newest odometry and the late scan moved into its frame (scan and pose
    of one time, and that time now): with the odometry of the scan's time the pose lagged and
    a turning PICO circled its goal."""
    odom = {round(0.1 * k, 3): OdometryData(0.1 * k, 0.0, 0.2 * k, 0.1 * k) for k in range(6)}
    io = FakeIO(scans={0.3: free_scan(0.0)}, odometry=odom)  # the scan of t = 0 arrives at 0.3
    bridge = SensorBridge(io)
    for t in (0.0, 0.1, 0.2, 0.3):
        io.t = t
        bridge.before_tick()
    storage = py_trees.blackboard.Blackboard.storage
    seen = storage[keys.ODOMETRY]
    assert seen.timestamp == pytest.approx(0.3) and seen.x == pytest.approx(0.3)
    assert seen.a == pytest.approx(0.6)
    # the wall 5 m ahead, seen from 0.3 m further on and turned 0.6 rad left: the beam ahead
    # then is at -0.6 rad, 4.7 m along the old heading
    tree_points = storage[keys.POINTS]
    ahead = np.array([5.0 - 0.3, 0.0])
    c, s = np.cos(0.6), np.sin(0.6)
    expected = np.array([c * ahead[0] + s * ahead[1], -s * ahead[0] + c * ahead[1]])
    assert tree_points.xy[500] == pytest.approx(expected, abs=0.01)
    assert tree_points.angle_min == pytest.approx(-2.0 - 0.6)
    points, lag = bridge.points_now()
    assert points.xy[500] == pytest.approx(expected, abs=0.01)  # the filter judges the same
    assert lag == pytest.approx(0.0)
    io.t = 0.4
    bridge.before_tick()  # no newer scan: the newest odometry, the scan moved on to it
    assert storage[keys.ODOMETRY].timestamp == pytest.approx(0.4)
    c, s = np.cos(0.8), np.sin(0.8)
    ahead = np.array([5.0 - 0.4, 0.0])
    assert storage[keys.POINTS].xy[500] == pytest.approx(
        [c * ahead[0] + s * ahead[1], -s * ahead[0] + c * ahead[1]], abs=0.01
    )


def test_a_scan_between_two_odometry_messages_is_moved_from_the_pose_of_its_own_time() -> None:
    """A laser faster than the odometry (the Hokuyo's 36 Hz against 10 Hz) gives a scan a few
    ms older than the newest odometry: it is moved from the pose interpolated at its time, not
    from the message before it (that moved it by 0.07 m and 0.14 rad it had already seen, and
    the default hospital failed under the hokuyo profile)."""
    odom = {round(0.1 * k, 3): OdometryData(0.1 * k, 0.0, 0.2 * k, 0.1 * k) for k in range(4)}
    io = FakeIO(scans={0.3: free_scan(0.27)}, odometry=odom)
    bridge = SensorBridge(io)
    for t in (0.0, 0.1, 0.2, 0.3):
        io.t = t
        bridge.before_tick()
    storage = py_trees.blackboard.Blackboard.storage
    dx, dy, da = relative((0.27, 0.0, 0.54), (0.3, 0.0, 0.6))
    seen = bridge.points.xy[500] - [dx, dy]  # the beam as the scan saw it, from PICO now
    c, s = np.cos(da), np.sin(da)
    expected = np.array([c * seen[0] + s * seen[1], -s * seen[0] + c * seen[1]])
    assert storage[keys.POINTS].xy[500] == pytest.approx(expected, abs=1e-6)


def test_a_fresh_scan_comes_as_it_is() -> None:
    odom = {0.0: OdometryData(0.0, 0.0, 0.0, 0.0), 0.1: OdometryData(0.1, 0.0, 0.1, 0.1)}
    io = FakeIO(scans={0.0: free_scan(0.0), 0.1: free_scan(0.1)}, odometry=odom)
    bridge = SensorBridge(io)
    for t in (0.0, 0.1):
        io.t = t
        bridge.before_tick()
    assert py_trees.blackboard.Blackboard.storage[keys.POINTS] is bridge.points


def _wall_at(bearing: float, rng: float, t: float) -> LaserData:
    """A scan with a short wall ``rng`` m away around ``bearing`` (rad), nothing else near."""
    ranges = np.full(1000, 5.0)
    angles = -2.0 + 4.0 / 999.0 * np.arange(1000)
    ranges[np.abs(angles - bearing) < 0.05] = rng
    return laser_from_ranges(ranges, timestamp=t)


def test_a_wall_that_went_into_the_unseen_rear_still_stops_a_side_step() -> None:
    def side_step(remember: bool, blind_reverse: bool = False) -> tuple[float, bool]:
        py_trees.blackboard.Blackboard.clear()
        scans = {0.1: laser_from_ranges(np.full(1000, 5.0), timestamp=0.1)}
        if remember:
            scans[0.0] = _wall_at(1.5, 0.3, 0.0)  # seen at +86 deg, 0.3 m away
        odom = {0.0: OdometryData(0.0, 0.0, 0.0, 0.0), 0.1: OdometryData(0.0, 0.0, -0.8, 0.1)}
        io = FakeIO(scans=scans, odometry=odom)
        bridge = SensorBridge(io)
        tree = tree_client()
        for t in (0.0, 0.1):  # then PICO turned 0.8 rad right: the wall is at +132 deg, unseen
            io.t = t
            bridge.before_tick()
            tree.set(keys.COMMAND, Command(0.0, 0.2, 0.0, blind_reverse=blind_reverse))
            bridge.after_tick()
        assert bridge.last_filtered is not None
        return io.sent[-1][1], bridge.last_filtered.blocked

    vy, blocked = side_step(remember=True)
    assert blocked and vy < 0.2  # the remembered wall behind-left refuses the step toward it
    assert side_step(remember=False) == (0.2, False)  # without having seen it: nothing to stop
    assert side_step(remember=True, blind_reverse=True) == (0.2, False)  # parking asks for it


def test_after_a_slow_tick_the_tree_sees_the_odometry_carried_on_by_the_last_command() -> None:
    """A tick that took 0.15 s of compute sends its command that late: the next tick's
    odometry (and the scan with it) is carried on to when its command leaves, by the command
    being driven, so PICO steers on where it will be, not where it was."""
    odom = {0.0: OdometryData(0.0, 0.0, 0.0, 0.0), 0.3: OdometryData(0.1, 0.0, 0.0, 0.2)}
    io = FakeIO(scans={0.0: free_scan(0.0), 0.3: free_scan(0.2)}, odometry=odom)
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(0.5, 0.0, 0.4))
    io.t = 0.15  # the tick's compute, charged by the runner
    bridge.compute_s = 0.15
    bridge.after_tick()
    io.t = 0.3
    bridge.before_tick()
    storage = py_trees.blackboard.Blackboard.storage
    seen = storage[keys.ODOMETRY]
    lead = 0.3 - 0.2 + 0.15  # the odometry's age and the last tick's compute
    assert seen.timestamp == pytest.approx(0.2 + lead)
    assert seen.a == pytest.approx(0.4 * lead)
    h = 0.5 * 0.4 * lead
    assert (seen.x, seen.y) == pytest.approx((0.1 + 0.5 * lead * np.cos(h), 0.5 * lead * np.sin(h)))
    ahead = np.array([5.0 - 0.5 * lead * np.cos(h), -0.5 * lead * np.sin(h)])
    c, s = np.cos(0.4 * lead), np.sin(0.4 * lead)
    assert storage[keys.POINTS].xy[500] == pytest.approx(
        [c * ahead[0] + s * ahead[1], -s * ahead[0] + c * ahead[1]], abs=0.01
    )


def test_without_compute_time_or_stale_odometry_nothing_is_carried_on() -> None:
    odom = {0.0: OdometryData(0.0, 0.0, 0.0, 0.0), 0.1: OdometryData(0.05, 0.0, 0.0, 0.1)}
    io = FakeIO(scans={0.0: free_scan(0.0), 0.1: free_scan(0.1)}, odometry=odom)
    bridge = SensorBridge(io)
    tree = tree_client()
    bridge.before_tick()
    tree.set(keys.COMMAND, Command(0.5, 0.0, 0.4))
    bridge.after_tick()
    io.t = 0.1
    bridge.before_tick()
    storage = py_trees.blackboard.Blackboard.storage
    assert storage[keys.ODOMETRY] == OdometryData(0.05, 0.0, 0.0, 0.1)
    assert storage[keys.POINTS] is bridge.points
