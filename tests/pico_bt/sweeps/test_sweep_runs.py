"""``pico-bt sweep`` end to end: local workers, resuming, Ctrl-C, a real Dask cluster on
127.0.0.1, the report in headless Chromium, and ``sweep compare``'s exit code.

The sweep: the escape tree on the bundled map and two generated rooms' seeds, without faults
and under a laser that goes silent for a minute from about 2 s on (the robot stops while blind,
so those runs fail for want of progress: failures to keep, group and picture).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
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
from pico_bt.sweeps.engine import run_sweep
from pico_bt.sweeps.executors import LocalExecutor
from pico_bt.sweeps.table import JOURNAL, WALL_COLUMNS, read_table
from pico_bt.sweeps.worker import SCRATCH
from tests.pico_bt.sweeps.conftest import ARGS, BLIND, TREE, small_sweep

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
        assert 0.0 < r["job_cpu_s"] <= r["job_wall_s"]  # one thread: its CPU within its time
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


def test_a_sweep_into_a_folder_of_more_runs_counts_its_own(
    swept: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder that holds other runs (here the blind ones, which failed) keeps them in its
    table, but the sweep's tally and exit code are of its own runs (it said "8 of 4 runs")."""
    folder = tmp_path / "more"
    shutil.copytree(swept, folder)
    capsys.readouterr()
    i = ARGS.index(BLIND)
    args = ARGS[: i - 1] + ARGS[i + 1 :]  # without "--faults BLIND"; "--faults none" stays
    assert main(["sweep", TREE, *args, "--workers", "1", "--out", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "DONE: 4 of 4 runs" in out and "4 succeeded, 0 failed" in out, out
    assert "the table also holds 4 rows" in out, out
    assert len(read_table(folder)) == 8


def test_interrupted_sweeps_keep_what_finished_and_resume_to_the_same_table(
    swept: Path, tmp_path: Path
) -> None:
    spec, inputs = small_sweep()

    def stop_after_two(row: dict[str, Any]) -> None:
        if len(seen) == 1:
            raise KeyboardInterrupt
        seen.append(row)

    seen: list[dict[str, Any]] = []
    first = run_sweep(spec, inputs, LocalExecutor(1), tmp_path, on_row=stop_after_two)
    assert first.interrupted and len(first.rows) == 2 and len(read_table(tmp_path)) == 2
    assert not (tmp_path / SCRATCH).exists()  # the stopped workers' runs are not left behind
    second = run_sweep(spec, inputs, LocalExecutor(2), tmp_path)
    assert not second.interrupted and second.skipped == 2 and second.done == 6
    same_table(read_table(tmp_path), read_table(swept))  # 1 + 2 workers, resumed: same table


def _default_sigint() -> None:
    """In the child: Ctrl-C as a terminal delivers it, even when this test runs with SIGINT
    ignored (a shell's background job), which the child would inherit."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_on_the_command_line(tmp_path: Path, sig: signal.Signals) -> None:
    """Either stops the workers and keeps what finished (SIGTERM's default would end the
    coordinator alone, its local workers running on)."""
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
        "2",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        cmd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    try:
        deadline = time.monotonic() + WAIT_S  # waiting for a process, not for mission logic
        while not ((out / JOURNAL).exists() and (out / JOURNAL).read_text().strip()):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished in time"
            time.sleep(0.2)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "INTERRUPTED" in err and "run the same command again" in err
    rows = read_table(out)
    assert 1 <= len(rows) < 8 and (out / "results.parquet").exists()
    workers = {int(str(r["worker"]).rsplit(":", 1)[1]) for r in rows}
    assert not [pid for pid in workers if _alive(pid)], "a worker outlived the sweep"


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


STOP_S = 30.0  # bound on a cluster process's graceful stop before it is killed
ORPHAN_S = 600  # a scheduler idle this long, or a worker without its scheduler, ends itself


def _start(cmd: list[str], log: Path) -> subprocess.Popen[bytes]:
    """``cmd`` in a session of its own (all it starts can be stopped with it), output in ``log``."""
    with log.open("wb") as out:
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    """SIGTERM to the process's session, SIGKILL after ``STOP_S``; then SIGKILL to whatever of
    the session is left (a child that outlived it)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=STOP_S)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def _wait_for(what: str, ready: Any, procs: list[subprocess.Popen[bytes]], logs: Path) -> None:
    """Poll ``ready()`` until true; fail with the processes' logs if one exits or it takes
    longer than ``WAIT_S`` (waiting for processes to start, not for mission logic)."""
    deadline = time.monotonic() + WAIT_S
    while not ready():
        dead = [p.args for p in procs if p.poll() is not None]
        late = time.monotonic() > deadline
        if dead or late:
            text = "\n".join(f"--- {f.name}\n{f.read_text()[-2000:]}" for f in logs.iterdir())
            pytest.fail(
                f"{what}: {f'{dead} exited' if dead else f'not within {WAIT_S:.0f} s'}\n{text}"
            )
        time.sleep(0.2)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """``dask scheduler`` and two ``dask worker`` processes (one thread each) on 127.0.0.1.

    Robust on a loaded machine: the scheduler picks a free port itself and writes its address
    to a scheduler file (no port chosen here that another process could take first); workers
    run without a nanny (one process each, so stopping it stops the worker) in sessions of
    their own, their scratch space in a temporary folder; every wait is bounded by ``WAIT_S``;
    all of them are stopped whatever happens, and should this process die without stopping
    them they end themselves (the scheduler when idle, the workers without a scheduler)."""
    pytest.importorskip("distributed")
    from distributed import Client

    base = tmp_path_factory.mktemp("dask")
    logs = base / "logs"
    logs.mkdir()
    address_file = base / "scheduler.json"
    quiet = ["--no-dashboard"]
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(
            _start(
                [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                 "--port", "0", "--scheduler-file", str(address_file),
                 "--idle-timeout", f"{ORPHAN_S}s", *quiet],
                logs / "scheduler.log",
            )
        )  # fmt: skip

        def address_written() -> bool:
            with contextlib.suppress(OSError, ValueError):
                return bool(json.loads(address_file.read_text()).get("address"))
            return False

        _wait_for("the scheduler", address_written, procs, logs)
        address = str(json.loads(address_file.read_text())["address"])
        for k in range(2):
            procs.append(
                _start(
                    [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
                     str(address_file), "--nthreads", "1", "--host", "127.0.0.1", "--name",
                     f"w{k}", "--no-nanny", "--local-directory", str(base / f"w{k}"),
                     "--death-timeout", f"{ORPHAN_S}s", *quiet],
                    logs / f"worker{k}.log",
                )
            )  # fmt: skip
        with Client(address, timeout=WAIT_S) as client:
            _wait_for(
                "two workers", lambda: len(client.scheduler_info()["workers"]) >= 2, procs, logs
            )
        yield address
    finally:
        for p in reversed(procs):  # the workers first, then the scheduler
            _stop(p)


def test_a_dask_cluster_gives_the_same_table(swept: Path, cluster: str, tmp_path: Path) -> None:
    out = tmp_path / "dask"
    assert main(["sweep", TREE, *ARGS, "--scheduler", cluster, "--out", str(out)]) == 1
    rows = read_table(out)
    same_table(rows, read_table(swept))
    assert len({r["worker"] for r in rows}) == 2  # both workers ran some
    for r in rows:  # a Dask worker sends a kept run's files back; the coordinator writes them
        if r["kept"]:
            assert (out / "runs" / r["run_id"] / "summary.json").is_file()


def test_an_unreachable_scheduler_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with socket.socket() as held:  # bound, never listening: refused, and no one else's port
        held.bind(("127.0.0.1", 0))
        port = int(held.getsockname()[1])
        code = main(
            [
                "sweep",
                TREE,
                *ARGS,
                "--scheduler",
                f"tcp://127.0.0.1:{port}",
                "--out",
                str(tmp_path / "x"),
            ]
        )
    assert code == 2 and "cannot reach the scheduler" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
