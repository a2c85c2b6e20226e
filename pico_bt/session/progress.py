"""The progress display of a run: a live line on a terminal, sparse lines elsewhere."""

from __future__ import annotations

import math
import sys
import time

from pico_bt.core import keys
from pico_bt.runtime.runner import TickInfo

PROGRESS_EVERY_WALL_S = 0.1  # a terminal progress line is redrawn at most this often
PROGRESS_EVERY_SIM_S = 10.0  # without a terminal, one progress line per this much sim time


class Progress:
    """A live progress line on a terminal (sim time, phase, state), sparse lines elsewhere."""

    def __init__(self, enabled: bool, time_limit: float) -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.time_limit = time_limit
        self.last_wall = 0.0
        self.last_sim = -math.inf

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
        line = self.describe(info)
        if self.tty:
            sys.stderr.write("\r\x1b[2K" + line[:160])
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def describe(self, info: TickInfo) -> str:
        from py_trees.blackboard import Blackboard

        phase = Blackboard.storage.get(keys.PHASE, "") or "-"
        tip = info.tree.tip()
        state = f"{tip.name}: {tip.feedback_message}" if tip is not None else "-"
        frac = min(1.0, info.time / self.time_limit) if self.time_limit else 0.0
        bar = "#" * int(frac * 20) + "." * (20 - int(frac * 20))
        return f"[{bar}] t={info.time:6.1f} s  tick {info.tick:5d}  {phase}  |  {state}"

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\r\x1b[2K")
            sys.stderr.flush()
