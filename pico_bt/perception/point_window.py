"""A rolling window of point sets (the last few scans' points): kept as contiguous x and y
columns, oldest set first, so that adding a set and dropping the oldest costs only the new
points (amortised), not a copy of the whole window, and a distance test reads two
contiguous columns.

Pure numpy; no frame is assumed (the caller keeps every set in one frame).
"""

from __future__ import annotations

from collections import deque

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import IntArray

# points the buffers hold at least: a window of 50 scans of ~300 points fits from the start
MIN_CAPACITY = 1 << 15


class PointWindow:
    """The points of the last ``size`` sets added, in the order they came (oldest set first,
    each set's rows in its order)."""

    def __init__(self, size: int) -> None:
        if size < 1:
            raise ValueError(f"a point window holds at least one set (got size {size})")
        self.size = size
        self._counts: deque[int] = deque()  # points of each set in the window, oldest first
        self._x = np.empty(MIN_CAPACITY)
        self._y = np.empty(MIN_CAPACITY)
        self._lo = 0  # the window is self._x[_lo:_hi] (and _y)
        self._hi = 0

    def add(self, xy: FloatArray) -> None:
        """Append the points ``(n, 2)`` as the newest set, dropping the oldest beyond ``size``."""
        n = len(xy)
        self._counts.append(n)
        if len(self._counts) > self.size:
            self._lo += self._counts.popleft()
        if self._hi + n > len(self._x):  # no room after the window: move it to the front
            live = self._hi - self._lo
            cap = max(2 * (live + n), MIN_CAPACITY)
            x, y = np.empty(cap), np.empty(cap)
            x[:live] = self._x[self._lo : self._hi]
            y[:live] = self._y[self._lo : self._hi]
            self._x, self._y, self._lo, self._hi = x, y, 0, live
        self._x[self._hi : self._hi + n] = xy[:, 0]
        self._y[self._hi : self._hi + n] = xy[:, 1]
        self._hi += n

    def __len__(self) -> int:
        return self._hi - self._lo

    def columns(self) -> tuple[FloatArray, FloatArray]:
        """The window's x and y columns (read-only views: valid until the next ``add``)."""
        x, y = self._x[self._lo : self._hi], self._y[self._lo : self._hi]
        x.flags.writeable = y.flags.writeable = False
        return x, y

    def stack(self) -> FloatArray:
        """The window's points as one ``(N, 2)`` array (a copy)."""
        x, y = self.columns()
        return np.column_stack([x, y])

    def nearer(self, cx: float, cy: float, limit2: float) -> IntArray:
        """Positions (in the window's order) of the points whose squared distance to
        ``(cx, cy)``, ``(x - cx)^2 + (y - cy)^2`` in that order of operations, is below
        ``limit2``."""
        x, y = self.columns()
        d2 = x - cx
        d2 *= d2
        dy = y - cy
        dy *= dy
        d2 += dy
        return (d2 < limit2).nonzero()[0]
