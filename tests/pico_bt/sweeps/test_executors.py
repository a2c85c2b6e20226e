"""Local workers forked from the coordinator (when safe) run the same sweep as spawned ones."""

from __future__ import annotations

import gc
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from pico_bt.cli.sweep import RUN_MODULES
from pico_bt.sweeps.engine import run_sweep
from pico_bt.sweeps.executors import LocalExecutor, start_method
from pico_bt.sweeps.table import read_table
from tests.pico_bt.sweeps.conftest import small_sweep
from tests.pico_bt.sweeps.test_sweep_runs import same_table

linux_only = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="fork is used on Linux"
)


def _modules_loaded(names: tuple[str, ...]) -> list[bool]:
    return [name in sys.modules for name in names]


@linux_only
def test_a_second_thread_makes_the_workers_spawned() -> None:
    """Forking copies a thread's locks mid-step: with any other thread alive, spawn."""
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait, daemon=True)
    thread.start()
    try:
        assert start_method() == "spawn"
    finally:
        stop.set()
        thread.join()


@linux_only
def test_forked_workers_have_what_the_coordinator_preloaded() -> None:
    forked = LocalExecutor(1, preload=RUN_MODULES, method="fork")
    spawned = LocalExecutor(1, preload=RUN_MODULES, method="spawn")
    try:
        assert list(forked.imap(_modules_loaded, [RUN_MODULES])) == [[True] * len(RUN_MODULES)]
        assert list(spawned.imap(_modules_loaded, [RUN_MODULES])) == [[False] * len(RUN_MODULES)]
    finally:
        forked.close()
        spawned.close()
    with pytest.raises(RuntimeError, match="closed"):
        list(forked.imap(_modules_loaded, [RUN_MODULES]))


def _frozen(_: object) -> int:
    return gc.get_freeze_count()


@linux_only
def test_forked_workers_inherit_a_frozen_heap_and_the_coordinator_does_not_keep_it() -> None:
    """The coordinator's objects are in the collector's permanent generation in a forked
    worker (its collections never walk them), and back in the coordinator's own after the
    fork (it collects them as before)."""
    assert gc.get_freeze_count() == 0
    forked = LocalExecutor(1, method="fork")
    try:
        assert gc.get_freeze_count() == 0
        assert list(forked.imap(_frozen, [None]))[0] > 1000
    finally:
        forked.close()
    gc.freeze()  # a heap frozen by someone else before stays frozen
    try:
        LocalExecutor(1, method="fork").close()
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
    spawned = LocalExecutor(1, method="spawn")  # a fresh interpreter: nothing inherited
    try:
        assert list(spawned.imap(_frozen, [None])) == [0]
    finally:
        spawned.close()


@linux_only
def test_forked_and_spawned_workers_write_the_same_table(swept: Path, tmp_path: Path) -> None:
    spec, inputs = small_sweep()
    run_sweep(spec, inputs, LocalExecutor(2, preload=RUN_MODULES, method="fork"), tmp_path / "f")
    same_table(read_table(tmp_path / "f"), read_table(swept))


def test_a_sweep_starts_uncollected_and_forks_its_workers_collecting(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The coordinator collects no garbage while it starts (imports, the tree), but the
    collector is back on before local workers are forked (they inherit it: a worker that never
    collected would keep every run's cycles) and after the sweep, as it was before."""
    from pico_bt.cli import main
    from pico_bt.core.problems import InputError, Problem
    from pico_bt.sweeps import engine, executors
    from tests.pico_bt.sweeps.conftest import TREE

    seen: dict[str, bool] = {}
    prepare = engine.prepare_sweep

    def preparing(*args: object, **kwargs: object) -> object:
        seen["preparing"] = gc.isenabled()
        return prepare(*args, **kwargs)  # type: ignore[arg-type]

    class Refused:
        def __init__(self, *args: object, **kwargs: object) -> None:
            seen["forking"] = gc.isenabled()
            raise InputError([Problem("--workers", None, "", "refused by the test")])

    monkeypatch.setattr(engine, "prepare_sweep", preparing)
    monkeypatch.setattr(executors, "LocalExecutor", Refused)
    assert gc.isenabled()
    words = ["sweep", TREE, "--maps", "generated:escape_room", "--seeds", "0", "--quiet"]
    assert main([*words, "--out", str(tmp_path / "s")]) == 2
    assert seen == {"preparing": False, "forking": True}
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_the_sweep_freezes_the_heap_at_exit_only() -> None:
    """``gc.freeze`` runs at the process's exit (its last collections skip the heap), not when
    the sweep returns."""
    code = (
        "import atexit, gc\n"
        "atexit.register(lambda: print('at exit', gc.get_freeze_count() > 0))\n"
        "from pico_bt.cli.sweep import _exit_uncollected\n"
        "_exit_uncollected(); _exit_uncollected()\n"
        "print('before', gc.get_freeze_count() > 0)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split("\n") == ["before False", "at exit True", ""]
