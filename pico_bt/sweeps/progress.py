"""A sweep's progress bar (rich): runs done of all, successes and failures, rate and ETA."""

from __future__ import annotations

import sys
from typing import Any


class SweepProgress:
    """A live bar on a terminal; without one, a line per tenth of the sweep."""

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self._bar: Any = None
        self._task: Any = None
        self.ok = 0
        self.failed = 0
        self.total = 0
        self.done = 0

    def start(self, total: int, skipped: int, workers: int, where: str) -> None:
        self.total, self.done = total, skipped
        if not self.enabled:
            return
        print(
            f"sweep: {total} runs ({skipped} done before) on {where} ({workers} at a time)",
            file=sys.stderr,
        )
        if not self.tty:
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[tally]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
        )
        self._bar.start()
        self._task = self._bar.add_task("sweep", total=total, completed=skipped, tally="")

    def advance(self, row: dict[str, Any]) -> None:
        self.done += 1
        if row.get("success"):
            self.ok += 1
        else:
            self.failed += 1
        if not self.enabled:
            return
        tally = f"ok {self.ok}  failed {self.failed}"
        if self._bar is not None:
            self._bar.update(self._task, advance=1, tally=tally)
        elif self.total and (self.done * 10 // self.total) != ((self.done - 1) * 10 // self.total):
            print(f"sweep: {self.done}/{self.total} runs, {tally}", file=sys.stderr)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
