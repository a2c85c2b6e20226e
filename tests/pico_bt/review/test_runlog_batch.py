"""The recorder's cheaper paths (issue 13) write the log the plain ones wrote: scans encoded
together at a sync point are the bytes of encoding each alone, a stop between ticks is
recorded, and the blackboard values a key gets anew every tick are no change only when
their copy is the last one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import py_trees
import pytest
from py_trees.common import Access, Status

from pico_bt.core.io import Command
from pico_bt.review.runlog import RunLogWriter, TickRecorder, encode_ranges, read_run_log
from pico_bt.review.runlog import writer as writer_module
from pico_bt.review.runlog.format import SCAN_MM, encode_scans
from tests.pico_bt.review.test_runlog import assert_same_record, record_escape_run


def _scans(seed: int) -> list[np.ndarray]:
    """Scans of every kind ``encode_ranges`` tells apart, mixed, of several beam counts."""
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    for k in range(60):
        n = 1000 if k % 4 == 0 else int(rng.integers(0, 40))
        r = np.rint(rng.uniform(0.0, 30.0, n) * 1000.0) / 1000.0
        if n:
            where = int(rng.integers(n))
            kind = k % 10
            if kind == 1:
                r[where] = np.nan
            elif kind == 2:
                r[where] = np.inf
            elif kind == 3:
                r[where] = -0.0  # not whole millimetres bit for bit
            elif kind == 4:
                r = r + 1e-4  # not whole millimetres: float32 or float64
            elif kind == 5:
                r[where] = 65.536  # out of uint16 millimetres
            elif kind == 6:
                r[where] = -0.001
            elif kind == 7:
                r = r.astype(np.float32)  # a robot's float32 ranges
        out.append(r)
    return out


@pytest.mark.parametrize("batch", [1, 2, 10, 60])
def test_scans_encoded_together_are_the_bytes_of_each_alone(batch: int) -> None:
    scans = _scans(batch)
    for start in range(0, len(scans), batch):
        part = scans[start : start + batch]
        assert encode_scans(part) == [encode_ranges(r) for r in part]
    kinds = {enc for enc, _ in encode_scans(scans)}
    assert SCAN_MM in kinds and len(kinds) == 3  # every encoding met


def test_a_run_log_is_the_bytes_of_encoding_each_scan_alone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A real run's records written twice: with the scans of a sync point encoded together,
    and one at a time (the writer before issue 13): the same file."""
    log = read_run_log(record_escape_run(tmp_path / "run"))
    assert sum(rec.laser is not None for rec in log.ticks) > 100
    root = py_trees.composites.Sequence(
        "Root",
        memory=False,
        children=[py_trees.behaviours.Running(name=f"N{i}") for i in range(len(log.nodes) - 1)],
    )

    def write(path: Path) -> bytes:
        writer = RunLogWriter(path, root, header={"tree": "t.yaml"})
        for rec in log.ticks:
            writer.write_tick(rec)
        writer.close({"result": "done"})
        return path.read_bytes()

    together = write(tmp_path / "together.pblog")
    monkeypatch.setattr(writer_module, "encode_scans", lambda s: [encode_ranges(r) for r in s])
    alone = write(tmp_path / "alone.pblog")
    assert together == alone
    for a, b in zip(log.ticks, read_run_log(tmp_path / "together.pblog").ticks, strict=True):
        assert_same_record(a, b)


def test_a_scan_changed_after_its_tick_is_logged_as_it_was(tmp_path: Path) -> None:
    """The writer keeps a copy of each tick's ranges until the sync point encodes them."""
    from pico_bt.core.io import LaserData
    from pico_bt.review.runlog import TickRecord

    root = py_trees.behaviours.Running(name="R")
    writer = RunLogWriter(tmp_path / "w.pblog", root, flush_every=10)
    ranges = np.array([1.0, 2.0, 3.0])
    scan = LaserData(0.01, 10.0, -1.0, 1.0, 1.0, ranges, 0.0)
    writer.write_tick(TickRecord(0, 0.0, (0,), (Status.RUNNING,), ("",), laser=scan))
    ranges[:] = 9.0  # after the tick, before the sync point
    writer.close({})
    read = read_run_log(tmp_path / "w.pblog").ticks[0].laser
    assert read is not None
    np.testing.assert_array_equal(read.ranges, [1.0, 2.0, 3.0])


def _record(recorder: TickRecorder, k: int) -> tuple[tuple[Status, ...], tuple[str, ...]]:
    rec = recorder.record(
        tick=k, time=0.1 * k, laser=None, odometry=None, effort=None, command=Command()
    )
    return rec.statuses, rec.feedback


class _Busy(py_trees.behaviour.Behaviour):
    """RUNNING; its ``terminate`` says how it was stopped (feedback changed by a stop)."""

    def update(self) -> Status:
        self.feedback_message = "busy"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        self.feedback_message = f"stopped to {new_status.value}"


def test_a_stop_between_ticks_is_recorded() -> None:
    """The runner stops the root after the last tick; a tree can be interrupted between ticks:
    the next record holds the stopped nodes as they are (as reading every node gives), with
    two recorders on one tree (each node's stop wrapped twice)."""
    busy = _Busy(name="Busy")
    inner = py_trees.decorators.Inverter(name="Not", child=busy)
    root = py_trees.composites.Sequence("Root", memory=False, children=[inner])
    tree = py_trees.trees.BehaviourTree(root)
    sparse, full = TickRecorder(root), TickRecorder(root, full_read=True)
    other = TickRecorder(root)
    for recorder in (sparse, full, other):
        recorder.attach(tree)
    tree.tick()
    first = _record(sparse, 0)
    assert first == _record(full, 0) == _record(other, 0)
    assert first[0] == (Status.RUNNING, Status.RUNNING, Status.RUNNING)
    root.stop(Status.INVALID)  # between ticks: nothing visits
    for recorder in (sparse, full, other):
        recorder.capture.initialise()
    after = _record(sparse, 1)
    assert after == _record(full, 1) == _record(other, 1)
    assert after[0] == (Status.INVALID,) * 3
    assert after[1][2] == "stopped to INVALID"


def test_values_given_anew_each_tick_are_no_change_only_when_copied_the_same() -> None:
    class Opaque:  # logged by object's own repr: every one copies the same
        pass

    class Shown:
        def __init__(self, text: str) -> None:
            self.text = text

        def __repr__(self) -> str:
            return f"Shown({self.text})"

    root = py_trees.behaviours.Success(name="A")
    py_trees.blackboard.Blackboard.clear()
    client = py_trees.blackboard.Client(name="batch-test")
    for key in ("/lines", "/queue", "/shown"):
        client.register_key(key, access=Access.WRITE)
    try:
        client.set("/lines", Opaque())
        client.set("/queue", [])
        client.set("/shown", Shown("a"))
        recorder = TickRecorder(root)
        assert recorder.board_changes() == ({}, ())
        for _ in range(3):  # new objects, the same copies
            client.set("/lines", Opaque())
            client.set("/queue", [])
            client.set("/shown", Shown("a"))
            assert recorder.board_changes() == ({}, ())
        client.get("/queue").append("hello")  # the new empty list, filled in place
        assert recorder.board_changes() == ({"/queue": ["hello"]}, ())
        client.set("/queue", [])
        client.set("/shown", Shown("b"))  # a repr of its own: looked at every time
        assert recorder.board_changes() == ({"/queue": [], "/shown": {"__repr__": "Shown(b)"}}, ())
        client.set("/lines", ())  # another type
        assert recorder.board_changes() == ({"/lines": []}, ())
        client.set("/queue", ())  # an empty tuple after an empty list: the same copy
        assert recorder.board_changes() == ({}, ())
        client.set("/queue", [])
        assert recorder.board_changes() == ({}, ())
        client.set("/queue", [1])  # a new list, not empty, where the last copy was []
        assert recorder.board_changes() == ({"/queue": [1]}, ())
    finally:
        py_trees.blackboard.Blackboard.clear()
