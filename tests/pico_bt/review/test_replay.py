"""Input replay of a logged run, a tick's statuses for pictures, and terminal stepping."""

from __future__ import annotations

import io
import shutil
from pathlib import Path
from typing import Any

import pytest
from py_trees.common import Status

import pico_bt.behaviours.mission
from pico_bt.behaviours import default_registry
from pico_bt.behaviours.escape import DriveToExit
from pico_bt.cli import main
from pico_bt.core.io import RobotIO
from pico_bt.core.problems import InputError
from pico_bt.review.replay import ReplayIO, record_at, replay_inputs, statuses_at_tick
from pico_bt.review.runlog import MAGIC, RunLog, read_run_log
from pico_bt.review.runlog.format import FLUSH_TICKS
from pico_bt.review.stepper import Stepper, format_value
from pico_bt.trees.loader import load_tree
from pico_bt.trees.render import STATUS_COLOURS, TICKED_PENWIDTH, tree_to_dot_source
from tests.pico_bt.conftest import node_index
from tests.pico_bt.review.test_runlog import ESCAPE_TREE, PROJECT, record_offsets

DRIVE = "Drive to the exit mouth"
STOP = "Stop outside"


def first_tick(log: RunLog, name: str, status: Status, *, after: int = 0) -> int:
    i = node_index(log, name)
    return next(
        r.tick for r in log.ticks if r.tick >= after and i in r.ticked and r.statuses[i] == status
    )


# --- input replay ---------------------------------------------------------------------------


def test_replaying_the_logged_inputs_takes_the_same_decisions(escape_log: Path) -> None:
    report = replay_inputs(escape_log, default_registry(), feedback=True)
    assert report.divergence is None, report.summary()
    assert report.identical
    assert report.ticks_replayed == report.ticks_logged == len(read_run_log(escape_log).ticks)
    assert report.warnings == []
    assert report.summary().startswith("IDENTICAL")


def test_a_changed_behaviour_is_caught_at_its_tick_and_node(
    log: RunLog, monkeypatch: pytest.MonkeyPatch
) -> None:
    # DriveToExit gives up 1 s after it started to drive, in the replay only
    start = first_tick(log, DRIVE, Status.RUNNING)
    broken = start + 10
    t_broken = log.ticks[log.position(broken)].time
    original = DriveToExit.update

    def impatient(self: DriveToExit) -> Status:
        status = original(self)
        if self.now >= t_broken - 1e-9:
            self.feedback_message = "gave up"
            return Status.FAILURE
        return status

    monkeypatch.setattr(DriveToExit, "update", impatient)
    report = replay_inputs(log, default_registry())
    div = report.divergence
    assert div is not None
    assert (div.tick, div.what, div.recorded, div.replayed) == (
        broken, "status", "RUNNING", "FAILURE"
    )  # fmt: skip
    assert div.node is not None and div.node.name == DRIVE  # the leaf, not its parents
    assert report.ticks_replayed == broken + 1  # stopped there
    assert f"tick {broken}" in report.summary() and DRIVE in report.summary()


def test_a_changed_parameter_is_caught(log: RunLog, monkeypatch: pytest.MonkeyPatch) -> None:
    # Stop never counts the robot as stopped: it stays RUNNING where the run had SUCCESS
    monkeypatch.setattr(pico_bt.behaviours.mission, "STOPPED_SPEED", -1.0)
    report = replay_inputs(log, default_registry())
    div = report.divergence
    assert div is not None
    assert div.tick == first_tick(log, STOP, Status.SUCCESS)
    assert div.node is not None and div.node.name == STOP
    assert (div.what, div.recorded, div.replayed) == ("status", "SUCCESS", "RUNNING")


def test_a_changed_tree_file_is_caught_at_the_command(log: RunLog, tmp_path: Path) -> None:
    trees = tmp_path / "trees"
    shutil.copytree(PROJECT / "trees", trees)
    shutil.copytree(PROJECT / "maps", tmp_path / "maps")
    drive = trees / "escape" / "drive_to_exit.yaml"
    text = drive.read_text()
    assert "offset_m: 0.5" in text
    drive.write_text(text.replace("offset_m: 0.5", "offset_m: 0.6"))
    report = replay_inputs(log, default_registry(), tree=trees / "escape_room.yaml")
    div = report.divergence
    assert div is not None
    # while it turns toward the mouth point the commands agree; once it drives they differ
    start = first_tick(log, DRIVE, Status.RUNNING)
    assert start <= div.tick < first_tick(log, DRIVE, Status.SUCCESS, after=start)
    assert div.what == "command"
    assert div.node is not None and div.node.name == DRIVE  # the tip that commanded it


def test_a_cut_log_replays_up_to_its_last_whole_tick(escape_log: Path, tmp_path: Path) -> None:
    ends = record_offsets(escape_log)
    cut = tmp_path / "cut.pblog"
    # inside record 9: the ticks from 80 (FLUSH_TICKS ticks a record after the header)
    cut.write_bytes(escape_log.read_bytes()[: ends[9] - 5])
    report = replay_inputs(cut, default_registry())
    assert report.truncated and report.divergence is None
    assert report.ticks_replayed == report.ticks_logged == 8 * FLUSH_TICKS


def test_another_tree_is_refused(log: RunLog, tmp_path: Path) -> None:
    other = tmp_path / "other.yaml"
    other.write_text("description: Just stop.\nroot: {type: Stop, name: Stop here}\n")
    with pytest.raises(InputError, match="not the one logged"):
        replay_inputs(log, default_registry(), tree=other)


def test_replay_io_gives_each_message_once() -> None:
    rec = read_like_record()
    rio = ReplayIO()
    assert isinstance(rio, RobotIO)
    rio.load(rec)
    assert rio.now() == 1.5
    assert rio.read_odometry_data() is rec.odometry
    assert rio.read_odometry_data() is None
    assert rio.read_laser_data() is None
    rio.send_base_reference(0.1, 0.0, 0.0)
    rio.speak("hi")
    assert rio.sent == [(0.1, 0.0, 0.0)] and rio.spoken == [(1.5, "hi")]


def read_like_record() -> Any:
    from pico_bt.core.io import OdometryData
    from pico_bt.review.runlog import TickRecord

    return TickRecord(3, 1.5, (), (), (), odometry=OdometryData(1.0, 2.0, 0.5, 1.5))


# --- statuses at a tick, for pictures ------------------------------------------------------


def test_statuses_at_a_tick_colour_the_tree_picture(log: RunLog, escape_log: Path) -> None:
    loaded = load_tree(ESCAPE_TREE, default_registry())
    tick = first_tick(log, DRIVE, Status.RUNNING) + 3
    statuses, ticked = statuses_at_tick(escape_log, tick, loaded)
    rec = log.ticks[log.position(tick)]
    nodes = list(loaded.nodes.values())  # preorder, as logged
    assert [statuses[n] for n in nodes] == list(rec.statuses)
    assert ticked == {nodes[i] for i in rec.ticked}
    dot = tree_to_dot_source(loaded, statuses=statuses, ticked=ticked)
    for k, node in enumerate(nodes):  # the render names nodes n0, n1, ... in preorder
        (line,) = [ln for ln in dot.splitlines() if ln.strip().startswith(f"n{k} [")]
        assert f'fillcolor="{STATUS_COLOURS[rec.statuses[k]]}"' in line
        assert (f"penwidth={TICKED_PENWIDTH}" in line) == (k in rec.ticked) or node.name.startswith(
            "Safety: "
        )  # safety decorators are always drawn with a thick border


def test_render_with_a_log_writes_the_tick_svg(
    escape_log: Path, log: RunLog, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "tick.svg"
    tick = first_tick(log, STOP, Status.RUNNING)
    code = main(
        ["render", str(ESCAPE_TREE), "--log", str(escape_log), "--tick", str(tick), "-o", str(out)]
    )
    assert code == 0
    svg = out.read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert f"(tick {tick} of" in svg
    assert STATUS_COLOURS[Status.RUNNING] in svg and STATUS_COLOURS[Status.SUCCESS] in svg
    assert main(["render", str(ESCAPE_TREE), "--log", str(escape_log), "--tick", "99999"]) == 2
    assert "no tick 99999" in capsys.readouterr().err


def test_a_missing_tick_is_an_input_error(log: RunLog) -> None:
    with pytest.raises(InputError, match="no tick 5000"):
        record_at(log, 5000)
    assert record_at(log, -1)[1] is log.ticks[-1]


# --- terminal stepping ---------------------------------------------------------------------


def test_stepping_driven_by_a_script(log: RunLog) -> None:
    out = io.StringIO()
    stepper = Stepper(log, out)
    seen: list[int] = []

    def run(line: str) -> str:
        out.seek(0)
        out.truncate()
        assert stepper.execute(line)
        seen.append(log.ticks[stepper.pos].tick)
        return out.getvalue()

    stepper.show()
    assert out.getvalue().startswith("── tick 0 of 0..")
    run("")
    run("n 4")
    run("p")
    assert seen == [1, 5, 4]
    view = run("g 40")
    rec = log.ticks[log.position(40)]
    assert view.startswith(f"── tick 40 of 0..{log.ticks[-1].tick} · t = {rec.time:.2f} s")
    assert f"vx={rec.command.vx:+.3f}" in view
    for key, value in rec.blackboard.items():
        assert f"  {key} = {format_value(value)}" in view

    # the next change of a blackboard key
    run("k phase")
    changed = next(r.tick for r in log.ticks[41:] if "/phase" in r.blackboard)
    assert seen[-1] == changed and "/phase = 'follow corridor'" in out.getvalue()

    # the next status change of a named node
    run("p 5")
    drive = node_index(log, DRIVE)
    view = run(f"s {DRIVE}")
    before = log.ticks[log.position(changed - 5)].statuses[drive]
    expected = next(r.tick for r in log.ticks[changed - 4 :] if r.statuses[drive] != before)
    assert seen[-1] == expected and f"{DRIVE}: RUNNING -> SUCCESS" in view

    # search feedback messages
    view = run("f stopping")
    assert seen[-1] == first_tick(log, STOP, Status.RUNNING)
    assert "found in Stop outside: stopping" in view
    assert "[*] -- stopping" in view  # the tree line of the node, ticked and running

    run("g -1")
    assert seen[-1] == log.ticks[-1].tick and 'said "I escaped!"' in out.getvalue()
    assert "no node matches" in run("s Nonexistent")
    assert "matches" in run("s Phase")  # ambiguous: listed
    assert "unknown command" in run("jump")
    assert "/failure = 'FailureReason.NONE'" in run("bb")
    assert not stepper.execute("q")


def test_stepper_run_stops_at_quit(log: RunLog) -> None:
    out = io.StringIO()
    Stepper(log, out).run(["n", "q", "n"])
    assert out.getvalue().count("── tick") == 2  # the first view, then tick 1


def test_replay_tick_prints_one_tick(escape_log: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(escape_log), "--tick", "12"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("── tick 12 of") and text.count("── tick") == 1
    assert "{-} Escape [*]" in text


def test_replay_check_and_bad_logs(
    escape_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["replay", str(escape_log), "--check"]) == 0
    assert "IDENTICAL" in capsys.readouterr().out
    bad = tmp_path / "bad.pblog"
    bad.write_bytes(MAGIC[:4])
    assert main(["replay", str(bad), "--tick", "0"]) == 2
    assert "not a pico-bt run log" in capsys.readouterr().err


def test_input_replay_of_a_hospital_run_is_exact_and_leaves_its_files(tmp_path: Path) -> None:
    """The hospital tree writes and reads its world model file: a replay must give it the same
    file inputs (else phase 2's load diverges) and must not overwrite what the run wrote."""
    out = tmp_path / "run"
    code = main(["run", str(PROJECT / "trees" / "hospital.yaml"), "--out", str(out), "--quiet"])
    assert code == 0
    saved = (out / "world_model.json").read_bytes()
    report = replay_inputs(out / "run.pblog", default_registry())
    assert report.divergence is None, report.divergence
    assert report.ticks_replayed == report.ticks_logged > 1000
    assert (out / "world_model.json").read_bytes() == saved


def test_a_run_under_tick_overrun_replays_exactly(tmp_path: Path) -> None:
    """The IO layer carries each snapshot on by the last tick's compute (as the runner charged
    it): the replay charges the same compute from the log's faults, else it diverged at the
    first overrun tick."""
    out = tmp_path / "run"
    tree = str(PROJECT / "trees" / "escape_room.yaml")
    code = main(
        ["run", tree, "--faults", "tick_overrun", "--seed", "1", "--out", str(out), "--quiet"]
    )
    assert code == 0
    report = replay_inputs(out / "run.pblog", default_registry())
    assert report.divergence is None, report.divergence
    assert report.ticks_replayed == report.ticks_logged > 100
