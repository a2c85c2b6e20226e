"""Localisation along a recording: each scan matched against a local map of the last
keyframe scans, odometry as the prior, with parameters derived from the laser itself.

Method: the engine's point-to-line ICP (``pico_bt.mapping.localisation``, Censi 2008) against
PL-ICP's reference polylines (consecutive points of a keyframe scan joined, placed with their
corrected poses), a scan becoming a keyframe after ``KEYFRAME_DISTANCE`` or ``KEYFRAME_TURN``
of motion, the last ``KEYFRAMES`` making the local map. Without a map of the building this is
scan-to-map odometry correction: the error still grows, far slower than raw odometry's.

Parameters (``derive_params``) come from the laser's geometry and noise, not from the log:
the beam spacing ``d = r_typ * increment`` at the recording's median range ``r_typ`` and the
range noise ``sigma_r``, estimated from the scans themselves as the median RMS residual of
their fitted wall lines (``estimate_range_noise``). A point's distance to the reference
polyline has ``sigma = hypot(sigma_r, d / 2)`` (noise plus half a chord); Huber, inlier and
gate distances are multiples of it; the polyline joins neighbours up to the spacing on a wall
seen at ``MAX_JOIN_INCIDENCE`` and stops where that spacing passes ``MAX_JOIN_GAP``.

Speed: a laser with more than ``MAX_MATCH_POINTS`` beams is used every ``stride``-th beam,
for the matched points and the keyframe polylines alike (``d`` is then the spacing of the
beams used), and a scan is matched once the robot moved ``CORRECT_EVERY`` or turned
``CORRECT_EVERY_TURN`` since the last match (every scan of a log taken a metre apart; about
one in seven of a 36 Hz Hokuyo at 0.5 m/s); the scans between keep the odometry prediction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray, LaserData
from pico_bt.core.scan import ScanPoints, scan_to_points
from pico_bt.mapping.localisation import (
    LocaliserParams,
    LocaliserState,
    MatchParams,
    MatchStatus,
    WallIndex,
    build_wall_index,
    compose,
    correct,
    correction_due,
    initial_state,
    predict,
    relative,
    scan_segments,
)
from pico_bt.perception.lines import LineParams, fit_lines
from pico_bt.recordings.frames import RecordedScan, Recording

KEYFRAMES = 10  # scans kept in the local map: a few metres of building around the robot
KEYFRAME_DISTANCE = 0.5  # m moved before a scan becomes a keyframe
KEYFRAME_TURN = 0.3  # rad turned, likewise
NOISE_SAMPLE_SCANS = 20  # scans whose wall lines estimate the range noise
MIN_NOISE = 0.005  # m: below this a laser's "noise" is its range quantisation and wall texture
MAX_JOIN_INCIDENCE = math.radians(75.0)  # rad: the polyline follows walls seen up to this
MAX_JOIN_GAP = 0.5  # m: neighbours farther apart are separate surfaces however far
# The motion model between scans: a wheeled base's odometry is good to a few per cent of the
# distance and about a tenth of the angle turned (Thrun et al., ch. 5), looser when it slips.
TRANS_PER_M = 0.1  # m/m
TRANS_PER_RAD = 0.05  # m/rad
ROT_PER_RAD = 0.2  # rad/rad
ROT_PER_M = 0.05  # rad/m
MAX_STEP_ERROR = 0.5  # m: the widest correspondence gate, the odometry error between scans
MIN_INLIER_RATIO = 0.3  # the local map covers only part of a new scan
MAX_MAHALANOBIS = 50.0  # chi-square, 3 dof: a loose bound, the motion model is generic
MAX_MATCH_POINTS = 400  # beams used at most: a SICK's 180-361 all, a Hokuyo's 1081 every third
CORRECT_EVERY = 0.1  # m driven between matches (the team asked for at least every 0.2 m)
CORRECT_EVERY_TURN = 0.1  # rad turned between matches


@dataclass(frozen=True)
class LaserProfile:
    """What the parameters are derived from: the laser's geometry and noise."""

    beams: int
    increment: float  # rad
    typical_range: float  # m, median valid range of the recording
    range_noise: float  # m, std

    @property
    def stride(self) -> int:
        """Every ``stride``-th beam is used (module docstring, speed)."""
        return max(1, math.ceil(self.beams / MAX_MATCH_POINTS))

    @property
    def spacing(self) -> float:
        """m between the used beams' points at the typical range, facing the wall."""
        return self.typical_range * self.increment * self.stride

    @property
    def sigma(self) -> float:
        """m, std of a point's distance to the reference polyline."""
        return math.hypot(self.range_noise, self.spacing / 2.0)


def estimate_range_noise(scans: list[LaserData]) -> float:
    """Median RMS residual (m) of the wall lines fitted to the scans (at least ``MIN_NOISE``)."""
    rms = [ln.rms for s in scans for ln in fit_lines(scan_to_points(s), LineParams())]
    return max(float(np.median(rms)) if rms else MIN_NOISE, MIN_NOISE)


def laser_profile(recording: Recording) -> LaserProfile:
    """The recording's laser: beams and spacing from its messages, noise from its walls."""
    first = recording.scans[0].laser
    step = max(1, len(recording) // NOISE_SAMPLE_SCANS)
    sample = [s.laser for s in recording.scans[::step]]
    ranges = np.concatenate([s.laser.ranges[s.laser.valid] for s in recording.scans])
    typical = float(np.median(ranges)) if len(ranges) else 1.0
    return LaserProfile(
        len(first.ranges), first.angle_increment, typical, estimate_range_noise(sample)
    )


def derive_params(laser: LaserProfile) -> tuple[LocaliserParams, float, float]:
    """Localiser parameters, the polyline join gap (m) and range (m) for ``laser``."""
    sigma = laser.sigma
    match = MatchParams(
        sigma=sigma,
        huber=1.5 * sigma,
        gate_start=MAX_STEP_ERROR,
        gate_end=max(6.0 * sigma, 2.0 * laser.spacing),
        inlier_distance=3.0 * sigma,
        min_inlier_ratio=MIN_INLIER_RATIO,
        max_rms=3.0 * sigma,
        max_points=math.ceil(laser.beams / laser.stride),
        max_mahalanobis=MAX_MAHALANOBIS,
    )
    params = LocaliserParams(
        match=match,
        trans_per_m=TRANS_PER_M,
        trans_per_rad=TRANS_PER_RAD,
        rot_per_rad=ROT_PER_RAD,
        rot_per_m=ROT_PER_M,
        correct_every=CORRECT_EVERY,
        correct_every_turn=CORRECT_EVERY_TURN,
    )
    # neighbours on a wall at MAX_JOIN_INCIDENCE are r * inc / cos(incidence) apart
    per_m = laser.increment * laser.stride / math.cos(MAX_JOIN_INCIDENCE)
    gap = min(MAX_JOIN_GAP, laser.typical_range * per_m)
    join_range = MAX_JOIN_GAP / per_m
    return params, gap, join_range


@dataclass(frozen=True, eq=False)
class Track:
    """Poses along a recording (global frame: the start is the first reference pose, or the
    origin): localised, raw odometry, and the reference where there is one."""

    localised: FloatArray  # (N, 3)
    odometry: FloatArray  # (N, 3) odometry placed at the start pose
    reference: FloatArray | None  # (N, 3)
    status: tuple[MatchStatus | None, ...]  # per scan (None: not matched, the first)
    laser: LaserProfile

    @property
    def rejected(self) -> int:
        return sum(s is MatchStatus.REJECTED for s in self.status)

    def localised_error(self) -> FloatArray:
        assert self.reference is not None
        return np.asarray(np.hypot(*(self.localised[:, :2] - self.reference[:, :2]).T))

    def odometry_error(self) -> FloatArray:
        assert self.reference is not None
        return np.asarray(np.hypot(*(self.odometry[:, :2] - self.reference[:, :2]).T))


class Tracker:
    """Localisation scan by scan (``step``), for ``perceive`` and ``track``."""

    def __init__(self, laser: LaserProfile, start: FloatArray) -> None:
        self.laser = laser
        self.params, self.gap, self.join_range = derive_params(laser)
        self.state: LocaliserState = initial_state(np.asarray(start, float), self.params)
        self.keys: list[FloatArray] = []
        self.local_map: WallIndex = build_wall_index(np.zeros((0, 4)))
        self.key_pose: FloatArray | None = None

    def step(
        self, scan: RecordedScan, points: ScanPoints | None = None
    ) -> tuple[FloatArray, MatchStatus | None]:
        """The pose at ``scan`` and the status of its match (None: not matched)."""
        assert scan.odometry is not None
        points = scan_to_points(scan.laser) if points is None else points
        pts = points.xy[points.index % self.laser.stride == 0]
        first = self.state.odom is None
        self.state = predict(self.state, scan.odometry, self.params)
        status = None
        if not first and self.keys and correction_due(self.state, self.params):
            self.state = correct(self.state, pts, self.local_map, self.params)
            m = self.state.last_match
            status = m.status if m is not None else None
        pose = self.state.pose.copy()
        moved = None if self.key_pose is None else relative(self.key_pose, pose)
        if (
            moved is None
            or np.hypot(*moved[:2]) > KEYFRAME_DISTANCE
            or abs(moved[2]) > KEYFRAME_TURN
        ):
            self.keys.append(scan_segments(pts, self.gap, self.join_range, pose=pose))
            self.key_pose = pose
            self.local_map = build_wall_index(np.vstack(self.keys[-KEYFRAMES:]))
        return pose, status


def start_pose(recording: Recording) -> FloatArray:
    ref = recording.scans[0].reference
    return np.zeros(3) if ref is None else np.asarray(ref, float).copy()


def track(recording: Recording, laser: LaserProfile | None = None) -> Track:
    """Localise along a recording with odometry (``Recording.has_odometry``)."""
    if not recording.has_odometry:
        raise ValueError("tracking needs odometry at every scan")
    laser = laser or laser_profile(recording)
    start = start_pose(recording)
    tracker = Tracker(laser, start)
    poses, status = [], []
    for s in recording.scans:
        p, st = tracker.step(s)
        poses.append(p)
        status.append(st)
    o0 = _odom(recording.scans[0])
    raw = np.array([compose(start, relative(o0, _odom(s))) for s in recording.scans])
    ref = np.array([s.reference for s in recording.scans]) if recording.has_reference else None
    return Track(np.array(poses), raw, ref, tuple(status), laser)


def _odom(s: RecordedScan) -> FloatArray:
    o = s.odometry
    assert o is not None
    return np.array([o.x, o.y, o.a])
