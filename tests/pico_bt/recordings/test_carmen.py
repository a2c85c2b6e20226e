"""Real data: the CARMEN logs of ``../shared/data/carmen`` (SOURCES.md), read by
``pico_bt.recordings.carmen`` and localised by ``pico_bt.recordings.tracking``.

Each FLASER scan is paired with the raw odometry at it and matched against a local map made
of the last keyframe scans (PL-ICP's reference polylines, placed with their corrected
poses), with parameters derived from the laser's geometry and the noise of its own wall
lines, not tuned per log. The localised track is compared with the logs' SLAM-corrected
poses, as raw odometry is, both starting from the first corrected pose.
"""

from __future__ import annotations

import gzip
import math
from pathlib import Path

import numpy as np
import pytest

from pico_bt.recordings import RecordingError, open_recording
from pico_bt.recordings.carmen import NO_RETURN, read_carmen_log
from pico_bt.recordings.tracking import derive_params, laser_profile, track
from tests.paths import SHARED

CARMEN = SHARED / "data" / "carmen"
LOGS = ["aces-corrected.log.gz", "freiburg-101-corrected.log.gz"]
TARGET_RATIO = 1.0 / 3.0  # median localised error / median raw odometry error (issue 11)


def carmen_log(name: str) -> Path:
    path = CARMEN / name
    if not path.is_file():
        pytest.skip(f"CARMEN log {name} not found under {CARMEN}: real-data tests need ../shared")
    return path


def test_the_log_re_anchors_odometry_at_every_scan() -> None:
    """Why the reader rebuilds raw odometry (``pico_bt.recordings.carmen``)."""
    rec = read_carmen_log(carmen_log(LOGS[0]))
    assert len(rec) > 400 and len(rec.scans[0].laser.ranges) == 180
    with gzip.open(carmen_log(LOGS[0]), "rt", encoding="ascii") as f:
        lines = [ln.split() for ln in f if ln.startswith(("ODOM", "FLASER"))]
    after = [lines[i + 1] for i, t in enumerate(lines[:-1]) if t[0] == "FLASER"]
    assert all(t[0] == "ODOM" and float(t[7]) == 0.0 for t in after)
    # raw odometry is not the corrected pose: it drifts away from it
    far = [
        np.hypot(s.odometry.x - s.reference[0], s.odometry.y - s.reference[1]) for s in rec.scans
    ]
    assert max(far) > 5.0


def test_the_laser_geometry_comes_from_each_line() -> None:
    for name, beams in zip(LOGS, (180, 360), strict=True):
        rec = open_recording(carmen_log(name))
        las = rec.scans[0].laser
        assert len(las.ranges) == beams
        assert las.angle_min == -math.pi / 2 and las.angles[-1] == pytest.approx(math.pi / 2)
        assert rec.has_odometry and rec.has_reference and rec.kind == "carmen"
        assert las.range_max == NO_RETURN and not las.valid[las.ranges >= NO_RETURN].any()


def test_a_broken_line_is_named(tmp_path: Path) -> None:
    log = tmp_path / "bad.log"
    log.write_text(
        "ODOM 0 0 0 0 0 0 1.0 host 1.0\nFLASER 3 1.0 oops 1.0 0 0 0 0 0 0 1.0 host 1.0\n"
    )
    with pytest.raises(RecordingError, match=r"bad.log: line 2: a FLASER line"):
        open_recording(log)
    empty = tmp_path / "empty.log"
    empty.write_text("# nothing\n")
    with pytest.raises(RecordingError, match="no FLASER line"):
        open_recording(empty)


@pytest.mark.parametrize("name", LOGS)
def test_scan_matching_beats_raw_odometry_on_real_logs(name: str) -> None:
    rec = read_carmen_log(carmen_log(name))
    laser = laser_profile(rec)
    params, gap, join_range = derive_params(laser)
    result = track(rec, laser)
    med_loc = float(np.median(result.localised_error()))
    med_raw = float(np.median(result.odometry_error()))
    print(
        f"\n{name}: {len(rec)} scans of {laser.beams} beams, noise {laser.range_noise:.4f} m, "
        f"typical range {laser.typical_range:.2f} m -> sigma {params.match.sigma:.3f} m, "
        f"polyline gap {gap:.2f} m, range {join_range:.1f} m; median error localised "
        f"{med_loc:.3f} m, raw odometry {med_raw:.3f} m (ratio {med_loc / med_raw:.3f}; max "
        f"{result.localised_error().max():.2f} / {result.odometry_error().max():.2f} m); "
        f"{result.rejected} matches rejected"
    )
    assert med_loc < TARGET_RATIO * med_raw
    assert result.rejected < 0.1 * len(rec)
