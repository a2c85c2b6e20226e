"""The blackboard contract: the keys the IO layer and the behaviours share.

All keys are absolute. The IO layer (``pico_bt.sensing``) writes the sensor snapshot
before each tick and reads ``COMMAND`` after it; behaviours read the snapshot and write
``COMMAND`` (one writer per tick: the running leaf, or the safety decorator overruling it).

| key | type | unit | written by |
|---|---|---|---|
| ``/time`` | float | s (IO clock) | IO layer |
| ``/laser`` | LaserData or None | | IO layer (last scan, kept when none is new) |
| ``/laser_age`` | float | s since the scan's timestamp | IO layer |
| ``/points`` | ScanPoints | robot frame, m | IO layer (valid beams of ``/laser``) |
| ``/odometry`` | OdometryData or None | m, rad | IO layer |
| ``/effort`` | ControlEffort or None | | IO layer |
| ``/command_sent`` | Command | m/s, rad/s | IO layer (what went to the base last tick) |
| ``/command`` | Command | m/s, rad/s | behaviours (reset to STOP before each tick) |
| ``/speech`` | list[str] | | behaviours append; the IO layer speaks and clears |
| ``/failure`` | FailureReason | | behaviours (why a branch failed) |
| ``/phase`` | str | | behaviours (mission phase, for progress and the log) |
"""

from __future__ import annotations

import enum

TIME = "/time"
LASER = "/laser"
LASER_AGE = "/laser_age"
POINTS = "/points"
ODOMETRY = "/odometry"
EFFORT = "/effort"
COMMAND_SENT = "/command_sent"
COMMAND = "/command"
SPEECH = "/speech"
FAILURE = "/failure"
PHASE = "/phase"
SAFETY_ACTIVE = "/safety_active"


class FailureReason(enum.Enum):
    """Why a branch failed; recovery branches read this, never the feedback text."""

    NONE = "none"
    TIME_LIMIT = "time_limit"
    NO_PROGRESS = "no_progress"
    EXIT_NOT_FOUND = "exit_not_found"
    EXIT_LOST = "exit_lost"
    CORRIDOR_LOST = "corridor_lost"
    SETPOINT_BLOCKED = "setpoint_blocked"
    NO_SENSOR_DATA = "no_sensor_data"
    DOOR_MISSED = "door_missed"
    POSE_LOST = "pose_lost"
    NO_ROUTE = "no_route"
    OBJECT_NOT_FOUND = "object_not_found"
