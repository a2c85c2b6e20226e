"""The progress display of a run: a live bar on a terminal, sparse lines elsewhere.

On a terminal, a ``rich`` progress bar that fits the terminal's width: the mission's own
progress (``Mission.progress``: a fraction and a few words; a pulsing bar when the mission
cannot tell), sim time, phase and the running node with its feedback, cut to fit with an
ellipsis. A run that succeeds ends at 100 %. Without a terminal (a log file, CI), one plain
line per ``PROGRESS_EVERY_SIM_S`` of sim time. The wall clock paces the redraws only, never
the run.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Mapping
from typing import Any, TextIO

from pico_bt.core import keys
from pico_bt.runtime.runner import TickInfo

PROGRESS_EVERY_WALL_S = 0.1  # a terminal progress bar is redrawn at most this often
PROGRESS_EVERY_SIM_S = 10.0  # without a terminal, one progress line per this much sim time

MissionProgress = Callable[[Mapping[str, Any]], tuple[float | None, str]]


def _none(_: Mapping[str, Any]) -> tuple[float | None, str]:
    return None, ""


class Progress:
    """A run observer that shows how far the run is (see the module docstring)."""

    def __init__(
        self,
        enabled: bool,
        time_limit: float,
        mission_progress: MissionProgress = _none,
        stream: TextIO | None = None,
    ) -> None:
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.time_limit = time_limit
        self.mission_progress = mission_progress
        self.last_wall = 0.0
        self.last_sim = -math.inf
        self._bar: Any = None
        self._task: Any = None
        self._shown = 0.0  # the furthest fraction shown: the bar never moves back

    def _start_bar(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, TaskProgressColumn, TextColumn
        from rich.progress import Progress as RichProgress

        console = Console(file=self.stream)
        self._bar = RichProgress(
            BarColumn(bar_width=20),
            TaskProgressColumn(),
            TextColumn("{task.description}", markup=False),
            console=console,
            auto_refresh=False,  # redrawn from the run's ticks, no thread
            transient=False,
            expand=False,
        )
        self._task = self._bar.add_task("", total=None)
        self._bar.start()

    def __call__(self, info: TickInfo) -> None:
        if not self.enabled:
            return
        if self.tty:
            now = time.monotonic()  # display pacing only, never mission logic
            if now - self.last_wall < PROGRESS_EVERY_WALL_S:
                return
            self.last_wall = now
        elif info.time - self.last_sim < PROGRESS_EVERY_SIM_S:
            return
        self.last_sim = info.time
        fraction, words = self.mission_state()
        line = self.describe(info, words)
        if self.tty:
            if self._bar is None:
                self._start_bar()
            self._bar.update(
                self._task,
                total=None if fraction is None else 1.0,
                completed=fraction or 0.0,
                description=self.fit(line),
            )
            self._bar.refresh()
        else:
            share = "--" if fraction is None else f"{fraction:4.0%}"
            self.stream.write(f"[{share}] {line}\n")
            self.stream.flush()

    def mission_state(self) -> tuple[float | None, str]:
        from py_trees.blackboard import Blackboard

        fraction, words = self.mission_progress(Blackboard.storage)
        if fraction is not None:
            # a mission's own estimate can fall (rooms found after others were explored make
            # the share of explored ones smaller); the bar holds its furthest point, the words
            # say the current count
            self._shown = max(self._shown, min(1.0, max(0.0, float(fraction))))
            fraction = self._shown
        return fraction, words

    def fit(self, line: str) -> str:
        """``line`` cut with an ellipsis to the room the terminal leaves beside the bar."""
        width = self._bar.console.width if self._bar is not None else 80
        room = max(10, width - 28)  # the bar (20) and its percentage take the rest
        return line if len(line) <= room else line[: room - 1] + "…"

    def describe(self, info: TickInfo, words: str = "") -> str:
        from py_trees.blackboard import Blackboard

        phase = Blackboard.storage.get(keys.PHASE, "") or "-"
        tip = info.tree.tip()
        state = f"{tip.name}: {tip.feedback_message}" if tip is not None else "-"
        mission = f" ({words})" if words else ""
        return f"t={info.time:6.1f} s  tick {info.tick:5d}  {phase}{mission}  |  {state}"

    def close(self, success: bool = False) -> None:
        """End the display; a successful run shows 100 % on a terminal before it goes."""
        if not self.enabled:
            return
        if not self.tty:
            if success:
                self.stream.write("[100%] the tree succeeded\n")
                self.stream.flush()
            return
        if self._bar is None:
            return
        if success:
            self._bar.update(self._task, total=1.0, completed=1.0)
            self._bar.refresh()
        self._bar.stop()
        self._bar = None
