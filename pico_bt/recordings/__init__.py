"""Recordings: what a robot recorded, read back and looked at offline.

Readers for ROS 1 bags and rosbag2 folders or files (sqlite3 and MCAP storage) through
``rosbags`` (``ros``) and for CARMEN logs (``carmen``), each giving a ``Recording`` of
``RecordedScan`` s (the scan, the odometry at it, a reference pose where the log has one;
``frames``); localisation along a recording against a local map of its own keyframe scans,
with parameters derived from the laser's geometry and noise (``tracking``); and
``perceive``, the per-scan perception pipeline with one JSON line a scan and a picture
(``perceive``, ``picture``): the debugging loop after a session on the robot.

It sits above ``perception`` and ``mapping`` and beside ``control``/``trees``: it may import
``pico_bt.core``, ``pico_bt.perception`` and ``pico_bt.mapping``; the CLI and ``export`` use it.
"""

from pico_bt.recordings.frames import RecordedScan, Recording, RecordingError
from pico_bt.recordings.open import open_recording

__all__ = ["RecordedScan", "Recording", "RecordingError", "open_recording"]
