"""ROS messages as rosbridge carries them (JSON objects), to and from the IO contract's types.

The rosbridge v2 protocol sends each ROS message as a JSON object with the message's field
names. Both sides of pico-bt's bridge use these conversions: the robot IO over rosbridge
(``pico_bt.robots``) decodes what a robot publishes, and the simulator's server
(``pico_bt.sim.server``) encodes what it publishes. Only the fields pico-bt reads are
filled; the rest keep ROS's defaults.

* ``sensor_msgs/LaserScan`` <-> ``LaserData``: ranges as given, a JSON list or a numpy
  array (a CBOR typed array); a ``null``, NaN or infinity, as rosbridge versions write
  "no return", becomes NaN: an invalid beam;
* ``nav_msgs/Odometry`` <-> ``OdometryData``: the planar pose, yaw from the quaternion;
* ``geometry_msgs/Twist`` <-> a base reference (vx, vy, va);
* ``geometry_msgs/WrenchStamped`` <-> ``ControlEffort`` (force x, y and torque z);
* ``rosgraph_msgs/Clock``, ``std_msgs/String``, ``std_msgs/Bool``.

Stamps: ROS 1 writes ``{secs, nsecs}``, ROS 2 ``{sec, nanosec}``; both are read, and
``stamp`` writes the form of the ROS version asked for.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from pico_bt.core.io import ControlEffort, LaserData, OdometryData

RosVersion = Literal[1, 2]
Json = dict[str, Any]

NSEC_PER_S = 1_000_000_000
# the simulator's ground truth, published by ``pico-bt sim serve`` only (a real robot has
# none); ``std_msgs/String`` holding one JSON object, so any rosbridge can carry it
GROUND_TRUTH_TOPIC = "/pico_bt/ground_truth"
GROUND_TRUTH_TYPE = "std_msgs/String"
# asking for the run's totals so far (clearance, distance: a pass over every pose, done when
# asked, as the simulator's own truth does); the answer comes on GROUND_TRUTH_TOPIC
GROUND_TRUTH_REQUEST_TOPIC = "/pico_bt/ground_truth/request"
# PICO's motor-effort proxy (``ControlEffort``: x, y, th) as a wrench: the course's ROS
# robots publish none that is known; the simulator's server publishes it here unless the
# robot profile names another topic (parking pushes until the effort rises)
EFFORT_TOPIC = "/pico_bt/control_effort"
EFFORT_TYPE = "geometry_msgs/WrenchStamped"


class MessageError(ValueError):
    """A message that lacks a field pico-bt needs or holds a value of the wrong kind."""


def plain_type(message_type: str) -> str:
    """``pkg/msg/Name`` (ROS 2) -> ``pkg/Name`` (ROS 1; rosbridge accepts both spellings)."""
    parts = message_type.split("/")
    return f"{parts[0]}/{parts[2]}" if len(parts) == 3 and parts[1] == "msg" else message_type


def stamp(t: float, ros: RosVersion = 1) -> Json:
    """A ROS time of ``t`` seconds (whole nanoseconds, rounded)."""
    ns = round(t * NSEC_PER_S)
    secs, nsecs = divmod(ns, NSEC_PER_S)
    return {"secs": secs, "nsecs": nsecs} if ros == 1 else {"sec": secs, "nanosec": nsecs}


def stamp_seconds(value: Any) -> float:
    """Seconds of a ROS 1 or ROS 2 time object."""
    if not isinstance(value, Mapping):
        raise MessageError(
            f"a time must be an object with secs/nsecs or sec/nanosec, got {value!r}"
        )
    if "secs" in value:
        secs, nsecs = value.get("secs"), value.get("nsecs", 0)
    elif "sec" in value:
        secs, nsecs = value.get("sec"), value.get("nanosec", 0)
    else:
        raise MessageError(f"a time needs secs/nsecs (ROS 1) or sec/nanosec (ROS 2), got {value!r}")
    return _number(secs, "stamp secs") + _number(nsecs, "stamp nsecs") / NSEC_PER_S


def header(t: float, frame_id: str, ros: RosVersion = 1, seq: int = 0) -> Json:
    h: Json = {"stamp": stamp(t, ros), "frame_id": frame_id}
    if ros == 1:
        h["seq"] = seq
    return h


def header_seconds(msg: Mapping[str, Any]) -> float:
    h = msg.get("header")
    if not isinstance(h, Mapping):
        raise MessageError("the message has no header")
    return stamp_seconds(h.get("stamp"))


def header_frame(msg: Mapping[str, Any]) -> str:
    h = msg.get("header")
    return str(h.get("frame_id", "")) if isinstance(h, Mapping) else ""


# --- sensor_msgs/LaserScan -----------------------------------------------------------------


def laser_scan(
    scan: LaserData, frame_id: str, ros: RosVersion = 1, seq: int = 0, *, as_array: bool = False
) -> Json:
    """``scan`` as a ``sensor_msgs/LaserScan`` object (a non-finite range as ``null``);
    ``as_array`` leaves the ranges a numpy array, for an encoder that writes them itself."""
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    values: Any = ranges
    if not as_array:
        values = ranges.tolist()
        if not np.isfinite(ranges).all():
            values = [r if math.isfinite(r) else None for r in values]
    return {
        "header": header(scan.timestamp, frame_id, ros, seq),
        "angle_min": scan.angle_min,
        "angle_max": scan.angle_max,
        "angle_increment": scan.angle_increment,
        "time_increment": 0.0,
        "scan_time": 0.0,
        "range_min": scan.range_min,
        "range_max": scan.range_max,
        "ranges": values,
        "intensities": [],
    }


def laser_data(msg: Mapping[str, Any], timestamp: float | None = None) -> LaserData:
    """A ``sensor_msgs/LaserScan`` object as ``LaserData``; ``timestamp`` replaces the
    header's stamp (a robot's stamps in the laptop's clock)."""
    raw = msg.get("ranges")
    if isinstance(raw, np.ndarray) and raw.ndim == 1 and raw.dtype.kind == "f" and raw.size:
        ranges = raw.astype(np.float64)  # a typed array (CBOR)
    elif isinstance(raw, list) and raw:
        try:
            ranges = np.array(raw, dtype=np.float64)
        except (TypeError, ValueError):
            try:
                ranges = np.array([np.nan if r is None else r for r in raw], dtype=np.float64)
            except (TypeError, ValueError):
                raise MessageError("LaserScan 'ranges' must be numbers (or null)") from None
    else:
        raise MessageError("a LaserScan needs a non-empty list of numbers 'ranges'")
    if ranges.ndim != 1:
        raise MessageError("LaserScan 'ranges' must be a flat list of numbers")
    ranges[~np.isfinite(ranges)] = np.nan
    t = header_seconds(msg) if timestamp is None else timestamp
    return LaserData(
        range_min=_number(msg.get("range_min"), "range_min"),
        range_max=_number(msg.get("range_max"), "range_max"),
        angle_min=_number(msg.get("angle_min"), "angle_min"),
        angle_max=_number(msg.get("angle_max"), "angle_max"),
        angle_increment=_number(msg.get("angle_increment"), "angle_increment"),
        ranges=ranges,
        timestamp=t,
    )


# --- nav_msgs/Odometry -----------------------------------------------------------------------


def yaw_quaternion(yaw: float) -> Json:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def quaternion_yaw(q: Mapping[str, Any]) -> float:
    """The rotation about z of a unit quaternion (``x, y, z, w``), rad in (-pi, pi]."""
    x, y, z, w = (_number(q.get(k), f"orientation.{k}") for k in ("x", "y", "z", "w"))
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def odometry(
    odom: OdometryData, frame_id: str, child_frame_id: str, ros: RosVersion = 1, seq: int = 0
) -> Json:
    zero3 = {"x": 0.0, "y": 0.0, "z": 0.0}
    return {
        "header": header(odom.timestamp, frame_id, ros, seq),
        "child_frame_id": child_frame_id,
        "pose": {
            "pose": {
                "position": {"x": odom.x, "y": odom.y, "z": 0.0},
                "orientation": yaw_quaternion(odom.a),
            },
            "covariance": [0.0] * 36,
        },
        "twist": {"twist": {"linear": zero3, "angular": dict(zero3)}, "covariance": [0.0] * 36},
    }


def odometry_data(msg: Mapping[str, Any], timestamp: float | None = None) -> OdometryData:
    """A ``nav_msgs/Odometry`` object as ``OdometryData`` (the planar part of the pose)."""
    pose = msg.get("pose")
    pose = pose.get("pose") if isinstance(pose, Mapping) else None
    if not isinstance(pose, Mapping):
        raise MessageError("an Odometry needs pose.pose")
    position, orientation = pose.get("position"), pose.get("orientation")
    if not isinstance(position, Mapping) or not isinstance(orientation, Mapping):
        raise MessageError("an Odometry needs pose.pose.position and pose.pose.orientation")
    t = header_seconds(msg) if timestamp is None else timestamp
    return OdometryData(
        x=_number(position.get("x"), "position.x"),
        y=_number(position.get("y"), "position.y"),
        a=quaternion_yaw(orientation),
        timestamp=t,
    )


# --- geometry_msgs/WrenchStamped (control effort) ----------------------------------------------


def wrench_stamped(effort: ControlEffort, frame_id: str, ros: RosVersion = 1, seq: int = 0) -> Json:
    return {
        "header": header(effort.timestamp, frame_id, ros, seq),
        "wrench": {
            "force": {"x": effort.x, "y": effort.y, "z": 0.0},
            "torque": {"x": 0.0, "y": 0.0, "z": effort.th},
        },
    }


def control_effort(msg: Mapping[str, Any], timestamp: float | None = None) -> ControlEffort:
    """A ``geometry_msgs/WrenchStamped`` object as ``ControlEffort``."""
    wrench = msg.get("wrench")
    force = wrench.get("force") if isinstance(wrench, Mapping) else None
    torque = wrench.get("torque") if isinstance(wrench, Mapping) else None
    if not isinstance(force, Mapping) or not isinstance(torque, Mapping):
        raise MessageError("a WrenchStamped needs wrench.force and wrench.torque")
    t = header_seconds(msg) if timestamp is None else timestamp
    return ControlEffort(
        x=_number(force.get("x"), "force.x"),
        y=_number(force.get("y"), "force.y"),
        th=_number(torque.get("z"), "torque.z"),
        timestamp=t,
    )


# --- geometry_msgs/Twist, rosgraph_msgs/Clock, std_msgs ----------------------------------------


def twist(vx: float, vy: float, va: float) -> Json:
    return {"linear": {"x": vx, "y": vy, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": va}}


def twist_velocity(msg: Mapping[str, Any]) -> tuple[float, float, float]:
    """The planar velocity (vx, vy, va) of a ``geometry_msgs/Twist`` object; finite only."""
    lin, ang = msg.get("linear"), msg.get("angular")
    if not isinstance(lin, Mapping) or not isinstance(ang, Mapping):
        raise MessageError("a Twist needs 'linear' and 'angular' objects")
    v = (
        _number(lin.get("x", 0.0), "linear.x"),
        _number(lin.get("y", 0.0), "linear.y"),
        _number(ang.get("z", 0.0), "angular.z"),
    )
    if not all(math.isfinite(c) for c in v):
        raise MessageError(f"a Twist must be finite, got {v}")
    return v


def clock(t: float, ros: RosVersion = 1) -> Json:
    return {"clock": stamp(t, ros)}


def clock_seconds(msg: Mapping[str, Any]) -> float:
    return stamp_seconds(msg.get("clock"))


def string(text: str) -> Json:
    return {"data": text}


def string_data(msg: Mapping[str, Any]) -> str:
    data = msg.get("data")
    if not isinstance(data, str):
        raise MessageError("a String needs a text 'data'")
    return data


def bool_data(msg: Mapping[str, Any]) -> bool:
    data = msg.get("data")
    if not isinstance(data, bool):
        raise MessageError("a Bool needs a true/false 'data'")
    return data


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise MessageError(f"'{name}' must be a number, got {value!r}")
    return float(value)
