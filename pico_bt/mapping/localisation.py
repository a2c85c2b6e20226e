"""Global pose from odometry, corrected by matching laser scans against the mapped walls.

Method: point-to-line ICP (Censi, "An ICP variant using a point-to-line metric", ICRA 2008),
solved as a robust MAP problem. For each scan point ``p`` (robot frame) and the current pose
``x = (tx, ty, th)`` the correspondence is the nearest wall segment; the residual is the
point's signed distance to that wall's line, ``r = n . (R(th) p + t - c)`` (``c`` the closest
point of the segment, ``n`` its unit normal; beyond a segment's end the direction to the end
point, i.e. point-to-point). Gauss-Newton with Huber weights (iteratively re-weighted least
squares) minimises

    sum_i  huber(r_i) / sigma^2  +  (x - x_odo)^T P^-1 (x - x_odo)

where ``x_odo`` is the odometry prediction and ``P`` its covariance. The prior term is what a
Kalman filter's update would add: in directions the scan cannot see (a featureless corridor
has no information along its axis) the estimate stays with odometry instead of sliding.
Correspondences are re-found every iteration within a gate that shrinks from
``gate_start`` to ``gate_end`` (coarse-to-fine, as in Censi's implementation).

Quality control on the converged match (the team's "reject bad matches", made explicit):

* too few points matched, a low inlier ratio or a high inlier RMS -> ``REJECTED``;
* a correction implausibly far from the odometry prediction (Mahalanobis distance against
  the prior, beyond a small free allowance) -> ``REJECTED``;
* a direction of the pose the scan does not constrain (eigenvalue of the scan's information
  matrix below ``min_information`` effective points) -> ``PARTIAL``: corrected only where the
  scan sees, flagged.

A rejected match falls back to the odometry prediction, flagged, and its covariance keeps
growing with the motion. The covariance of an accepted match is ``(J^T W J / sigma^2 +
P^-1)^-1`` plus a small floor (ICP's own covariance is known to be optimistic).

``Localiser`` / ``localise_step`` predict from odometry deltas (covariance grown with the
motion, Thrun et al., *Probabilistic Robotics*, odometry motion model) and correct from the
laser whenever ``correct_every`` metres (or ``correct_every_turn`` radians) have been driven
since the last accepted fix: the team required at least every 0.2 m.

The walls matched against are an ``(N, 4)`` array of global segments: the known map (phase 2,
tests) or walls accumulated from fitted lines while exploring (``merge_walls``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import FloatArray, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.mapping.nearest_segment import (
    AX,
    AY,
    DEN,
    DX,
    DY,
    NX,
    NY,
    SEG,
    nearest_among_all,
    nearest_among_candidates,
)

# (merge_walls and its params lived here: still importable from here)
from pico_bt.mapping.wall_merge import WallMergeParams, merge_walls  # noqa: F401

# --- poses ------------------------------------------------------------------------------


def compose(a: FloatArray, b: FloatArray) -> FloatArray:
    """Pose ``a`` followed by pose ``b`` expressed in ``a``'s frame: a (+) b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array(
        [a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_angle(a[2] + b[2])]
    )


def relative(a: FloatArray, b: FloatArray) -> FloatArray:
    """Pose ``b`` in the frame of pose ``a``: (-a) (+) b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, wrap_angle(b[2] - a[2])])


def transform_points(pose: FloatArray, xy: FloatArray) -> FloatArray:
    """Points ``(N, 2)`` of the frame at ``pose`` in the parent frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x, y = xy[:, 0], xy[:, 1]
    out = np.empty((len(xy), 2))
    out[:, 0] = pose[0] + c * x - s * y
    out[:, 1] = pose[1] + s * x + c * y
    return out


def transform_segments(pose: FloatArray, segs: FloatArray) -> FloatArray:
    """Segments ``(N, 4)`` of the frame at ``pose`` in the parent frame."""
    segs = np.asarray(segs, dtype=float).reshape(-1, 4)
    return np.hstack([transform_points(pose, segs[:, 0:2]), transform_points(pose, segs[:, 2:4])])


def pose_difference(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a - b`` with the angle wrapped."""
    d = np.asarray(a, float) - np.asarray(b, float)
    d[2] = wrap_angle(float(d[2]))
    return d


# --- walls: nearest segment -------------------------------------------------------------

BRUTE_FORCE_PAIRS = 60_000  # point x segment pairs up to which all distances are computed
SAMPLE_SPACING = 0.05  # m, spacing of the wall samples in the k-d tree
CANDIDATES = 4  # nearest wall samples whose segments are checked exactly


@dataclass(frozen=True, eq=False)
class WallIndex:
    """Wall segments with a k-d tree over points sampled along them (for large maps), and
    what every query needs of each segment, computed once (``segment_terms``)."""

    walls: FloatArray  # (M, 4), m
    tree: cKDTree | None  # over samples; None when there are no walls
    sample_segment: np.ndarray  # (S,) segment of each sample
    terms: FloatArray | None = None  # (TERMS, M), ``segment_terms(walls)``
    # (TERMS, S + 1): ``terms`` of each sample's segment; the last column, for the k-d tree's
    # "no sample" index S, is segment 0's (a query gathers its candidates' terms at once)
    sample_terms: FloatArray | None = None

    def __len__(self) -> int:
        return len(self.walls)


# rows of ``segment_terms``: start point, end - start, squared length (1 for a point
# segment), the segment's index, the unit normal of its line
# (``nearest_segment``'s row names, the compiled loops reading this table)
TERMS = 8


def segment_terms(w: FloatArray) -> FloatArray:
    """``(TERMS, M)``: per segment, what ``nearest_walls`` computes the foot points from."""
    out = np.empty((TERMS, len(w)))
    ax, ay = w[:, 0], w[:, 1]
    dx, dy = w[:, 2] - ax, w[:, 3] - ay
    len2 = dx * dx + dy * dy
    norm = np.maximum(np.hypot(dx, dy), 1e-12)
    out[AX], out[AY], out[DX], out[DY] = ax, ay, dx, dy
    out[DEN] = np.where(len2 > 0.0, len2, 1.0)
    out[SEG] = np.arange(len(w))
    out[NX], out[NY] = -dy / norm, dx / norm
    return out


def build_wall_index(walls: FloatArray, spacing: float = SAMPLE_SPACING) -> WallIndex:
    """Index ``walls`` for nearest-segment queries."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    if len(w) == 0:
        return WallIndex(w, None, np.zeros(0, dtype=np.int64))
    length = np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1])
    n = np.maximum(2, np.ceil(length / spacing).astype(np.int64) + 1)
    seg = np.repeat(np.arange(len(w)), n)
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    t = (np.arange(len(seg)) - start[seg]) / (n[seg] - 1)
    pts = w[seg, 0:2] + t[:, None] * (w[seg, 2:4] - w[seg, 0:2])
    terms = segment_terms(w)
    return WallIndex(w, cKDTree(pts), seg, terms, terms[:, np.append(seg, 0)])


@dataclass(frozen=True, eq=False)
class Correspondences:
    """For each query point: its nearest segment, the closest point there and the normal."""

    segment: np.ndarray  # (N,) int, -1 where none within reach
    closest: FloatArray  # (N, 2)
    normal: FloatArray  # (N, 2) unit vector along which the residual is measured
    distance: FloatArray  # (N,), m, inf where none


def nearest_walls(index: WallIndex, q: FloatArray, reach: float = np.inf) -> Correspondences:
    """Nearest wall segment of each point of ``q`` (N, 2), within ``reach`` m.

    Up to ``BRUTE_FORCE_PAIRS`` point x segment pairs every segment is tried; beyond, the
    segments of the ``CANDIDATES`` nearest wall samples (k-d tree). The loops over points
    and candidates are compiled (``pico_bt.mapping.nearest_segment``), on the segment terms
    computed once per index (``segment_terms``).
    """
    n = len(q)
    w = index.walls
    if n == 0 or len(w) == 0:
        return Correspondences(
            np.full(n, -1), np.zeros((n, 2)), np.zeros((n, 2)), np.full(n, np.inf)
        )
    q = np.ascontiguousarray(q, dtype=np.float64)
    reach = float(reach)
    if index.tree is None or n * len(w) <= BRUTE_FORCE_PAIRS:
        terms = index.terms if index.terms is not None else segment_terms(w)
        return Correspondences(*nearest_among_all(q, terms, reach))
    upper = reach + SAMPLE_SPACING if np.isfinite(reach) else np.inf
    _, idx = index.tree.query(q, k=CANDIDATES, distance_upper_bound=upper)
    assert index.sample_terms is not None  # built with the tree
    return Correspondences(*nearest_among_candidates(q, index.sample_terms, idx, reach))


# --- scan matching ----------------------------------------------------------------------


class MatchStatus(enum.Enum):
    OK = "ok"  # corrected in all three directions
    PARTIAL = "partial"  # corrected only in the directions the scan constrains (flagged)
    REJECTED = "rejected"  # poor match: the odometry prediction stands (flagged)


@dataclass(frozen=True)
class MatchParams:
    sigma: float = 0.02  # m, std of a point's distance to its wall (laser noise + wall fit)
    huber: float = 0.03  # m, residual beyond which a point is down-weighted (Huber loss)
    gate_start: float = 0.5  # m, correspondence reach at the first iteration
    gate_end: float = 0.1  # m, correspondence reach once converged
    gate_iterations: int = 6  # iterations over which the gate shrinks geometrically
    max_iterations: int = 40
    step_tolerance: float = 1e-5  # m (and rad): converged when a step is smaller
    max_points: int = 500  # the scan is thinned evenly to at most this many points
    min_points: int = 30  # matched points below which a match is rejected
    inlier_distance: float = 0.05  # m, a point this close to its wall counts as an inlier
    min_inlier_ratio: float = 0.6  # inliers / all scan points; lower = the scan is not the map
    max_rms: float = 0.03  # m, inlier RMS residual above which a match is rejected
    min_information: float = 10.0  # effective points a pose direction needs to be "seen"
    angle_scale: float = 1.0  # m, length that makes a rotation comparable to a translation
    max_mahalanobis: float = 16.27  # chi-square, 3 dof, 99.9 %: beyond = implausible jump
    free_jump: float = 0.05  # m, corrections up to this are never called implausible
    free_jump_angle: float = 0.05  # rad, likewise
    covariance_floor: tuple[float, float, float] = (0.005, 0.005, 0.003)  # m, m, rad std
    default_prior: tuple[float, float, float] = (0.5, 0.5, 0.3)  # m, m, rad std, no prior given


@dataclass(frozen=True, eq=False)
class ScanMatch:
    """The outcome of one scan match."""

    status: MatchStatus
    pose: FloatArray  # (3,) corrected pose (the prior when rejected)
    covariance: FloatArray  # (3, 3)
    rms: float  # m, RMS residual of the inliers
    inlier_ratio: float
    n_points: int  # scan points offered (after thinning)
    n_inliers: int
    iterations: int
    weak_directions: FloatArray  # (k, 3) unit pose directions the scan does not constrain
    reason: str = ""
    proposed: FloatArray | None = None  # where a good match rejected only as a jump converged

    @property
    def accepted(self) -> bool:
        return self.status is not MatchStatus.REJECTED


def _thin(xy: FloatArray, max_points: int) -> FloatArray:
    if len(xy) <= max_points:
        return xy
    idx = np.linspace(0, len(xy) - 1, max_points).round().astype(np.int64)
    return xy[idx]


def _huber_weights(r: FloatArray, k: float) -> FloatArray:
    a = np.abs(r)
    return np.where(a <= k, 1.0, k / np.maximum(a, 1e-12))


def _jacobian(q: FloatArray, pose: FloatArray, normal: FloatArray) -> FloatArray:
    """d r / d (tx, ty, th) for r = n . (R p + t - c): [n_x, n_y, n . perp(R p)]."""
    rp = q - pose[0:2]
    out = np.empty((len(q), 3))
    out[:, 0:2] = normal
    out[:, 2] = normal[:, 0] * -rp[:, 1] + normal[:, 1] * rp[:, 0]
    return out


def _correspond(
    index: WallIndex, pts: FloatArray, pose: FloatArray, reach: float
) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray]:
    q = transform_points(pose, pts)
    c = nearest_walls(index, q, reach)
    ok = c.segment >= 0
    # n . (q - c): the two products, their sum and a zero added (what ``einsum("ij,ij->i")``
    # computes, bit for bit, its sum starting from +0: a -0 comes out +0), without its parsing
    n, cl = c.normal, c.closest
    r = n[:, 0] * (q[:, 0] - cl[:, 0]) + n[:, 1] * (q[:, 1] - cl[:, 1])
    r += 0.0
    return q, r, n, ok


def match_scan(
    points: FloatArray | ScanPoints,
    walls: FloatArray | WallIndex,
    guess: FloatArray,
    prior_covariance: FloatArray | None = None,
    params: MatchParams = MatchParams(),
) -> ScanMatch:
    """Match robot-frame scan points against global wall segments, starting at ``guess``.

    ``prior_covariance`` is the uncertainty of ``guess`` (odometry prediction); without it a
    weak default prior keeps unobservable directions at the guess.
    """
    xy = points.xy if isinstance(points, ScanPoints) else np.asarray(points, dtype=float)
    xy = _thin(xy.reshape(-1, 2), params.max_points)
    index = walls if isinstance(walls, WallIndex) else build_wall_index(walls)
    x0 = np.asarray(guess, dtype=float).copy()
    prior = (
        np.diag(np.square(params.default_prior))
        if prior_covariance is None
        else np.asarray(prior_covariance, dtype=float)
    )
    prior_info = np.linalg.inv(prior + np.eye(3) * 1e-12)
    floor = np.diag(np.square(params.covariance_floor))

    def rejected(
        reason: str, iterations: int = 0, rms: float = math.inf, ratio: float = 0.0, n_in: int = 0
    ) -> ScanMatch:
        return ScanMatch(
            MatchStatus.REJECTED,
            x0.copy(),
            prior.copy(),
            rms,
            ratio,
            len(xy),
            n_in,
            iterations,
            np.zeros((0, 3)),
            reason,
        )

    if len(index) == 0:
        return rejected("no walls to match against")
    if len(xy) < params.min_points:
        return rejected(f"too few scan points ({len(xy)} < {params.min_points})")

    x = x0.copy()
    inv_s2 = 1.0 / params.sigma**2
    shrink = (params.gate_end / params.gate_start) ** (1.0 / max(params.gate_iterations, 1))
    it = 0
    for it in range(1, params.max_iterations + 1):  # noqa: B007 (it is reported)
        gate = max(params.gate_end, params.gate_start * shrink ** (it - 1))
        q, r, normal, ok = _correspond(index, xy, x, gate)
        matched = int(np.count_nonzero(ok))
        if matched < params.min_points:
            return rejected(f"too few points near a wall ({matched})", it)
        if matched < len(ok):
            q, r, normal = q[ok], r[ok], normal[ok]
        j = _jacobian(q, x, normal)
        jw = j.T * _huber_weights(r, params.huber)
        h = jw @ j * inv_s2 + prior_info
        g = jw @ r * inv_s2 + prior_info @ pose_difference(x, x0)
        step = -np.linalg.solve(h, g)
        x = x + step
        x[2] = wrap_angle(float(x[2]))
        if gate <= params.gate_end and abs(step).max() < params.step_tolerance:
            break

    # Quality of the converged match, with correspondences at the final gate.
    q, r, normal, ok = _correspond(index, xy, x, params.gate_end)
    inl = ok & (np.abs(r) <= params.inlier_distance)
    n_in = int(inl.sum())
    ratio = n_in / len(xy)
    rms = float(np.sqrt(np.mean(r[inl] ** 2))) if n_in else math.inf
    if n_in < params.min_points:
        return rejected(f"too few inliers ({n_in} < {params.min_points})", it, rms, ratio, n_in)
    if ratio < params.min_inlier_ratio:
        return rejected(
            f"inlier ratio {ratio:.2f} < {params.min_inlier_ratio}", it, rms, ratio, n_in
        )
    if rms > params.max_rms:
        return rejected(f"inlier RMS {rms:.3f} m > {params.max_rms} m", it, rms, ratio, n_in)

    j = _jacobian(q[inl], x, normal[inl])
    w = _huber_weights(r[inl], params.huber)
    info = (j.T * w) @ j  # scan information, in effective points (unit normals)
    scale = np.diag([1.0, 1.0, 1.0 / params.angle_scale])
    lam, vec = np.linalg.eigh(scale @ info @ scale)
    weak = vec[:, lam < params.min_information].T
    cov = np.linalg.inv(info * inv_s2 + prior_info) + floor

    d = pose_difference(x, x0)
    maha = float(d @ np.linalg.solve(prior + floor, d))
    if maha > params.max_mahalanobis and (
        math.hypot(d[0], d[1]) > params.free_jump or abs(d[2]) > params.free_jump_angle
    ):
        why = f"correction ({d[0]:.3f} m, {d[1]:.3f} m, {d[2]:.3f} rad) implausible for the "
        why += f"odometry uncertainty (Mahalanobis^2 {maha:.1f})"
        return replace(rejected(why, it, rms, ratio, n_in), proposed=x.copy())
    if len(weak):
        return ScanMatch(
            MatchStatus.PARTIAL,
            x,
            cov,
            rms,
            ratio,
            len(xy),
            n_in,
            it,
            weak,
            f"{len(weak)} pose direction(s) not constrained by the scan",
        )
    return ScanMatch(MatchStatus.OK, x, cov, rms, ratio, len(xy), n_in, it, weak)


# --- the localiser ----------------------------------------------------------------------


@dataclass(frozen=True)
class LocaliserParams:
    match: MatchParams = field(default_factory=MatchParams)
    correct_every: float = 0.1  # m driven between laser corrections (the team: <= 0.2 m)
    correct_every_turn: float = 0.15  # rad turned between corrections (long turns)
    # Odometry motion model (std grown per motion): translation per m and per rad turned,
    # rotation per rad turned and per m driven. PICO's odometry drifts most in turns.
    trans_per_m: float = 0.05  # m/m
    trans_per_rad: float = 0.01  # m/rad
    rot_per_rad: float = 0.1  # rad/rad
    rot_per_m: float = 0.03  # rad/m
    initial_std: tuple[float, float, float] = (0.05, 0.05, 0.05)  # m, m, rad


@dataclass(frozen=True, eq=False)
class LocaliserState:
    """Where PICO is (global frame) and how sure, plus bookkeeping for the next step."""

    pose: FloatArray  # (3,) x, y (m), yaw (rad)
    covariance: FloatArray  # (3, 3)
    odom: FloatArray | None = None  # the last odometry pose used, odometry frame
    driven: float = 0.0  # m since the last accepted correction
    turned: float = 0.0  # rad since the last accepted correction
    last_match: ScanMatch | None = None
    fallback: bool = False  # True while the pose rests on odometry because matches failed
    corrections: int = 0
    rejections: int = 0

    @property
    def std(self) -> FloatArray:
        # (``np.maximum``: what ``np.clip`` with no upper bound computes, without its wrappers)
        return np.sqrt(np.maximum(self.covariance.diagonal(), 0.0))


def initial_state(
    pose: FloatArray | tuple[float, float, float],
    params: LocaliserParams = LocaliserParams(),
    covariance: FloatArray | None = None,
) -> LocaliserState:
    cov = np.diag(np.square(params.initial_std)) if covariance is None else np.asarray(covariance)
    return LocaliserState(pose=np.asarray(pose, dtype=float).copy(), covariance=cov.copy())


def _odom_pose(odom: OdometryData | FloatArray | tuple[float, float, float]) -> FloatArray:
    if isinstance(odom, OdometryData):
        return np.array([odom.x, odom.y, odom.a])
    return np.asarray(odom, dtype=float)


def predict(
    state: LocaliserState,
    odom: OdometryData | FloatArray | tuple[float, float, float],
    params: LocaliserParams = LocaliserParams(),
) -> LocaliserState:
    """Apply the odometry delta since the last odometry pose; grow the covariance."""
    o = _odom_pose(odom)
    if state.odom is None:
        return replace(state, odom=o)
    delta = relative(state.odom, o)
    dist = math.hypot(delta[0], delta[1])
    turn = abs(delta[2])
    th = state.pose[2]
    c, s = math.cos(th), math.sin(th)
    f = np.array(
        [
            [1.0, 0.0, -s * delta[0] - c * delta[1]],
            [0.0, 1.0, c * delta[0] - s * delta[1]],
            [0, 0, 1],
        ]
    )
    g = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    st = params.trans_per_m * dist + params.trans_per_rad * turn
    sr = params.rot_per_rad * turn + params.rot_per_m * dist
    q = np.diag([st**2, st**2, sr**2])
    cov = f @ state.covariance @ f.T + g @ q @ g.T
    return replace(
        state,
        pose=compose(state.pose, delta),
        covariance=cov,
        odom=o,
        driven=state.driven + dist,
        turned=state.turned + turn,
    )


def correction_due(state: LocaliserState, params: LocaliserParams = LocaliserParams()) -> bool:
    """A laser correction is due: never matched yet, the last failed, or moved enough."""
    return (
        state.last_match is None
        or state.fallback
        or state.driven >= params.correct_every
        or state.turned >= params.correct_every_turn
    )


def correct(
    state: LocaliserState,
    points: FloatArray | ScanPoints,
    walls: FloatArray | WallIndex,
    params: LocaliserParams = LocaliserParams(),
) -> LocaliserState:
    """Match the scan from the current pose; accept it or fall back to odometry (flagged)."""
    m = match_scan(points, walls, state.pose, state.covariance, params.match)
    if not m.accepted:
        return replace(state, last_match=m, fallback=True, rejections=state.rejections + 1)
    return replace(
        state,
        pose=m.pose,
        covariance=m.covariance,
        last_match=m,
        fallback=False,
        driven=0.0,
        turned=0.0,
        corrections=state.corrections + 1,
    )


def localise_step(
    state: LocaliserState,
    odom: OdometryData | FloatArray | None,
    points: FloatArray | ScanPoints | None,
    walls: FloatArray | WallIndex | None,
    params: LocaliserParams = LocaliserParams(),
    force: bool = False,
) -> LocaliserState:
    """Predict from new odometry, then correct from the scan when due (or ``force``)."""
    if odom is not None:
        state = predict(state, odom, params)
    if points is not None and walls is not None and (force or correction_due(state, params)):
        state = correct(state, points, walls, params)
    return state


class Localiser:
    """A small holder of ``LocaliserState`` for callers that keep state in an object."""

    def __init__(
        self,
        pose: FloatArray | tuple[float, float, float],
        params: LocaliserParams = LocaliserParams(),
    ) -> None:
        self.params = params
        self.state = initial_state(pose, params)

    def step(
        self,
        odom: OdometryData | FloatArray | None,
        points: FloatArray | ScanPoints | None = None,
        walls: FloatArray | WallIndex | None = None,
        force: bool = False,
    ) -> LocaliserState:
        self.state = localise_step(self.state, odom, points, walls, self.params, force)
        return self.state

    @property
    def pose(self) -> FloatArray:
        return self.state.pose


# --- walls from fitted lines (``pico_bt.mapping.wall_merge``) ------------------------------


def lines_to_global(pose: FloatArray, lines: FloatArray) -> FloatArray:
    """Fitted lines ``(K, 4)`` in the robot frame to the global frame with ``pose``."""
    return transform_segments(np.asarray(pose, float), lines)


def scan_segments(
    xy: FloatArray,
    max_gap: float = 0.3,
    max_range: float = np.inf,
    pose: FloatArray | None = None,
) -> FloatArray:
    """A reference scan as segments between consecutive points (PL-ICP's reference polyline).

    ``xy`` are the scan's points in beam order, sensor frame. Neighbours farther apart than
    ``max_gap`` m are not joined (depth jumps, open space); points beyond ``max_range`` m from
    the sensor are left out. With ``pose`` the segments are returned in the parent frame.
    """
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    p = p[np.hypot(p[:, 0], p[:, 1]) <= max_range]
    if len(p) < 2:
        return np.zeros((0, 4))
    a, b = p[:-1], p[1:]
    keep = np.hypot(*(b - a).T) <= max_gap
    segs = np.hstack([a[keep], b[keep]])
    return segs if pose is None else transform_segments(np.asarray(pose, float), segs)
