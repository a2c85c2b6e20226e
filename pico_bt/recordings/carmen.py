"""CARMEN logs (``ODOM`` and ``FLASER`` lines), as the Radish data sets hold them.

Format (CARMEN's logger): ``ODOM x y theta tv rv accel ts host ts`` and
``FLASER n r1 .. rn x y theta odom_x odom_y odom_theta ts host ts``. The laser spans 180
degrees (beam 0 on the right, ``n`` beams evenly over it); a range of ``NO_RETURN`` or more
means no return (a SICK LMS reports its 81.83 m maximum).

What the "corrected" logs hold (found by reading them, beyond the format): the FLASER pose is
the SLAM-corrected one (our reference), and after every FLASER line the log re-anchors the
odometry stream, an ODOM line equal to that scan's corrected pose (time stamp 0); the
following ODOM lines continue from it with the wheel increments. "The last ODOM before a
scan" is therefore the corrected pose of the previous scan plus one interval's odometry,
not raw odometry. Raw odometry is rebuilt by chaining the increments between consecutive
ODOM lines and skipping the re-anchoring jumps. A log without re-anchoring (raw CARMEN logs)
reads the same way: every ODOM line is then an increment of the last.
"""

from __future__ import annotations

import gzip
import math
from pathlib import Path
from typing import TextIO

import numpy as np

from pico_bt.core.io import LaserData, OdometryData
from pico_bt.mapping.localisation import compose, relative
from pico_bt.recordings.frames import RecordedScan, Recording, RecordingError

NO_RETURN = 81.83  # m: SICK readings at or beyond this are "no return"
REANCHOR_TOLERANCE = 1e-6  # m, rad: an ODOM line equal to the last scan's corrected pose
FIELD_OF_VIEW = math.pi  # rad: CARMEN's FLASER front laser spans 180 degrees
CARMEN_RANGE_MIN = 0.001  # m: the format has none; a 0 reading is no measurement (below it)
SUFFIXES = (".log", ".log.gz", ".clf", ".clf.gz")


def looks_like_carmen(path: Path) -> bool:
    """A CARMEN log by its name (``.log``, ``.clf``, optionally gzipped)."""
    return path.is_file() and path.name.lower().endswith(SUFFIXES)


def _open(path: Path) -> TextIO:
    if path.name.lower().endswith(".gz"):
        return gzip.open(path, "rt", encoding="ascii", errors="replace")
    return path.open("rt", encoding="ascii", errors="replace")


def read_carmen_log(path: Path | str) -> Recording:
    """The FLASER scans of a CARMEN log, each with the raw odometry pose (rebuilt, see the
    module docstring) and the log's corrected pose as the reference."""
    path = Path(path)
    scans: list[RecordedScan] = []
    raw: np.ndarray | None = None
    prev: np.ndarray | None = None
    anchor: np.ndarray | None = None  # the last scan's corrected pose, until the next ODOM
    try:
        with _open(path) as f:
            for lineno, line in enumerate(f, 1):
                tok = line.split()
                if not tok:
                    continue
                try:
                    if tok[0] == "ODOM":
                        o = np.array([float(v) for v in tok[1:4]])
                        if anchor is not None and np.allclose(o, anchor, atol=REANCHOR_TOLERANCE):
                            prev, anchor = o, None  # re-anchoring, not motion
                            continue
                        raw = (
                            o.copy()
                            if raw is None or prev is None
                            else compose(raw, relative(prev, o))
                        )
                        prev, anchor = o, None
                    elif tok[0] == "FLASER" and raw is not None:
                        scans.append(_flaser(tok, raw))
                        anchor = scans[-1].reference
                except (ValueError, IndexError):
                    raise RecordingError(
                        path,
                        f"a {tok[0]} line that does not parse: {line.strip()[:60]!r}",
                        f"line {lineno}",
                    ) from None
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise RecordingError(path, f"cannot read the CARMEN log: {exc}") from None
    if not scans:
        raise RecordingError(
            path, "no FLASER line after an ODOM line: not a CARMEN log with a laser"
        )
    return Recording(path, "carmen", "FLASER", "ODOM", tuple(scans))


def _flaser(tok: list[str], raw: np.ndarray) -> RecordedScan:
    n = int(tok[1])
    if n < 2 or len(tok) < 9 + n:
        raise ValueError("short FLASER line")
    ranges = np.array([float(v) for v in tok[2 : 2 + n]])
    reference = np.array([float(v) for v in tok[2 + n : 5 + n]])
    t = float(tok[8 + n])
    # "no return" readings become the message's range_max: invalid like a Hokuyo's
    ranges = np.where(ranges >= NO_RETURN, NO_RETURN, ranges)
    laser = LaserData(
        range_min=CARMEN_RANGE_MIN,
        range_max=NO_RETURN,
        angle_min=-FIELD_OF_VIEW / 2,
        angle_max=FIELD_OF_VIEW / 2,
        angle_increment=FIELD_OF_VIEW / (n - 1),
        ranges=ranges,
        timestamp=t,
    )
    odom = OdometryData(float(raw[0]), float(raw[1]), float(raw[2]), t)
    return RecordedScan(laser, odom, reference)
