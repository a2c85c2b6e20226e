"""Something moving in a still robot's view (two scans of the same beams compared), and a
view covered (a sector that sees nothing).

A robot standing still to average its scans (``averaging``) must not average a person or a
box walking through its view: their edges, seen at a new place in every scan, chain into
tracks of their own (0.03 m a scan at 0.3 m/s, inside the 0.1 m association gate) and their
faces into wall lines, so a box 1 m in front measured a room 1.35 m long with two doors
beside the box (a generated map under the moving_object fault, seed 2: two rooms not
there, searched until the time ran out).

Between two scans taken standing still a wall reads the same in each beam up to the range
noise (0.01 m); a lost beam or a grazed jamb changes one or two beams at a time. Something
moving changes a run of adjacent beams where it was and where it is: a 0.4 m box crossing
1 m ahead at 0.3 m/s changes 19 adjacent beams in 0.2 s, 28 in 0.3 s. (The first scan taken
after the base stopped may still have been taken moving: compare with a later one.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from pico_bt.core.geometry import to_child, to_parent
from pico_bt.core.io import FloatArray, LaserData
from pico_bt.core.scan import ScanPoints
from pico_bt.perception import kernels


@dataclass(frozen=True)
class MovingViewParams:
    # m: a beam whose range changed by this much sees something else (ten times the noise)
    changed_m: float = 0.1
    # adjacent changed beams (lost beams between neither break nor count) that make a moving
    # thing: at PICO's 0.004 rad a beam, 0.09 m at 1.5 m; a still view changes at most 1-5
    # (the default tree's runs on generated maps 0 and 3 and on a chain of rooms)
    min_run: int = 15


def moved_run(before: LaserData, after: LaserData, params: MovingViewParams) -> int:
    """The longest run of adjacent beams whose range changed by more than ``changed_m``
    from ``before`` to ``after`` (beams valid in both; scans of another layout: 0)."""
    a = np.asarray(before.ranges, dtype=float)
    b = np.asarray(after.ranges, dtype=float)
    if a.shape != b.shape:
        return 0
    valid = (a > before.range_min) & (a < before.range_max)
    valid &= (b > after.range_min) & (b < after.range_max)
    starts, ends = _runs(np.abs(a - b)[valid] > params.changed_m)
    return int((ends - starts).max(initial=0))


def view_moving(before: LaserData, after: LaserData, params: MovingViewParams) -> bool:
    """True when something moved in the view between the two scans of a still robot."""
    return moved_run(before, after, params) >= params.min_run


# adjacent beams with no return that make a covered view (a hand or a person in front of the
# laser): 0.2 rad; indoors a wall is in range everywhere, and a lost beam is one at a time
COVERED_BEAMS = 50


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each run of True in ``mask`` starts and ends (exclusive), in order."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return edges[0::2], edges[1::2]


def _lost_runs(scan: LaserData) -> tuple[np.ndarray, np.ndarray]:
    """The runs of adjacent beams of ``scan`` without a valid return."""
    r = np.asarray(scan.ranges, dtype=float)
    return _runs(~((r > scan.range_min) & (r < scan.range_max)))


def covered_run(scan: LaserData) -> int:
    """The longest run of adjacent beams of ``scan`` without a valid return."""
    starts, ends = _lost_runs(scan)
    return int((ends - starts).max(initial=0))


# s: a move that needs the view waits at most this long while it is covered (a hand or a
# person in front of the laser, the blanked_sector fault: a 5 s outage), then goes on as if
# it saw what it sees (generated maps under blanked_sector, seeds 30 and 40)
COVERED_WAIT_S = 8.0


# s: a scan older than this is no view now (three missed 10 Hz scans: the laser is silent,
# the laser_outage fault's 2 s; the IO layer stops the base then too); a stand that needs
# the view waits it out like a covered one (generated maps 5000, 5020, 5024 under
# laser_outage: a room's stand timed out blind, its doors unseen)
STALE_SCAN_S = 0.35


def scan_stale(age: float | None) -> bool:
    """Is the newest scan, ``age`` s old (``/laser_age``; None: not known), no view now?"""
    return age is not None and age > STALE_SCAN_S


def view_covered(scan: LaserData, beams: int = COVERED_BEAMS) -> bool:
    """True when a sector of at least ``beams`` adjacent beams sees nothing."""
    return covered_run(scan) >= beams


def covered_beams(scan: LaserData, beams: int = COVERED_BEAMS) -> npt.NDArray[np.bool_]:
    """Per beam of ``scan``: True in a covered sector (a run of at least ``beams`` adjacent
    beams without a valid return)."""
    starts, ends = _lost_runs(scan)
    long = (ends - starts) >= beams
    edges = np.zeros(len(scan.ranges) + 1, dtype=int)
    np.add.at(edges, starts[long], 1)
    np.add.at(edges, ends[long], -1)
    return np.cumsum(edges[:-1]) > 0


def looked_at(
    scan: LaserData, places: FloatArray, beams: int = COVERED_BEAMS
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """For ``places`` (N, 2, the laser's frame): which lie in its field within its range (the
    scan looked at them, unless something nearer stood in the way), and which of those lie
    in a covered sector (``covered_beams``: looked at blind)."""
    p = np.asarray(places, dtype=float).reshape(-1, 2)
    n = len(scan.ranges)
    beam = np.round((np.arctan2(p[:, 1], p[:, 0]) - scan.angle_min) / scan.angle_increment)
    looked = (beam >= 0) & (beam < n) & (np.hypot(p[:, 0], p[:, 1]) < scan.range_max)
    k = np.clip(beam, 0, n - 1).astype(int)
    return looked, looked & covered_beams(scan, beams)[k]


@dataclass
class EpisodeWait:
    """Waiting out a spoilt view, episode by episode: ``waiting_while`` is True while the view
    is spoilt and has been for at most ``wait_s`` (then the move goes on with what it sees);
    a view not spoilt ends the episode."""

    wait_s: float = COVERED_WAIT_S
    since: float | None = None  # s: the view has been spoilt since then

    def waiting_while(self, spoilt: bool, now: float) -> bool:
        """Should a move that needs the view wait, the view at ``now`` ``spoilt`` or not?"""
        if not spoilt:
            self.since = None
            return False
        if self.since is None:
            self.since = now
        return now - self.since <= self.wait_s


@dataclass
class CoveredWait(EpisodeWait):
    """Waiting out a covered view (``view_covered``), episode by episode (``EpisodeWait``)."""

    def waiting(self, scan: LaserData | None, now: float) -> bool:
        """Should a move that needs the view wait, with ``scan`` the newest scan at ``now``?"""
        return self.waiting_while(scan is not None and view_covered(scan), now)


# m: a distance ahead measured this much nearer than the one before ...
JUMP_M = 0.5
# s: ... is something that stepped in (a person, a box crossing), taken only once it has held
# this long: the moving_object fault's 0.4 m box crosses a 0.6 m band at 0.3 m/s in 3.3 s.
HOLD_S = 4.0


# m: the first distance ahead ever measured is taken at once when it is this far or more (the
# end of a long hallway comes into range far off), or from the drive's first scan (in view
# from the start); nearer, after scans that saw nothing ahead, it stepped in: held
# ``HOLD_S`` like a jump (a generated map, seed 59, under moving_object: a box stepping out 1.5 m ahead in a
# 14.5 m hallway, its end not yet in range, was taken for the end: 2 rooms of 6 found)
FIRST_FAR_M = 6.0


@dataclass
class SteadyDistance:
    """A distance ahead (the end of a corridor, measured from a moving robot) that comes
    nearer by a jump only once the nearer reading has held for ``hold_s``.

    A wall ahead reads the same from scan to scan (up to noise); a box stepping into the
    band in front makes the reading jump nearer from one scan to the next, and leave again
    when it has passed. Farther readings and small changes are taken at once. Before any
    reading is taken, a first one nearer than ``FIRST_FAR_M`` (``ahead``: its distance from
    the robot; None on the drive's first scan, taken at once) is held the same way.
    """

    jump_m: float = JUMP_M
    hold_s: float = HOLD_S
    value: float | None = None
    nearer_since: float | None = None  # s: a nearer reading has held since then
    held: float | None = None  # the first reading being held (no value yet)

    def update(self, reading: float, now: float, ahead: float | None = None) -> float | None:
        """Take ``reading`` at time ``now`` (s); the distance (m), None while none is taken."""
        if self.value is None and ahead is not None and ahead < FIRST_FAR_M:
            if self.held is None or abs(reading - self.held) > self.jump_m:
                self.held, self.nearer_since = reading, now  # a new first reading: hold it
            elif now - self.nearer_since >= self.hold_s:  # type: ignore[operator]
                self.value, self.nearer_since, self.held = reading, None, None
            return self.value
        if self.value is None or reading >= self.value - self.jump_m:
            self.value, self.nearer_since = reading, None
        elif self.nearer_since is None:
            self.nearer_since = now
        elif now - self.nearer_since >= self.hold_s:
            self.value, self.nearer_since = reading, None
        return self.value


# m: a line the scan sees through over a stretch longer than this is no wall of the room:
# through a wall the scan sees only doorways, at most 1.5 m wide (``specs/mission.md``)
SEEN_THROUGH_M = 1.7
# m: a point this far beyond a line was seen through it (range noise 0.01 m, a wall's line
# fitted to a few cm)
BEYOND_M = 0.3
# m: crossings of the line this far apart are two stretches (a jamb between them: beams hit
# it, none cross; at 4 m, 0.004 rad a beam puts them 0.02 m apart, more at a grazing angle)
THROUGH_GAP_M = 0.15


def seen_through(
    points_uv: np.ndarray, across: int, offset: float, lo: float = -np.inf, hi: float = np.inf
) -> float:
    """The longest stretch of a line through which the scan saw something beyond it, m.

    ``points_uv`` (N, 2): scan points in a frame whose origin is the viewpoint; the line is
    ``uv[:, across] == offset`` (``across`` 0: a line of constant u, 1: of constant v),
    taken between ``lo`` and ``hi`` along it. A beam to a point more than ``BEYOND_M`` beyond
    the line crossed it on the way; those crossings, sorted along the line, make stretches
    (broken where ``THROUGH_GAP_M`` apart). A room's wall is seen through only at its
    doorways; the face of something standing in the room (a box, a person) is seen past all
    along the room's side.
    """
    uv = np.asarray(points_uv, dtype=float).reshape(-1, 2)
    if offset == 0.0 or len(uv) == 0:
        return 0.0
    a = uv[:, across] * np.sign(offset)  # depth along the line's normal, away from the viewer
    beyond = a > abs(offset) + BEYOND_M
    if not beyond.any():
        return 0.0
    along = uv[beyond, 1 - across] * (abs(offset) / a[beyond])  # where each beam crossed it
    along = np.sort(along[(along > lo) & (along < hi)])
    if len(along) < 2:
        return 0.0
    breaks = np.flatnonzero(np.diff(along) > THROUGH_GAP_M)
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [len(along) - 1]])
    return float((along[ends] - along[starts]).max())


# beams: a jamb seen within this many beams of a covered sector's edge may be that edge (the
# scan jumps from a wall to no return there, as at a doorway), 0.02 rad
COVERED_EDGE_BEAMS = 5


def beside_covered(bearings: np.ndarray, scan: LaserData, beams: int = COVERED_BEAMS) -> np.ndarray:
    """Which ``bearings`` (rad, the robot's frame) lie in or within ``COVERED_EDGE_BEAMS`` of a
    covered sector of ``scan`` (``beams`` or more adjacent beams without a return)."""
    b = np.asarray(bearings, dtype=float).reshape(-1)
    out = np.zeros(len(b), dtype=bool)
    starts, ends = _lost_runs(scan)
    for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
        if end - start < beams:
            continue
        lo = scan.angle_min + (start - COVERED_EDGE_BEAMS) * scan.angle_increment
        hi = scan.angle_min + (end - 1 + COVERED_EDGE_BEAMS) * scan.angle_increment
        out |= (b >= lo) & (b <= hi)
    return out


# -- what moved in: returns in space an earlier scan saw through ------------------------------

# m: a return this much nearer than where the earlier scan's beams through it ended (its own
# and both neighbours) lies in space that scan saw free: something moved in (range noise
# 0.01 m; the moving_object fault's box moves 0.3 m in ``MOVED_COMPARE_S``)
MOVED_IN_M = 0.2
# beams: adjacent returns that moved in make something that moved (a 0.4 m box at 4 m spans
# 23; a mixed return is a beam, a jamb's corner seen from the doorway beside it up to 7)
MOVED_MIN_BEAMS = 10
# m: returns farther than this are not judged (a grazing wall far off changes range fast
# from beam to beam)
MOVED_RANGE_M = 4.0
# m a beam: nor returns off a surface whose range changes faster than this from beam to beam
# (a wall grazed at under ~17 deg: a pose off by a beam's angle moves its range 0.03 m+; the
# default mission tree's unfaulted runs flagged runs of such walls backing out of a room)
MOVED_GRAZING_M = 0.03
# beams: the earlier scan's beams this many either side of a return's ended beyond it too
# (not only its neighbours): the side of a thing that scan saw edge-on, seen from nearer,
# lies just beyond the thing's edge in that scan when the poses between are off by a
# centimetre (odometry over a second of driving: 0.005 rad and 0.008 m, 3 beams at 0.8 m);
# a course map, seed 9103: 10-19 places a scan along the side of the object (still, there
# since parking), taken then for something that moved in, and the search failed
# (object_not_found). A box moving 0.3 m a second still leaves 14 beams at 4 m
MOVED_EDGE_BEAMS = 4
# rad/s: nor scans taken turning faster than this (a 0.1 s scan turning 1.2 rad/s is skewed
# 0.12 rad: walls seem to move; unfaulted runs flagged them in every turn)
MOVED_MAX_TURN = 0.3
# s: a scan is compared with the newest one at least this much older (the box's edge moves
# 0.03 m a scan: scan to scan it stays within the margin)
MOVED_COMPARE_S = 1.0
# s: where something moved in is remembered this long (a box crossing waits while PICO is in
# its way, 0.5 m off: still then, it is still the box)
MOVED_KEEP_S = 10.0

# -- a jump of the pose the odometry did not see (a push, an odometry jump) -------------------
# An unseen push moves every depth edge in view at once: compared with a scan from before it,
# the jambs and corners seen past shift into space the earlier scan saw through, as if
# something had moved in there (a generated map, seed 10402, under the bump fault: 0.1 m over
# 0.2 s while driving through a doorway; 12-322 places a scan for a second, kept 10 s, and the
# search then dropped the object's sighting under them: object_not_found). So each scan is
# also compared with the kept scan ``JUMP_BASELINE_S`` older (just longer than a push): a
# still world from accurate odometry has nothing moved in over 0.3 s (the default tree's
# unfaulted runs, the default map and generated maps 3327, 10402, 10424, a course map 3327:
# none in any scan), and what it finds is a jump when the two scans' ranges disagree all
# over (``pose_jumped``): the scans from before are dropped and the places found since the
# earlier scan forgotten. Something that moved changes its own few beams only: the rest of
# the view still agrees.
JUMP_BASELINE_S = 0.25  # s: compared with the newest kept scan at least this much older ...
JUMP_BASELINE_MAX_S = 0.5  # s: ... and at most this much (after a gap in the scans: not)
# m: two scans' ranges this far apart (the median over the later scan's returns, each against
# the earlier scan's beam towards it) were taken from poses the odometry has wrong: a still
# view from accurate odometry agrees to 0.005 m, and so does one with a box crossing it (a
# generated map, seed 49, under moving_object: 0.005-0.006 m at each of the 20 scans where
# the box moved in); a push of 0.1 m over 0.2 s puts them 0.02-0.12 m apart (seed 10402)
JUMP_RESIDUAL_M = 0.015
# A push along the walls in view changes few ranges (a shift along a wall reads the same), so
# what moved in is a jump also when the later pose moved by some error (``JUMP_SHIFTS_M`` each
# way, ``JUMP_TURNS``) leaves nothing moved in and the ranges agree as well as from the pose
# given (within ``JUMP_AS_WELL_M``); a box's returns stay in space the earlier scan saw free
# whatever the error, and a pose moved off makes the rest of the view disagree (seed 49 under
# moving_object: 0.047 m at the errors that leave nothing moved in, against 0.005 m)
JUMP_SHIFTS_M = (-0.1, -0.05, 0.0, 0.05, 0.1)
JUMP_TURNS = (-0.05, 0.0, 0.05)
JUMP_AS_WELL_M = 0.005


def range_residual(
    before: ScanPoints,
    before_pose: tuple[float, float, float],
    after: ScanPoints,
    after_pose: tuple[float, float, float],
) -> float:
    """How far ``after``'s returns lie from where ``before``'s beams towards them ended: the
    median over those within ``MOVED_RANGE_M`` (m; NaN when none compares)."""
    q = to_child(before_pose, to_parent(after_pose, after.xy))
    dist = np.hypot(q[:, 0], q[:, 1])
    beam = np.rint((np.arctan2(q[:, 1], q[:, 0]) - before.angle_min) / before.angle_increment)
    ok = (beam >= 0) & (beam < before.n_beams) & (dist < MOVED_RANGE_M)
    r = _beam_ranges(before)[beam[ok].astype(int)]
    off = np.abs(dist[ok] - r)
    off = off[np.isfinite(off)]
    return float(np.median(off)) if len(off) else float("nan")


def pose_jumped(
    before: ScanPoints,
    before_pose: tuple[float, float, float],
    after: ScanPoints,
    after_pose: tuple[float, float, float],
) -> bool:
    """True when ``after`` has returns in space ``before`` saw through (``moved_in``) and the
    two scans disagree all over (``range_residual`` over ``JUMP_RESIDUAL_M``), or a small
    error of the later pose leaves none and fits the view as well: not something moving in
    but the pose off (the base pushed unseen, the odometry jumped)."""
    if not moved_in(before, before_pose, after, after_pose).any():
        return False
    given = range_residual(before, before_pose, after, after_pose)
    if given > JUMP_RESIDUAL_M:
        return True
    x, y, a = after_pose
    for da in JUMP_TURNS:
        for dx in JUMP_SHIFTS_M:
            for dy in JUMP_SHIFTS_M:
                off = (x + dx, y + dy, a + da)
                if off == after_pose or moved_in(before, before_pose, after, off).any():
                    continue
                if range_residual(before, before_pose, after, off) <= given + JUMP_AS_WELL_M:
                    return True
    return False


def _beam_ranges(points: ScanPoints) -> np.ndarray:
    """The range of every beam of ``points``' scan (NaN: no return)."""
    r = np.full(points.n_beams, np.nan)
    r[points.index] = points.ranges
    return r


def moved_in(
    before: ScanPoints,
    before_pose: tuple[float, float, float],
    after: ScanPoints,
    after_pose: tuple[float, float, float],
) -> np.ndarray:
    """Which points of ``after`` lie in space ``before`` saw through (poses: where each scan
    was taken, one frame; the points as the scan measured them): its beam towards the point
    and the ``MOVED_EDGE_BEAMS`` either side ended more than ``MOVED_IN_M`` beyond it; in runs of
    ``MOVED_MIN_BEAMS`` adjacent beams, within ``MOVED_RANGE_M``, off surfaces neither scan
    grazed (``MOVED_GRAZING_M``). A still world has none; a box or a person stepping in, many.

    ``moved_in_numpy`` after the transforms and the arc tangent, in one compiled pass
    (``kernels.moved_in_pass``): the same bits."""
    n = len(after)
    if n == 0 or len(before) == 0 or before.n_beams < 2 * MOVED_EDGE_BEAMS + 1:
        return moved_in_numpy(before, before_pose, after, after_pose)
    q = to_child(before_pose, to_parent(after_pose, after.xy))
    return kernels.moved_in_pass(
        q,
        np.arctan2(q[:, 1], q[:, 0]),
        after.ranges,
        after.index,
        after.n_beams,
        before.ranges,
        before.index,
        before.n_beams,
        float(before.angle_min),
        float(before.angle_increment),
        MOVED_EDGE_BEAMS,
        MOVED_RANGE_M,
        MOVED_IN_M,
        MOVED_GRAZING_M,
        MOVED_MIN_BEAMS,
    )


def moved_in_numpy(
    before: ScanPoints,
    before_pose: tuple[float, float, float],
    after: ScanPoints,
    after_pose: tuple[float, float, float],
) -> np.ndarray:
    """``moved_in`` in numpy (the form the compiled pass replaced; the tests compare them)."""
    n = len(after)
    out = np.zeros(n, dtype=bool)
    if n == 0 or len(before) == 0 or before.n_beams < 3:
        return out
    q = to_child(before_pose, to_parent(after_pose, after.xy))
    dist = np.hypot(q[:, 0], q[:, 1])
    beam = np.rint((np.arctan2(q[:, 1], q[:, 0]) - before.angle_min) / before.angle_increment)
    k = MOVED_EDGE_BEAMS
    ok = (beam >= k) & (beam <= before.n_beams - 1 - k) & (dist < MOVED_RANGE_M)
    ok &= after.ranges < MOVED_RANGE_M
    b = np.where(ok, beam, k).astype(int)
    r = _beam_ranges(before)
    # where the beam and those beside it ended (NaN: one of them saw nothing)
    ended = np.lib.stride_tricks.sliding_window_view(r, 2 * k + 1).min(axis=1)[b - k]
    seen_through = ok & (ended > dist + MOVED_IN_M)
    if np.count_nonzero(seen_through) < MOVED_MIN_BEAMS:
        return out
    ra = _beam_ranges(after)
    i = np.clip(after.index, 1, after.n_beams - 2)
    slope = 0.5 * np.abs(ra[i + 1] - ra[i - 1])  # NaN (a lost neighbour): not judged
    seen_through &= slope < MOVED_GRAZING_M
    # nor through a surface the earlier scan grazed (seen from a doorway, the wall it is in)
    seen_through &= 0.5 * np.abs(r[b + 1] - r[b - 1]) < MOVED_GRAZING_M
    # runs of adjacent beams of ``after``
    gap = np.diff(after.index) > 2  # a lost beam or two between neither breaks nor counts
    starts, ends = _runs(seen_through)
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        if e - s >= MOVED_MIN_BEAMS and not gap[s : e - 1].any():
            out[s:e] = True
    return out


@dataclass
class MovedInMemory:
    """Where something moved in lately (``moved_in``), kept ``MOVED_KEEP_S``: each new scan
    (``add``, with the pose it was taken from, one frame throughout) is compared with the
    newest kept one at least ``MOVED_COMPARE_S`` older; ``places`` (N, 3): x, y (that frame,
    m) and when (s). A scan taken after a jump of the pose (``pose_jumped`` against the kept
    one ``JUMP_BASELINE_S`` older) is compared with none from before the jump."""

    scans: list[tuple[float, tuple[float, float, float], ScanPoints]] = field(default_factory=list)
    places: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def add(
        self, points: ScanPoints, pose: tuple[float, float, float], now: float, turn: float = 0.0
    ) -> bool:
        """Take the scan ``points`` seen from ``pose`` at ``now``, turning at ``turn`` (rad/s;
        a scan taken turning faster than ``MOVED_MAX_TURN`` is neither judged nor kept to judge
        by, and the scans before it are dropped); True when ``places`` changed."""
        changed = False
        if len(self.places) and now - float(self.places[0, 2]) > MOVED_KEEP_S:
            self.places = self.places[now - self.places[:, 2] <= MOVED_KEEP_S]
            changed = True
        if abs(turn) > MOVED_MAX_TURN:  # and none from before the turn (odometry's turns
            self.scans = []  # are off by 2 %: 0.04 rad a half turn, 0.15 m at 4 m)
            return changed
        near = [s for s in self.scans if JUMP_BASELINE_S <= now - s[0] <= JUMP_BASELINE_MAX_S]
        if near and pose_jumped(near[-1][2], near[-1][1], points, pose):
            since = near[-1][0]  # the pose jumped after this scan: none from before it, and
            self.scans = [(now, pose, points)]  # nothing found since (found through the jump)
            if len(self.places) and float(self.places[:, 2].max()) > since:
                self.places = self.places[self.places[:, 2] <= since]
                changed = True
            return changed
        older = [s for s in self.scans if now - s[0] >= MOVED_COMPARE_S]
        if older:
            _, before_pose, before = older[-1]
            moved = moved_in(before, before_pose, points, pose)
            if moved.any():
                xy = to_parent(pose, points.xy[moved])
                new = np.column_stack([xy, np.full(len(xy), now)])
                self.places = np.vstack([self.places, new])
                changed = True
        # keep the newest scan older than the comparison interval, and all newer ones
        keep_from = len(older) - 1 if older else 0
        self.scans = self.scans[keep_from:] + [(now, pose, points)]
        return changed
