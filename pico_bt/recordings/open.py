"""Which reader a recording needs, from its name."""

from __future__ import annotations

from pathlib import Path

from pico_bt.recordings.carmen import looks_like_carmen, read_carmen_log
from pico_bt.recordings.frames import Recording, RecordingError
from pico_bt.recordings.ros import looks_like_ros, read_ros_recording


def open_recording(
    path: Path | str, topic: str | None = None, odometry_topic: str | None = None
) -> Recording:
    """A ROS 1 bag (``.bag``), a rosbag2 folder or storage file (``.db3``, ``.mcap``) or a
    CARMEN log (``.log``, ``.clf``, optionally ``.gz``)."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(path, "no such file or folder")
    if looks_like_ros(path):
        return read_ros_recording(path, topic, odometry_topic)
    if looks_like_carmen(path):
        if topic not in (None, "FLASER") or odometry_topic not in (None, "ODOM"):
            raise RecordingError(
                path, "a CARMEN log has one laser (FLASER) and odometry (ODOM)", "--topic"
            )
        return read_carmen_log(path)
    raise RecordingError(
        path,
        "not a recording this reads: a ROS 1 bag (.bag), a rosbag2 folder (metadata.yaml) or "
        "file (.db3, .mcap), or a CARMEN log (.log, .clf, .log.gz)",
    )
