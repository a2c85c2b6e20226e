"""ROS messages as rosbridge carries them, to and from the IO contract (``pico_bt.core.rosmsg``)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pico_bt.core import rosmsg
from pico_bt.core.io import ControlEffort, LaserData, OdometryData


def scan(ranges: list[float]) -> LaserData:
    n = len(ranges)
    return LaserData(0.01, 10.0, -2.0, 2.0, 4.0 / (n - 1), np.asarray(ranges, float), 12.25)


def test_a_scan_survives_json_exactly() -> None:
    original = scan([0.0, 1.234, 9.999, 3.5])
    msg = json.loads(json.dumps(rosmsg.laser_scan(original, "laser", ros=1, seq=7)))
    back = rosmsg.laser_data(msg)
    assert msg["header"] == {
        "stamp": {"secs": 12, "nsecs": 250_000_000},
        "frame_id": "laser",
        "seq": 7,
    }
    assert np.array_equal(back.ranges, original.ranges)
    assert (back.angle_min, back.angle_increment, back.timestamp) == (-2.0, 4.0 / 3, 12.25)


@pytest.mark.parametrize("no_return", [None, float("nan"), float("inf")])
def test_no_return_readings_become_invalid_beams(no_return: float | None) -> None:
    msg = rosmsg.laser_scan(scan([1.0, 2.0, 3.0]), "l")
    msg["ranges"][1] = no_return
    back = rosmsg.laser_data(msg)
    assert math.isnan(back.ranges[1]) and back.valid.tolist() == [True, False, True]


def test_a_typed_array_is_read_as_the_ranges() -> None:
    msg = rosmsg.laser_scan(scan([1.0, 2.0]), "l")
    msg["ranges"] = np.array([1.5, 2.5], dtype="<f4")
    assert rosmsg.laser_data(msg).ranges.tolist() == [1.5, 2.5]


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"ranges": []}, "non-empty"),
        ({"ranges": ["a", 1.0]}, "numbers"),
        ({"ranges": [[1.0], [2.0]]}, "flat"),
        ({"angle_min": "x"}, "angle_min"),
        ({"header": {"stamp": {"seconds": 1}}}, "secs"),
    ],
)
def test_a_malformed_scan_is_refused_by_name(change: dict, words: str) -> None:
    msg = {**rosmsg.laser_scan(scan([1.0, 2.0]), "l"), **change}
    with pytest.raises(rosmsg.MessageError, match=words):
        rosmsg.laser_data(msg)


@pytest.mark.parametrize("yaw", [0.0, 0.5, -1.5, math.pi - 1e-9, -math.pi + 1e-9])
def test_odometry_keeps_the_planar_pose(yaw: float) -> None:
    odom = OdometryData(1.5, -2.25, yaw, 3.0)
    back = rosmsg.odometry_data(rosmsg.odometry(odom, "odom", "base_link", ros=2))
    assert (back.x, back.y, back.timestamp) == (1.5, -2.25, 3.0)
    assert back.a == pytest.approx(yaw, abs=1e-12)


def test_ros1_and_ros2_stamps_are_both_read() -> None:
    assert rosmsg.stamp(1.5, 1) == {"secs": 1, "nsecs": 500_000_000}
    assert rosmsg.stamp(1.5, 2) == {"sec": 1, "nanosec": 500_000_000}
    assert rosmsg.stamp_seconds({"sec": 2, "nanosec": 250_000_000}) == 2.25
    assert rosmsg.clock_seconds(rosmsg.clock(7.1, 2)) == pytest.approx(7.1)


def test_a_twist_must_be_finite() -> None:
    assert rosmsg.twist_velocity(rosmsg.twist(0.1, -0.2, 0.3)) == (0.1, -0.2, 0.3)
    with pytest.raises(rosmsg.MessageError, match="finite"):
        rosmsg.twist_velocity({"linear": {"x": math.inf}, "angular": {}})
    with pytest.raises(rosmsg.MessageError, match="number"):
        rosmsg.twist_velocity({"linear": {"x": True}, "angular": {}})


def test_effort_travels_as_a_wrench() -> None:
    effort = ControlEffort(0.4, -0.1, 0.05, 2.0)
    assert rosmsg.control_effort(rosmsg.wrench_stamped(effort, "base_link")) == effort


def test_ros2_type_names_are_plain() -> None:
    assert rosmsg.plain_type("sensor_msgs/msg/LaserScan") == "sensor_msgs/LaserScan"
    assert rosmsg.plain_type("sensor_msgs/LaserScan") == "sensor_msgs/LaserScan"
