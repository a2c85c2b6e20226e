"""The speed work on ``perceive`` (issue 11) changes no answer: on every scan of a real
recording, the nearest walls the localisation finds, the JSON lines and the doors on the
picture are the very bits the direct computations below give.

The direct computations are the plain forms the fast code replaced: the candidates' wall
segments taken from the walls themselves and the foot points computed from their end points
(``nearest_walls``), each group of numbers rounded on its own (``as_json``), each door's
jambs placed with ``transform_points`` (the picture).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

import pico_bt.mapping.localisation as loc
from pico_bt.mapping.localisation import (
    BRUTE_FORCE_PAIRS,
    CANDIDATES,
    SAMPLE_SPACING,
    Correspondences,
    WallIndex,
    transform_points,
)
from pico_bt.recordings import open_recording
from pico_bt.recordings.perceive import DIGITS, Perceived, as_json, perceive_scans
from pico_bt.recordings.picture import _door_ends
from tests.pico_bt.recordings.test_carmen import carmen_log

SCANS = 120  # of the ACES log: about 120 matches against maps of 500-1500 polyline segments


def direct_nearest_walls(index: WallIndex, q: np.ndarray, reach: float) -> Correspondences:
    """``nearest_walls`` computed from the walls' end points, candidate by candidate."""
    n, w = len(q), index.walls
    qx, qy = q[:, 0:1], q[:, 1:2]
    if index.tree is None or n * len(w) <= BRUTE_FORCE_PAIRS:
        cand = np.broadcast_to(np.arange(len(w)), (n, len(w)))
        valid = np.ones(cand.shape, dtype=bool)
    else:
        upper = reach + SAMPLE_SPACING if np.isfinite(reach) else np.inf
        _, idx = index.tree.query(q, k=CANDIDATES, distance_upper_bound=upper)
        valid = idx < len(index.sample_segment)
        cand = np.where(
            valid, index.sample_segment[np.minimum(idx, len(index.sample_segment) - 1)], 0
        )
    seg_w = w[cand]
    ax, ay = seg_w[..., 0], seg_w[..., 1]
    dx, dy = seg_w[..., 2] - ax, seg_w[..., 3] - ay
    len2 = dx * dx + dy * dy
    t_all = ((qx - ax) * dx + (qy - ay) * dy) / np.where(len2 > 0.0, len2, 1.0)
    t_all = np.clip(t_all, 0.0, 1.0)
    ex, ey = qx - (ax + t_all * dx), qy - (ay + t_all * dy)
    d2_all = np.where(valid, ex * ex + ey * ey, np.inf)
    rows = np.arange(n)
    k = np.argmin(d2_all, axis=1)
    seg, t, d2 = cand[rows, k], t_all[rows, k], d2_all[rows, k]
    dist = np.sqrt(d2)
    seg = np.where(np.isfinite(dist) & (dist <= reach), seg, -1)
    dist = np.where(seg >= 0, dist, np.inf)
    s = w[np.maximum(seg, 0)]
    sdx, sdy = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
    closest = np.column_stack([s[:, 0] + t * sdx, s[:, 1] + t * sdy])
    to = q - closest
    lq = np.hypot(to[:, 0], to[:, 1])
    use_dir = ((t <= 0.0) | (t >= 1.0)) & (lq > 1e-6)
    norm = np.maximum(np.hypot(sdx, sdy), 1e-12)
    lq = np.maximum(lq, 1e-12)
    normal = np.column_stack(
        [
            np.where(use_dir, to[:, 0] / lq, -sdy / norm),
            np.where(use_dir, to[:, 1] / lq, sdx / norm),
        ]
    )
    return Correspondences(seg, closest, normal, dist)


def direct_json(p: Perceived) -> dict[str, Any]:
    """``as_json`` rounding each group of numbers on its own."""

    def r(v: Any) -> Any:
        return np.round(np.asarray(v, dtype=float), DIGITS).tolist()

    s, f, o = p.scan, p.features, p.scan.odometry
    return {
        "i": p.index,
        "t": round(s.laser.timestamp, 6),
        "beams": len(s.laser.ranges),
        "valid": p.valid,
        "odometry": None if o is None else r([o.x, o.y, o.a]),
        "pose": None if p.pose is None else r(p.pose),
        "match": p.match,
        "reference": None if s.reference is None else r(s.reference),
        "lines": [r([*ln.start, *ln.end, ln.rms]) for ln in f.lines],
        "corners": [[*r(c.xy), c.kind.value] for c in f.corners],
        "doors": [r([*d.first, *d.second, d.width]) for d in f.doors],
        "furthest": None if p.furthest is None else r(p.furthest.xy),
    }


@pytest.fixture(scope="module")
def run() -> tuple[list[Perceived], list[tuple[WallIndex, np.ndarray, float, Correspondences]]]:
    """The first ``SCANS`` scans of the ACES log perceived and localised, with every
    nearest-wall query the localisation made and its answer."""
    rec = open_recording(carmen_log("aces-corrected.log.gz"))
    rec = dataclasses.replace(rec, scans=rec.scans[:SCANS])
    queries = []
    fast = loc.nearest_walls

    def recorded(index: WallIndex, q: np.ndarray, reach: float = np.inf) -> Correspondences:
        c = fast(index, q, reach)
        queries.append((index, q.copy(), reach, c))
        return c

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(loc, "nearest_walls", recorded)
        kept = list(perceive_scans(rec))
    return kept, queries


def test_every_nearest_wall_query_of_a_recording_has_the_direct_answer(run: Any) -> None:
    kept, queries = run
    assert len(queries) > 10 * len(kept)  # the ICP iterations of about one match a scan
    kd = sum(i.tree is not None and len(q) * len(i) > BRUTE_FORCE_PAIRS for i, q, _, _ in queries)
    assert kd > len(queries) // 2  # mostly the k-d tree branch, the one whose terms are gathered
    for index, q, reach, got in queries:
        want = direct_nearest_walls(index, q, reach)
        for name in ("segment", "closest", "normal", "distance"):
            a, b = getattr(got, name), getattr(want, name)
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name


def test_every_json_line_of_a_recording_has_the_direct_rounding(run: Any) -> None:
    kept, _ = run
    assert sum(len(p.features.lines) for p in kept) > len(kept)
    assert any(p.features.doors for p in kept) and any(p.pose is not None for p in kept)
    for p in kept:
        assert as_json(p) == direct_json(p)


def test_the_pictures_doors_are_placed_as_transform_points_places_them(run: Any) -> None:
    kept, _ = run
    pose = np.array([p.pose for p in kept], dtype=float)
    want = [
        transform_points(q, np.vstack([d.first, d.second]))
        for p, q in zip(kept, pose, strict=True)
        for d in p.features.doors
    ]
    got = _door_ends(kept, pose)
    assert len(want) > 10 and got.tobytes() == np.vstack(want).tobytes()
