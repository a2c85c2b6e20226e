"""A clean wheel: ``pip install .`` (not editable) into a fresh environment, then the main
job runs from any folder by the bundled tree's name, and the wheel adds no generic top-level
import names (``sim``, ``behaviours``) to site-packages."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from tests.paths import PROJECT

pytestmark = pytest.mark.slow


def _run(
    cmd: list[str], cwd: Path, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    done = _run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(PROJECT)], out
    )
    assert done.returncode == 0, done.stderr
    (found,) = out.glob("pico_bt-*.whl")
    return found


def test_the_wheel_has_one_import_namespace_and_the_bundled_files(wheel: Path) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"pico_bt"}
    for needed in (
        "pico_bt/sim/simio.py",
        "pico_bt/behaviours/safety.py",
        "pico_bt/data/trees/hospital.yaml",
        "pico_bt/data/trees/hospital/explore.yaml",
        "pico_bt/data/trees/tree.schema.json",
        "pico_bt/data/maps/hospital.yaml",
        "pico_bt/data/maps/map.schema.json",
        "pico_bt/review/viewer/viewer.js",
    ):
        assert needed in names, needed


def test_a_plain_install_runs_the_main_job_from_any_folder(wheel: Path, tmp_path: Path) -> None:
    env_dir = tmp_path / "venv"
    # the dependencies come from this interpreter's site-packages; pico-bt itself from the wheel
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    done = _run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(wheel)], tmp_path)
    assert done.returncode == 0, done.stderr
    site = Path(
        _run(
            [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp_path
        ).stdout.strip()
    )
    assert not (site / "sim").exists() and not (site / "behaviours").exists()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = _run([str(py), "-c", "import pico_bt; print(pico_bt.__file__)"], elsewhere, env)
    assert where.stdout.strip().startswith(str(site)), where.stdout
    version = _run([str(env_dir / "bin" / "pico-bt"), "--version"], elsewhere, env)
    assert version.returncode == 0 and version.stdout.startswith("pico-bt 0."), version
    out = elsewhere / "run"
    done = _run(
        [str(env_dir / "bin" / "pico-bt"), "run", "hospital", "--quiet", "--out", str(out)],
        elsewhere,
        env,
    )
    assert done.returncode == 0, done.stderr + done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["mission"] == "hospital"
    assert Path(summary["tree"]).is_relative_to(site)
