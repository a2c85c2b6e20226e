"""The run log: what is written is what is read, cut logs read to their last whole tick,
statuses as they were during the tick, diffs, new-message flags, events."""

from __future__ import annotations

import dataclasses
import math
import struct
import typing
import zlib
from pathlib import Path

import numpy as np
import py_trees
import pytest
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData
from pico_bt.core.problems import InputError
from pico_bt.review.runlog import (
    LOG_NAME,
    MAGIC,
    SCAN_F32,
    SCAN_F64,
    SCAN_MM,
    RunLog,
    RunLogWriter,
    TickRecord,
    TickRecorder,
    decode_ranges,
    encode_ranges,
    read_run_log,
    to_jsonable,
)
from pico_bt.review.runlog.format import FLUSH_TICKS
from pico_bt.runtime.runner import MissionRunner
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.trees.loader import load_tree
from tests.paths import PROJECT

ESCAPE_TREE = PROJECT / "trees" / "escape_room.yaml"


# --- shared with test_replay and test_html_viewer ---------------------------------------


def record_escape_run(out: Path, **options: typing.Any) -> Path:
    """Run the escape room on the simulator as ``pico-bt run`` does; the log's path."""
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO

    py_trees.blackboard.Blackboard.clear()
    try:
        run_mission(
            RunOptions(tree=ESCAPE_TREE, out=out, progress=False, **options),
            default_registry(),
            lambda world, profile, seed: SimIO(world, profile=profile, seed=seed),
        )
    finally:
        py_trees.blackboard.Blackboard.clear()
    return out / LOG_NAME


def assert_same_record(a: TickRecord, b: TickRecord) -> None:
    """Field by field (scans by value: ``LaserData`` compares by identity)."""
    for name in (
        "tick", "time", "ticked", "statuses", "feedback", "ended", "blackboard", "removed",
        "odometry", "effort", "command", "pose", "events",
    ):  # fmt: skip
        assert getattr(a, name) == getattr(b, name), (a.tick, name)
    assert (a.laser is None) == (b.laser is None), a.tick
    if a.laser is not None and b.laser is not None:
        for name in ("range_min", "range_max", "angle_min", "angle_max", "angle_increment"):
            assert getattr(a.laser, name) == getattr(b.laser, name)
        assert a.laser.timestamp == b.laser.timestamp
        np.testing.assert_array_equal(a.laser.ranges, b.laser.ranges)


def record_offsets(path: Path) -> list[int]:
    """Byte offsets where each record of a log ends."""
    data = path.read_bytes()
    pos, ends = len(MAGIC), []
    while pos < len(data):
        text, blob, _ = struct.unpack_from("<III", data, pos)  # lengths, crc
        pos += 12 + text + blob
        ends.append(pos)
    return ends


@pytest.fixture(scope="module")
def escape_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_escape_run(tmp_path_factory.mktemp("escape"))


# --- a real run, recorded and read back ----------------------------------------------------


def test_a_simulated_run_reads_back_as_written(tmp_path: Path) -> None:
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO

    loaded = load_tree(ESCAPE_TREE, default_registry())
    assert loaded.map_path is not None
    from pico_bt.worlds.maps import load_map

    io = SimIO(load_map(loaded.map_path), profile="realistic", seed=3)
    runner = MissionRunner(loaded.root, io, time_limit_s=6.0, seed=3)
    writer = RunLogWriter.attached(
        tmp_path / "run.pblog",
        runner,
        sources=loaded.sources,
        header={"tree": str(ESCAPE_TREE), "seed": 3},
        pose=lambda: io.truth.pose,
        speech=lambda: io.speech.lines,
        contacts=lambda: io.truth.contacts,
        keep=True,
    )
    outcome = runner.run()
    writer.close({"result": outcome.result})

    log = read_run_log(tmp_path / "run.pblog")
    assert not log.truncated
    assert log.end == {"result": outcome.result}
    assert len(log.ticks) == len(writer.records) == outcome.ticks == 60
    for written, read in zip(writer.records, log.ticks, strict=True):
        assert_same_record(written, read)
    assert [n.path for n in log.nodes] == [s.path for s in loaded.sources.values()]
    assert log.header.seed == 3
    # the simulator's laser is in whole millimetres: stored as uint16 mm, still exact
    assert all(r.laser is not None for r in log.ticks)
    assert encode_ranges(log.ticks[5].laser.ranges)[0] == SCAN_MM  # type: ignore[union-attr]
    # the true pose at each tick is the simulator's at that time
    traj = io.truth.trajectory
    for rec in log.ticks[::10]:
        row = traj[np.argmin(np.abs(traj[:, 0] - rec.time))]
        assert rec.pose == tuple(row[1:])


def test_pico_bt_run_writes_the_log_by_default(escape_log: Path) -> None:
    log = read_run_log(escape_log)
    assert log.end is not None and log.end["end"] == "success"
    assert log.header.raw["mission"] == "escape_room"
    assert log.header.walls.shape[1] == 4 and len(log.header.walls) > 4
    phases = [e["phase"] for r in log.ticks for e in r.events if e["kind"] == "phase"]
    assert phases == ["find exit", "drive to exit", "follow corridor"]
    said = [e["text"] for r in log.ticks for e in r.events if e["kind"] == "speech"]
    assert said == ["I escaped!"]
    # compact: well under the 20 MB budget of a 6000-tick run, per tick
    assert escape_log.stat().st_size / len(log.ticks) < 2000


def test_no_log_writes_none(tmp_path: Path) -> None:
    record_escape_run(tmp_path, log=False, time_limit_s=0.5)
    assert (tmp_path / "summary.json").exists()
    assert not (tmp_path / LOG_NAME).exists()


# --- cut logs ------------------------------------------------------------------------------


def test_a_cut_log_reads_up_to_its_last_whole_tick(escape_log: Path, tmp_path: Path) -> None:
    full = read_run_log(escape_log)
    data = escape_log.read_bytes()
    ends = record_offsets(escape_log)
    # record 0 is the header, record k the ticks from (k - 1) F to k F - 1 (F ticks between
    # sync points); cut inside record 6 (ticks 50 to 59 at F = 10)
    f = FLUSH_TICKS
    assert f > 1 and len(ends) == 2 + (len(full.ticks) - 1) // f
    for cut, whole_ticks in ((ends[5] + 7, 5 * f), (ends[5] + 3, 5 * f), (ends[6] - 1, 5 * f)):
        path = tmp_path / "cut.pblog"
        path.write_bytes(data[:cut])
        log = read_run_log(path)
        assert log.truncated
        assert log.end is None
        assert len(log.ticks) == whole_ticks
        for a, b in zip(full.ticks, log.ticks, strict=False):
            assert_same_record(a, b)
    # cut exactly at a record boundary: nothing partial, but no END record either
    path.write_bytes(data[: ends[2]])
    log = read_run_log(path)
    assert not log.truncated and log.end is None and len(log.ticks) == 2 * f


def test_a_run_that_crashes_leaves_a_log_up_to_its_last_tick(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pico_bt.session.run import Progress

    def crash(self: Progress, info: typing.Any) -> None:
        if info.tick == 40:
            raise RuntimeError("boom")

    monkeypatch.setattr(Progress, "__call__", crash)
    with pytest.raises(RuntimeError, match="boom"):
        record_escape_run(tmp_path)
    log = read_run_log(tmp_path / LOG_NAME)
    assert [r.tick for r in log.ticks] == list(range(41))
    assert log.end is None and not log.truncated


KILL_CHILD = """
import os, signal, sys
from pathlib import Path
sys.path.insert(0, {root!r})
from pico_bt.session.run import Progress
from tests.pico_bt.review.test_runlog import record_escape_run
def kill(self, info):
    if info.tick == {tick}:
        os.kill(os.getpid(), signal.SIGKILL)  # no finally, no close: as a power cut
Progress.__call__ = kill
record_escape_run(Path({out!r}))
"""


@pytest.mark.parametrize("tick", [57, 59, 60])
def test_a_killed_run_reads_to_its_last_sync_point(
    tick: int, escape_log: Path, tmp_path: Path
) -> None:
    """SIGKILL right after tick ``tick`` is recorded: every tick up to the last sync point
    (0 to 49 when killed after tick 57, 0 to 59 after 59 or 60) is there, exactly as in the
    run that was not killed; the rest is lost and nothing is half there."""
    import signal
    import subprocess
    import sys

    code = KILL_CHILD.format(root=str(PROJECT), tick=tick, out=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", code], cwd=PROJECT, timeout=600)
    assert done.returncode == -signal.SIGKILL
    log = read_run_log(tmp_path / LOG_NAME)
    full = read_run_log(escape_log)
    # the observer runs after the writer: tick ``tick`` was recorded, tick + 1 never was
    kept = (tick + 1) // FLUSH_TICKS * FLUSH_TICKS
    assert [r.tick for r in log.ticks] == list(range(kept))
    assert log.end is None and not log.truncated
    for a, b in zip(full.ticks, log.ticks, strict=False):
        assert_same_record(a, b)


def test_ticks_go_to_the_file_at_sync_points_only(tmp_path: Path) -> None:
    root = py_trees.behaviours.Running(name="A")
    tree = py_trees.trees.BehaviourTree(root)
    writer = RunLogWriter(tmp_path / "s.pblog", root, flush_every=4)
    writer.recorder.attach(tree)
    sizes = []
    for k in range(9):
        writer.write_tick(tick_and_record(tree, writer.recorder, k))
        sizes.append((tmp_path / "s.pblog").stat().st_size)
        # what a kill would leave now: whole ticks up to the last multiple of 4
        assert len(read_run_log(tmp_path / "s.pblog").ticks) == (k + 1) // 4 * 4
    assert sizes[0] == sizes[2] < sizes[3] == sizes[6] < sizes[7] == sizes[8]
    writer.close({"result": "x"})
    log = read_run_log(tmp_path / "s.pblog")
    assert len(log.ticks) == 9 and log.end == {"result": "x"}
    with pytest.raises(ValueError, match="flush_every"):
        RunLogWriter(tmp_path / "z.pblog", root, flush_every=0)


def test_a_version_2_log_one_frame_a_record_still_reads(escape_log: Path, tmp_path: Path) -> None:
    import json as _json

    from pico_bt.review.runlog.reader import _frames

    frames, _ = _frames(escape_log.read_bytes())
    assert frames[0][1]["version"] == 3
    frames[0][1]["version"] = 2
    zt, zb = zlib.compressobj(1), zlib.compressobj(1)
    out = bytearray(MAGIC)
    from pico_bt.review.runlog.format import RECORD

    for kind, doc, blob in frames:
        tchunk = zt.compress(bytes((kind,)) + _json.dumps(doc).encode()) + zt.flush(
            zlib.Z_SYNC_FLUSH
        )
        bchunk = zb.compress(blob) + zb.flush(zlib.Z_SYNC_FLUSH) if blob else b""
        crc = zlib.crc32(bchunk, zlib.crc32(tchunk))
        out += RECORD.pack(len(tchunk), len(bchunk), crc) + tchunk + bchunk
    (tmp_path / "v2.pblog").write_bytes(bytes(out))
    old, new = read_run_log(tmp_path / "v2.pblog"), read_run_log(escape_log)
    assert len(old.ticks) == len(new.ticks) and old.end == new.end and not old.truncated
    for a, b in zip(new.ticks, old.ticks, strict=True):
        assert_same_record(a, b)


def test_a_corrupt_record_ends_the_log_there(escape_log: Path, tmp_path: Path) -> None:
    data = bytearray(escape_log.read_bytes())
    ends = record_offsets(escape_log)
    data[ends[3] + 12] ^= 0xFF  # a byte inside record 4 (ticks 30 to 39)
    path = tmp_path / "bad.pblog"
    path.write_bytes(bytes(data))
    log = read_run_log(path)
    assert log.truncated and len(log.ticks) == 3 * FLUSH_TICKS


def test_not_a_log_is_an_input_error(tmp_path: Path) -> None:
    path = tmp_path / "x.pblog"
    path.write_text("hello")
    with pytest.raises(InputError, match="not a pico-bt run log"):
        read_run_log(path)
    path.write_bytes(MAGIC)
    with pytest.raises(InputError, match="no readable header"):
        read_run_log(path)
    with pytest.raises(InputError, match="run log not found"):
        read_run_log(tmp_path / "missing.pblog")


def test_another_version_is_refused(tmp_path: Path) -> None:
    root = py_trees.behaviours.Success(name="A")
    writer = RunLogWriter(tmp_path / "v.pblog", root, header={"version": 99})
    writer.close({})
    with pytest.raises(InputError, match="version 99 is not supported"):
        read_run_log(tmp_path / "v.pblog")


# --- statuses during the tick --------------------------------------------------------------


def tick_and_record(
    tree: py_trees.trees.BehaviourTree, recorder: TickRecorder, k: int
) -> TickRecord:
    tree.tick()
    return recorder.record(
        tick=k, time=0.1 * k, laser=None, odometry=None, effort=None, command=Command()
    )


def test_a_child_its_parent_invalidates_still_shows_what_it_did() -> None:
    done = py_trees.behaviours.Success(name="Done")
    busy = py_trees.behaviours.Running(name="Busy")
    par = py_trees.composites.Parallel(
        "Both", policy=py_trees.common.ParallelPolicy.SuccessOnOne(), children=[done, busy]
    )
    tree = py_trees.trees.BehaviourTree(par)
    recorder = TickRecorder(par)
    recorder.attach(tree)
    rec = tick_and_record(tree, recorder, 0)
    assert busy.status == Status.INVALID  # stopped by the parallel after its visit
    assert rec.ticked == (1, 2, 0)  # children first, then the parallel: visiting order
    assert rec.statuses == (Status.SUCCESS, Status.SUCCESS, Status.RUNNING)
    assert rec.ended == {2: Status.INVALID}  # Busy: RUNNING in the tick, INVALID after it


def test_statuses_of_nodes_not_ticked_are_what_they_kept() -> None:
    first = py_trees.behaviours.SuccessEveryN(name="Every2", n=2)
    second = py_trees.behaviours.Running(name="Then")
    sel = py_trees.composites.Selector("Pick", memory=False, children=[first, second])
    tree = py_trees.trees.BehaviourTree(sel)
    recorder = TickRecorder(sel)
    recorder.attach(tree)
    recs = [tick_and_record(tree, recorder, k) for k in range(3)]
    # tick 0: Every2 fails, Then runs; tick 1: Every2 succeeds, Then is invalidated
    assert recs[0].statuses == (Status.RUNNING, Status.FAILURE, Status.RUNNING)
    assert recs[1].ticked == (1, 0)
    assert recs[1].statuses == (Status.SUCCESS, Status.SUCCESS, Status.INVALID)
    assert recs[2].statuses == (Status.RUNNING, Status.FAILURE, Status.RUNNING)


# --- blackboard diffs ------------------------------------------------------------------------


def test_blackboard_changes_only() -> None:
    root = py_trees.behaviours.Success(name="A")
    client = py_trees.blackboard.Client(name="test")
    for key in ("/x", "/items", "/gone", keys.LASER_AGE):
        client.register_key(key, access=Access.WRITE)
    client.set("/x", 1.5)
    client.set("/items", [1])
    client.set("/gone", "here")
    client.set(keys.LASER_AGE, 0.1)  # a sensor key: the IO section holds it
    recorder = TickRecorder(root)
    assert recorder.initial_blackboard == {"/x": 1.5, "/items": [1], "/gone": "here"}
    assert recorder.board_changes() == ({}, ())
    client.get("/items").append(2)  # mutated in place: still seen
    client.set("/x", 1.5)  # same value: no change
    client.set(keys.LASER_AGE, 0.2)
    assert recorder.board_changes() == ({"/items": [1, 2]}, ())
    client.unset("/gone")
    client.set("/x", math.nan)
    assert recorder.board_changes() == ({"/x": "nan"}, ("/gone",))
    assert recorder.board_changes() == ({}, ())  # NaN equals NaN in the copies


def test_json_copies_of_values() -> None:
    assert to_jsonable(Command(0.1, 0.0, -0.2)) == {
        "__type__": "Command", "vx": 0.1, "vy": 0.0, "va": -0.2, "blind_reverse": False,
    }  # fmt: skip
    assert to_jsonable(keys.FailureReason.NO_PROGRESS) == "FailureReason.NO_PROGRESS"
    assert to_jsonable(np.array([1.0, np.inf])) == [1.0, "inf"]
    big = to_jsonable(np.zeros((100, 2)))
    assert big["__ndarray__"] == [100, 2] and big["dtype"] == "float64"
    other = np.zeros((100, 2))
    other[99, 1] = 1e-9
    assert to_jsonable(other)["digest"] != big["digest"]  # any change shows
    long = to_jsonable(list(range(100)))
    assert long["__len__"] == 100 and long["head"] == list(range(8))
    assert to_jsonable(list(range(99)) + [5])["digest"] != long["digest"]


@dataclasses.dataclass(frozen=True)
class _Frozen:
    name: str
    items: list[int]  # a mutable field: a _Frozen is not deeply frozen


@dataclasses.dataclass
class _Plain:
    x: float
    tag: tuple[int, ...] = ()


def test_blackboard_copies_see_every_change_and_reuse_what_did_not() -> None:
    from pico_bt.mapping.world_model import HALLWAY_ID, Pose2D, Room, WorldModel

    root = py_trees.behaviours.Success(name="A")
    client = py_trees.blackboard.Client(name="test")
    names = ("/wm", "/arr", "/list", "/frozen", "/plain", "/dict", "/same")
    for key in names:
        client.register_key(key, access=Access.WRITE)
    rooms = tuple(Room(id=i, name=f"room {i}", doors=(i,)) for i in range(HALLWAY_ID, 3))
    model = WorldModel(rooms=rooms, pose=Pose2D(x=1.0))
    client.set("/wm", model)
    client.set("/arr", np.arange(100.0))
    client.set("/list", [(1, "a"), (2, "b")])
    client.set("/frozen", _Frozen("f", [1]))
    client.set("/plain", _Plain(0.5))
    client.set("/dict", {"a": 1, "b": np.zeros(3)})
    client.set("/same", (1.5, "x"))
    recorder = TickRecorder(root)
    first = recorder.initial_blackboard
    assert set(first) == set(names)
    assert recorder.board_changes() == ({}, ())  # nothing changed, nothing new
    # a new model differing in its pose: the pose is new, the rooms' copy is reused
    client.set("/wm", model.model_copy(update={"pose": Pose2D(x=2.0)}))
    changed, _ = recorder.board_changes()
    assert list(changed) == ["/wm"]
    assert changed["/wm"]["pose"]["x"] == 2.0
    assert changed["/wm"]["rooms"] is first["/wm"]["rooms"]
    assert changed["/wm"] == to_jsonable(client.get("/wm"))
    # changes in place, each seen
    client.get("/arr")[99] = -1.0
    client.get("/list").append((3, "c"))
    client.get("/frozen").items.append(2)  # inside a frozen dataclass
    client.get("/plain").x = 0.25
    client.get("/dict")["b"][1] = 7.0  # an array inside a dict
    changed, _ = recorder.board_changes()
    assert sorted(changed) == ["/arr", "/dict", "/frozen", "/list", "/plain"]
    for key in changed:
        assert changed[key] == to_jsonable(client.get(key)), key
    # a field of a non-frozen object replaced (by an equal-looking frozen value)
    client.get("/plain").tag = (1,)
    assert list(recorder.board_changes()[0]) == ["/plain"]
    assert recorder.board_changes() == ({}, ())


def test_memo_copies_are_the_fresh_copies() -> None:
    from pico_bt.review.runlog.values import Copier as _Copier

    values: list[typing.Any] = [
        [1, 2.5, "s", None, True, (1, 2)],
        list(range(100)),  # summarised past MAX_INLINE_ITEMS
        {str(k): [k] for k in range(70)},
        np.arange(10.0),
        np.zeros((100, 2)),
        _Frozen("x" * 3000, [1]),  # a long text is cut
        keys.FailureReason.NO_PROGRESS,
        np.float32(1.5),
        [float("nan"), float("inf"), -0.0],
        [[[[[[[["deep"]]]]]]]],
        object(),
    ]
    memo = None
    for _ in range(3):  # fresh, then twice with the memo of the copy before
        copier = _Copier(memo)
        got = [copier.copy(v, 0)[0] for v in values]
        assert got == [to_jsonable(v) for v in values]
        memo = copier.new


def test_blackboard_patches_read_back_as_whole_copies(tmp_path: Path) -> None:
    from pico_bt.review.runlog.reader import _frames

    root = py_trees.behaviours.Success(name="A")
    writer = RunLogWriter(tmp_path / "p.pblog", root)
    S = Status.SUCCESS
    big = {"__type__": "M", "rooms": [[1, 2]] * 50, "pose": {"x": 0.0, "y": 0.0}, "n": 1}
    boards: list[dict[str, typing.Any]] = [
        {"/m": big, "/v": 1.0},
        {"/m": {**big, "pose": {"x": 0.5, "y": 0.0}}},  # one entry differs: a patch
        {"/m": {**big, "pose": {"x": 0.5, "y": 0.0}, "n": 2}},
        {"/m": {"__type__": "M", "other": 1}},  # other keys: whole
        {"/m": {"__type__": "M", "other": 2}, "/v": 2.0},  # all differ... but one: a patch
    ]
    records = [
        TickRecord(k, 0.1 * k, (0,), (S,), ("",), blackboard=b) for k, b in enumerate(boards)
    ]
    records.append(TickRecord(5, 0.5, (0,), (S,), ("",), removed=("/m",)))
    records.append(TickRecord(6, 0.6, (0,), (S,), ("",), blackboard={"/m": {"__type__": "M"}}))
    for rec in records:
        writer.write_tick(rec)
    writer.close({})
    docs = [doc for _, doc, _ in _frames((tmp_path / "p.pblog").read_bytes())[0][1:-1]]
    assert [sorted(d.get("bb", {})) for d in docs] == [
        ["/m", "/v"],
        [],
        [],
        ["/m"],
        ["/v"],
        [],
        ["/m"],
    ]
    assert docs[1]["bbp"] == {"/m": {"pose": {"x": 0.5, "y": 0.0}}}
    assert docs[2]["bbp"] == {"/m": {"n": 2}}
    assert docs[4]["bbp"] == {"/m": {"other": 2}}
    log = read_run_log(tmp_path / "p.pblog")
    for written, read in zip(records, log.ticks, strict=True):
        assert_same_record(written, read)
    assert log.blackboard_at(3) == {"/m": {"__type__": "M", "other": 1}, "/v": 1.0}
    assert log.blackboard_at(5) == {"/v": 2.0}


def test_a_real_run_logs_patches_and_reads_them_back(escape_log: Path) -> None:
    from pico_bt.review.runlog.reader import _frames

    frames, truncated = _frames(escape_log.read_bytes())
    assert not truncated
    assert sum("bbp" in doc for _, doc, _ in frames) > len(frames) // 2
    log = read_run_log(escape_log)
    board = dict(log.header.raw["initial_blackboard"])
    for rec in log.ticks:  # every changed key reads back whole
        for key, copy in rec.blackboard.items():
            if key in board and isinstance(copy, dict) and isinstance(board[key], dict):
                assert copy.keys() == board[key].keys()
        board.update(rec.blackboard)
    assert board["/command"]["__type__"] == "Command"


# --- scans -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("ranges", "encoding"),
    [
        (np.round(np.random.default_rng(0).uniform(0.0, 10.0, 1000), 3), SCAN_MM),
        (np.array([0.0, 0.001, 65.535, 3.0, 0.0]), SCAN_MM),
        (np.array([0.0, 10.0, 0.5, 70.0]), SCAN_F32),  # beyond uint16 mm
        (np.array([0.1234, 2.5]).astype(np.float32).astype(float), SCAN_F32),
        (np.array([np.inf, 1.0, np.nan]), SCAN_F32),
        (np.random.default_rng(1).uniform(0.0, 10.0, 1000), SCAN_F64),
        (np.array([]), SCAN_MM),
        (np.array([-0.0, 1.0]), SCAN_F32),  # not 0 mm: -0.0 is kept, bit for bit
        (np.round(np.random.default_rng(3).uniform(0.0, 10.0, 999), 3)[::2], SCAN_MM),  # strided
    ],
)
def test_scans_are_stored_losslessly(ranges: np.ndarray, encoding: str) -> None:
    enc, data = encode_ranges(ranges)
    assert enc == encoding
    back = decode_ranges(enc, data, len(ranges))
    assert back.dtype == np.float64
    np.testing.assert_array_equal(back, ranges)
    assert back.tobytes() == np.asarray(ranges, dtype=np.float64).tobytes()  # bit for bit


def test_millimetre_scans_take_two_bytes_a_beam_before_compression() -> None:
    ranges = np.round(3.0 + np.cumsum(np.random.default_rng(2).normal(0, 0.01, 1000)), 3)
    enc, data = encode_ranges(ranges)
    assert enc == SCAN_MM and len(data) == 2000


# --- new messages, events, a synthetic round trip -------------------------------------------


class SparseIO:
    """Odometry every 2nd tick, a scan every 3rd, effort never: the log flags what is new."""

    def __init__(self) -> None:
        self.k = 0
        self.t = 0.0
        self.spoken: list[str] = []

    def read_laser_data(self) -> LaserData | None:
        if self.k % 3:
            return None
        r = np.full(1000, 1.0 + 0.001 * self.k)
        return LaserData(0.01, 10.0, -2.0, 2.0, 4.0 / 999.0, r, self.t)

    def read_odometry_data(self) -> OdometryData | None:
        return None if self.k % 2 else OdometryData(0.1 * self.k, 0.0, 0.0, self.t)

    def read_control_effort(self) -> ControlEffort | None:
        return None

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        pass

    def speak(self, text: str) -> None:
        self.spoken.append(text)

    def ok(self) -> bool:
        return True

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.k += 1
        self.t = round(self.t + seconds, 9)


class Overrule(py_trees.decorators.Decorator):
    """A safety-like decorator: on ticks 2 and 3 it runs without ticking its child."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.n = 0

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        self.n += 1
        if self.n in (3, 4):
            self.status = Status.RUNNING
            self.feedback_message = "repulsing"
            yield self
            return
        yield from super().tick()

    def update(self) -> Status:
        self.feedback_message = "passing"
        return self.decorated.status


def test_only_new_messages_and_events_are_logged(tmp_path: Path) -> None:
    leaf = py_trees.behaviours.Running(name="Work")
    root = Overrule("Safety: demo", leaf)
    io = SparseIO()
    runner = MissionRunner(root, io, time_limit_s=0.55)
    contacts: list[typing.Any] = []
    writer = RunLogWriter.attached(
        tmp_path / "s.pblog",
        runner,
        pose=lambda: (io.t, 0.0, 0.0),
        speech=lambda: [(0.2, "hello")] if io.k >= 2 else [],
        contacts=lambda: contacts,
        keep=True,
    )

    def bump(info: typing.Any) -> None:
        if info.tick == 4:
            contacts.append(
                type(
                    "C", (), {"time": 0.4, "x": 1.0, "y": 2.0, "label": "wall", "parking": False}
                )()
            )

    runner.observers.insert(0, bump)
    runner.run()
    writer.close()
    log = read_run_log(tmp_path / "s.pblog")
    assert len(log.ticks) == 6
    assert [r.odometry is not None for r in log.ticks] == [True, False, True, False, True, False]
    assert [r.laser is not None for r in log.ticks] == [True, False, False, True, False, False]
    assert all(r.effort is None for r in log.ticks)
    assert log.ticks[3].laser is not None and log.ticks[3].laser.ranges[0] == 1.003
    assert log.last_odometry(3) == OdometryData(0.2, 0.0, 0.0, 0.2)
    assert log.ticks[5].pose == (0.5, 0.0, 0.0)
    assert log.nodes[0].is_safety
    events = [(r.tick, e["kind"], e.get("active")) for r in log.ticks for e in r.events]
    assert events == [
        (2, "safety", True),
        (2, "speech", None),
        (4, "safety", False),
        (4, "contact", None),
    ]
    assert log.ticks[2].ticked == (0,)  # the child was not ticked while overruled
    assert log.ticks[2].statuses == (Status.RUNNING, Status.RUNNING)
    for written, read in zip(writer.records, log.ticks, strict=True):
        assert_same_record(written, read)


def test_written_records_read_back_exactly(tmp_path: Path) -> None:
    a, b = py_trees.behaviours.Success(name="A"), py_trees.behaviours.Failure(name="B")
    root = py_trees.composites.Sequence("Root", memory=True, children=[a, b])
    writer = RunLogWriter(tmp_path / "w.pblog", root, header={"tree": "t.yaml", "seed": 7})
    S, F, R, I = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID  # noqa: E741
    scan = LaserData(0.01, 10.0, -2.0, 2.0, 0.004, np.array([0.3, np.inf, 1e-7]), 0.1)
    records = [
        TickRecord(0, 0.0, (1, 0), (R, S, I), ("", "ok ✓", ""), laser=scan,
                   odometry=OdometryData(1 / 3, -0.0, 1e300, 0.0), command=Command(0.1, 0, 0)),
        TickRecord(1, 0.1, (2, 0), (F, S, F), ("ünïcode", "ok ✓", "no"), ended={2: I},
                   blackboard={"/k": {"__type__": "X", "v": [1, "nan"]}, "/phase": "p"},
                   effort=ControlEffort(0.5, 0.25, 0.0, 0.1),
                   command=Command(0.0, 0.0, -1.2, True), pose=(1.0, 2.0, -3.0),
                   events=({"kind": "phase", "phase": "p"},)),
        TickRecord(2, 0.2, (), (F, S, F), ("ünïcode", "ok ✓", "no"), removed=("/k",)),
    ]  # fmt: skip
    for rec in records:
        writer.write_tick(rec)
    writer.close({"result": "done"})
    log = read_run_log(tmp_path / "w.pblog")
    assert log.header.tree == "t.yaml" and log.header.seed == 7
    assert [n.name for n in log.nodes] == ["Root", "A", "B"]
    assert [n.parent for n in log.nodes] == [None, 0, 0]
    assert log.nodes[0].memory is True and log.nodes[0].kind == "composite"
    assert log.end == {"result": "done"}
    for written, read in zip(records, log.ticks, strict=True):
        assert_same_record(written, read)
    assert log.blackboard_at(1)["/k"] == {"__type__": "X", "v": [1, "nan"]}
    assert "/k" not in log.blackboard_at(2)
    assert log.last_laser(2) is log.ticks[0].laser


# --- hostile run logs (issue 10): an InputError naming the file, never a traceback ---------


def frame_log(path: Path, *texts: bytes, blob: bytes = b"") -> Path:
    """A run log whose frames hold exactly ``texts`` (kind byte + JSON), CRC-valid."""
    import zlib

    from pico_bt.review.runlog.format import RECORD

    zt = zlib.compressobj(1)
    out = bytearray(MAGIC)
    for text in texts:
        chunk = zt.compress(text) + zt.flush(zlib.Z_SYNC_FLUSH)
        crc = zlib.crc32(blob, zlib.crc32(chunk))
        out += RECORD.pack(len(chunk), len(blob), crc) + chunk + blob
    path.write_bytes(bytes(out))
    return path


def test_a_header_frame_holding_a_json_list(tmp_path: Path) -> None:
    path = frame_log(tmp_path / "list.pblog", b"\x01[1, 2, 3]")
    with pytest.raises(InputError) as info:
        read_run_log(path)
    (p,) = info.value.problems
    assert p.file == str(path) and "header is not a JSON object" in p.message


def test_a_header_with_a_broken_node_table(tmp_path: Path, escape_log: Path) -> None:
    import json as _json

    from pico_bt.review.runlog.reader import _frames

    header = _frames(escape_log.read_bytes())[0][0][1]
    for change, words in [
        ({"nodes": [{"index": 0}]}, "header.nodes.0"),
        ({"initial_statuses": "X" * len(header["nodes"])}, "initial_statuses"),
        ({"initial_feedback": []}, "initial_feedback"),
        ({"walls": [[0, 0, 1]]}, "header.walls"),
        ({"start": "here"}, "header.start"),
    ]:
        bad = {**header, **change}
        path = frame_log(tmp_path / "h.pblog", b"\x01" + _json.dumps(bad).encode())
        with pytest.raises(InputError) as info:
            read_run_log(path)
        assert any(words in str(p) for p in info.value.problems), (change, info.value)


def test_a_zlib_bomb_frame_is_refused(tmp_path: Path) -> None:
    import zlib

    from pico_bt.core.limits import MAX_FRAME_BYTES
    from pico_bt.review.runlog.format import RECORD

    zt = zlib.compressobj(9)
    chunk = zt.compress(b"\x01" + b" " * (MAX_FRAME_BYTES + 10)) + zt.flush(zlib.Z_SYNC_FLUSH)
    assert len(chunk) < 200_000
    path = tmp_path / "bomb.pblog"
    path.write_bytes(MAGIC + RECORD.pack(len(chunk), 0, zlib.crc32(chunk)) + chunk)
    with pytest.raises(InputError, match="decompresses to more than"):
        read_run_log(path)


def test_a_tick_that_does_not_fit_its_header_ends_the_reading(
    tmp_path: Path, escape_log: Path
) -> None:
    import json as _json

    from pico_bt.review.runlog.reader import _frames

    header = _frames(escape_log.read_bytes())[0][0][1]
    head = b"\x01" + _json.dumps(header).encode()
    for tick in [b'\x02{"k": 0, "t": 0.0, "s": [[99999, "S"]]}', b'\x02{"t": 0}', b"\x02[1]"]:
        log = read_run_log(frame_log(tmp_path / "t.pblog", head, tick))
        assert log.truncated and log.ticks == []


def test_blackboard_reprs_hold_no_memory_address() -> None:
    from pico_bt.review.runlog.values import stable_repr, to_jsonable

    class Opaque:
        pass

    value = to_jsonable(Opaque())
    assert " at 0x" in repr(Opaque()) and " at 0x" not in value["__repr__"]
    assert stable_repr(Opaque()) == stable_repr(Opaque())


def test_the_stepper_shows_only_what_was_ticked_or_changed(log: RunLog) -> None:
    import io

    from pico_bt.review.stepper import Stepper

    full, compact = io.StringIO(), io.StringIO()
    pos = len(log.ticks) // 2
    Stepper(log, full, full_tree=True).show(pos)
    Stepper(log, compact).show(pos)
    rec = log.ticks[pos]
    assert len(compact.getvalue().splitlines()) < len(full.getvalue().splitlines())
    for i in rec.ticked:  # every node ticked this tick is shown
        assert f" {log.nodes[i].name} [" in compact.getvalue()
    assert "not shown; 'tree': all" in compact.getvalue()
    out = io.StringIO()
    Stepper(log, out).run(["tree", "q"])
    assert "tree: every node" in out.getvalue()
