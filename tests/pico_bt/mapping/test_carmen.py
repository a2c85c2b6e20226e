"""Localisation on real data: the CARMEN logs of ``../shared/data/carmen`` (SOURCES.md).

Each FLASER scan is paired with the odometry before it and matched against a local map made
of the last keyframe scans (PL-ICP's reference polylines, placed with their corrected
poses). The corrected track is compared with the logs' SLAM-corrected poses, as raw
odometry is, after aligning both to the first corrected pose.

What the logs hold (found by reading them, beyond SOURCES.md): after every FLASER line the
log re-anchors the odometry stream, an ODOM line equal to that scan's corrected pose (time
stamp 0); the following ODOM lines continue from it with the wheel increments. "The last
ODOM before a scan" is therefore the corrected pose of the previous scan plus one
interval's odometry, not raw odometry. Raw odometry is rebuilt by chaining the increments
between consecutive ODOM lines and skipping the re-anchoring jumps.
"""

from __future__ import annotations

import gzip
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from pico_bt.core.io import FloatArray
from pico_bt.mapping.localisation import (
    LocaliserParams,
    MatchParams,
    MatchStatus,
    build_wall_index,
    compose,
    correct,
    initial_state,
    predict,
    relative,
    scan_segments,
)
from tests.paths import SHARED

CARMEN = SHARED / "data" / "carmen"
LOGS = ["aces-corrected.log.gz", "freiburg-101-corrected.log.gz"]

NO_RETURN = 81.83  # m: SICK readings at or beyond this are "no return" (SOURCES.md)
REANCHOR_TOLERANCE = 1e-6  # m, rad: an ODOM line equal to the scan's corrected pose

# A SICK LMS on a Pioneer, scans ~1 m and ~0.5 rad apart: looser than PICO's defaults.
CARMEN_PARAMS = LocaliserParams(
    match=MatchParams(
        sigma=0.03,  # m: 1 cm SICK noise plus reference-polyline chords
        huber=0.05,
        gate_start=0.5,
        gate_end=0.2,
        inlier_distance=0.1,
        min_inlier_ratio=0.3,  # the local map covers only part of a new scan
        max_rms=0.1,
        max_points=180,
        max_mahalanobis=50.0,
    ),
    trans_per_m=0.1,
    trans_per_rad=0.05,
    rot_per_rad=0.2,
    rot_per_m=0.05,
    correct_every=0.0,  # every scan
    correct_every_turn=0.0,
)
KEYFRAMES = 10  # scans kept in the local map
KEYFRAME_DISTANCE = 0.5  # m moved before a scan becomes a keyframe
KEYFRAME_TURN = 0.3  # rad turned, likewise
POLYLINE_GAP = 0.5  # m: neighbouring beams farther apart are not joined
POLYLINE_RANGE = 20.0  # m: longer readings are too sparse for the reference polyline


@dataclass(frozen=True, eq=False)
class CarmenScan:
    ranges: FloatArray
    odometry: FloatArray  # raw odometry pose (rebuilt), odometry frame
    truth: FloatArray  # SLAM-corrected pose from the FLASER line
    timestamp: float


def read_carmen_log(path: Path) -> list[CarmenScan]:
    """FLASER scans with the raw odometry pose at each (see the module docstring)."""
    scans: list[CarmenScan] = []
    raw: FloatArray | None = None
    prev: FloatArray | None = None
    anchor: FloatArray | None = None  # the last scan's corrected pose, until the next ODOM
    with gzip.open(path, "rt", encoding="ascii") as f:
        for line in f:
            tok = line.split()
            if not tok:
                continue
            if tok[0] == "ODOM":
                o = np.array([float(v) for v in tok[1:4]])
                if anchor is not None and np.allclose(o, anchor, atol=REANCHOR_TOLERANCE):
                    prev, anchor = o, None  # re-anchoring, not motion
                    continue
                raw = o.copy() if raw is None or prev is None else compose(raw, relative(prev, o))
                prev, anchor = o, None
            elif tok[0] == "FLASER" and raw is not None:
                n = int(tok[1])
                ranges = np.array([float(v) for v in tok[2 : 2 + n]])
                truth = np.array([float(v) for v in tok[2 + n : 5 + n]])
                scans.append(CarmenScan(ranges, raw.copy(), truth, float(tok[8 + n])))
                anchor = truth
    return scans


def scan_points(ranges: FloatArray) -> FloatArray:
    """180 degrees, beam 0 on the right; readings at or beyond NO_RETURN dropped."""
    n = len(ranges)
    a = -np.pi / 2 + np.arange(n) * np.pi / (n - 1)
    ok = ranges < NO_RETURN
    return np.column_stack([ranges[ok] * np.cos(a[ok]), ranges[ok] * np.sin(a[ok])])


@dataclass(frozen=True)
class TrackResult:
    corrected: FloatArray  # (N, 3)
    raw: FloatArray  # (N, 3) odometry aligned to the first corrected pose
    truth: FloatArray  # (N, 3)
    rejected: int

    @property
    def corrected_error(self) -> FloatArray:
        return np.asarray(np.hypot(*(self.corrected[:, :2] - self.truth[:, :2]).T))

    @property
    def raw_error(self) -> FloatArray:
        return np.asarray(np.hypot(*(self.raw[:, :2] - self.truth[:, :2]).T))


def track_log(scans: list[CarmenScan], params: LocaliserParams = CARMEN_PARAMS) -> TrackResult:
    """Scan-to-local-map matching from the first corrected pose, odometry as the prior."""
    start = scans[0].truth
    st = predict(initial_state(start, params), scans[0].odometry, params)
    keys: list[FloatArray] = []
    local_map = build_wall_index(np.zeros((0, 4)))
    key_pose: FloatArray | None = None
    corrected, rejected = [], 0
    for k, s in enumerate(scans):
        pts = scan_points(s.ranges)
        if k > 0:
            st = predict(st, s.odometry, params)
            st = correct(st, pts, local_map, params)
            rejected += st.last_match is not None and st.last_match.status is MatchStatus.REJECTED
        corrected.append(st.pose.copy())
        moved = None if key_pose is None else relative(key_pose, st.pose)
        if (
            moved is None
            or np.hypot(*moved[:2]) > KEYFRAME_DISTANCE
            or abs(moved[2]) > KEYFRAME_TURN
        ):
            keys.append(scan_segments(pts, POLYLINE_GAP, POLYLINE_RANGE, pose=st.pose))
            key_pose = st.pose.copy()
            local_map = build_wall_index(np.vstack(keys[-KEYFRAMES:]))
    o0 = scans[0].odometry
    raw = np.array([compose(start, relative(o0, s.odometry)) for s in scans])
    return TrackResult(np.array(corrected), raw, np.array([s.truth for s in scans]), rejected)


def carmen_log(name: str) -> Path:
    path = CARMEN / name
    if not path.is_file():
        pytest.skip(f"CARMEN log {name} not found under {CARMEN}: real-data tests need ../shared")
    return path


def test_the_log_re_anchors_odometry_at_every_scan() -> None:
    """Why the reader rebuilds raw odometry (module docstring)."""
    scans = read_carmen_log(carmen_log(LOGS[0]))
    assert len(scans) > 400 and len(scans[0].ranges) == 180
    with gzip.open(carmen_log(LOGS[0]), "rt", encoding="ascii") as f:
        lines = [ln.split() for ln in f if ln.startswith(("ODOM", "FLASER"))]
    after = [lines[i + 1] for i, t in enumerate(lines[:-1]) if t[0] == "FLASER"]
    assert all(t[0] == "ODOM" and float(t[7]) == 0.0 for t in after)


@pytest.mark.parametrize("name", LOGS)
def test_scan_matching_beats_raw_odometry_on_real_logs(name: str) -> None:
    scans = read_carmen_log(carmen_log(name))
    result = track_log(scans)
    med_corr = float(np.median(result.corrected_error))
    med_raw = float(np.median(result.raw_error))
    print(
        f"\n{name}: {len(scans)} scans, median position error corrected {med_corr:.3f} m, "
        f"raw odometry {med_raw:.3f} m (max {result.corrected_error.max():.2f} / "
        f"{result.raw_error.max():.2f} m); {result.rejected} matches rejected"
    )
    assert med_corr < 0.5 * med_raw
    assert result.rejected < 0.1 * len(scans)
