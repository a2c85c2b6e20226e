"""``pico-bt export``: a run log as MCAP (Foxglove schemas) and rosbag2, read back with
``mcap``'s and ``rosbags``' own readers: counts, times and values against the run log."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import py_trees
import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from pico_bt.cli import main
from pico_bt.export.mcap_file import ranges_json
from pico_bt.review.runlog import LOG_NAME, RunLog, read_run_log
from pico_bt.session.run import RunOptions, run_mission
from tests.paths import PROJECT

NS = 1_000_000_000


@pytest.fixture(scope="module")
def hospital_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The default hospital under the Hokuyo profile: 1081-beam scans, a localised pose,
    speech, events; its run log."""
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO

    out = tmp_path_factory.mktemp("hospital")
    py_trees.blackboard.Blackboard.clear()
    try:
        run_mission(
            RunOptions(
                tree=PROJECT / "trees" / "hospital.yaml", out=out, progress=False, profile="hokuyo"
            ),
            default_registry(),
            lambda world, profile, seed: SimIO(world, profile=profile, seed=seed),
        )
    finally:
        py_trees.blackboard.Blackboard.clear()
    return out / LOG_NAME


@pytest.fixture(scope="module")
def run(hospital_log: Path) -> RunLog:
    return read_run_log(hospital_log)


@pytest.fixture(scope="module")
def mcap_messages(hospital_log: Path, tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    assert main(["export", str(hospital_log), "--mcap", str(path)]) == 0
    out: dict[str, list] = {}
    with path.open("rb") as f:
        reader = make_reader(f)
        schemas = {c.topic: s.name for s, c, _ in reader.iter_messages()}
        f.seek(0)
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=True):
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            out.setdefault(channel.topic, []).append((msg.log_time, json.loads(msg.data)))
    return path, schemas, out


def t_ns(t: float) -> int:
    return int(round(t * NS))


def test_mcap_has_foxglove_schemas_on_every_topic(mcap_messages) -> None:
    _, schemas, _ = mcap_messages
    assert schemas["/scan"] == "foxglove.LaserScan"
    assert {schemas[t] for t in ("/pose/true", "/pose/odometry", "/pose/localised")} == {
        "foxglove.PoseInFrame"
    }
    assert schemas["/tf"] == "foxglove.FrameTransforms"
    assert schemas["/map"] == "foxglove.SceneUpdate"
    assert schemas["/speech"] == schemas["/events"] == "foxglove.Log"
    assert schemas["/tree/status"] == "pico_bt.TreeStatus"
    assert schemas["/command"] == "pico_bt.Command"


def test_mcap_scans_are_the_run_logs_scans(run: RunLog, mcap_messages) -> None:
    _, _, msgs = mcap_messages
    scans = [t.laser for t in run.ticks if t.laser is not None]
    got = msgs["/scan"]
    assert len(got) == len(scans) == len(run.ticks)
    for (log_time, m), s in zip(got, scans, strict=True):
        assert log_time == t_ns(s.timestamp)
        assert m["timestamp"]["sec"] * NS + m["timestamp"]["nsec"] == t_ns(s.timestamp)
        assert len(m["ranges"]) == 1081 and np.array_equal(np.asarray(m["ranges"]), s.ranges)
        assert m["start_angle"] == s.angle_min
        assert m["end_angle"] == pytest.approx(s.angle_max)
        assert m["frame_id"] == "base_link"


def test_mcap_poses_commands_and_statuses_follow_the_run(run: RunLog, mcap_messages) -> None:
    _, _, msgs = mcap_messages
    ticks = run.ticks
    assert (
        len(msgs["/pose/true"]) == len(ticks) == len(msgs["/command"]) == len(msgs["/tree/status"])
    )
    k = len(ticks) // 2
    tick = ticks[k]
    t, true = msgs["/pose/true"][k]
    assert t == t_ns(tick.time) and true["frame_id"] == "map"
    assert (true["pose"]["position"]["x"], true["pose"]["position"]["y"]) == tick.pose[:2]
    q = true["pose"]["orientation"]
    yaw = 2 * math.atan2(q["z"], q["w"])
    assert math.remainder(yaw - tick.pose[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    _, cmd = msgs["/command"][k]
    assert (cmd["vx"], cmd["vy"], cmd["va"]) == (tick.command.vx, tick.command.vy, tick.command.va)
    _, st = msgs["/tree/status"][k]
    assert st["tick"] == tick.tick and len(st["statuses"]) == len(run.nodes)
    assert st["statuses"] == "".join(s.name[0] for s in tick.statuses)
    assert st["ticked"] == list(tick.ticked)
    odo = [t.odometry for t in ticks if t.odometry is not None]
    assert [m["pose"]["position"]["x"] for _, m in msgs["/pose/odometry"]] == [o.x for o in odo]
    localised = [t for t in ticks if "/pose" in t.blackboard]
    assert len(msgs["/pose/localised"]) == len(localised) > 0
    _, loc = msgs["/pose/localised"][-1]
    assert loc["pose"]["position"]["x"] == localised[-1].blackboard["/pose"][0]


def test_mcap_transform_tree_map_speech_and_events(run: RunLog, mcap_messages) -> None:
    _, _, msgs = mcap_messages
    edges = {
        (tr["parent_frame_id"], tr["child_frame_id"])
        for _, m in msgs["/tf"]
        for tr in m["transforms"]
    }
    assert edges == {
        ("map", "start"),
        ("map", "odom"),
        ("start", "base_link"),
        ("odom", "base_link_odom"),
        ("map", "base_link_true"),
    }
    _, first = msgs["/tf"][0]
    start = {tr["child_frame_id"]: tr for tr in first["transforms"]}["start"]
    assert (start["translation"]["x"], start["translation"]["y"]) == pytest.approx(
        run.header.start[:2]
    )
    ((_, scene),) = msgs["/map"]
    walls = scene["entities"][0]
    assert walls["id"] == "walls" and walls["frame_id"] == "map"
    assert len(walls["lines"][0]["points"]) == 2 * len(run.header.walls)
    said = [e for t in run.ticks for e in t.events if e["kind"] == "speech"]
    assert (
        [m["message"] for _, m in msgs["/speech"]]
        == [e["text"] for e in said]
        == [
            "I am parked!",
            "I found the object!",
        ]
    )
    assert [t for t, _ in msgs["/speech"]] == [t_ns(e["time"]) for e in said]
    # events carry their own time (a contact between two ticks), else their tick's
    others = [
        (e.get("time", t.time), e) for t in run.ticks for e in t.events if e["kind"] != "speech"
    ]
    others.sort(key=lambda te: te[0])
    assert [(t, m["name"]) for t, m in msgs["/events"]] == [(t_ns(t), e["kind"]) for t, e in others]


def test_mcap_is_smaller_than_twice_the_run_log(hospital_log: Path, mcap_messages) -> None:
    path, _, _ = mcap_messages
    assert path.stat().st_size < 2 * hospital_log.stat().st_size


def test_rosbag2_reads_back_with_rosbags(run: RunLog, hospital_log: Path, tmp_path: Path) -> None:
    for storage in ("sqlite3", "mcap"):
        folder = tmp_path / f"bag_{storage}"
        assert (
            main(["export", str(hospital_log), "--rosbag2", str(folder), "--storage", storage]) == 0
        )
        got: dict[str, list] = {}
        with AnyReader([folder]) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            for conn, t, raw in reader.messages():
                got.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
        assert types["/scan"] == "sensor_msgs/msg/LaserScan"
        assert types["/odom"] == types["/ground_truth"] == "nav_msgs/msg/Odometry"
        assert types["/cmd_vel"] == "geometry_msgs/msg/Twist"
        scans = [t.laser for t in run.ticks if t.laser is not None]
        assert len(got["/scan"]) == len(scans)
        for (t, m), s in zip(got["/scan"], scans, strict=True):
            assert t == t_ns(s.timestamp) == m.header.stamp.sec * NS + m.header.stamp.nanosec
            assert np.array_equal(m.ranges, s.ranges.astype(np.float32))
            assert (m.range_min, m.range_max) == pytest.approx((s.range_min, s.range_max))
            assert m.angle_increment == pytest.approx(s.angle_increment)
        odo = [t.odometry for t in run.ticks if t.odometry is not None]
        assert [m.pose.pose.position.x for _, m in got["/odom"]] == [o.x for o in odo]
        cmds = [(t.time, t.command) for t in run.ticks]
        assert len(got["/cmd_vel"]) == len(cmds)
        for (t, m), (tt, c) in zip(got["/cmd_vel"], cmds, strict=True):
            assert t == t_ns(tt) and (m.linear.x, m.linear.y, m.angular.z) == (c.vx, c.vy, c.va)
        assert [m.data for _, m in got["/speech"]] == ["I am parked!", "I found the object!"]


def test_exported_bags_are_recordings_perceive_reads(hospital_log: Path, tmp_path: Path) -> None:
    from pico_bt.recordings import open_recording

    folder = tmp_path / "bag"
    assert main(["export", str(hospital_log), "--rosbag2", str(folder)]) == 0
    with pytest.raises(Exception, match="several odometry topics"):
        open_recording(folder)
    rec = open_recording(folder, odometry_topic="/odom")
    assert rec.laser_topic == "/scan" and len(rec.scans[0].laser.ranges) == 1081


def test_bad_outputs_and_logs_are_refused_with_nothing_written(
    hospital_log: Path, tmp_path: Path, capsys
) -> None:
    assert main(["export", str(hospital_log), "--mcap", str(tmp_path / "x.txt")]) == 2
    assert main(["export", str(hospital_log), "--mcap", str(tmp_path / "no" / "x.mcap")]) == 2
    (tmp_path / "taken").mkdir()
    assert main(["export", str(hospital_log), "--rosbag2", str(tmp_path / "taken")]) == 2
    junk = tmp_path / "junk.pblog"
    junk.write_bytes(b"not a run log")
    assert main(["export", str(junk), "--mcap", str(tmp_path / "y.mcap")]) == 2
    err = capsys.readouterr().err
    assert "must end in .mcap" in err and "exists" in err and "junk.pblog" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.pblog", "taken"]
    with pytest.raises(SystemExit):
        main(["export", str(hospital_log)])


def test_ranges_read_back_exactly_in_every_form() -> None:
    for r in (
        np.array([0.0, 0.001, 1.234, 9.999, 10.0, 59.999, 60.0]),
        np.array([0.5, 1 / 3]),
        np.array([]),
    ):
        assert np.array_equal(np.asarray(json.loads(ranges_json(r)), dtype=float), r)
