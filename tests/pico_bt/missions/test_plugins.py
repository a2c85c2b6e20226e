"""A third mission from outside the package: found through the ``pico_bt.missions`` entry
points, validated, run end to end and scored by its own plug-in, with no engine change.

The toy distribution lives in a temporary folder: a package with the mission, its tree and
its map, and a ``.dist-info`` folder whose ``entry_points.txt`` registers it, put on the
path of a ``pico-bt`` subprocess (how an installed plug-in is found: by its metadata).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from pico_bt.core.problems import InputError
from pico_bt.missions.base import Mission, RunFiles
from pico_bt.missions.registry import MissionRegistry, builtin_missions
from tests.paths import PROJECT

TOY_MISSION = '''
"""A toy third mission: turn on the spot by a quarter turn and say so."""

import math
from pathlib import Path
from typing import ClassVar

import numpy as np

from pico_bt.missions.base import FileOutput, Mission, RunResult, Score

HERE = Path(__file__).parent


class Pirouette(Mission):
    name: ClassVar[str] = "pirouette"
    description: ClassVar[str] = "turn a quarter turn on the spot and say so"
    default_tree: ClassVar[str] = str(HERE / "pirouette.yaml")
    time_limit_s: ClassVar[float] = 20.0
    summary_fields: ClassVar[tuple[str, ...]] = ("turned_deg",)
    outputs: ClassVar[tuple[FileOutput, ...]] = (FileOutput("/pirouette_out", "pirouette.txt"),)

    def score(self, result: RunResult) -> Score:
        yaw = np.unwrap(np.asarray(result.truth.trajectory)[:, 3])
        turned = math.degrees(float(yaw[-1] - yaw[0]))
        said = any(text == "done" for _, text in result.speech)
        return Score({"turned_deg": round(turned, 1)}, result.tree_succeeded and said and turned > 80)

    def finish(self, files, board):
        (files.out / "pirouette.txt").write_text(f"{board.get('/pirouette_out')}\\n")
'''

TOY_TREE = """
description: Turn a quarter turn, then say so.
mission: pirouette
map: pirouette_map.yaml
root:
  type: Sequence
  children:
    - {type: TurnBy, angle_deg: 90}
    - {type: Say, text: done}
"""

TOY_MAP = """
name: pirouette-box
description: A 3 x 3 m box to turn in.
mission: pirouette
start: {x: 1.5, y: 1.5, yaw: 0.0}
walls:
  - [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
"""


@pytest.fixture
def plugin_path(tmp_path: Path) -> Path:
    site = tmp_path / "site"
    pkg = site / "toy_pirouette"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(textwrap.dedent(TOY_MISSION))
    (pkg / "pirouette.yaml").write_text(textwrap.dedent(TOY_TREE))
    (pkg / "pirouette_map.yaml").write_text(textwrap.dedent(TOY_MAP))
    info = site / "toy_pirouette-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-pirouette\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[pico_bt.missions]\npirouette = toy_pirouette:Pirouette\n"
    )
    return site


def pico_bt(args: list[str], cwd: Path, path: Path | None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(path), env.get("PYTHONPATH", "")])
    return subprocess.run(
        [sys.executable, "-m", "pico_bt", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_third_mission_runs_end_to_end_from_its_entry_point(
    plugin_path: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    done = pico_bt(["run", "pirouette", "--out", str(out), "--quiet"], tmp_path, plugin_path)
    assert done.returncode == 0, done.stderr + done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mission"] == "pirouette" and summary["success"] is True
    assert 80 < summary["turned_deg"] < 100
    assert (out / "pirouette.txt").read_text().strip() == str(out / "pirouette.txt")
    assert (out / "run.pblog").is_file() and (out / "trajectory.png").is_file()
    replay = pico_bt(["replay", str(out / "run.pblog"), "--check"], tmp_path, plugin_path)
    assert replay.returncode == 0 and "IDENTICAL" in replay.stdout, replay.stderr
    tree = plugin_path / "toy_pirouette" / "pirouette.yaml"
    valid = pico_bt(
        ["validate", str(tree), str(tree.with_name("pirouette_map.yaml"))], tmp_path, plugin_path
    )
    assert valid.returncode == 0, valid.stderr


def test_without_the_plugin_its_files_are_refused_with_the_installed_names(
    plugin_path: Path, tmp_path: Path
) -> None:
    tree = plugin_path / "toy_pirouette" / "pirouette.yaml"
    done = pico_bt(["validate", str(tree)], tmp_path, None)
    assert done.returncode == 2
    assert "unknown mission 'pirouette'; installed: escape_room, hospital" in done.stderr


def test_a_broken_plugin_is_reported_and_the_others_still_load(tmp_path: Path) -> None:
    site = tmp_path / "site"
    info = site / "broken-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[pico_bt.missions]\nbroken = no_such_module:Nope\n")
    done = pico_bt(["validate", str(PROJECT / "maps")], tmp_path, site)
    assert done.returncode == 0, done.stderr
    assert "mission plug-in not loaded: entry point broken = no_such_module:Nope" in done.stderr


def test_the_registry_refuses_unknown_and_doubled_missions() -> None:
    registry = MissionRegistry(builtin_missions())
    assert registry.names() == ["escape_room", "hospital"]
    with pytest.raises(InputError) as info:
        registry.get("hospitl")
    assert info.value.problems[0].suggestion == "hospital"

    class Again(Mission):
        name = "hospital"

    with pytest.raises(ValueError, match="registered twice"):
        registry.register(Again)
    with pytest.raises(TypeError, match="not a pico_bt.missions.Mission"):
        registry.register(object())  # type: ignore[arg-type]


def test_the_default_mission_refuses_inputs_it_does_not_read(tmp_path: Path) -> None:
    class Plain(Mission):
        name = "plain"

    with pytest.raises(InputError, match="reads no such file"):
        Plain().check_inputs(RunFiles(tmp_path, {"world_model": tmp_path / "m.json"}))
    assert Plain().initial_blackboard(RunFiles(tmp_path)) == {}
