"""End to end over rosbridge: the tree on one side, the simulator on the other, on loopback.

``pico-bt run TREE --robot pico --bridge ws://127.0.0.1:PORT`` against ``pico-bt sim serve
--lockstep`` (its ``SimServer`` on a thread here): the escape room and the default hospital
succeed, judged by the missions' own scoring on the ground truth the server publishes; a
seed repeats a run; a run's log replays IDENTICAL; without ground truth (as on a robot) its
summary fields are null. Bad robot input is exit 2 with nothing written.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from pico_bt.cli import EXIT_BAD_INPUT, EXIT_OK, main
from tests.bridge import ESCAPE_MAP, served
from tests.paths import PROJECT

HOSPITAL_MAP = PROJECT / "maps" / "hospital.yaml"
WAIT_S = 30.0


def run_over_bridge(url: str, tree: str, out: Path, *extra: str) -> tuple[int, dict[str, Any]]:
    code = main(
        ["run", tree, "--robot", "pico", "--bridge", url, "--out", str(out), "--quiet", *extra]
    )
    summary = (
        json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    )
    return code, summary


def test_the_escape_room_over_the_bridge_succeeds_and_replays(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with served(ESCAPE_MAP) as server:
        code, summary = run_over_bridge(server.url, "escape_room", tmp_path / "a")
    assert code == EXIT_OK, summary
    assert summary["success"] and summary["escaped"] is True
    assert summary["collisions"] == 0 and summary["min_clearance_m"] > 0.1
    assert summary["profile"] == "robot:pico"
    assert 15.0 < summary["sim_time_s"] < 60.0  # simulated time, not wall time
    capsys.readouterr()
    assert main(["replay", str(tmp_path / "a" / "run.pblog"), "--check"]) == EXIT_OK
    assert "IDENTICAL" in capsys.readouterr().out


def test_a_seed_repeats_a_run_over_the_bridge(tmp_path: Path) -> None:
    summaries = []
    for name in ("a", "b"):
        with served(ESCAPE_MAP, seed=3) as server:
            code, summary = run_over_bridge(server.url, "escape_room", tmp_path / name)
        assert code == EXIT_OK
        summaries.append(
            {k: v for k, v in summary.items() if k not in ("wall_time_s", "realtime_factor")}
        )
    assert summaries[0] == summaries[1]


def test_the_default_hospital_over_the_bridge_succeeds(tmp_path: Path) -> None:
    with served(HOSPITAL_MAP) as server:
        code, summary = run_over_bridge(server.url, "hospital", tmp_path)
    assert code == EXIT_OK, summary["result"]
    assert summary["rooms_found"] == summary["rooms_total"] > 0
    assert summary["parked"] is True and summary["object_found"] is True
    assert summary["collisions"] == 0
    assert (tmp_path / "world_model.json").exists()


def test_without_ground_truth_its_fields_are_null(tmp_path: Path) -> None:
    with served(ESCAPE_MAP, publish_truth=False) as server:
        code, summary = run_over_bridge(server.url, "escape_room", tmp_path)
    assert code == EXIT_OK  # the tree's own verdict
    assert summary["success"] is True and "no ground truth" in summary["result"]
    for field in ("collisions", "min_clearance_m", "distance_m", "escaped"):
        assert summary[field] is None, field
    assert (tmp_path / "run.pblog").exists() and (tmp_path / "trajectory.png").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--robot", "hero"], "--bridge"),
        (["--bridge", "ws://127.0.0.1:9"], "--robot"),
        (["--robot", "heroo", "--bridge", "ws://127.0.0.1:9"], "did you mean 'hero'"),
        (["--robot", "hero", "--bridge", "127.0.0.1:9090"], "rosbridge URL"),
    ],
)
def test_bad_robot_options_are_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], words: str
) -> None:
    out = tmp_path / "out"
    assert main(["run", "escape_room", "--out", str(out), "--quiet", *args]) == EXIT_BAD_INPUT
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_a_robot_whose_laser_is_silent_is_refused_naming_the_topic(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    profile = tmp_path / "mine.yaml"
    text = (PROJECT / "pico_bt" / "robots" / "profiles" / "pico.yaml").read_text()
    profile.write_text(text.replace("/pico/laser", "/mine/scan"), encoding="utf-8")
    out = tmp_path / "out"
    with served(ESCAPE_MAP) as server:
        code = main(
            ["run", "escape_room", "--robot", str(profile), "--bridge", server.url,
             "--ready-timeout", "2", "--out", str(out), "--quiet"]
        )  # fmt: skip
    assert code == EXIT_BAD_INPUT
    assert "/mine/scan: no message within 2 s" in capsys.readouterr().err
    assert not out.exists()


def test_sim_serve_runs_as_a_command_and_stops_on_sigterm() -> None:
    cmd = [sys.executable, "-m", "pico_bt", "sim", "serve", "--port", "0", "--lockstep"]
    server = subprocess.Popen(
        cmd + ["--robot", "hero", "--map", "escape_room"], stdout=subprocess.PIPE, text=True
    )
    try:
        assert server.stdout is not None
        line = server.stdout.readline()
        assert "as hero on ws://127.0.0.1:" in line and "lock-step" in line
        url = next(w for w in line.split() if w.startswith("ws://"))
        from websockets.sync.client import connect

        with connect(url, open_timeout=WAIT_S) as ws:
            ws.send(json.dumps({"op": "subscribe", "topic": "/hero/base_scan"}))
            assert json.loads(ws.recv(timeout=WAIT_S))["topic"] == "/hero/base_scan"
    finally:
        server.terminate()
        out, _ = server.communicate(timeout=WAIT_S)
    assert server.returncode == EXIT_OK
    assert "stopped at sim 0.0 s" in out


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--map", "hopsital"], "did you mean 'hospital'"),
        (["--robot", "nosuch"], "no robot profile 'nosuch'"),
        (["--profile", "realistc"], "did you mean 'realistic'"),
        (["--port", "70000"], "not a TCP port"),
    ],
)
def test_sim_serve_refuses_bad_options(
    capsys: pytest.CaptureFixture[str], args: list[str], words: str
) -> None:
    assert main(["sim", "serve", *args]) == EXIT_BAD_INPUT
    assert words in capsys.readouterr().err


def test_ctrl_c_during_a_robot_run_stops_the_base(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pico_bt.runtime.runner import MissionRunner

    step = MissionRunner.step
    with served(ESCAPE_MAP) as server:
        moving: list[tuple[float, float, float]] = []

        def interrupted_at_tick_20(self: MissionRunner) -> Any:
            if self.ticks == 20:
                moving.append(server.sim.command)  # what the base does when Ctrl-C comes
                raise KeyboardInterrupt
            return step(self)

        monkeypatch.setattr(MissionRunner, "step", interrupted_at_tick_20)
        code = main(["run", "escape_room", "--robot", "pico", "--bridge", server.url,
                     "--out", str(tmp_path), "--quiet"])  # fmt: skip
        assert code == 130  # interrupted
        assert moving and moving[0] != (0.0, 0.0, 0.0)
        assert server.sim.command == (0.0, 0.0, 0.0)
