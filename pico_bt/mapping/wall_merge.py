"""Wall segments accumulated from fitted lines: collinear, overlapping ones become one.

``merge_walls`` adds global lines to the walls mapped so far (``pico_bt.mapping.localisation``
matches scans against them). Pure functions on numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.geometry import segment_distances
from pico_bt.core.io import FloatArray


@dataclass(frozen=True)
class WallMergeParams:
    max_angle: float = 0.05  # rad (~3 deg): segments this parallel may be one wall
    max_offset: float = 0.05  # m, the world-model margin: lateral distance still one wall
    max_gap: float = (
        0.1  # m, end-to-end gap bridged; far below a door (>= 0.5 m) so doors stay open
    )
    min_length: float = 0.1  # m, shorter fitted lines are not added


def _unit(seg: FloatArray) -> FloatArray:
    d = seg[2:4] - seg[0:2]
    return np.asarray(d / max(float(np.hypot(*d)), 1e-12))


def _same_wall(a: FloatArray, b: FloatArray, p: WallMergeParams) -> bool:
    ua, ub = _unit(a), _unit(b)
    if abs(float(ua[0] * ub[1] - ua[1] * ub[0])) > math.sin(p.max_angle):
        return False
    la = float(np.hypot(*(a[2:4] - a[0:2])))
    lb = float(np.hypot(*(b[2:4] - b[0:2])))
    longer, shorter = (a, b) if la >= lb else (b, a)
    u = _unit(longer)
    n = np.array([-u[1], u[0]])
    off = [abs(float(n @ (shorter[k : k + 2] - longer[0:2]))) for k in (0, 2)]
    if max(off) > p.max_offset:
        return False
    s0 = sorted([float(u @ (longer[k : k + 2] - longer[0:2])) for k in (0, 2)])
    s1 = sorted([float(u @ (shorter[k : k + 2] - longer[0:2])) for k in (0, 2)])
    gap = max(s0[0], s1[0]) - min(s0[1], s1[1])  # > 0: apart by that much; <= 0: overlapping
    return gap <= p.max_gap


def _merge_two(a: FloatArray, b: FloatArray) -> FloatArray:
    la = float(np.hypot(*(a[2:4] - a[0:2])))
    lb = float(np.hypot(*(b[2:4] - b[0:2])))
    ua, ub = _unit(a), _unit(b)
    if ua @ ub < 0:
        ub = -ub
    u = ua * la + ub * lb
    u = u / max(float(np.hypot(*u)), 1e-12)
    centre = ((a[0:2] + a[2:4]) / 2 * la + (b[0:2] + b[2:4]) / 2 * lb) / max(la + lb, 1e-12)
    ends = np.array([a[0:2], a[2:4], b[0:2], b[2:4]])
    s = (ends - centre) @ u
    return np.concatenate([centre + s.min() * u, centre + s.max() * u])


def merge_walls(
    walls: FloatArray, lines: FloatArray, params: WallMergeParams = WallMergeParams()
) -> FloatArray:
    """Accumulate global lines into wall segments: collinear overlapping ones become one.

    A new line joins every wall it lies on (parallel within ``max_angle``, within
    ``max_offset`` laterally, overlapping or within ``max_gap`` end to end); the merged wall
    is the length-weighted mean line spanning all their end points. Lines shorter than
    ``min_length`` are dropped. Returns a new ``(M', 4)`` array.
    """
    out = [np.asarray(w, dtype=float) for w in np.asarray(walls, dtype=float).reshape(-1, 4)]
    for line in np.asarray(lines, dtype=float).reshape(-1, 4):
        if float(np.hypot(*(line[2:4] - line[0:2]))) < params.min_length:
            continue
        seg = line
        merged = True
        while merged:
            merged = False
            # ``_same_wall`` decides, in the walls' order; the walls it surely refuses (far
            # from parallel, or too far apart) are left out of the asking at once
            for i in _may_be_same_wall(out, seg, params).nonzero()[0]:
                w = out[i]
                if _same_wall(w, seg, params):
                    seg = _merge_two(w, seg)
                    del out[i]
                    merged = True
                    break
        out.append(seg)
    return np.asarray(out, dtype=float).reshape(-1, 4)


# Round-off allowance of ``_may_be_same_wall`` over ``_same_wall``'s own arithmetic (which
# differs from it by a few 1e-16): far below any tolerance, far above any round-off.
SAME_WALL_SLACK = 1e-9


def _may_be_same_wall(walls: list[FloatArray], seg: FloatArray, p: WallMergeParams) -> np.ndarray:
    """Per wall, False where ``_same_wall(wall, seg, p)`` is surely False, by two necessary
    conditions computed for all walls at once: directions within ``max_angle`` (the same test)
    and segments within ``max_offset + max_gap`` of each other (a shorter segment within
    ``max_offset`` of the longer one's line and within ``max_gap`` of it along that line has
    an end that close to it)."""
    if not walls:
        return np.zeros(0, dtype=bool)
    w = np.asarray(walls).reshape(-1, 4)
    d = w[:, 2:4] - w[:, 0:2]
    u = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    ub = _unit(seg)
    parallel = np.abs(u[:, 0] * ub[1] - u[:, 1] * ub[0]) <= math.sin(p.max_angle) + SAME_WALL_SLACK
    near = _segment_distances(w, seg) <= p.max_offset + p.max_gap + SAME_WALL_SLACK
    return np.asarray(parallel & near)


def _segment_distances(w: FloatArray, seg: FloatArray) -> FloatArray:
    """Per segment of ``w`` (M, 4), the smallest of the four distances from an end of one
    of it and ``seg`` (4,) to the other (what ``_may_be_same_wall`` bounds: an end near the
    other segment; not less than the segments' distance, more where they cross)."""
    ends_to_seg = segment_distances(w.reshape(-1, 2), seg)  # (2M, 1): w's ends, in turn
    seg_ends_to_w = segment_distances(seg.reshape(2, 2), w)  # (2, M)
    return np.minimum.reduce(
        [ends_to_seg[0::2, 0], ends_to_seg[1::2, 0], seg_ends_to_w[0], seg_ends_to_w[1]]
    )
