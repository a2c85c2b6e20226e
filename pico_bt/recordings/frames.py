"""A recording as the rest of the engine sees it: scans with the odometry at each."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pico_bt.core.io import FloatArray, LaserData, OdometryData
from pico_bt.core.problems import InputError, Problem


@dataclass(frozen=True, eq=False)
class RecordedScan:
    """One scan of a recording (``LaserData``: the message's own geometry), the odometry pose
    at its time (odometry frame) when the recording has odometry, and a reference pose
    (global frame; CARMEN's SLAM-corrected pose) when it has one."""

    laser: LaserData
    odometry: OdometryData | None = None
    reference: FloatArray | None = None


@dataclass(frozen=True, eq=False)
class Recording:
    """The scans of one recording in time order, and where they came from."""

    path: Path
    kind: str  # "ros1", "rosbag2" (sqlite3 or mcap storage), "carmen"
    laser_topic: str  # the topic (or CARMEN message) the scans came from
    odometry_topic: str | None  # None: no odometry in the recording
    scans: tuple[RecordedScan, ...]

    def __len__(self) -> int:
        return len(self.scans)

    @property
    def has_odometry(self) -> bool:
        return self.odometry_topic is not None and all(s.odometry is not None for s in self.scans)

    @property
    def has_reference(self) -> bool:
        return bool(self.scans) and all(s.reference is not None for s in self.scans)


class RecordingError(InputError):
    """Bad recording input (exit 2): the file, the place and what is wrong."""

    def __init__(self, path: Path | str, message: str, where: str = "") -> None:
        super().__init__([Problem(str(path), None, where, message)])
