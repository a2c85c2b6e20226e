"""The remembered points' local queries (``RecentPoints.within``) answer what the queries on
all of them (``RecentPoints.around``) answer, bit for bit: DriveToExit and BackOff use them
for speed only."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.behaviours.escape import detour_obstacles, mouth_obstacles, mouth_offset
from pico_bt.behaviours.motion import (
    RECENT_SCANS,
    RecentPoints,
    clear_of,
    clear_of_remembered,
)
from pico_bt.control.detour import plan_detour
from pico_bt.control.drive import Setpoint
from pico_bt.core.io import Command, OdometryData
from pico_bt.core.scan import ScanPoints


def scan_points(rng: np.random.Generator, stamp: float, spread: float) -> ScanPoints:
    """A scan of points scattered about the robot (robot frame), every one supported."""
    n = 400
    angles = np.sort(rng.uniform(-2.0, 2.0, n))
    ranges = rng.uniform(0.2, spread, n)
    xy = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    return ScanPoints(xy, ranges, angles, np.arange(n), n, timestamp=stamp)


def memory_and_pose(seed: int, spread: float = 3.0) -> tuple[RecentPoints, OdometryData]:
    rng = np.random.default_rng(seed)
    memory = RecentPoints()
    pose = rng.uniform(-3.0, 3.0, 3)
    for k in range(RECENT_SCANS + 5):  # the oldest are dropped
        pose = pose + rng.normal(0.0, 0.05, 3)
        memory.add(scan_points(rng, 0.1 * k, spread), OdometryData(*pose, 0.1 * k))
    return memory, OdometryData(*(pose + rng.normal(0.0, 0.05, 3)), 9.9)


@pytest.mark.parametrize("seed", range(20))
def test_within_hands_back_around_s_rows_bit_for_bit_in_its_order(seed: int) -> None:
    memory, odom = memory_and_pose(seed)
    everything = memory.around(odom)
    rng = np.random.default_rng(100 + seed)
    local = rng.uniform(-2.0, 2.0, 2)
    centre = np.array([odom.x, odom.y]) + local @ np.array(
        [[math.cos(odom.a), math.sin(odom.a)], [-math.sin(odom.a), math.cos(odom.a)]]
    )
    radius = float(rng.uniform(0.2, 2.0))
    got = memory.within(odom, centre, radius)
    inside = np.hypot(*(everything - local).T) < radius
    # every row around() has there, and only rows of around() (a superset by the slack)
    rows = {tuple(r) for r in everything.tolist()}
    assert all(tuple(r) in rows for r in got.tolist())
    assert {tuple(r) for r in everything[inside].tolist()} <= {tuple(r) for r in got.tolist()}
    assert np.array_equal(got[np.hypot(*(got - local).T) < radius], everything[inside])
    assert len(got) < len(everything)  # a local query looks at fewer points


@pytest.mark.parametrize("seed", range(30))
def test_clear_of_remembered_is_clear_of_on_everything(seed: int) -> None:
    memory, odom = memory_and_pose(seed, spread=0.8)  # many points within the filter's reach
    rng = np.random.default_rng(200 + seed)
    everything = memory.around(odom)
    for _ in range(10):
        cmd = Command(*rng.uniform(-0.5, 0.5, 3))
        assert clear_of_remembered(cmd, memory, odom) == clear_of(cmd, everything)
    stop_turning = Command(0.0, 0.0, 0.4)
    assert clear_of_remembered(stop_turning, memory, odom) == clear_of(stop_turning, everything)
    assert clear_of_remembered(Command(-0.0, 0.1, 0.0), RecentPoints(), odom) == Command(
        -0.0, 0.1, 0.0
    )


@pytest.mark.parametrize("seed", range(30))
def test_a_detour_planned_on_its_points_is_the_one_planned_on_everything(seed: int) -> None:
    memory, odom = memory_and_pose(seed, spread=2.5)
    rng = np.random.default_rng(300 + seed)
    everything = memory.around(odom)
    target = Setpoint(*rng.uniform(-3.0, 3.0, 2), 0.0)
    goal = np.array([target.x, target.y])
    want = plan_detour(everything, goal)
    got = plan_detour(detour_obstacles(memory, odom, target), goal)
    assert (want is None) == (got is None)
    if want is not None and got is not None:
        assert np.array_equal(want.waypoint, got.waypoint)
        assert np.array_equal(want.path, got.path)
        assert want.length == got.length


@pytest.mark.parametrize("seed", range(30))
def test_the_mouth_offset_on_nearby_points_is_the_one_on_everything(seed: int) -> None:
    memory, odom = memory_and_pose(seed, spread=2.0)
    rng = np.random.default_rng(400 + seed)
    everything = memory.around(odom)
    local = rng.uniform(-1.5, 1.5, 2)
    heading = float(rng.uniform(-math.pi, math.pi))
    normal = np.array([math.cos(heading), math.sin(heading)])
    width, offset = float(rng.uniform(0.5, 1.2)), 0.5
    c, s = math.cos(odom.a), math.sin(odom.a)
    centre_odom = np.array(
        [odom.x + c * local[0] - s * local[1], odom.y + s * local[0] + c * local[1]]
    )
    normal_odom = np.array([c * normal[0] - s * normal[1], s * normal[0] + c * normal[1]])
    nearby = mouth_obstacles(memory, odom, centre_odom, normal_odom, offset)
    assert len(nearby) < len(everything)
    assert mouth_offset(nearby, local, normal, width, offset) == mouth_offset(
        everything, local, normal, width, offset
    )
