"""pico_bt.recordings.ros and ``perceive`` on bags written with ``rosbags`` from simulated
scans: ROS 1 and rosbag2 (sqlite3, MCAP), the EMC framework's 1000 beams and the Hokuyo's 1081."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pico_bt.cli import main
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.features import extract_features
from pico_bt.recordings import RecordingError, open_recording
from pico_bt.recordings.perceive import perceive_recording
from pico_bt.recordings.ros import odometry_at
from pico_bt.recordings.tracking import track
from tests.pico_bt.recordings.bags import LASER_TOPIC, ODOM_TOPIC, simulated_drive, write_bag

PROFILES = {"emc2018": 1000, "hokuyo": 1081}
FORMATS = {"ros1": "drive.bag", "sqlite3": "drive_sqlite3", "mcap": "drive_mcap"}


@pytest.fixture(scope="module", params=sorted(PROFILES))
def drive(request):
    return request.param, simulated_drive(request.param)


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_a_bag_reads_back_as_it_was_written(drive, fmt, tmp_path: Path) -> None:
    profile, d = drive
    path = write_bag(d, tmp_path / FORMATS[fmt], fmt)
    rec = open_recording(path)
    assert (rec.laser_topic, rec.odometry_topic) == (LASER_TOPIC, ODOM_TOPIC)
    assert rec.kind == ("ros1" if fmt == "ros1" else "rosbag2")
    assert len(rec) == len(d.scans) and rec.has_odometry and not rec.has_reference
    for got, want, odo in zip(rec.scans, d.scans, d.odometry, strict=True):
        las = got.laser
        assert len(las.ranges) == PROFILES[profile]
        assert las.timestamp == pytest.approx(want.timestamp, abs=1e-9)
        assert las.angle_increment == pytest.approx(want.angle_increment, rel=1e-6)
        assert (las.range_min, las.range_max) == pytest.approx((want.range_min, want.range_max))
        assert np.allclose(las.ranges, want.ranges, atol=1e-6)  # float32 in the message
        assert got.odometry is not None and got.odometry.timestamp == las.timestamp
        # the Hokuyo's scans fall between odometry messages: interpolated, at most one
        # scan period (28 ms) of motion away from the odometry message before them
        tol = 1e-9 if odo.timestamp == want.timestamp else 0.03 * 0.3
        assert (got.odometry.x, got.odometry.y) == pytest.approx((odo.x, odo.y), abs=tol)
        assert math.remainder(got.odometry.a - odo.a, 2 * math.pi) == pytest.approx(0.0, abs=tol)


def test_the_detection_of_a_bag_scan_is_the_detection_of_the_simulated_scan(
    drive, tmp_path
) -> None:
    profile, d = drive
    rec = open_recording(write_bag(d, tmp_path / "d.bag", "ros1"))
    for k in (0, len(d.scans) // 2, len(d.scans) - 1):
        a = extract_features(scan_to_points(rec.scans[k].laser))
        b = extract_features(scan_to_points(d.scans[k]))
        assert len(a.lines) == len(b.lines) and len(a.doors) == len(b.doors)
        for la, lb in zip(a.lines, b.lines, strict=True):
            assert np.allclose(la.start, lb.start, atol=1e-4)


def test_localisation_along_a_simulated_bag_beats_its_odometry(drive, tmp_path) -> None:
    profile, d = drive
    rec = open_recording(write_bag(d, tmp_path / "d_mcap", "mcap"))
    result = track(rec)
    truth = np.array(d.truth)
    start = truth[0]
    # the track starts at the origin: compare motion relative to the first true pose
    c, s = math.cos(-start[2]), math.sin(-start[2])
    rel = truth[:, :2] - start[:2]
    want = np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]])
    err = np.hypot(*(result.localised[:, :2] - want).T)
    raw = np.hypot(*(result.odometry[:, :2] - want).T)
    assert result.laser.beams == PROFILES[profile]
    assert result.rejected == 0
    assert np.median(err) < 0.05
    if profile == "hokuyo":  # drifting odometry: the scans pull the track back
        assert np.median(err) < np.median(raw) / 3


def test_perceive_writes_a_line_a_scan_and_a_picture(drive, tmp_path) -> None:
    profile, d = drive
    path = write_bag(d, tmp_path / "d_sqlite3", "sqlite3")
    out = tmp_path / "out"
    assert main(["perceive", str(path), "--out", str(out)]) == 0
    lines = (out / "scans.jsonl").read_text().splitlines()
    assert len(lines) == len(d.scans)
    first = json.loads(lines[0])
    assert first["beams"] == PROFILES[profile] and first["pose"] is not None
    assert first["lines"] and all(len(ln) == 5 for ln in first["lines"])
    assert (out / "recording.png").stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scans"] == len(d.scans) and summary["beams"] == [PROFILES[profile]]


def test_without_odometry_the_scans_are_perceived_but_not_localised(tmp_path) -> None:
    d = simulated_drive("emc2018", seconds=2.0)
    rec = open_recording(write_bag(d, tmp_path / "d.bag", "ros1", odometry=False))
    assert rec.odometry_topic is None and not rec.has_odometry
    summary = perceive_recording(rec, tmp_path / "out")
    assert summary.localised == 0 and summary.scans == len(d.scans)


def test_bad_topics_and_files_are_named(tmp_path, capsys) -> None:
    d = simulated_drive("emc2018", seconds=1.0)
    path = write_bag(d, tmp_path / "d.bag", "ros1")
    with pytest.raises(RecordingError, match="no topic '/scan'; topics: /pico/laser, /pico/odom"):
        open_recording(path, topic="/scan")
    with pytest.raises(RecordingError, match="is nav_msgs/msg/Odometry, not sensor_msgs"):
        open_recording(path, topic=ODOM_TOPIC)
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag")
    assert main(["perceive", str(junk), "--out", str(tmp_path / "o")]) == 2
    assert "junk.bag" in capsys.readouterr().err and not (tmp_path / "o").exists()
    other = tmp_path / "notes.txt"
    other.write_text("hello")
    with pytest.raises(RecordingError, match="not a recording this reads"):
        open_recording(other)


def test_odometry_is_interpolated_at_the_scan_times() -> None:
    out = odometry_at([0.05, 0.5, 3.0], [0.0, 0.1], [(0.0, 0.0, 3.1), (1.0, 0.0, -3.1)])
    assert out[0] is not None and out[0].x == pytest.approx(0.5)
    assert abs(out[0].a) == pytest.approx(math.pi, abs=1e-9)  # the short way round
    assert out[1] is not None and out[1].x == 1.0  # 0.4 s past the last: nearest
    assert out[2] is None  # too far from any odometry


def test_an_output_folder_that_cannot_be_made_is_refused_first(tmp_path, capsys) -> None:
    d = simulated_drive("emc2018", seconds=1.0)
    path = write_bag(d, tmp_path / "d.bag", "ros1")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["perceive", str(path), "--out", str(blocker)]) == 2
    assert main(["perceive", str(path), "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert "is a file" in err and "is not a folder" in err
    assert blocker.read_text() == "x"
