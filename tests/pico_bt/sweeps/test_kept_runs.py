"""Kept runs: local workers move a kept run's folder into the sweep's ``runs/`` themselves,
Dask workers send its files back; either way each folder holds its own run's files, and the
rows are the runs' own summaries (the sweep adds columns, never changes one)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import py_trees
import pytest

from pico_bt.cli.common import behaviour_registry, make_sim_io, mission_registry
from pico_bt.core.faults import FaultSet
from pico_bt.sweeps.engine import run_sweep
from pico_bt.sweeps.executors import LocalExecutor
from pico_bt.sweeps.table import WALL_COLUMNS, read_table
from pico_bt.sweeps.worker import RUNS, SCRATCH, Toolkit, run_job
from tests.pico_bt.sweeps.conftest import small_sweep


def _broken_io(*args: Any, **kwargs: Any) -> Any:
    raise RuntimeError("no IO today")


def test_kept_folders_hold_their_own_runs_files(tmp_path: Path) -> None:
    spec, inputs = small_sweep()
    out = tmp_path / "all"
    run_sweep(spec, replace(inputs, keep="all"), LocalExecutor(2), out)
    rows = read_table(out)
    assert len(rows) == 8 and all(r["kept"] for r in rows)
    for r in rows:
        folder = out / RUNS / r["run_id"]
        summary = json.loads((folder / "summary.json").read_text())
        assert (summary["seed"], summary["sim_time_s"], summary["ticks"]) == (
            r["seed"],
            r["sim_time_s"],
            r["ticks"],
        )
        assert (folder / "map.yaml").is_file() == r["map"].startswith("generated:")
    assert not (out / SCRATCH).exists()


def test_rows_are_the_runs_own_summaries(swept: Path, tmp_path: Path) -> None:
    """Two of the sweep's runs made again with ``run_mission`` itself, one after another in
    this process: every field of their summaries is in the sweep's rows, unchanged."""
    from pico_bt.session.run import RunOptions, run_mission

    spec, _ = small_sweep()
    jobs = {j.key: j for j in spec.jobs()}
    rows = [r for r in read_table(swept) if not r["map"].startswith("generated:")][:2]
    assert {r["success"] for r in rows} == {True, False}  # without faults, and blind
    for r in rows:
        job = jobs[(r["map"], r["seed"], r["profile"], r["faults"])]
        py_trees.blackboard.Blackboard.clear()
        options = RunOptions(
            tree=Path(spec.tree),
            map=Path(str(job.source.path)),
            seed=job.seed,
            profile=job.profile,
            out=tmp_path / job.run_id,
            progress=False,
            faults=FaultSet.parse(job.faults),
        )
        summary = run_mission(options, behaviour_registry(), make_sim_io, mission_registry())
        py_trees.blackboard.Blackboard.clear()
        # the sweep names the tree, the map and the faults as it was given them
        own = {k: _cell(v) for k, v in summary.items() if k not in (*WALL_COLUMNS, *NAMED)}
        assert len(own) > 10 and {k: r[k] for k in own} == own


NAMED = ("tree", "map", "faults")


def _cell(v: Any) -> Any:
    return json.dumps(v, sort_keys=True) if isinstance(v, (dict, list)) else v


def test_a_run_that_raises_keeps_its_traceback_locally_and_remotely(tmp_path: Path) -> None:
    spec, inputs = small_sweep()
    broken = replace(
        inputs,
        keep="none",
        toolkit=Toolkit(registry=behaviour_registry, missions=mission_registry, make_io=_broken_io),
    )
    job = spec.jobs()[0]
    sent = run_job(job, broken)  # as on a Dask worker: the files come back as bytes
    assert sent["kept"] and set(sent["files"]) == {"error.txt"}
    assert b"no IO today" in sent["files"]["error.txt"]
    moved = run_job(job, replace(broken, local_out=str(tmp_path)))  # a local worker: moved
    assert moved["kept"] and moved["files"] == {}
    text = (tmp_path / RUNS / job.run_id / "error.txt").read_text()
    assert "no IO today" in text and moved["row"]["error"] and not moved["row"]["success"]
    assert [p.name for p in (tmp_path / SCRATCH).iterdir()] == []


def test_an_error_in_the_coordinator_stops_the_workers_first(tmp_path: Path) -> None:
    """Not only Ctrl-C: the workers are stopped before their scratch folder is removed (not
    whenever the results' iterator is collected), and what finished is kept."""
    spec, inputs = small_sweep()
    executor = LocalExecutor(1)

    def fail(row: dict[str, Any]) -> None:
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        run_sweep(spec, inputs, executor, tmp_path, on_row=fail)
    assert executor._pool is None  # stopped, while the traceback still holds the iterator
    assert not (tmp_path / SCRATCH).exists() and len(read_table(tmp_path)) == 1
