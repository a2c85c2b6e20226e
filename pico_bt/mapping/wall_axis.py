"""The building's axis as its mapped wall lines run (for ``pico_bt.mapping.regions``).

The axis the segmentation is given is the one measured at the start (a few scans of the
first stretch of floor). Over a whole run the map the localiser builds can lie a degree
or more off it, up to 3.6 degrees on the course's grids. Along such an axis, a trace over
a 1.3 m doorway drifts a cell or more beside the line it goes on from. It then misses
the door's far jamb, which may itself stand a cell off the near one's line. An arm 6 m
long also looks 0.4 m wider in a box along that axis than it is. Four held-out course runs
stopped ``rooms_unseen``, "too long for one room", this way:

- generated course 11641: the axis 1.1 deg off. The trace off C's jamb passed D's far
  jamb and ran 2.2 m along D's wall. Through that cut, wider than a door, C and D were
  one room.
- 12605: 2.2 deg off. D's door to F was not cut, and D's south half and F were one region.
- 12651: 2.2 deg off. A's door to D was missed as in 11641.
- 11630: 3.6 deg off. The T's branch, 6.6 m long, was 1.56 m wide along the axis, and
  its band no longer matched the branch's first piece; it was taken for a room.

So the axis the segmentation works in is the given one, turned by the length-weighted
median of how far the long mapped lines lie off it. Only lines within
``AXIS_TOLERANCE`` of an axis count: slanted clutter does not.

Pure numpy; global frame, radians.
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.io import FloatArray

# rad: a wall line this close to the axis given (or the one across it) tells its direction:
# the tolerance of a wall line that cuts
from pico_bt.mapping.wall_cuts import AXIS_TOLERANCE

# m: lines this long or more: a fitted line's direction is known to a cell over its length
# (2 deg over 1.5 m); jambs and clutter, shorter, are left out
AXIS_LINE_MIN = 1.5
# fewer such lines leave the axis as given (too little wall seen to tell it better)
AXIS_MIN_LINES = 3
# passes: the lines within the tolerance are chosen again about the axis of the first pass
AXIS_PASSES = 2


def _offsets(walls: FloatArray, axis: float) -> tuple[FloatArray, FloatArray]:
    """Per wall line, its angle off the nearer of ``axis`` and the axis across it (rad,
    within +-45 deg) and its length (m)."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    d = w[:, 2:4] - w[:, 0:2]
    angle = np.arctan2(d[:, 1], d[:, 0]) - axis
    off = (angle + math.pi / 4) % (math.pi / 2) - math.pi / 4
    return off, np.hypot(d[:, 0], d[:, 1])


def wall_axis(walls: FloatArray, axis: float) -> float:
    """The building's axis (rad) as the mapped wall lines run (module docstring).
    ``walls`` is ``(n, 4)`` lines x1, y1, x2, y2 (m). ``axis`` is the axis given,
    returned unchanged when fewer than ``AXIS_MIN_LINES`` long lines lie near it."""
    for _ in range(AXIS_PASSES):
        off, length = _offsets(walls, axis)
        keep = (length >= AXIS_LINE_MIN) & (np.abs(off) <= AXIS_TOLERANCE)
        if int(np.count_nonzero(keep)) < AXIS_MIN_LINES:
            return axis
        order = np.argsort(off[keep])
        weight = np.cumsum(length[keep][order])
        median = float(off[keep][order][int(np.searchsorted(weight, weight[-1] / 2))])
        axis += median
    return axis
