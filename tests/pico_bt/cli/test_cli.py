"""The command line contract (specs/cli.md): validate, run and render, with their exit codes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from pico_bt.cli import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, main
from tests.paths import PROJECT

SUMMARY_FIELDS = {
    "success",
    "mission",
    "tree",
    "map",
    "seed",
    "profile",
    "result",
    "sim_time_s",
    "wall_time_s",
    "ticks",
    "collisions",
    "min_clearance_m",
    "distance_m",
    "escaped",
}

BAD_TREE = """\
description: A tree with a typo in a node type.
mission: escape_room
root:
  type: Sequence
  name: Escape
  children:
    - {type: TurnBi, name: Turn, angle_deg: 90}
"""

BAD_MAP = """\
name: bad
description: A map with an unknown key.
mission: escape_room
start: {x: 1.0, y: 1.0}
walls:
  - [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
colour: red
"""

CLOSED_ROOM = """\
name: closed
description: A closed 4 x 3 m room with no way out.
mission: escape_room
start: {x: 2.0, y: 1.5, yaw: 0.0}
walls:
  - [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
annotations:
  finish_line: [[5.0, 0.0], [5.0, 3.0]]
"""


@pytest.fixture
def at_project(monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(PROJECT)
    return PROJECT


# --- validate -----------------------------------------------------------------------------------


def test_validate_the_project_trees_and_maps(
    at_project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["validate", "trees", "maps"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "ok  trees/escape_room.yaml" in out
    assert "ok  maps/escape_room.yaml" in out
    assert "file(s) valid" in out


def test_validate_bad_tree_and_bad_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "tree.yaml"
    tree.write_text(BAD_TREE, encoding="utf-8")
    world = tmp_path / "map.yaml"
    world.write_text(BAD_MAP, encoding="utf-8")
    assert main(["validate", str(tmp_path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{tree}:7:" in err
    assert "TurnBi" in err and "did you mean 'TurnBy'?" in err
    assert f"{world}:7: colour: unknown key" in err
    assert "2 problem(s)" in err


def test_validate_a_missing_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(tmp_path / "nothing.yaml")]) == EXIT_BAD_INPUT
    assert "no such file or directory" in capsys.readouterr().err


# --- run ------------------------------------------------------------------------------------------


def test_run_the_escape_room(
    at_project: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    code = main(["run", "trees/escape_room.yaml", "--out", str(out), "--quiet", "--seed", "1"])
    assert code == EXIT_OK
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert set(summary) >= SUMMARY_FIELDS
    assert summary["success"] is True
    assert summary["escaped"] is True
    assert summary["mission"] == "escape_room"
    assert summary["tree"] == "trees/escape_room.yaml"
    assert Path(summary["map"]).resolve() == (at_project / "maps" / "escape_room.yaml")
    assert summary["seed"] == 1
    assert summary["profile"] == "realistic"
    assert isinstance(summary["result"], str) and "\n" not in summary["result"]
    assert summary["collisions"] == 0
    assert summary["ticks"] > 0 and summary["sim_time_s"] > 0 and summary["distance_m"] > 0
    assert summary["min_clearance_m"] > 0
    assert summary["wall_time_s"] >= 0
    png = (out / "trajectory.png").read_bytes()
    assert png.startswith(b"\x89PNG")
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("SUCCESS:")


def test_run_is_repeatable_with_a_seed(at_project: Path, tmp_path: Path) -> None:
    summaries = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        assert (
            main(["run", "trees/escape_room.yaml", "--out", str(out), "--quiet", "--seed", "3"])
            == 0
        )
        s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        summaries.append(
            {k: v for k, v in s.items() if k not in ("wall_time_s", "realtime_factor")}
        )
    assert summaries[0] == summaries[1]


def test_run_that_cannot_succeed_in_time_fails(
    at_project: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = tmp_path / "closed.yaml"
    world.write_text(CLOSED_ROOM, encoding="utf-8")
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "trees/escape_room.yaml",
            "--map",
            str(world),
            "--time-limit",
            "2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == EXIT_FAILED
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["success"] is False
    assert summary["escaped"] is False
    assert summary["sim_time_s"] == pytest.approx(2.0, abs=0.15)
    assert "time limit" in summary["result"]
    assert capsys.readouterr().out.strip().splitlines()[-1].startswith("FAILED:")


def test_run_with_an_unknown_profile_writes_nothing(
    at_project: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    code = main(["run", "trees/escape_room.yaml", "--out", str(out), "--profile", "realistc"])
    assert code == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "--profile" in err and "realistc" in err
    assert "did you mean 'realistic'?" in err
    assert not out.exists()


def test_run_refuses_to_overwrite_a_previous_run(
    at_project: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    previous = '{"previous": true}\n'
    (out / "summary.json").write_text(previous, encoding="utf-8")
    code = main(["run", "trees/escape_room.yaml", "--out", str(out), "--quiet"])
    assert code == EXIT_BAD_INPUT
    assert "--force" in capsys.readouterr().err
    assert (out / "summary.json").read_text(encoding="utf-8") == previous
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]

    assert (
        main(["run", "trees/escape_room.yaml", "--out", str(out), "--quiet", "--force"]) == EXIT_OK
    )
    assert json.loads((out / "summary.json").read_text(encoding="utf-8"))["success"] is True


def test_run_with_a_bad_map_writes_nothing(
    at_project: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = tmp_path / "bad.yaml"
    world.write_text(BAD_MAP, encoding="utf-8")
    out = tmp_path / "run"
    code = main(
        ["run", "trees/escape_room.yaml", "--map", str(world), "--out", str(out), "--quiet"]
    )
    assert code == EXIT_BAD_INPUT
    assert f"{world}:7: colour: unknown key" in capsys.readouterr().err
    assert not out.exists()


def test_run_with_a_bad_tree_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tree = tmp_path / "tree.yaml"
    tree.write_text(BAD_TREE, encoding="utf-8")
    shutil.copy(PROJECT / "maps" / "escape_room.yaml", tmp_path / "map.yaml")
    out = tmp_path / "run"
    code = main(
        ["run", str(tree), "--map", str(tmp_path / "map.yaml"), "--out", str(out), "--quiet"]
    )
    assert code == EXIT_BAD_INPUT
    assert f"{tree}:7:" in capsys.readouterr().err
    assert not out.exists()


# --- render ---------------------------------------------------------------------------------------


def test_render_the_escape_room_tree(at_project: Path, tmp_path: Path) -> None:
    svg_path = tmp_path / "x.svg"
    assert main(["render", "trees/escape_room.yaml", "-o", str(svg_path)]) == EXIT_OK
    svg = svg_path.read_text(encoding="utf-8")
    assert svg.lstrip().startswith(("<?xml", "<svg", "<!DOCTYPE"))
    assert "SAFETY" in svg
    for name in ("Escape within the rules", "Drive to the exit mouth", "Follow the corridor out"):
        assert name in svg


def test_render_a_bad_tree(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "tree.yaml"
    tree.write_text(BAD_TREE, encoding="utf-8")
    svg_path = tmp_path / "x.svg"
    assert main(["render", str(tree), "-o", str(svg_path)]) == EXIT_BAD_INPUT
    assert f"{tree}:7:" in capsys.readouterr().err
    assert not svg_path.exists()
