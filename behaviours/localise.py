"""Localisation behaviours: the global pose every tick, the room PICO is in, re-localising.

* ``Localise`` runs beside the mission for the whole run (RUNNING forever): it predicts the
  global pose (start = origin) from odometry every tick and corrects it from the laser
  (``pico_bt.mapping.localisation``: point-to-line ICP) at least every ``correct_every_m`` driven or
  ``correct_every_rad`` turned, against the walls mapped so far (phase 1: each accepted
  scan's wall lines are merged into ``/map_walls``; no line on which something moved in
  lately, ``/moved_in``, is a wall) or the saved walls (phase 2, mapping off).
  It also publishes the wall lines of each new scan (``/scan_lines``) so that the other
  leaves do not fit them again.
* ``TrackRoom`` moves PICO in the world model to the localised pose: crossing a door's span
  changes the room (and creates the room behind it on the first passage).
* ``IsPoseGood`` asks whether the pose rests on the laser; ``Relocalise`` stands still and
  asks ``Localise`` to match the scan from a spread of candidate poses around the current one.

The localiser keeps its state in the behaviour, so a pause (the safety layer overruling the
branch) loses nothing: the next prediction applies the whole odometry delta since the last.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D
from pico_bt.core import keys
from pico_bt.core.geometry import segment_distances
from pico_bt.core.io import Command, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.mapping.localisation import (
    LocaliserParams,
    LocaliserState,
    MatchParams,
    WallIndex,
    build_wall_index,
    correct,
    correction_due,
    initial_state,
    lines_to_global,
    match_scan,
    merge_walls,
    nearest_walls,
    pose_difference,
    predict,
    transform_points,
)
from pico_bt.mapping.odometry_jumps import (
    COMMAND_HISTORY,
    jump_beyond_commands,
    jump_beyond_limits,
    step_between,
)
from pico_bt.mapping.world_model import Pose2D as ModelPose
from pico_bt.mapping.world_model import WorldModel, move_to
from pico_bt.perception.lines import ScanLines, segment_scan
from pico_bt.trees import board

from .base import BehaviourParams, MovingBehaviour, PicoBehaviour
from .standing import moved_places

# A mapped line must be supported by this many points and fit them this well (m): the wall
# map is built only from clean, well-seen walls.
MAP_MIN_POINTS = 10
MAP_MAX_RMS = 0.02
MAP_MIN_LENGTH = 0.3  # m
# A new line whose end points and middle all lie this close (m) to mapped walls adds nothing.
COVERED_DISTANCE = 0.04
# A new line with this many places where something moved in lately (``/moved_in``: one a
# beam, in runs of 10 or more) within ``MOVED_NEAR_LINE_M`` of it is something that moved
# in, no wall: the moving_object fault's box crossing a room, its faces mapped as walls
# there, hid the object that appeared there after parking (generated 5311 under
# moving_object: the object 0.1 m from the box's mapped faces, "no object in view"). A wall
# beside it is mapped once the places are forgotten (``moving_view.MOVED_KEEP_S``).
MOVED_ON_LINE = 10
# m: the faces of something standing where it moved in lie this near the places its faces
# were seen moving in (a 0.4 m box: the face seen later meets them at a corner; the one seen
# moving in is on them); 5311's box's side face was mapped 0.13 m off them at its middle
MOVED_NEAR_LINE_M = 0.3
# m: a line mapped before anything could tell it had moved in (generated 5624: the box's faces
# mapped from the first scan that saw it, just after a turn, with no scan a second older to
# compare with) is unmapped once such places lie near its middle and this near both its ends
# (the places come from where the box went on: its side face's far end lay 0.38 m from them)
UNMAP_END_M = 2 * MOVED_NEAR_LINE_M
# m: a scan point whose nearest mapped wall ends this far short of it (along the wall) sees a
# part of that wall not mapped yet; matched point-to-point to the wall's end it would drag the
# pose along the wall, so it is left out of the match (it is mapped after the fix instead).
BEYOND_WALL_END = 0.03
# m: points farther than this from every mapped wall are left to the match's own gate.
FILTER_REACH = 0.5
# The scan match starts from the odometry prediction at most 0.2 m (or 0.3 rad) after the
# last fix, a few centimetres off: a 0.3 m gate shrinking to 0.1 m in 4 iterations, stopping
# at 0.1 mm steps, converges as well as the library's wider defaults at about half the cost.
MATCH_GATE_START = 0.3  # m
MATCH_GATE_ITERATIONS = 4
MATCH_STEP_TOLERANCE = 1e-4  # m and rad
# TrackRoom moves PICO in the world model once it has moved this far (m) or turned this much
# (rad): door crossings are found on the segment between the stored and the new pose.
TRACK_STEP = 0.01
TRACK_TURN = 0.02
# Candidate poses a re-localisation tries around the current one (m, rad).
RELOCALISE_OFFSETS = (0.0, -0.25, 0.25)
RELOCALISE_TURNS = (0.0, -0.15, 0.15)
# The prior a candidate pose is matched with (std, m, m, rad): wide, it is only a guess.
RESET_PRIOR_STD = (0.3, 0.3, 0.2)
# After a good match rejected as an implausible jump the pose's std per axis grows by this
# times the rejected correction (``widen_after_jump``): the same correction found again is
# then (1 / 1.5)^2 ~ 0.44 per axis in Mahalanobis^2, well inside the 3-dof gate (16.3).
JUMP_WIDEN = 1.5


def widen_after_jump(state: LocaliserState) -> LocaliserState:
    """The localiser's state after a correction, its gate widened if the match was good but
    rejected only as too far from the prediction (the odometry jumped, or the base was
    pushed): the next scan that agrees with that match is accepted, one that does not is
    judged as before. A single stray match moves nothing; a real jump is corrected one scan
    later instead of being driven on, 0.1 m off, until the pose counts as lost after 1.5 m
    (the default tree on generated hospitals under odometry_jump: doors and rooms missed)."""
    m = state.last_match
    if m is None or m.accepted or m.proposed is None:
        return state
    d = pose_difference(m.proposed, state.pose)
    return replace(state, covariance=state.covariance + np.diag(np.square(JUMP_WIDEN * d)))


class PoseStatus(enum.Enum):
    OK = "ok"  # the last laser correction was accepted in every direction
    PARTIAL = "partial"  # accepted only where the scan constrains the pose (a corridor)
    ODOMETRY = "odometry"  # no walls yet, or the last matches were rejected: odometry only
    LOST = "lost"  # odometry only for too long or too uncertain: re-localise


@dataclass(frozen=True)
class PoseQuality:
    """How good ``/pose`` is: status, standard deviations (m, rad), metres driven since the
    last accepted correction, accepted and rejected corrections so far."""

    status: PoseStatus
    std_xy: float
    std_yaw: float
    since_fix_m: float
    corrections: int
    rejections: int
    resets: int = 0


class TimedLines:
    """The wall lines of one scan (robot frame), fitted on first use and then kept.

    ``Localise`` publishes one per new scan; whoever needs the lines first (the mapping, the
    door detection) pays for the fit, the others reuse it.
    """

    def __init__(self, points: ScanPoints) -> None:
        self.points = points
        self.timestamp = points.timestamp
        self._lines: ScanLines | None = None

    @property
    def lines(self) -> ScanLines:
        if self._lines is None:
            self._lines = segment_scan(self.points)
        return self._lines


def scan_lines_for(points: ScanPoints, published: TimedLines | None) -> ScanLines:
    """The lines ``Localise`` published for this scan, or freshly fitted ones."""
    if published is not None and published.points is points:
        return published.lines
    return segment_scan(points)


def _closest_distance(start: np.ndarray, end: np.ndarray) -> float:
    """Distance (m) from the robot (the origin) to the segment start-end."""
    d = end - start
    n2 = float(d @ d)
    t = 0.0 if n2 == 0.0 else min(1.0, max(0.0, -float(start @ d) / n2))
    return float(np.hypot(*(start + t * d)))


def _segments(lines: ScanLines, points: ScanPoints, max_range: float) -> np.ndarray:
    """Robot-frame segments ``(K, 4)`` of the clean lines of a scan that come within
    ``max_range`` of the robot (for mapping)."""
    rows = [
        (*ln.start, *ln.end)
        for ln in lines.lines
        if ln.n >= MAP_MIN_POINTS
        and ln.rms <= MAP_MAX_RMS
        and ln.length >= MAP_MIN_LENGTH
        and _closest_distance(ln.start, ln.end) <= max_range
    ]
    return np.asarray(rows, dtype=float).reshape(-1, 4)


class Localise(PicoBehaviour):
    """Keep the global pose (start = origin) from odometry and laser corrections; RUNNING forever.

    Blackboard:

    | key | type | unit | r/w |
    |---|---|---|---|
    | ``/odometry`` | OdometryData | m, rad | r |
    | ``/command_sent`` | Command | m/s, rad/s | r (odometry against the motion commanded) |
    | ``/points`` | ScanPoints | robot frame, m | r |
    | ``/mapping`` | bool | | r (absent: ``mapping`` parameter) |
    | ``/moved_in`` | (N, 3) array | odometry frame, m, s | r (no wall where it moved in) |
    | ``/pose_reset`` | list of (x, y, yaw) or None | global | r/w (cleared when done) |
    | ``/map_walls`` | (N, 4) array | global, m | r/w (w while mapping) |
    | ``/pose`` | drive.Pose2D | global, m, rad | w |
    | ``/pose_quality`` | PoseQuality | | w |
    | ``/scan_lines`` | TimedLines | robot frame | w (each new scan) |
    """

    class Params(BehaviourParams):
        correct_every_m: float = Field(
            default=0.2, gt=0, le=0.2, description="laser fix at least every, m"
        )
        correct_every_rad: float = Field(default=0.3, gt=0, description="and every turn of, rad")
        map_every_m: float = Field(default=0.3, gt=0, description="merge the walls seen every, m")
        map_every_rad: float = Field(default=0.3, gt=0, description="and every turn of, rad")
        mapping: bool = Field(
            default=True, description="build the wall map (phase 1) unless /mapping says"
        )
        max_points: int = Field(
            default=200, ge=30, description="scan points matched (thinned evenly)"
        )
        min_inlier_ratio: float = Field(
            default=0.25,
            gt=0,
            le=1,
            description="share of the scan on mapped walls for a fix (new ground is unmapped)",
        )
        map_range_m: float = Field(
            default=4.0, gt=0, description="walls farther than this are not mapped, m"
        )
        lost_after_m: float = Field(
            default=1.5, gt=0, description="odometry only for this far: lost, m"
        )
        lost_std_m: float = Field(
            default=0.3, gt=0, description="position std beyond which the pose is lost, m"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.ODOMETRY, keys.POINTS, keys.MAPPING, keys.COMMAND_SENT, keys.MOVED_IN):
            self.bb.register_key(key, access=Access.READ)
        for key in (keys.POSE_RESET, keys.MAP_WALLS, keys.POSE, keys.POSE_QUALITY, keys.SCAN_LINES):
            self.bb.register_key(key, access=Access.WRITE)
        p = self.params
        self.loc_params = LocaliserParams(
            match=MatchParams(
                max_points=p.max_points,
                min_inlier_ratio=p.min_inlier_ratio,
                gate_start=MATCH_GATE_START,
                gate_iterations=MATCH_GATE_ITERATIONS,
                step_tolerance=MATCH_STEP_TOLERANCE,
            ),
            correct_every=p.correct_every_m,
            correct_every_turn=p.correct_every_rad,
        )
        self.state: LocaliserState = initial_state((0.0, 0.0, 0.0), self.loc_params)
        self._index: WallIndex | None = None
        self._index_of: np.ndarray | None = None
        self._last_scan: float | None = None
        self._since_map_m = math.inf
        self._since_map_rad = 0.0
        self._resets = 0
        self._odom: OdometryData | None = None  # the last odometry read
        self._jumped = False  # the odometry jumped and no scan has been matched since
        # the last COMMAND_HISTORY commands sent (vx, vy, va)
        self._sent: list[tuple[float, float, float]] = []
        self._step_velocity: tuple[float, float, float] | None = None  # of the last odometry step

    def initialise(self) -> None:
        self.state = initial_state((0.0, 0.0, 0.0), self.loc_params)
        self._odom = None
        self._jumped = False
        self._sent = []
        self._step_velocity = None
        self._last_scan = None
        self._since_map_m = math.inf
        self._since_map_rad = 0.0

    # --- helpers --------------------------------------------------------------------

    def _walls(self) -> tuple[np.ndarray, WallIndex]:
        walls = self._read(keys.MAP_WALLS)
        if walls is None:
            walls = np.zeros((0, 4))
        if self._index is None or self._index_of is not walls:
            self._index = build_wall_index(walls)
            self._index_of = walls
        return walls, self._index

    def _on_mapped_walls(self, points: ScanPoints, index: WallIndex) -> np.ndarray:
        """The scan points (robot frame) that do not lie beyond the end of a mapped wall."""
        xy = points.xy
        walls = index.walls
        n = self.params.max_points
        if len(xy) > n:  # the match thins evenly to this many anyway
            xy = xy[np.linspace(0, len(xy) - 1, n).round().astype(np.int64)]
        if len(xy) == 0 or len(walls) == 0:
            return np.asarray(xy)
        q = transform_points(self.state.pose, xy)
        c = nearest_walls(index, q, reach=FILTER_REACH)
        ok = c.segment >= 0
        seg = walls[np.maximum(c.segment, 0)]
        at_a = np.hypot(*(c.closest - seg[:, 0:2]).T) < 1e-9
        at_b = np.hypot(*(c.closest - seg[:, 2:4]).T) < 1e-9
        d = seg[:, 2:4] - seg[:, 0:2]
        u = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
        along = np.abs(np.einsum("ij,ij->i", q - c.closest, u))
        beyond = ok & (at_a | at_b) & (along > BEYOND_WALL_END)
        return np.asarray(xy[~beyond])

    def _mapping(self) -> bool:
        m = self._read(keys.MAPPING)
        return bool(self.params.mapping if m is None else m)

    def _reset(self, candidates: list[Any], points: ScanPoints, index: WallIndex) -> str:
        """Match the scan from every candidate pose; the best accepted match becomes the pose."""
        prior = np.diag(np.square(RESET_PRIOR_STD))
        wide = MatchParams(
            max_points=self.params.max_points, min_inlier_ratio=self.params.min_inlier_ratio
        )
        best = None
        for c in candidates:
            m = match_scan(points, index, np.asarray(c, dtype=float), prior, wide)
            if m.accepted and (
                best is None or (m.inlier_ratio, -m.rms) > (best.inlier_ratio, -best.rms)
            ):
                best = m
        self._resets += 1
        odom = self.state.odom
        if best is None:
            self.state = replace(
                initial_state(np.asarray(candidates[0], dtype=float), self.loc_params, prior),
                odom=odom,
                fallback=True,
            )
            return "re-localisation found no match: first candidate kept"
        self.state = replace(
            initial_state(best.pose, self.loc_params, best.covariance),
            odom=odom,
            last_match=best,
            corrections=self.state.corrections + 1,
        )
        return f"re-localised from {len(candidates)} candidates (inliers {best.inlier_ratio:.2f})"

    def _map(
        self, lines: ScanLines, points: ScanPoints, walls: np.ndarray, index: WallIndex
    ) -> int:
        """Merge the scan's new wall lines into the map; returns how many were new."""
        stale = self._moved_on(walls, whole=True)
        if stale.any():  # mapped from a scan before the move was seen: no wall after all
            board.write(self.bb, keys.MAP_WALLS, walls[~stale])
            walls, index = self._walls()
        local = _segments(lines, points, self.params.map_range_m)
        if len(local) == 0:
            return 0
        segs = lines_to_global(self.state.pose, local)
        if len(walls):
            a, b = segs[:, 0:2], segs[:, 2:4]
            probe = np.vstack([a, b, 0.5 * (a + b)])
            near = nearest_walls(index, probe, reach=COVERED_DISTANCE).segment >= 0
            covered = near.reshape(3, -1).all(axis=0)
            segs = segs[~covered]
        segs = segs[~self._moved_on(segs)]
        if len(segs) == 0:
            return 0
        merged = merge_walls(walls, segs)
        board.write(self.bb, keys.MAP_WALLS, merged)
        self._walls()
        return len(segs)

    def _moved_on(self, segs: np.ndarray, whole: bool = False) -> np.ndarray:
        """Which of the lines ``segs`` (global, (K, 4)) have ``MOVED_ON_LINE`` places where
        something moved in lately (``/moved_in``) near them: no walls. ``whole``: and a place
        near its middle and within ``UNMAP_END_M`` of each end (a mapped wall is unmapped
        only where what moved in lies along it, never a long wall a box stood beside)."""
        out = np.zeros(len(segs), dtype=bool)
        odom = self.state.odom
        if len(segs) == 0 or odom is None:
            return out
        xy = moved_places(self._read(keys.MOVED_IN), tuple(odom), tuple(self.state.pose))
        if len(xy) < MOVED_ON_LINE:
            return out
        dist = segment_distances(xy, segs)  # (N places, K lines)
        out = np.count_nonzero(dist <= MOVED_NEAR_LINE_M, axis=0) >= MOVED_ON_LINE
        if whole and out.any():
            a, d = segs[:, None, 0:2], segs[:, None, 2:4] - segs[:, None, 0:2]  # (K, 1, 2)
            for f, reach in ((0.0, UNMAP_END_M), (0.5, MOVED_NEAR_LINE_M), (1.0, UNMAP_END_M)):
                probe = a + f * d  # (K, 1, 2): its ends and its middle
                out &= (np.hypot(*np.moveaxis(xy[None] - probe, -1, 0)) <= reach).any(axis=1)
        return out

    # --- the tick -------------------------------------------------------------------

    def update(self) -> Status:
        odom = self._read(keys.ODOMETRY)
        points: ScanPoints | None = self._read(keys.POINTS)
        before = self.state
        sent: Command | None = self._read(keys.COMMAND_SENT)
        if sent is not None:
            self._sent = [*self._sent, (sent.vx, sent.vy, sent.va)][-COMMAND_HISTORY:]
        if odom is not None:
            jump = self._jump(odom)
            self._odom = odom
            self.state = predict(self.state, odom, self.loc_params)
            if jump is not None:
                # not motion: the pose is that uncertain now, nothing is mapped until a
                # scan has been matched, and the next scan is matched whatever the distance
                widened = self.state.covariance + np.diag(np.square(JUMP_WIDEN * jump))
                self.state = replace(self.state, covariance=widened)
                self._jumped = True
        pose, was = self.state.pose, before.pose
        moved = math.hypot(pose[0] - was[0], pose[1] - was[1])
        turned = abs(float(pose[2] - was[2]))
        self._since_map_m += moved
        self._since_map_rad += min(turned, 2 * math.pi - turned)
        note = ""
        new_scan = points is not None and len(points) > 0 and points.timestamp != self._last_scan
        if new_scan:
            assert points is not None
            self._last_scan = points.timestamp
            lines = TimedLines(points)
            board.write(self.bb, keys.SCAN_LINES, lines)
            walls, index = self._walls()
            reset = self._read(keys.POSE_RESET)
            if reset and len(walls):
                note = self._reset(list(reset), points, index)
                board.write(self.bb, keys.POSE_RESET, None)
                self._jumped = self._jumped and self.state.fallback
            elif len(walls) and (self._jumped or correction_due(self.state, self.loc_params)):
                self.state = widen_after_jump(
                    correct(
                        self.state, self._on_mapped_walls(points, index), index, self.loc_params
                    )
                )
                match = self.state.last_match
                if match is not None and match.accepted:
                    self._jumped = False
            mapping = self._mapping()
            fixed = self.state.last_match is not None and self.state.last_match.accepted
            fixed = fixed and not self._jumped
            due = (
                len(walls) == 0
                or self._since_map_m >= self.params.map_every_m
                or self._since_map_rad >= self.params.map_every_rad
            )
            if mapping and due and (len(walls) == 0 or (fixed and not self.state.fallback)):
                added = self._map(lines.lines, points, walls, index)
                self._since_map_m = 0.0
                self._since_map_rad = 0.0
                if added:
                    note = note or f"mapped {added} new wall line(s)"
        quality = self._quality()
        x, y, yaw = (float(v) for v in self.state.pose)
        board.write(self.bb, keys.POSE, Pose2D(x, y, yaw))
        board.write(self.bb, keys.POSE_QUALITY, quality)
        self.feedback_message = (
            f"pose ({x:.2f}, {y:.2f}, {math.degrees(yaw):.0f} deg) {quality.status.value}, "
            f"std {quality.std_xy * 100:.0f} cm" + (f"; {note}" if note else "")
        )
        return Status.RUNNING

    def _jump(self, odom: OdometryData) -> np.ndarray | None:
        """The unexplained part of the odometry's move since the last message when it
        jumped: faster than the base can (``odometry_jump``) or away from every motion the
        commands sent, the velocity it had and a stall explain (``commanded_jump``)."""
        previous = self._odom
        if previous is None:
            return None
        step = step_between(previous, odom)
        dt = odom.timestamp - previous.timestamp
        jump = jump_beyond_limits(step, max(0.0, dt))
        if dt <= 0.0:
            return None if jump is None else np.array(jump)
        if jump is None:
            had = [] if self._step_velocity is None else [self._step_velocity]
            jump = jump_beyond_commands(step, dt, [*self._sent, *had])
        self._step_velocity = (step[0] / dt, step[1] / dt, step[2] / dt)
        return None if jump is None else np.array(jump)

    def _quality(self) -> PoseQuality:
        st = self.state
        std = st.std
        std_xy = float(math.hypot(std[0], std[1]))
        walls = self._read(keys.MAP_WALLS)
        have_walls = walls is not None and len(walls) > 0
        if st.last_match is None or not have_walls or st.fallback:
            status = PoseStatus.ODOMETRY
        else:
            status = PoseStatus.OK if st.last_match.status.value == "ok" else PoseStatus.PARTIAL
        if have_walls and (
            (st.fallback and st.driven >= self.params.lost_after_m)
            or std_xy >= self.params.lost_std_m
        ):
            status = PoseStatus.LOST
        return PoseQuality(
            status,
            std_xy,
            float(std[2]),
            float(st.driven),
            st.corrections,
            st.rejections,
            self._resets,
        )


class TrackRoom(PicoBehaviour):
    """Keep PICO's pose and room in the world model; RUNNING forever.

    Crossing a door's span (between two ticks' poses) moves PICO into the room behind it,
    creating that room on the first passage (``pico_bt.mapping.world_model.move_to``).

    Blackboard: ``/pose`` (drive.Pose2D, global, r), ``/world_model`` (WorldModel, r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POSE, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        pose: Pose2D | None = self._read(keys.POSE)
        if model is None or pose is None:
            self.feedback_message = "no world model or pose yet"
            return Status.RUNNING
        p = model.pose
        if (
            math.hypot(pose.x - p.x, pose.y - p.y) >= TRACK_STEP
            or abs(pose.yaw - p.yaw) >= TRACK_TURN
        ):
            model = move_to(model, ModelPose(x=pose.x, y=pose.y, yaw=pose.yaw))
            board.write(self.bb, keys.WORLD_MODEL, model)
        room = model.room(model.current_room)
        self.feedback_message = f"in {room.kind} {room.name}"
        return Status.RUNNING


class IsPoseGood(PicoBehaviour):
    """Does the pose rest on the laser (not lost)?

    Blackboard: ``/pose_quality`` (PoseQuality, r).
    """

    KIND = "condition"

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POSE_QUALITY, access=Access.READ)

    def update(self) -> Status:
        q: PoseQuality | None = self._read(keys.POSE_QUALITY)
        if q is None:
            self.feedback_message = "no pose yet"
            return Status.FAILURE
        if q.status is PoseStatus.LOST:
            self.feedback_message = (
                f"pose lost ({q.since_fix_m:.1f} m on odometry, std {q.std_xy:.2f} m)"
            )
            return Status.FAILURE
        self.feedback_message = f"pose {q.status.value}, std {q.std_xy * 100:.0f} cm"
        return Status.SUCCESS


class Relocalise(MovingBehaviour):
    """Stand still and have ``Localise`` match the scan from poses spread around the current one.

    Succeeds once the localiser reports a reset with an accepted match; fails with
    ``POSE_LOST`` after ``timeout_s``.

    Blackboard: ``/pose`` (r), ``/pose_quality`` (r), ``/pose_reset`` (w), ``/command`` (w),
    ``/failure`` (w).
    """

    class Params(BehaviourParams):
        timeout_s: float = Field(default=2.0, gt=0)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POSE, access=Access.READ)
        self.bb.register_key(keys.POSE_QUALITY, access=Access.READ)
        self.bb.register_key(keys.POSE_RESET, access=Access.WRITE)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.started = 0.0
        self.resets_before = 0

    def initialise(self) -> None:
        self.started = self.now
        q: PoseQuality | None = self._read(keys.POSE_QUALITY)
        self.resets_before = q.resets if q is not None else 0
        pose: Pose2D | None = self._read(keys.POSE)
        x, y, a = (pose.x, pose.y, pose.yaw) if pose is not None else (0.0, 0.0, 0.0)
        board.write(
            self.bb,
            keys.POSE_RESET,
            [
                (x + dx, y + dy, a + da)
                for da in RELOCALISE_TURNS
                for dx in RELOCALISE_OFFSETS
                for dy in RELOCALISE_OFFSETS
            ],
        )

    def update(self) -> Status:
        self.halt()
        q: PoseQuality | None = self._read(keys.POSE_QUALITY)
        if q is not None and q.resets > self.resets_before:
            if q.status in (PoseStatus.OK, PoseStatus.PARTIAL):
                self.feedback_message = "re-localised"
                return Status.SUCCESS
            board.write(self.bb, keys.FAILURE, keys.FailureReason.POSE_LOST)
            self.feedback_message = "re-localisation found no match"
            return Status.FAILURE
        if self.now - self.started > self.params.timeout_s:
            board.write(self.bb, keys.FAILURE, keys.FailureReason.POSE_LOST)
            self.feedback_message = "re-localisation timed out"
            return Status.FAILURE
        self.feedback_message = "re-localising: waiting for a scan"
        return Status.RUNNING
