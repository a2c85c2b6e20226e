"""Read-only arrays (``pico_bt.core.frozen``): the ``/exit`` and ``/features`` values cannot
change in place, the run log's recorder takes them as deeply frozen (met again: skipped), and
the log it writes is the one it wrote when it copied them again every tick (same bytes, same
records read back)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import py_trees
import pytest

from pico_bt.behaviours.exit_memory import ExitEstimate
from pico_bt.core.frozen import frozen_array, is_frozen_array
from pico_bt.mapping.rooms import AveragedDoor, AveragedFeatures
from pico_bt.review.runlog import LOG_NAME, read_run_log
from pico_bt.review.runlog import values as values_module
from pico_bt.review.runlog.values import Copier
from pico_bt.session.run import RunOptions, run_mission
from tests.pico_bt.review.test_runlog_changes import write_scripted

PROJECT = Path(__file__).resolve().parents[3]


def test_an_array_is_frozen_when_no_array_it_views_can_be_written() -> None:
    owned = np.arange(4.0)
    assert not is_frozen_array(owned)
    owned.flags.writeable = False
    assert is_frozen_array(owned)
    assert is_frozen_array(owned[1:3]) and is_frozen_array(owned[None, :])  # views of it
    base = np.arange(4.0)
    view = base[1:3]
    view.flags.writeable = False  # read-only, but its base is not: it changes with the base
    assert not is_frozen_array(view)
    assert not is_frozen_array(np.frombuffer(bytearray(16)))  # a buffer's: not trusted


def test_frozen_array_copies_unless_frozen_already_and_leaves_its_input_alone() -> None:
    base = np.vstack([[1.0, 2.0], [3.0, -0.0]])
    row = base[1]
    got = frozen_array(row)
    assert got is not row and is_frozen_array(got) and row.flags.writeable
    assert got.dtype == row.dtype and got.tolist() == [3.0, -0.0]
    assert np.signbit(got[1])
    assert frozen_array(got) is got
    assert frozen_array((1.0, 2.0)).tolist() == [1.0, 2.0]


def _estimate() -> ExitEstimate:
    jambs = np.vstack([[1.0, 0.0], [1.0, 0.6], [1.0, 0.3]])
    return ExitEstimate(*jambs, np.array([1.0, 0.0]), 0.6, 2.0, weight=0.5)  # rows: views


def _features() -> AveragedFeatures:
    lines = np.zeros((20, 4))  # more than are inlined: logged by digest
    door = AveragedDoor((1.0, 0.0), (1.0, 0.8), 3, 0.01)
    return AveragedFeatures((door,), lines, 10, (0.0, 0.0, 0.0))


def test_the_exit_and_feature_values_cannot_change_in_place() -> None:
    est, feats = _estimate(), _features()
    for a in (est.first, est.second, est.centre, est.normal, feats.lines):
        assert is_frozen_array(a)
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 9.0
    moved = dataclasses.replace(est, depth=1.0)
    assert moved.centre is est.centre  # already frozen: not copied again


@pytest.mark.parametrize("make", [_estimate, _features])
def test_the_recorder_takes_them_as_deeply_frozen(make: object) -> None:
    value = make()  # type: ignore[operator]
    copier = Copier()
    copy, frozen = copier.copy(value, 0)
    assert frozen
    again = Copier(copier.new)
    assert again.copy(value, 0) == (copy, True)
    assert again.new[id(value)][2] is copy  # met again: the last copy, no look inside


class _Views(py_trees.behaviour.Behaviour):
    """Each tick: writes into an array through its base and puts a read-only view of it (the
    same object every tick) on the blackboard, beside the same frozen array."""

    def __init__(self) -> None:
        super().__init__(name="Views")
        self.base = np.zeros(3)
        self.view = self.base[:2]
        self.view.flags.writeable = False
        self.frozen = frozen_array(np.ones(2))
        self.bb = self.attach_blackboard_client(name="Views")
        for key in ("/view", "/frozen"):
            self.bb.register_key(key, access=py_trees.common.Access.WRITE)

    def update(self) -> py_trees.common.Status:
        self.base[0] += 1.0
        self.bb.set("/view", self.view)
        self.bb.set("/frozen", self.frozen)
        return py_trees.common.Status.RUNNING


def test_a_read_only_view_of_a_writeable_array_is_logged_as_it_changes(tmp_path: Path) -> None:
    ticks = write_scripted(tmp_path / "v.pblog", _Views, 4).ticks
    assert [t.blackboard.get("/view") for t in ticks] == [[float(k + 1), 0.0] for k in range(4)]
    assert [t.blackboard.get("/frozen") for t in ticks] == [[1.0, 1.0], None, None, None]


def _run(tree: str, where: Path, keep: str, **options: object) -> bytes:
    """A run of ``tree`` in ``where / "run"`` (the same folder each time: the header names
    files in it), moved to ``where / keep`` after; its log's bytes."""
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO

    out = where / "run"
    py_trees.blackboard.Blackboard.clear()
    try:
        run_mission(
            RunOptions(tree=PROJECT / "trees" / tree, out=out, progress=False, **options),  # type: ignore[arg-type]
            default_registry(),
            lambda world, profile, seed: SimIO(world, profile=profile, seed=seed),
        )
    finally:
        py_trees.blackboard.Blackboard.clear()
    out.rename(where / keep)
    return (where / keep / LOG_NAME).read_bytes()


@pytest.mark.parametrize(
    ("tree", "options", "key"),
    [
        ("escape_room.yaml", {}, "/exit"),
        ("hospital.yaml", {"time_limit_s": 27.0}, "/features"),  # its first two averagings
    ],
)
def test_a_log_is_the_one_written_copying_them_every_tick(
    tree: str,
    options: dict[str, object],
    key: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The same run twice, once with read-only arrays not taken as frozen (copied again
    every tick, as before they were read-only): the same bytes, and read back the same."""
    frozen = _run(tree, tmp_path, "frozen", **options)
    monkeypatch.setattr(values_module, "is_frozen_array", lambda a: False)
    copied = _run(tree, tmp_path, "copied", **options)
    assert frozen == copied
    log = read_run_log(tmp_path / "frozen" / LOG_NAME)
    again = read_run_log(tmp_path / "copied" / LOG_NAME)
    assert not log.truncated and log.end == again.end
    assert sum(key in r.blackboard for r in log.ticks) >= 3  # the value was logged, changing
    for a, b in zip(log.ticks, again.ticks, strict=True):
        assert (a.tick, a.blackboard, a.statuses, a.feedback, a.command) == (
            b.tick,
            b.blackboard,
            b.statuses,
            b.feedback,
            b.command,
        )
