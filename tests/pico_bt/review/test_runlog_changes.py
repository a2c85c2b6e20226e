"""The writer's observer path (``TickRecorder.changes``: only the nodes and blackboard
fields a tick changed) writes the bytes of the whole-record path (``record`` and
``_write_tick``), on a replayed run and on blackboard values built to hit every branch of
the frozen-fields path (``TickRecorder._fields_changed``)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import py_trees
import pytest
from py_trees.common import Access, Status

from pico_bt.review import replay as rp
from pico_bt.review.runlog import RunLog, RunLogWriter, read_run_log
from pico_bt.review.runlog import recorder as recorder_module
from pico_bt.runtime.runner import seed_blackboard
from pico_bt.trees.loader import load_tree


def test_the_observer_path_writes_the_whole_record_paths_bytes(log: RunLog, tmp_path: Path) -> None:
    """Two writers on one replayed escape run: one in step with its recorder (the changes
    path), one keeping its records (``keep=True``: every tick through a whole record)."""
    from pico_bt.behaviours import default_registry
    from pico_bt.missions.registry import default_missions

    py_trees.blackboard.Blackboard.clear()
    try:
        loaded = load_tree(rp.tree_file_of(log), default_registry())
        io, runner = rp.replay_runner(log, loaded)
        head = log.header
        mission = default_missions().get(str(head.raw["mission"]))
        initial = head.raw.get("initial_blackboard", {})
        seed_blackboard(
            mission.initial_blackboard(mission.files_from_blackboard(initial, tmp_path))
        )
        fast = RunLogWriter.attached(tmp_path / "fast.pblog", runner, sources=loaded.sources)
        whole = RunLogWriter.attached(
            tmp_path / "whole.pblog", runner, sources=loaded.sources, keep=True
        )
        for rec in log.ticks:
            io.load(rec)
            runner.step()
        fast.close({"result": "done"})
        whole.close({"result": "done"})
    finally:
        py_trees.blackboard.Blackboard.clear()
    assert len(whole.records) == len(log.ticks) > 100
    assert any(r.blackboard for r in whole.records) and any(r.laser for r in whole.records)
    assert (tmp_path / "fast.pblog").read_bytes() == (tmp_path / "whole.pblog").read_bytes()
    again = read_run_log(tmp_path / "fast.pblog")
    for a, b in zip(again.ticks, whole.records, strict=True):
        assert (a.ticked, a.statuses, a.feedback, a.ended) == (
            b.ticked,
            b.statuses,
            b.feedback,
            b.ended,
        )
        assert a.command == b.command


@dataclasses.dataclass(frozen=True)
class _Pose:
    x: float
    y: float


@dataclasses.dataclass(frozen=True)
class _Model:
    pose: _Pose
    walls: tuple[tuple[float, float], ...]
    count: Any
    extra: Any = None


_WALLS = ((0.0, 1.0), (2.0, 3.0))
_SHARED: list[int] = []


def _values() -> list[Any]:
    """A value a tick: the same object, a field replaced by an equal one (1 by 1.0, 0.0 by
    -0.0), by another, by a list (not deeply frozen: the next tick copies whole), NaN, a new
    type, the same walls object throughout or an equal new one."""
    pose = _Pose(0.0, 1.0)
    first = _Model(pose, _WALLS, 1)
    held = _Model(_Pose(0.5, 1.0), _WALLS, _SHARED)
    return [
        first,
        first,  # the same object
        _Model(pose, _WALLS, 1.0),  # an equal count
        _Model(_Pose(-0.0, 1.0), _WALLS, 1.0),  # an equal pose, another object
        _Model(_Pose(0.5, 1.0), _WALLS, 1.0),  # the pose moved
        _Model(_Pose(0.5, 1.0), ((0.0, 1.0), (2.0, 3.0)), 2),  # equal walls, new objects
        _Model(_Pose(0.5, 1.0), _WALLS, [1, 2]),  # a list: not deeply frozen
        held,
        _Model(held.pose, _WALLS, _SHARED),  # the same list, grown in place (``_Writes``)
        _Model(_Pose(0.5, 1.0), _WALLS, 3),  # deeply frozen again
        _Model(_Pose(math.nan, 1.0), _WALLS, 3),
        _Model(_Pose(math.nan, 1.0), _WALLS, 3, extra=math.inf),
        _Pose(1.0, 2.0),  # another type
        _Model(_Pose(0.5, 1.0), _WALLS, 3),
        _Model(_Pose(0.5, 2.0), _WALLS, 3, extra=(1, "a" * 3000)),  # a long text, cut
        _Model(_Pose(0.5, 2.0), _WALLS, 3, extra=(1, "a" * 3001)),  # the same cut text
    ]


class _Writes(py_trees.behaviour.Behaviour):
    """Puts the next of ``values`` on the blackboard each tick."""

    def __init__(self, values: list[Any]) -> None:
        super().__init__(name="Writes")
        self.values = values
        self.k = 0
        self.bb = self.attach_blackboard_client(name="Writes")
        self.bb.register_key("/model", access=Access.WRITE)

    def update(self) -> Status:
        _SHARED.append(self.k)  # (a list held by two values in a row: changed in place)
        self.bb.set("/model", self.values[min(self.k, len(self.values) - 1)])
        self.k += 1
        return Status.RUNNING


def write_scripted(
    path: Path, make_root: Callable[[], py_trees.behaviour.Behaviour], ticks: int
) -> RunLog:
    """A scripted tree (``make_root``, built on an emptied blackboard) ticked ``ticks`` times,
    each tick written to a run log at ``path`` as a run writes it; the log read back."""
    from pico_bt.core.io import Command

    py_trees.blackboard.Blackboard.clear()
    try:
        root = make_root()
        tree = py_trees.trees.BehaviourTree(root)
        writer = RunLogWriter(path, root, header={"tree": "t.yaml"})
        writer.recorder.attach(tree)
        for k in range(ticks):
            tree.tick()
            writer.write_tick(
                writer.recorder.record(
                    tick=k, time=0.1 * k, laser=None, odometry=None, effort=None, command=Command()
                )
            )
        writer.close({})
    finally:
        py_trees.blackboard.Blackboard.clear()
    return read_run_log(path)


def _write(path: Path) -> tuple[bytes, list[Any]]:
    _SHARED.clear()
    values = _values()
    log = write_scripted(path, lambda: _Writes(values), len(values))
    return path.read_bytes(), [t.blackboard.get("/model") for t in log.ticks]


def test_frozen_fields_copy_as_the_whole_value_does(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fields_path, logged = _write(tmp_path / "fields.pblog")
    monkeypatch.setattr(recorder_module, "frozen_fields", lambda t: None)  # whole copies only
    whole_path, _ = _write(tmp_path / "whole.pblog")
    assert fields_path == whole_path
    # what the log holds: no change for the same or equal values, the change otherwise
    changes = [v is not None for v in logged]
    assert changes == [
        True, False, False, False, True, True, True, True, True, True, True, True, True,
        True, True, False,
    ]  # fmt: skip
    assert logged[4]["pose"] == {"__type__": "_Pose", "x": 0.5, "y": 1.0}
    assert logged[10]["pose"]["x"] == "nan" and logged[11]["extra"] == "inf"
