"""``export --rosbag2``: a run as a rosbag2 recording of ROS 2 messages, written with ``rosbags``.

Topics (frames as in ``series``): ``/scan`` sensor_msgs/msg/LaserScan (``base_link``, ranges as
the message's float32, no-return readings as they were: ROS 2's convention puts them outside
[range_min, range_max] too), ``/odom`` nav_msgs/msg/Odometry (``odom`` -> ``base_link``),
``/cmd_vel`` geometry_msgs/msg/Twist (every tick; a Twist has no header: the bag's time is its
time), ``/localised_pose`` geometry_msgs/msg/PoseStamped (``start``), ``/ground_truth``
nav_msgs/msg/Odometry (``map``; simulated runs only) and ``/speech`` std_msgs/msg/String.
Message types are ROS 2 Humble's (rosbags' typestore), CDR-serialised; storage is sqlite3
(the rosbag2 default through Humble) or MCAP (Jazzy's default).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pico_bt.export.series import Pose, RunSeries

NS_PER_S = 1_000_000_000
STORAGES = ("sqlite3", "mcap")
SCAN_TIME_S = 0.0  # s: unknown from the run log (the message's scan_time is optional)


@dataclass
class Rosbag2Stats:
    messages: dict[str, int] = field(default_factory=dict)
    bytes: int = 0


def _ns(t: float) -> int:
    return int(round(t * NS_PER_S))


class _Msgs:
    """Builders of the ROS 2 messages from rosbags' typestore."""

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        self.ts = get_typestore(Stores.ROS2_HUMBLE)
        self.T = self.ts.types

    def header(self, t: float, frame: str) -> Any:
        n = _ns(t)
        stamp = self.T["builtin_interfaces/msg/Time"](sec=n // NS_PER_S, nanosec=n % NS_PER_S)
        return self.T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def pose(self, p: Pose) -> Any:
        T = self.T
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](
                x=0.0, y=0.0, z=math.sin(p[2] / 2.0), w=math.cos(p[2] / 2.0)
            ),
        )

    def vector(self, x: float, y: float, z: float) -> Any:
        return self.T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)

    def odometry(self, t: float, frame: str, child: str, p: Pose) -> Any:
        T = self.T
        zero = self.vector(0.0, 0.0, 0.0)
        return T["nav_msgs/msg/Odometry"](
            header=self.header(t, frame),
            child_frame_id=child,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](
                pose=self.pose(p), covariance=np.zeros(36)
            ),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=zero, angular=zero),
                covariance=np.zeros(36),
            ),
        )


def write_rosbag2(series: RunSeries, folder: Path, storage: str = "sqlite3") -> Rosbag2Stats:
    """Write ``series`` as a rosbag2 recording in the new folder ``folder`` (built beside it
    under a ``.part`` name and renamed when complete)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    if storage not in STORAGES:
        raise ValueError(f"storage must be one of {', '.join(STORAGES)}, got {storage!r}")
    m = _Msgs()
    ser = m.ts.serialize_cdr
    stats = Rosbag2Stats()
    tmp = folder.with_name(folder.name + ".part")
    if tmp.exists():
        shutil.rmtree(tmp)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    items: list[tuple[int, str, str, Any]] = []
    for s in series.scans:
        msg = m.T["sensor_msgs/msg/LaserScan"](
            header=m.header(s.timestamp, "base_link"),
            angle_min=s.angle_min,
            angle_max=s.angle_max,
            angle_increment=s.angle_increment,
            time_increment=0.0,
            scan_time=SCAN_TIME_S,
            range_min=s.range_min,
            range_max=s.range_max,
            ranges=np.asarray(s.ranges, dtype=np.float32),
            intensities=np.zeros(0, dtype=np.float32),
        )
        items.append((_ns(s.timestamp), "/scan", "sensor_msgs/msg/LaserScan", msg))
    for o in series.odometry:
        msg = m.odometry(o.timestamp, "odom", "base_link", (o.x, o.y, o.a))
        items.append((_ns(o.timestamp), "/odom", "nav_msgs/msg/Odometry", msg))
    for t, c in series.commands:
        msg = m.T["geometry_msgs/msg/Twist"](
            linear=m.vector(c.vx, c.vy, 0.0), angular=m.vector(0.0, 0.0, c.va)
        )
        items.append((_ns(t), "/cmd_vel", "geometry_msgs/msg/Twist", msg))
    for t, p in series.localised:
        msg = m.T["geometry_msgs/msg/PoseStamped"](header=m.header(t, "start"), pose=m.pose(p))
        items.append((_ns(t), "/localised_pose", "geometry_msgs/msg/PoseStamped", msg))
    for t, p in series.truth:
        items.append(
            (
                _ns(t),
                "/ground_truth",
                "nav_msgs/msg/Odometry",
                m.odometry(t, "map", "base_link_true", p),
            )
        )
    for t, text in series.speech:
        items.append(
            (_ns(t), "/speech", "std_msgs/msg/String", m.T["std_msgs/msg/String"](data=text))
        )
    items.sort(key=lambda it: it[0])
    with Writer(tmp, version=8, storage_plugin=plugin) as writer:
        conns: dict[str, Any] = {}
        for n, topic, msgtype, msg in items:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=m.ts)
                stats.messages[topic] = 0
            writer.write(conns[topic], n, ser(msg, msgtype))
            stats.messages[topic] += 1
    if folder.exists():
        shutil.rmtree(folder)
    tmp.replace(folder)
    stats.bytes = sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())
    return stats
