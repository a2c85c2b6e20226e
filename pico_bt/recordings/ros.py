"""ROS recordings: ROS 1 bags and rosbag2 (sqlite3 and MCAP storage), read with ``rosbags``.

``rosbags``' ``AnyReader`` reads both generations without a ROS install, with the message
definitions stored in the bag (ROS 1, MCAP) or its typestore (rosbag2 sqlite3). Scans are
``sensor_msgs/LaserScan`` (ROS 1 ``sensor_msgs/msg/LaserScan`` in rosbags' names) and
odometry ``nav_msgs/Odometry``; their time is the message header's stamp (the bag's receive
time when the stamp is zero). Without ``--topic`` the recording's one laser topic is taken
(several: an error naming them); likewise odometry (none: scans without odometry).

The odometry at a scan is interpolated between the two odometry messages around its time
(x, y linearly, yaw along the shorter arc); scans before the first or after the last
odometry message take the nearest one if it is within ``MAX_ODOMETRY_GAP``, else none.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import LaserData, OdometryData
from pico_bt.recordings.frames import RecordedScan, Recording, RecordingError

LASER_TYPES = ("sensor_msgs/msg/LaserScan",)
ODOMETRY_TYPES = ("nav_msgs/msg/Odometry",)
MAX_ODOMETRY_GAP = 0.5  # s: odometry farther from a scan than this is not its odometry
NS_PER_S = 1e9


def looks_like_ros(path: Path) -> bool:
    """A ROS 1 bag (``.bag``), a rosbag2 folder (``metadata.yaml``) or storage file."""
    if path.is_dir():
        return (path / "metadata.yaml").is_file()
    return path.suffix.lower() in (".bag", ".db3", ".mcap")


def _stamp(msg: Any, fallback_ns: int) -> float:
    st = msg.header.stamp
    ns = int(st.sec) * 1_000_000_000 + int(st.nanosec)
    return (ns if ns > 0 else fallback_ns) / NS_PER_S


def yaw_of(q: Any) -> float:
    """Yaw (rad) of a geometry_msgs/Quaternion."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def laser_from_msg(msg: Any, t: float) -> LaserData:
    """``LaserData`` from a sensor_msgs/LaserScan: its own beam count and spacing; NaN and
    infinite ranges (REP 117: no return) read as range_max."""
    r = np.asarray(msg.ranges, dtype=np.float64)
    r = np.where(np.isfinite(r), r, float(msg.range_max))
    return LaserData(
        range_min=float(msg.range_min),
        range_max=float(msg.range_max),
        angle_min=float(msg.angle_min),
        angle_max=float(msg.angle_max),
        angle_increment=float(msg.angle_increment),
        ranges=r,
        timestamp=t,
    )


def _pick(
    path: Path,
    found: dict[str, str],
    wanted: str | None,
    kinds: tuple[str, ...],
    what: str,
    flag: str,
) -> str | None:
    if wanted is not None:
        if wanted not in found:
            raise RecordingError(
                path, f"no topic {wanted!r}; topics: {', '.join(sorted(found)) or 'none'}", flag
            )
        if found[wanted] not in kinds:
            raise RecordingError(
                path, f"topic {wanted!r} is {found[wanted]}, not {' or '.join(kinds)}", flag
            )
        return wanted
    matches = sorted(t for t, k in found.items() if k in kinds)
    if len(matches) > 1:
        raise RecordingError(
            path, f"several {what} topics ({', '.join(matches)}): choose one with {flag}", flag
        )
    return matches[0] if matches else None


def read_ros_recording(
    path: Path | str, topic: str | None = None, odometry_topic: str | None = None
) -> Recording:
    """The scans of a ROS 1 bag or rosbag2 recording with the odometry at each."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    try:
        reader = AnyReader([path])
        reader.open()
    except Exception as exc:  # rosbags raises several kinds for an unreadable bag
        raise RecordingError(path, f"cannot read the ROS recording: {exc}") from None
    try:
        found = {c.topic: c.msgtype for c in reader.connections}
        laser_topic = _pick(path, found, topic, LASER_TYPES, "laser", "--topic")
        if laser_topic is None:
            raise RecordingError(
                path,
                f"no sensor_msgs/LaserScan topic; topics: {', '.join(sorted(found)) or 'none'}",
            )
        odom_topic = _pick(path, found, odometry_topic, ODOMETRY_TYPES, "odometry", "--odom-topic")
        lasers: list[LaserData] = []
        odom_t: list[float] = []
        odom_p: list[tuple[float, float, float]] = []
        conns = [c for c in reader.connections if c.topic in (laser_topic, odom_topic)]
        for conn, ns, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            t = _stamp(msg, ns)
            if conn.topic == laser_topic:
                lasers.append(laser_from_msg(msg, t))
            else:
                p = msg.pose.pose
                odom_t.append(t)
                odom_p.append((float(p.position.x), float(p.position.y), yaw_of(p.orientation)))
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(path, f"cannot decode a message: {exc}", laser_topic or "") from None
    finally:
        reader.close()
    if not lasers:
        raise RecordingError(path, f"topic {laser_topic!r} holds no message", "--topic")
    lasers.sort(key=lambda s: s.timestamp)
    odoms = odometry_at([s.timestamp for s in lasers], odom_t, odom_p)
    scans = tuple(RecordedScan(s, o) for s, o in zip(lasers, odoms, strict=True))
    return Recording(
        path, "ros1" if path.suffix == ".bag" else "rosbag2", laser_topic, odom_topic, scans
    )


def odometry_at(
    times: list[float], odom_t: list[float], odom_p: list[tuple[float, float, float]]
) -> list[OdometryData | None]:
    """The odometry pose at each of ``times`` (module docstring), or None."""
    if not odom_t:
        return [None] * len(times)
    order = np.argsort(odom_t, kind="stable")
    ot = np.asarray(odom_t)[order]
    op = np.asarray(odom_p, dtype=float).reshape(-1, 3)[order]
    out: list[OdometryData | None] = []
    for t in times:
        j = int(np.searchsorted(ot, t, side="right"))
        if 0 < j < len(ot):
            t0, t1 = ot[j - 1], ot[j]
            if t1 - t0 > 2 * MAX_ODOMETRY_GAP:
                out.append(None)
                continue
            f = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            a, b = op[j - 1], op[j]
            yaw = wrap_angle(a[2] + f * wrap_angle(b[2] - a[2]))
            xy = a[:2] + f * (b[:2] - a[:2])
            out.append(OdometryData(float(xy[0]), float(xy[1]), float(yaw), t))
        else:
            k = 0 if j == 0 else len(ot) - 1
            if abs(ot[k] - t) <= MAX_ODOMETRY_GAP:
                out.append(OdometryData(float(op[k, 0]), float(op[k, 1]), float(op[k, 2]), t))
            else:
                out.append(None)
    return out
