"""Whether a gap leads into a corridor, judged from its mouth point (``DriveToExit``, face on
at last): the corridor's walls seen along both sides of the exit's axis behind the gap
(``corridor_walls``), running along it (``corridor_wall_spans``). Robot frame, metres.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.perception.openings import passage_band, walls_beside

# An exit leads into a corridor 0.5-1.5 m wide: from the mouth point its walls are seen along
# both sides of the axis behind the gap, CORRIDOR_POINTS or more within CORRIDOR_PROBE (m)
# and CORRIDOR_SLACK (m) of where the gap's width puts them (a skewed corridor, a stub
# narrowing its mouth); a gap between a free-standing block and a wall has none.
CORRIDOR_PROBE = 1.5
CORRIDOR_SLACK = 0.3
CORRIDOR_POINTS = 5
# m: the corridor's walls are looked for from this far behind the gap's line on: beyond the
# far side of a small block standing at a jamb (the course's are up to 0.16 m, seen
# diagonally 0.23 m), which otherwise passes for the start of a corridor wall.
CORRIDOR_FROM = 0.3
# A corridor's wall seen from its mouth at a grazing angle is sampled sparser than a point's
# support distance (``pico_bt.core.scan.supported_mask``): its points also count when this
# many consecutive beams in a row all fall on that side's wall band (a stray pixel or a
# block's corner is one or two beams). Course seed 1764: a 0.58 m exit flush with a side
# wall, its far wall's beams 0.1-0.2 m apart, one of eleven supported.
GRAZING_RUN = 3
# m: a corridor's walls run along it: each side's wall points spread at least this far along
# the axis (``corridor_wall_spans``). A wall across the way behind a gap lies at one depth and
# fills the band's width there: course room 2532, a gap between a small block and the side
# wall 1.2 m before the room's far wall, its points 0.03 m along, driven into and followed to
# that wall three times (36 s) as the way out. The true exits' least on course rooms 0-29 and
# 1430, 1524, 1742, 1764, 1879, 1930, 2205, from their mouth points: 0.78 m.
CORRIDOR_SPAN = 0.4


def corridor_walls(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
) -> tuple[int, int]:
    """(left, right): ``walls_beside``'s wall points behind a gap (the same band, robot
    frame), each side also counting its points in a row of ``GRAZING_RUN`` or more
    consecutive beams within the band, supported or not."""
    left, right = walls_beside(points, origin, direction, half_width, depth, slack, start)
    if len(points) < GRAZING_RUN:
        return left, right
    _, sides = _corridor_wall_points(points, origin, direction, half_width, depth, slack, start)
    return max(left, int(np.count_nonzero(sides[0]))), max(right, int(np.count_nonzero(sides[1])))


def corridor_wall_spans(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
) -> tuple[float, float]:
    """(left, right): how far along the line from ``origin`` along ``direction`` each side's
    ``corridor_walls`` points spread (m, between their 10th and 90th percentiles; 0 for
    fewer than two): a corridor's wall runs along it, a wall across the way lies at one
    depth."""
    along, sides = _corridor_wall_points(points, origin, direction, half_width, depth, slack, start)
    spans = []
    for side in sides:
        a = along[side]
        spans.append(float(np.percentile(a, 90) - np.percentile(a, 10)) if len(a) > 1 else 0.0)
    return spans[0], spans[1]


def _corridor_wall_points(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
) -> tuple[FloatArray, tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]]:
    """Each point's distance along the line, and which points ``corridor_walls`` counts on
    its left and on its right."""
    band, across = passage_band(points.xy, origin, direction, half_width, depth, slack, start)
    u = np.asarray(direction, dtype=float)
    along = (points.xy - np.asarray(origin, dtype=float)) @ (u / float(np.hypot(*u)))
    supported = supported_mask(points)
    sides = []
    for side in (across > 0, across < 0):
        on = band & side
        sides.append(on & (_in_runs(on, points.index, GRAZING_RUN) | supported))
    return along, (sides[0], sides[1])


def _in_runs(
    mask: npt.NDArray[np.bool_], index: npt.NDArray[np.int64], run: int
) -> npt.NDArray[np.bool_]:
    """Which of ``mask``'s points lie in a row of ``run`` or more set points of consecutive
    beams (``index``, the beam numbers in order)."""
    follows = np.zeros(len(mask), dtype=bool)  # set, and the beam before it is set too
    follows[1:] = mask[1:] & mask[:-1] & (np.diff(index) == 1)
    run_id = np.cumsum(mask & ~follows) * mask
    lengths = np.bincount(run_id)
    return mask & (lengths[run_id] >= run)
