"""Recordings made here: a simulated PICO drive written as ROS 1 bags and rosbag2 (sqlite3,
MCAP) with ``rosbags``' own writers, as a robot's recorder would write them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

from pico_bt.core.io import LaserData, OdometryData
from pico_bt.sim import SimIO
from pico_bt.worlds.maps import load_map
from tests.paths import PROJECT

LASER_TOPIC = "/pico/laser"
ODOM_TOPIC = "/pico/odom"
TICK = 0.1  # s


@dataclass
class Drive:
    """What was recorded: the scans, the odometry at each, and the true poses."""

    scans: list[LaserData]
    odometry: list[OdometryData]
    truth: list[tuple[float, float, float]]


def simulated_drive(profile: str, seconds: float = 12.0, seed: int = 3) -> Drive:
    """PICO driving a slow S through the bundled escape room, one scan and odometry a tick."""
    world = load_map(PROJECT / "maps" / "escape_room.yaml")
    sio = SimIO(world, profile=profile, seed=seed)
    drive = Drive([], [], [])
    for k in range(round(seconds / TICK)):
        sio.sleep(TICK)
        scan, odom = sio.read_laser_data(), sio.read_odometry_data()
        assert scan is not None and odom is not None
        drive.scans.append(scan)
        drive.odometry.append(odom)
        drive.truth.append(sio.world.pose)
        t = k * TICK
        sio.send_base_reference(0.15, 0.0, 0.3 * math.sin(0.4 * t))
    return drive


def _stamp(ts, t: float):  # type: ignore[no-untyped-def]
    Time = ts.types["builtin_interfaces/msg/Time"]
    sec = math.floor(t)
    return Time(sec=int(sec), nanosec=int(round((t - sec) * 1e9)))


def _header(ts, ros1: bool, t: float, frame: str, seq: int):  # type: ignore[no-untyped-def]
    Header = ts.types["std_msgs/msg/Header"]
    if ros1:
        return Header(seq=seq, stamp=_stamp(ts, t), frame_id=frame)
    return Header(stamp=_stamp(ts, t), frame_id=frame)


def laser_msg(ts, ros1: bool, s: LaserData, seq: int):  # type: ignore[no-untyped-def]
    LaserScan = ts.types["sensor_msgs/msg/LaserScan"]
    r = np.asarray(s.ranges, dtype=np.float32)
    return LaserScan(
        header=_header(ts, ros1, s.timestamp, "laser", seq),
        angle_min=s.angle_min,
        angle_max=s.angle_max,
        angle_increment=s.angle_increment,
        time_increment=0.0,
        scan_time=0.1,
        range_min=s.range_min,
        range_max=s.range_max,
        ranges=r,
        intensities=np.zeros(0, dtype=np.float32),
    )


def odom_msg(ts, ros1: bool, o: OdometryData, seq: int):  # type: ignore[no-untyped-def]
    T = ts.types
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=o.x, y=o.y, z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(o.a / 2), w=math.cos(o.a / 2)
        ),
    )
    zero3 = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    return T["nav_msgs/msg/Odometry"](
        header=_header(ts, ros1, o.timestamp, "odom", seq),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=zero3, angular=zero3),
            covariance=np.zeros(36),
        ),
    )


LASER_TYPE = "sensor_msgs/msg/LaserScan"
ODOM_TYPE = "nav_msgs/msg/Odometry"


def write_bag(drive: Drive, path: Path, fmt: str, odometry: bool = True) -> Path:
    """``fmt``: "ros1" (``path`` a .bag file), "sqlite3" or "mcap" (``path`` a folder)."""
    ros1 = fmt == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    ser = ts.serialize_ros1 if ros1 else ts.serialize_cdr
    if ros1:
        writer = Writer1(path)
    else:
        plugin = StoragePlugin.MCAP if fmt == "mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=8, storage_plugin=plugin)
    with writer:
        lc = writer.add_connection(LASER_TOPIC, LASER_TYPE, typestore=ts)
        oc = writer.add_connection(ODOM_TOPIC, ODOM_TYPE, typestore=ts) if odometry else None
        for k, (s, o) in enumerate(zip(drive.scans, drive.odometry, strict=True)):
            ns = int(round(s.timestamp * 1e9)) + 1_000_000_000
            writer.write(lc, ns, ser(laser_msg(ts, ros1, s, k), LASER_TYPE))
            if oc is not None:
                writer.write(oc, ns, ser(odom_msg(ts, ros1, o, k), ODOM_TYPE))
    return path
