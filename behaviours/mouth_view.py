"""The exit corridor's walls as seen from the mouth point (``escape.DriveToExit``'s last
check before it hands over): how many of their points the scan holds on each side, and
whether a side that shows too few was seen at all (its beams returned nothing: a hand on the
laser, ``blanked_sector``), so that what was not seen is not judged "no corridor"."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.perception.openings import passage_band, walls_beside

# A corridor's wall seen from its mouth at a grazing angle is sampled sparser than a point's
# support distance (``pico_bt.core.scan.supported_mask``): its points also count when this
# many consecutive beams in a row all fall on that side's wall band (a stray pixel or a
# block's corner is one or two beams). Course seed 1764: a 0.58 m exit flush with a side
# wall, its far wall's beams 0.1-0.2 m apart, one of eleven supported.
GRAZING_RUN = 3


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
    band, across = passage_band(points.xy, origin, direction, half_width, depth, slack, start)
    supported = supported_mask(points)
    counts = []
    for side in (across > 0, across < 0):
        on = band & side
        runs = _in_runs(on, points.index, GRAZING_RUN)
        counts.append(int(np.count_nonzero(on & (runs | supported))))
    return max(left, counts[0]), max(right, counts[1])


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


# A side of the band whose beams more than this share returned nothing (no range at all,
# not a far one) was not seen: its count says nothing of the wall. A real wall 0.25-0.75 m
# beside the axis and at most 1.5 m on returns nearly every beam; the blanked sector of a
# hand on the laser returns none (escape 5738: the left wall's 40 deg blanked at the mouth).
UNSEEN_SHARE = 0.5


def band_beams(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
    side: float,
) -> tuple[int, int]:
    """(beams, returned): how many of the scan's beams point into the wall band on the
    ``side`` (> 0: left) of the line from ``origin`` along ``direction`` (``passage_band``'s
    band, robot frame), and how many of them returned a range."""
    if points.n_beams == 0:
        return 0, 0
    u = np.asarray(direction, dtype=float)
    u = u / float(np.hypot(*u))
    m = np.array([-u[1], u[0]]) * math.copysign(1.0, side)
    o = np.asarray(origin, dtype=float)
    lateral = (max(half_width - slack, 0.0), half_width + slack)
    corners = np.array([o + u * a + m * lat for a in (start, depth) for lat in lateral])
    bearings = np.arctan2(corners[:, 1], corners[:, 0])
    lo = math.ceil((float(bearings.min()) - points.angle_min) / points.angle_increment)
    hi = math.floor((float(bearings.max()) - points.angle_min) / points.angle_increment)
    lo, hi = max(lo, 0), min(hi, points.n_beams - 1)
    if hi < lo:
        return 0, 0
    returned = int(np.count_nonzero((points.index >= lo) & (points.index <= hi)))
    return hi - lo + 1, returned


def unseen_side(
    points: ScanPoints,
    origin: FloatArray,
    direction: FloatArray,
    half_width: float,
    depth: float,
    slack: float,
    start: float,
    side: float,
) -> bool:
    """Whether most beams toward that side's wall band (``band_beams``) returned nothing."""
    beams, returned = band_beams(points, origin, direction, half_width, depth, slack, start, side)
    return beams > 0 and beams - returned > UNSEEN_SHARE * beams
