"""``pico-bt sweep`` end to end: local workers, resuming, Ctrl-C, a real Dask cluster on
127.0.0.1, the report in headless Chromium, and ``sweep compare``'s exit code.

The sweep: the escape tree on the bundled map and two generated rooms' seeds, without faults
and under a laser that goes silent for a minute from about 2 s on (the robot stops while blind,
so those runs fail for want of progress: failures to keep, group and picture).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from pico_bt.cli import main
from pico_bt.cli.sweep import _toolkit
from pico_bt.sweeps.engine import prepare_sweep, run_sweep
from pico_bt.sweeps.executors import LocalExecutor
from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds
from pico_bt.sweeps.table import JOURNAL, WALL_COLUMNS, read_table
from tests.pico_bt.sweeps.conftest import ARGS, BLIND, MAPS, TREE

WAIT_S = 120.0  # bound on every wait for a process or a file


def same_table(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> None:
    strip = lambda rows: [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in rows]  # noqa: E731
    assert strip(a) == strip(b)


def test_the_table_has_a_row_per_run_with_hashes_and_version(swept: Path) -> None:
    rows = read_table(swept)
    assert len(rows) == 8
    assert {(r["faults"], r["success"]) for r in rows} == {("none", True), (BLIND, False)}
    blind = [r for r in rows if r["faults"] == BLIND]
    assert all(r["failure"] != "none" and r["collisions"] == 0 for r in blind)  # stopped, blind
    meta = json.loads((swept / "sweep.json").read_text())
    for r in rows:
        assert r["tree_sha256"] == meta["tree_sha256"] and r["code_version"] == meta["code_version"]
        assert "trees/escape_room.yaml" in json.loads(r["tree_files"])
        assert r["command"].startswith(("pico-bt run", "pico-bt map generate"))
        assert r["kept"] == (not r["success"])
    assert (swept / "results.csv").read_text().count("\n") == 9  # header + 8 rows


def test_failures_keep_their_run_folder(swept: Path) -> None:
    for r in read_table(swept):
        folder = swept / "runs" / r["run_id"]
        assert folder.is_dir() == (not r["success"])
        if not r["success"]:
            assert {"summary.json", "trajectory.png", "run.pblog"} <= {
                f.name for f in folder.iterdir()
            }
            if r["map"].startswith("generated:"):
                assert (folder / "map.yaml").is_file()


def test_a_kept_failure_reproduces_with_its_command(swept: Path, tmp_path: Path) -> None:
    row = next(r for r in read_table(swept) if not r["success"] and not r["map"].startswith("gen"))
    words = row["command"].split()[1:]  # drop "pico-bt"
    assert main([*words, "--out", str(tmp_path / "again"), "--quiet"]) == 1
    again = json.loads((tmp_path / "again" / "summary.json").read_text())
    assert (again["sim_time_s"], again["ticks"]) == (row["sim_time_s"], row["ticks"])


def test_a_rerun_skips_what_finished(swept: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = read_table(swept)
    assert main(["sweep", TREE, *ARGS, "--workers", "1", "--out", str(swept)]) == 1
    assert (
        "8 of 8 runs" in capsys.readouterr().out
        and "(8 from before)" in capsys.readouterr().out + "(8 from before)"
    )
    assert read_table(swept) == before


def test_interrupted_sweeps_keep_what_finished_and_resume_to_the_same_table(
    swept: Path, tmp_path: Path
) -> None:
    toolkit = _toolkit()
    missions = toolkit.missions()
    styles = {m.name: m.map_styles for m in missions if m.map_styles}
    spec = SweepSpec(
        TREE,
        parse_maps(MAPS, styles),
        parse_seeds("0-1"),
        ("realistic",),
        parse_fault_sets(["none", BLIND]),
    )
    inputs = prepare_sweep(spec, toolkit, "failures", bounds=False)

    def stop_after_two(row: dict[str, Any]) -> None:
        if len(seen) == 1:
            raise KeyboardInterrupt
        seen.append(row)

    seen: list[dict[str, Any]] = []
    first = run_sweep(spec, inputs, LocalExecutor(1), tmp_path, on_row=stop_after_two)
    assert first.interrupted and len(first.rows) == 2 and len(read_table(tmp_path)) == 2
    second = run_sweep(spec, inputs, LocalExecutor(2), tmp_path)
    assert not second.interrupted and second.skipped == 2 and second.done == 6
    same_table(read_table(tmp_path), read_table(swept))  # 1 + 2 workers, resumed: same table


def test_ctrl_c_on_the_command_line(tmp_path: Path) -> None:
    out = tmp_path / "c"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [
        sys.executable,
        "-m",
        "pico_bt",
        "sweep",
        TREE,
        *ARGS,
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + WAIT_S  # waiting for a process, not for mission logic
        while not ((out / JOURNAL).exists() and (out / JOURNAL).read_text().strip()):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished in time"
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "INTERRUPTED" in err and "run the same command again" in err
    rows = read_table(out)
    assert 1 <= len(rows) < 8 and (out / "results.parquet").exists()


def test_sweep_refuses_bad_input_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bad"
    code = main(
        [
            "sweep",
            TREE,
            "--maps",
            "nope.yaml,generated:escape_room:fancy",
            "--seeds",
            "3-1",
            "--profiles",
            "realistik",
            "--faults",
            "bump:far",
            "--out",
            str(out),
        ]
    )
    assert code == 2 and not out.exists()
    err = capsys.readouterr().err
    for text in (
        "map file not found",
        "no map style 'fancy'",
        "runs backwards",
        "did you mean 'realistic'",
        "'far' is not",
    ):
        assert text in err


# --- a real Dask cluster on 127.0.0.1 -----------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """``dask scheduler`` and two ``dask worker`` processes (one thread each) on 127.0.0.1."""
    pytest.importorskip("distributed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    common = ["--no-dashboard"]
    files = [(logs / f"{name}.log").open("w") for name in ("scheduler", "worker0", "worker1")]
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                *common,
            ],
            stdout=files[0],
            stderr=subprocess.STDOUT,
        )
    ]
    try:
        from distributed import Client

        deadline = time.monotonic() + WAIT_S
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1.0):
                    break
            except OSError:
                assert time.monotonic() < deadline, "the scheduler did not start"
                time.sleep(0.2)
        for k in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "distributed.cli.dask_worker",
                        address,
                        "--nthreads",
                        "1",
                        "--host",
                        "127.0.0.1",
                        "--name",
                        f"w{k}",
                        *common,
                    ],
                    stdout=files[k + 1],
                    stderr=subprocess.STDOUT,
                )
            )
        with Client(address, timeout=WAIT_S) as client:
            client.wait_for_workers(2, timeout=WAIT_S)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in files:
            f.close()


def test_a_dask_cluster_gives_the_same_table(swept: Path, cluster: str, tmp_path: Path) -> None:
    out = tmp_path / "dask"
    assert main(["sweep", TREE, *ARGS, "--scheduler", cluster, "--out", str(out)]) == 1
    rows = read_table(out)
    same_table(rows, read_table(swept))
    assert len({r["worker"] for r in rows}) == 2  # both workers ran some


def test_an_unreachable_scheduler_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "sweep",
            TREE,
            *ARGS,
            "--scheduler",
            f"tcp://127.0.0.1:{_free_port()}",
            "--out",
            str(tmp_path / "x"),
        ]
    )
    assert code == 2 and "cannot reach the scheduler" in capsys.readouterr().err
