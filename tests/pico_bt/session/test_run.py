"""``session.run.run_mission``: what a run leaves behind when it cannot end normally, and runs
in one process not seeing each other (py_trees' blackboard is process-global)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import py_trees
import pytest

from pico_bt.behaviours import default_registry
from pico_bt.core import keys
from pico_bt.runtime.runner import EndReason
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.sim.simio import SimIO
from tests.paths import PROJECT

ESCAPE_TREE = PROJECT / "trees" / "escape_room.yaml"


class BreaksAt(SimIO):
    """The simulator, whose ``sleep`` raises ``error`` at the ``at``-th call (a bug mid-run:
    a behaviour raising ends the runner's loop the same way). Records every command sent."""

    def __init__(self, *args: Any, at: int, error: BaseException, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.at, self.error, self.calls = at, error, 0
        self.sent: list[tuple[float, float, float]] = []

    def sleep(self, seconds: float) -> None:
        self.calls += 1
        if self.calls == self.at:
            raise self.error
        super().sleep(seconds)

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        self.sent.append((vx, vy, va))
        super().send_base_reference(vx, vy, va)


def _run(out: Path, make_io: Any, **options: Any) -> dict[str, Any]:
    return run_mission(
        RunOptions(tree=ESCAPE_TREE, out=out, progress=False, **options),
        default_registry(),
        make_io,
    )


@pytest.mark.parametrize(
    ("error", "end", "words"),
    [
        (RuntimeError("a behaviour's bug\nsecond line"), EndReason.ERROR, "RuntimeError"),
        (KeyboardInterrupt(), EndReason.INTERRUPTED, "Ctrl-C"),
    ],
)
def test_a_run_that_raises_leaves_a_whole_summary_and_picture_and_stops_the_base(
    tmp_path: Path, error: BaseException, end: EndReason, words: str
) -> None:
    ios: list[BreaksAt] = []

    def make_io(world: Any, profile: str, seed: int) -> BreaksAt:
        ios.append(BreaksAt(world, profile=profile, seed=seed, at=30, error=error))
        return ios[-1]

    out = tmp_path / "run"
    with pytest.raises(type(error)):
        _run(out, make_io)
    summary = json.loads((out / "summary.json").read_text())  # valid JSON: no Infinity
    assert summary["success"] is False
    assert summary["end"] == end.value
    assert words in summary["result"]
    assert "second line" not in summary["result"]  # one line
    assert summary["ticks"] == 30
    assert summary["sim_time_s"] > 0
    assert summary["collisions"] == 0
    assert (out / "trajectory.png").stat().st_size > 0
    assert (out / "run.pblog").is_file()
    assert ios[0].sent[-1] == (0.0, 0.0, 0.0)  # the base was stopped


def test_a_run_that_raises_keeps_its_error_when_the_summary_cannot_be_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*args: Any, **kwargs: Any) -> None:
        raise OSError("disk full")

    monkeypatch.setattr("pico_bt.worlds.pictures.draw_map", broken)

    def make_io(world: Any, profile: str, seed: int) -> BreaksAt:
        return BreaksAt(world, profile=profile, seed=seed, at=5, error=RuntimeError("the bug"))

    with pytest.raises(RuntimeError, match="the bug") as caught:
        _run(tmp_path / "run", make_io)
    assert any("disk full" in note for note in getattr(caught.value, "__notes__", []))


def test_consecutive_runs_in_one_process_start_on_an_empty_blackboard(tmp_path: Path) -> None:
    def make_io(world: Any, profile: str, seed: int) -> SimIO:
        return SimIO(world, profile=profile, seed=seed)

    first = _run(tmp_path / "a", make_io, seed=3)
    # what a run, a test or a notebook left on the process-global blackboard
    py_trees.blackboard.Blackboard.set("/left_over", "from an earlier run")
    second = _run(tmp_path / "b", make_io, seed=3)
    assert "/left_over" not in py_trees.blackboard.Blackboard.storage
    wall = ("wall_time_s", "realtime_factor")
    assert {k: v for k, v in first.items() if k not in wall} == {
        k: v for k, v in second.items() if k not in wall
    }
    py_trees.blackboard.Blackboard.clear()


class RecoveredOnce(SimIO):
    """The simulator, with a failure reason left on the blackboard at the ``at``-th tick, as a
    branch that failed and was recovered from leaves it (the tree goes on and succeeds)."""

    def __init__(self, *args: Any, at: int, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.at, self.calls = at, 0

    def sleep(self, seconds: float) -> None:
        self.calls += 1
        if self.calls == self.at:
            py_trees.blackboard.Blackboard.set(keys.FAILURE, keys.FailureReason.NO_PROGRESS)
        super().sleep(seconds)


def test_a_run_that_succeeds_names_no_failure_and_keeps_the_one_recovered_from(
    tmp_path: Path,
) -> None:
    def make_io(world: Any, profile: str, seed: int) -> SimIO:
        return RecoveredOnce(world, profile=profile, seed=seed, at=20)

    summary = _run(tmp_path / "run", make_io)
    assert summary["success"] is True and summary["end"] == "success"
    assert summary["failure"] == "none"  # it did not fail
    assert summary["recovered_failure"] == "no_progress"
    plain = _run(tmp_path / "plain", lambda w, p, s: SimIO(w, profile=p, seed=s))
    assert plain["failure"] == "none" and plain["recovered_failure"] == "none"
