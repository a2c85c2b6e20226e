"""Where a sweep's jobs run: local worker processes, or a Dask distributed cluster.

Both are long-lived workers: a process imports pico-bt once and runs job after job, so no
run pays a start-up. ``imap`` hands every item to the workers at once and returns an iterator
of the results as they finish (in any order: the table sorts them); ``close`` stops what is
still running (Ctrl-C).

* ``LocalExecutor(workers=N)``: a ``multiprocessing`` pool of N processes that ignore SIGINT
  (the coordinator handles Ctrl-C and terminates them). On Linux, while the coordinator runs
  no other thread, they are *forked* from it once it has imported what a run needs
  (``preload``), so a worker starts in milliseconds instead of importing pico-bt again (about
  2 s of CPU here, paid per worker per sweep), from a frozen heap (``gc.freeze``: a worker's
  collections skip the inherited objects, 0.31 -> 0.09 s of collection over 12 escape runs,
  and copy fewer of their pages); otherwise (another thread alive, which a fork
  would copy mid-step, or a platform without a safe fork) they are spawned. The pool starts
  when the executor is made: make it before starting a display thread.
* ``DaskExecutor(address)``: a ``distributed.Client`` on a running scheduler
  (``dask scheduler`` + ``dask worker tcp://HOST:8786 --nthreads 1`` per process wanted);
  ``check_versions`` refuses workers whose pico-bt differs from the coordinator's.
"""

from __future__ import annotations

import gc
import importlib
import multiprocessing
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Protocol

from pico_bt.core.problems import InputError, Problem
from pico_bt.sweeps.worker import code_version


class Executor(Protocol):
    """Runs ``fn(item)`` for many items in worker processes."""

    workers: int
    local: bool  # the workers run on this machine (they write on the sweep folder's disk)

    def imap(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]: ...

    def close(self) -> None: ...


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def start_method() -> str:
    """``fork`` where it is safe here (Linux, this process runs one thread), else ``spawn``."""
    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return "fork"
    return "spawn"


def _forked_pool(ctx: Any, workers: int) -> Any:
    """A pool forked from a frozen heap: every object the coordinator made so far (pico-bt's
    modules, the tree, the inputs) goes to the collector's permanent generation before the
    fork and back after it, so a worker's collections never walk (and so never write to,
    copying the page) the inherited objects, as ``gc.freeze``'s documentation advises."""
    # no gc.collect() first: it takes 0.05 s of the coordinator's start (82k objects with the
    # larger of the two bundled trees loaded) to free about 5k objects a worker then keeps
    ours = gc.get_freeze_count() == 0  # a heap someone else froze stays frozen after
    gc.freeze()
    try:
        return ctx.Pool(workers, initializer=_ignore_sigint)
    finally:
        if ours:  # the coordinator collects as before; a worker the pool forks again (one
            gc.unfreeze()  # that died) inherits an unfrozen heap: slower collections


class LocalExecutor:
    """N worker processes on this machine, started at once (see the module's docstring)."""

    local = True

    def __init__(
        self, workers: int, preload: Iterable[str] = (), method: str | None = None
    ) -> None:
        if workers < 1:
            raise ValueError(f"need at least one worker, got {workers}")
        self.workers = workers
        self.method = method or start_method()
        if self.method == "fork":
            for name in preload:  # imported once here, inherited by every worker
                importlib.import_module(name)
        ctx = multiprocessing.get_context(self.method)
        if self.method == "fork":
            self._pool: Any = _forked_pool(ctx, workers)
        else:
            self._pool = ctx.Pool(workers, initializer=_ignore_sigint)

    def imap(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        if self._pool is None:
            raise RuntimeError("this executor was closed")
        # handed to the workers now, not at the first next(): the caller may do its own work
        # (load the table's writer) while the first runs go
        return self._results(self._pool.imap_unordered(fn, items, chunksize=1))

    def _results(self, results: Iterator[Any]) -> Iterator[Any]:
        try:
            yield from results
            self._pool.close()
            self._pool.join()
            self._pool = None
        finally:
            self.close()  # the consumer stopped early (an error): stop the workers too

    def close(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None


class DaskExecutor:
    """The workers of a Dask distributed cluster (``distributed.Client(address)``)."""

    local = False  # even on 127.0.0.1: a worker may be anywhere, with no shared folder

    def __init__(self, address: str, timeout_s: float = 10.0) -> None:
        from distributed import Client

        try:
            self.client = Client(address, timeout=timeout_s, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise InputError(
                [Problem("--scheduler", None, address, f"cannot reach the scheduler: {exc}")]
            ) from None
        self._futures: list[Any] = []
        self.workers = self._count()
        if self.workers == 0:
            self.client.close()
            raise InputError(
                [Problem("--scheduler", None, address, "the scheduler has no workers yet")]
            )
        self.check_versions()

    def _count(self) -> int:
        info = self.client.scheduler_info(n_workers=-1)
        return sum(int(w.get("nthreads", 1)) for w in info["workers"].values())

    def check_versions(self) -> None:
        """Every worker runs the coordinator's pico-bt (version and source hash)."""
        mine = code_version()
        theirs = self.client.run(code_version)
        wrong = {addr: v for addr, v in theirs.items() if v != mine}
        if wrong:
            self.client.close()
            raise InputError(
                [
                    Problem(
                        "--scheduler",
                        None,
                        addr,
                        f"worker runs pico-bt {v}, this machine {mine}: install the same code",
                    )
                    for addr, v in sorted(wrong.items())
                ]
            )

    def imap(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        self._futures = [self.client.submit(fn, item, pure=False) for item in items]
        return self._results()

    def _results(self) -> Iterator[Any]:
        from distributed import as_completed

        for future in as_completed(self._futures, loop=self.client.loop):
            result = future.result()
            future.release()
            yield result
        self._futures = []

    def close(self) -> None:
        if self._futures:
            self.client.cancel(self._futures)
            self._futures = []
        self.client.close()
