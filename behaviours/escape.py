"""Escape-room behaviours, after the team's plan (``specs/mission.md``, challenge 1), made to
hold on the course's own maps (issue 9): hand-drawn rooms with cabinets, blocks and stubs.

* ``IsExitVisible``: is there an exit (a 0.5-1.5 m gap between wall lines) in the scan that
  has not been given up? The deep ones first (the beams through them reach far beyond the
  jambs, ``pico_bt.perception.openings``), then those seen too obliquely to tell; a gap that
  shows less depth than a corridor would from here (a recess beside a cabinet) is passed
  over, and so is a given-up one seen again where the odometry's drift has moved it since
  (``ExitMemory.seen_again``). The chosen one goes to ``/exit`` in the odometry frame.
* ``IsExitKnown``: is there an exit estimate on ``/exit`` that has not been given up?
* ``DriveToExit``: drive to a point ``offset_m`` before the exit's centre, facing out,
  re-detecting the exit on the way and going around what stands in the straight way
  (``pico_bt.control.detour``). It fails with ``NOT_AN_EXIT`` when the gap, seen from in
  front, shows no depth, and with ``SETPOINT_BLOCKED`` when it stops getting closer.
* ``GiveUpExit`` (recovery): count a failure against ``/exit``, and give the exit up (it is
  kept in ``/exit_memory`` and passed over from then on) when the failure says it is no exit
  or after ``max_failures``; a given-up exit is removed from ``/exit``.

Following the corridor out is ``corridor.FollowCorridor``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.detour import DetourParams, plan_detour
from pico_bt.control.drive import ROTATION_GAIN, DriveParams, Setpoint, drive_to_setpoint
from pico_bt.control.velocity_filter import filter_command
from pico_bt.core import keys
from pico_bt.core.geometry import Pose2, to_child, to_parent, wrap_angle
from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    ROBOT_RADIUS,
    Command,
    FloatArray,
    OdometryData,
)
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import Exit, ExitParams, ScanDirection, detect_exits
from pico_bt.perception.lines import segment_scan
from pico_bt.perception.openings import (
    DepthParams,
    DepthVerdict,
    depth_verdict,
    free_along,
    opening_depth,
    seen_width,
)

from .base import BehaviourParams, PicoBehaviour
from .exit_memory import (
    SAME_WIDTH_M,
    ExitEstimate,
    ExitMemory,
    nested_in,
    sighting_weight,
)
from .motion import (
    RecentPoints,
    RememberingMove,
    clear_of_remembered,
    declare_passage,
)
from .mouth_view import corridor_walls, unseen_side
from .passable import PASSABLE_SHARE, passable_turned, passes_filter

EXIT_KEY = "/exit"
EXIT_MEMORY_KEY = "/exit_memory"


def odom_pose(odom: OdometryData) -> Pose2:
    return (odom.x, odom.y, odom.a)


def exit_in_odom(ex: Exit, odom: OdometryData, now: float) -> ExitEstimate:
    pose = odom_pose(odom)
    first, second, centre = to_parent(pose, np.vstack([ex.first, ex.second, ex.centre]))
    normal = to_parent((0.0, 0.0, odom.a), ex.normal)
    return ExitEstimate(
        first, second, centre, normal, ex.width, now, weight=sighting_weight(ex.centre)
    )


def visible_exits(points: ScanPoints, params: ExitParams) -> list[Exit]:
    """Exits found searching both ways, nearest first (coincident ones kept once)."""
    scan_lines = segment_scan(points, params.lines)
    found: list[Exit] = []
    for direction in (ScanDirection.RIGHT_TO_LEFT, ScanDirection.LEFT_TO_RIGHT):
        for ex in detect_exits(points, params, scan_lines, direction=direction):
            if all(np.linalg.norm(ex.centre - f.centre) > 0.2 for f in found):
                found.append(ex)
    found.sort(key=lambda e: float(np.linalg.norm(e.centre)))
    return found


@dataclass(frozen=True)
class Sighting:
    """One exit seen in one scan: the detection (robot frame), its depth and verdict."""

    exit: Exit
    depth: float
    verdict: DepthVerdict


def sightings(points: ScanPoints, params: ExitParams, depth: DepthParams) -> list[Sighting]:
    """The exits of the scan with the depth seen through each (robot frame), nearest first;
    the verdict expects the depth of the part of each gap seen through (``seen_width``: a
    block standing before it hides the rest, course seed 10890)."""
    out = []
    for ex in visible_exits(points, params):
        d = opening_depth(points, ex.first, ex.second)
        seen = seen_width(points, ex.first, ex.second)
        out.append(Sighting(ex, d, depth_verdict(d, seen, ex.incidence, depth)))
    return out


class ExitParamsModel(BehaviourParams):
    min_width_m: float = Field(default=0.5, gt=0)
    max_width_m: float = Field(default=1.5, gt=0)
    deep_m: float = Field(
        default=DepthParams().deep,
        gt=0,
        description="beams through a gap reaching this far beyond its jambs: it leads out, m",
    )


# m: a free-standing object up to this long in front of a gap is a block before the exit
# (the course's small blocks are ~0.1 m, seen end on up to ~0.2 m), not an occluding corner.
SMALL_OCCLUDER = 0.25


def _exit_params(p: ExitParamsModel) -> ExitParams:
    return ExitParams(
        min_width=p.min_width_m,
        max_width=p.max_width_m,
        max_occluder=SMALL_OCCLUDER,
        carry_jamb=True,
    )


def _depth_params(p: ExitParamsModel) -> DepthParams:
    return DepthParams(deep=p.deep_m)


class IsExitVisible(PicoBehaviour):
    """Is an exit 0.5-1.5 m wide, not given up, in the current scan? On SUCCESS ``/exit``
    holds the best one: the nearest deep one, else the nearest that cannot be told yet.

    Blackboard: ``/points`` (ScanPoints, r), ``/odometry`` (OdometryData, r),
    ``/exit_memory`` (ExitMemory, r/w: a given-up exit seen again is moved onto the
    sighting, ``ExitMemory.seen_again``), ``/exit`` (ExitEstimate, odometry frame, w).
    """

    KIND = "condition"
    Params = ExitParamsModel

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POINTS, access=Access.READ)
        self.bb.register_key(keys.ODOMETRY, access=Access.READ)
        self.bb.register_key(EXIT_MEMORY_KEY, access=Access.WRITE)
        self.bb.register_key(EXIT_KEY, access=Access.WRITE)

    def update(self) -> Status:
        points = self._read(keys.POINTS)
        odom = self._read(keys.ODOMETRY)
        if points is None or odom is None:
            self.feedback_message = "no scan or odometry yet"
            return Status.FAILURE
        memory: ExitMemory = self._read(EXIT_MEMORY_KEY) or ExitMemory()
        seen = sightings(points, _exit_params(self.params), _depth_params(self.params))
        ests = [exit_in_odom(s.exit, odom, self.now) for s in seen]
        tracked, again = memory.seen_again(ests, self.now)
        if tracked != memory:
            self.bb.set(EXIT_MEMORY_KEY, tracked)
        kept, passed = [], []
        for s, est, given_up in zip(seen, ests, again, strict=True):
            if given_up:
                passed.append("given up")
            elif s.verdict is DepthVerdict.SHALLOW:
                passed.append("a recess")
            else:
                kept.append((s, est))
        # a gap drawn across the front of a narrower one behind it is not the exit: that is
        kept = [k for k in kept if not any(nested_in(k[1], o[1]) for o in kept if o is not k)]
        if not kept:
            self.feedback_message = "no exit in view" + (
                f" (passed over: {', '.join(passed)})" if passed else ""
            )
            return Status.FAILURE
        s, est = min(
            kept,
            key=lambda k: (
                k[0].verdict is not DepthVerdict.DEEP,
                float(np.hypot(*k[0].exit.centre)),
            ),
        )
        self.bb.set(EXIT_KEY, replace(est, depth=s.depth, verdict=s.verdict))
        ex = s.exit
        self.feedback_message = (
            f"exit {ex.width:.2f} m wide at {np.linalg.norm(ex.centre):.2f} m, "
            f"{math.degrees(math.atan2(ex.centre[1], ex.centre[0])):+.0f} deg, "
            f"{s.verdict.value} ({s.depth:.1f} m beyond)"
        )
        return Status.SUCCESS


class IsExitKnown(PicoBehaviour):
    """Is there an exit estimate on ``/exit`` that has not been given up?

    Blackboard: ``/exit`` (ExitEstimate, r), ``/exit_memory`` (ExitMemory, r).
    """

    KIND = "condition"

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(EXIT_KEY, access=Access.READ)
        self.bb.register_key(EXIT_MEMORY_KEY, access=Access.READ)

    def update(self) -> Status:
        ex: ExitEstimate | None = self._read(EXIT_KEY)
        memory: ExitMemory = self._read(EXIT_MEMORY_KEY) or ExitMemory()
        if ex is None:
            self.feedback_message = "no exit known"
            return Status.FAILURE
        if memory.given_up(ex.centre):
            self.feedback_message = "the known exit was given up"
            return Status.FAILURE
        rec = memory.find(ex.centre)
        self.feedback_message = f"exit known ({ex.verdict.value}, {ex.sightings} sightings" + (
            f", {rec.failures} failed tries)" if rec is not None else ")"
        )
        return Status.SUCCESS


PASSAGE_ZONE = 1.0  # m: within this of the mouth point the robot is passing the exit
# m: the last stretch to the mouth point merges onto the exit's axis instead of driving
# straight at the point: the velocity filter refuses steep moves toward a wall closer than
# its 0.35 m, and the wall of a corridor flush with a side wall runs on into the room, 0.25 m
# off the axis of a 0.5 m exit; merging toward a point this far ahead keeps the angle shallow
MERGE_ZONE = 1.0
MERGE_LOOKAHEAD = 0.5
DETOUR_MIN = 0.3  # m: closer to the mouth point than this the way is driven straight
AXIS_STEP_SPEED = 0.1  # m/s, the sideways step toward the axis the velocity filter is asked about


# m: the exit's centre line is checked free this far either side of it, from the mouth
# point: a jamb met off-centre lies outside, a recess's back wall across it does not
CENTRE_BAND = 0.1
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
# The mouth point slides along the exit's axis toward the mouth, in MOUTH_STEP steps down to
# MOUTH_MIN_OFFSET before it (the disc's front still short of the mouth), until the disc
# there keeps MOUTH_CLEARANCE beyond its radius from what was seen (a cabinet standing near
# the mouth) or, for a narrow exit, all the gap leaves (its half width less MOUTH_SLACK).
MOUTH_MIN_OFFSET = 0.25  # m
MOUTH_STEP = 0.05  # m
MOUTH_CLEARANCE = 0.08  # m beyond the footprint
MOUTH_SLACK = 0.02  # m


def mouth_offset(
    obstacles: FloatArray, centre: FloatArray, normal: FloatArray, width: float, offset: float
) -> float:
    """How far before the exit's ``centre`` (robot frame, m; ``normal`` out through it) the
    mouth point lies: ``offset``, or nearer the mouth where the disc at ``offset`` comes
    closer than the clearance above to ``obstacles`` (robot frame points), down to
    ``MOUTH_MIN_OFFSET``; ``offset`` when nowhere on the way fits."""
    need = min(ROBOT_RADIUS + MOUTH_CLEARANCE, width / 2 - MOUTH_SLACK)
    if len(obstacles) == 0:
        return offset
    o = offset
    while o >= MOUTH_MIN_OFFSET - 1e-9:
        p = centre - o * normal
        if float(np.min(np.hypot(*(obstacles - p).T))) >= need:
            return o
        o -= MOUTH_STEP
    return offset


# A gap seen face on within this incidence that shows no depth is a recess: the verdict of
# such a sighting counts (more obliquely, the near jamb hides what lies behind it).
FACE_ON = math.radians(40.0)
# face-on sightings finding a recess before the exit is refused, and more of them than
# face-on sightings that did not: one view through a gap can be cut short (a stub on the
# corridor's wall, a beam's noise) where the others saw the corridor (course seed 3049)
SHALLOW_SIGHTINGS = 2


def merge_sighting(
    current: ExitEstimate, seen: ExitEstimate, s: Sighting, now: float
) -> ExitEstimate:
    """``current`` with one more sighting ``s`` of it (``seen``: the sighting in the odometry
    frame): a running mean weighted by range (``sighting_weight``), so the near sightings,
    taken last, dominate (course seed 1392: 49 sightings from 6-4 m, off by the odometry's
    drift since and a notch at a jamb, held the estimate 0.25 m beside a 0.7 m exit, and the
    gap was judged no exit from in front of its jamb); the depth seen, the verdict (once DEEP
    it stays so) and the face-on shallow / open counts go on."""
    k = current.sightings
    mine = sighting_weight(s.exit.centre)
    before = current.weight if current.weight > 0.0 else k * mine
    w = mine / (before + mine)
    normal = (1 - w) * current.normal + w * seen.normal
    normal /= np.linalg.norm(normal)
    deep = current.verdict is DepthVerdict.DEEP or s.verdict is DepthVerdict.DEEP
    face_on = s.exit.incidence <= FACE_ON
    shallow = face_on and s.verdict is DepthVerdict.SHALLOW and not deep
    return ExitEstimate(
        (1 - w) * current.first + w * seen.first,
        (1 - w) * current.second + w * seen.second,
        (1 - w) * current.centre + w * seen.centre,
        normal,
        (1 - w) * current.width + w * seen.width,
        now,
        k + 1,
        max(current.depth, s.depth),
        DepthVerdict.DEEP if deep else current.verdict,
        current.shallow + int(shallow),
        current.open + int(face_on and not shallow),
        before + mine,
    )


def mouth_obstacles(
    memory: RecentPoints, odom: OdometryData, centre: FloatArray, normal: FloatArray, offset: float
) -> FloatArray:
    """The remembered points that can crowd a mouth point up to ``offset`` before the exit's
    ``centre`` along ``normal`` (odometry frame), in the robot frame (``RecentPoints.within``):
    those within the disc's clearance of that way (``mouth_offset``)."""
    along = offset * max(1.0, float(np.linalg.norm(normal)))
    return memory.within(odom, centre, along + ROBOT_RADIUS + MOUTH_CLEARANCE)


DETOUR = DetourParams()  # the parameters DriveToExit plans its detours with


def detour_obstacles(memory: RecentPoints, odom: OdometryData, target: Setpoint) -> FloatArray:
    """The remembered points a detour to ``target`` (robot frame) can be decided by, in the
    robot frame (``RecentPoints.within``): the straight way's test sees only points nearer
    the segment than a clearance, and the grid covers the box around robot and target
    ``margin`` wide; the disc about the segment's middle that holds both."""
    half = 0.5 * math.hypot(target.x, target.y)
    reach = half + max(DETOUR.margin * math.sqrt(2.0), DETOUR.clearance, DETOUR.goal_clearance)
    middle = to_parent(odom_pose(odom), np.array([0.5 * target.x, 0.5 * target.y]))
    return memory.within(odom, middle, reach)


class DriveToExit(RememberingMove):
    """Drive to ``offset_m`` before the exit's centre, facing out, re-detecting on the way;
    nearer the mouth when a cabinet or block seen near it leaves the disc no room there
    (``mouth_offset``).

    The exit estimate is refined with every re-detection (a running mean); its depth is
    checked: seen face on and shallow ``SHALLOW_SIGHTINGS`` times (and more often than not,
    face on), or once in front of it
    with less than ``deep_m`` free along its centre line beyond it (``free_along``) or no
    corridor walls behind it (``corridor_walls``), it is not an exit (``NOT_AN_EXIT``; with
    no scan at all nothing is checked). When what is in the scan stands in the straight way
    to the mouth point, the move goes around it (``plan_detour``); it never moves toward what
    it saw a moment ago beside or behind itself (``clear_of``). Stuck: ``SETPOINT_BLOCKED``.

    With ``through`` the last stretch pursues the axis point ``MERGE_LOOKAHEAD`` ahead of the
    robot rather than the mouth point itself, so the robot passes the point moving and the corridor drive takes over at speed instead
    of from rest (the same checks decide there: aligned, on the axis, the gap deep).

    Within ``PASSAGE_ZONE`` of the mouth point it declares ``/passage`` (the safety layer
    then keeps only ``motion.PASSAGE_CLEARANCE`` from the jambs, and from the side wall that runs on
    into a corridor flush with it).

    Blackboard: ``/points`` (r), ``/odometry`` (r), ``/command_sent`` (r),
    ``/exit`` (ExitEstimate, odometry frame, r/w), ``/command`` (w), ``/failure`` (w),
    ``/passage`` (keys.Passage, w), ``/recent_points`` (RecentPoints, r/w).
    """

    class Params(ExitParamsModel):
        offset_m: float = Field(default=0.2, ge=0, description="stop this far before the centre, m")
        match_m: float = Field(
            default=0.4,
            gt=0,
            description="a re-detection this close (and as wide, SAME_WIDTH_M) is the same exit, m",
        )
        redetect_beyond_m: float = Field(
            default=0.5, ge=0, description="re-detect only while the exit is farther than this, m"
        )
        # The mouth point only hands over to FollowCorridor, which centres the robot itself;
        # in a 0.5 m corridor the jambs stop the last centimetres of a diagonal approach.
        reach_m: float = Field(default=0.06, gt=0, description="position tolerance, m")
        reach_yaw_rad: float = Field(default=0.06, gt=0, description="heading tolerance, rad")
        lateral_m: float = Field(
            default=0.06,
            gt=0,
            description="off the exit's axis at the mouth point: the corridor drive merges on, m",
        )
        through: bool = Field(
            default=False,
            description=(
                "pass the mouth point at speed: on the last stretch pursue the axis point"
                " MERGE_LOOKAHEAD ahead of the robot, and hand over to the corridor drive"
                " moving (false: brake to a stop at the point)"
            ),
        )
        detour: bool = Field(default=True, description="go around what stands in the way")

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(EXIT_KEY, access=Access.WRITE)
        self.bb.register_key(keys.PASSAGE, access=Access.WRITE)

    def _redetect(self, current: ExitEstimate, odom: OdometryData) -> ExitEstimate:
        pose = odom_pose(odom)
        if float(np.linalg.norm(to_child(pose, current.centre))) < self.params.redetect_beyond_m:
            return current
        depth = _depth_params(self.params)
        seen_now = sightings(self.points, _exit_params(self.params), depth)
        for s in seen_now:
            seen = exit_in_odom(s.exit, odom, self.now)
            if s.verdict is not DepthVerdict.SHALLOW and nested_in(current, seen):
                # the estimate was drawn across the front of the exit: that one from now on
                return replace(seen, depth=s.depth, verdict=s.verdict)
        for s in seen_now:
            seen = exit_in_odom(s.exit, odom, self.now)
            near = float(np.linalg.norm(seen.centre - current.centre)) <= self.params.match_m
            if near and abs(seen.width - current.width) <= SAME_WIDTH_M:
                return merge_sighting(current, seen, s, self.now)
        return current

    def initialise(self) -> None:
        super().initialise()
        self.offset = self.params.offset_m  # m, the mouth point's offset: only ever shrinks

    def _slide_mouth(self, current: ExitEstimate, odom: OdometryData, memory: RecentPoints) -> None:
        """Bring the mouth point nearer the mouth when what was seen crowds it (``mouth_offset``)."""
        if self.offset <= MOUTH_MIN_OFFSET:
            return
        seen = mouth_obstacles(memory, odom, current.centre, current.normal, self.params.offset_m)
        pose = odom_pose(odom)
        centre = to_child(pose, current.centre)
        normal = to_parent((0.0, 0.0, -odom.a), current.normal)
        self.offset = min(
            self.offset, mouth_offset(seen, centre, normal, current.width, self.params.offset_m)
        )

    def _goal_yaw(self, current: ExitEstimate, odom: OdometryData) -> tuple[FloatArray, float]:
        goal = current.centre - self.offset * current.normal
        yaw = wrap_angle(math.atan2(current.normal[1], current.normal[0]) - odom.a)
        return goal, yaw

    def _no_exit_here(
        self, local: FloatArray, n: FloatArray, current: ExitEstimate
    ) -> tuple[str, bool] | None:
        """Why the gap in front of the robot, face on at last, is no exit (None: it is one),
        and whether that is decided: its centre line must run free well beyond it, and a
        corridor's walls run on along both sides of it. With no scan at all there is nothing
        to judge by; a side short of wall points whose beams mostly returned nothing was not
        seen (``mouth_view.unseen_side``): undecided, looked at again."""
        points = self.points
        if len(points) == 0:
            return None
        abeam = local - n * float(local @ n)  # on the axis, abeam the robot
        to_gap = float(local @ n) + self.offset
        beyond = free_along(points, abeam, n, CENTRE_BAND) - to_gap
        if beyond < self.params.deep_m:
            return f"{beyond:.2f} m free beyond the gap", True
        gap = local + n * self.offset
        band = (gap, n, current.width / 2, CORRIDOR_PROBE, CORRIDOR_SLACK, CORRIDOR_FROM)
        left, right = corridor_walls(points, *band)
        if min(left, right) < CORRIDOR_POINTS:
            short = [
                (name, side)
                for name, side, count in (("left", 1.0, left), ("right", -1.0, right))
                if count < CORRIDOR_POINTS
            ]
            unseen = [name for name, side in short if unseen_side(points, *band, side)]
            if len(unseen) == len(short):
                return f"the corridor's {' and '.join(unseen)} wall unseen (no returns)", False
            return f"no corridor behind the gap ({left} / {right} wall points)", True
        return None

    def _through_in_time(self, remaining: float, yaw: float, along: float, across: float) -> bool:
        """Whether driving on at full speed still arrives at the mouth point facing out and on
        the axis (else the last stretch brakes to the point, as without ``through``): the
        heading, closing at the drive's rotation gain (and rate limit), within
        ``reach_yaw_rad`` before ``remaining`` is covered at full speed, and the offset from
        the axis, shrinking by e over each MERGE_LOOKAHEAD of pursuit, within ``lateral_m``
        at the point. Course room 2616: an exit seen late, the robot passed the point 0.16 m
        off the axis, turned back toward it and stood turning 1 s."""
        tol, e = self.params.reach_yaw_rad, abs(yaw)
        knee = MAX_ROTATION / ROTATION_GAIN  # rad: above it the rate limit turns the robot
        turn = 0.0
        if e > tol:
            turn = max(e - knee, 0.0) / MAX_ROTATION + math.log(min(e, knee) / tol) / ROTATION_GAIN
        off_axis = abs(across) * math.exp(min(along, 0.0) / MERGE_LOOKAHEAD)
        return remaining / MAX_TRANSLATION >= turn and off_axis <= self.params.lateral_m

    def _held_off_axis(self, across: float, m: FloatArray, width: float) -> bool:
        """Whether the velocity filter holds the robot off the exit's axis: within the exit's
        span, a step toward the axis (``m`` its left, robot frame) would be refused (a side
        wall that runs on into a corridor flush with it, nearer than the filter's 0.35 m:
        course room 1430, a 0.51 m exit, the room's wall 0.23 m off its axis). FollowCorridor,
        driving on, merges the rest."""
        if abs(across) > width / 2:
            return False
        toward = -math.copysign(1.0, across) * m * AXIS_STEP_SPEED
        step = Command(float(toward[0]), float(toward[1]), 0.0)
        got = filter_command(step, self.points)
        return math.hypot(got.vx, got.vy) < PASSABLE_SHARE * AXIS_STEP_SPEED

    def update(self) -> Status:
        odom = self.odometry
        current: ExitEstimate | None = self._read(EXIT_KEY)
        if odom is None or current is None:
            return self.fail(keys.FailureReason.EXIT_LOST, "no exit estimate to drive to")
        memory = self.remember()
        current = self._redetect(current, odom)
        self.bb.set(EXIT_KEY, current)
        if current.shallow >= SHALLOW_SIGHTINGS and current.shallow > current.open:
            return self.fail(
                keys.FailureReason.NOT_AN_EXIT,
                f"not an exit: seen face on, it ends {current.depth:.2f} m behind its jambs",
            )
        self._slide_mouth(current, odom, memory)
        goal, yaw = self._goal_yaw(current, odom)
        local = to_child(odom_pose(odom), goal)
        remaining = float(np.hypot(*local))
        if remaining < PASSAGE_ZONE:
            declare_passage(self.bb, self.now)
        # the robot in the exit's axis frame: ``along`` < 0 before the goal, ``across`` left
        n = to_parent((0.0, 0.0, -odom.a), current.normal)
        m = np.array([-n[1], n[0]])
        along, across = float(-local @ n), float(-local @ m)
        detour = None
        merging = remaining < MERGE_ZONE and along < -self.params.reach_m
        if merging:
            # merge onto the axis at a shallow angle: the target on the goal's cross line,
            # on the way to a point MERGE_LOOKAHEAD ahead on the axis
            lateral = across * min(max(1.0 + along / MERGE_LOOKAHEAD, 0.0), 1.0)
            point = local + m * lateral
            if self.params.through and self._through_in_time(remaining, yaw, along, across):
                # the same way on, the point itself: beyond the braking curve's reach, so the
                # robot is not brought to rest at the mouth point (the corridor drive, next in
                # the same tick, starts from the speed it arrives with)
                point = local + n * (along + MERGE_LOOKAHEAD)
            target = Setpoint(float(point[0]), float(point[1]), yaw)
        else:
            target = Setpoint(float(local[0]), float(local[1]), yaw)
        if self.params.detour and remaining > DETOUR_MIN:
            detour = plan_detour(
                detour_obstacles(memory, odom, target), np.array([target.x, target.y])
            )
            if detour is not None and detour.length <= self.params.reach_m:
                # the grid's nearest open cell to a goal it has closed is where the robot
                # stands (a mouth point nearer a flush side wall than the grid's hard
                # clearance: course room 1430): that way goes nowhere, the straight one is
                # driven (the velocity filter keeps the disc off what stands in it)
                detour = None
        if detour is not None:
            wp = detour.waypoint
            target = Setpoint(float(wp[0]), float(wp[1]), math.atan2(float(wp[1]), float(wp[0])))
            remaining = detour.length
        out = drive_to_setpoint(
            target,
            self.last_command,
            self.period(),
            DriveParams(
                position_tolerance=self.params.reach_m, yaw_tolerance=self.params.reach_yaw_rad
            ),
        )
        # off the axis by up to lateral_m the corridor drive merges on: a sideways correction
        # here, toward a side wall closer than the filter's 0.35 m, would be refused
        arrived = (
            abs(along) <= self.params.reach_m
            and abs(yaw) <= self.params.reach_yaw_rad
            and (
                abs(across) <= self.params.lateral_m
                or self._held_off_axis(across, m, current.width)
            )
        )
        if arrived or (out.reached and detour is None and not merging):
            verdict = self._no_exit_here(local, n, current)
            if verdict is not None and verdict[1]:
                return self.fail(keys.FailureReason.NOT_AN_EXIT, f"not an exit: {verdict[0]}")
            if verdict is not None:
                # not seen is not judged: stand and look again (the stall window bounds it:
                # SETPOINT_BLOCKED, counted against the exit, which is tried again after)
                self.halt()
                if self.stalled(remaining + 0.1 * abs(yaw)):
                    return self.fail(
                        keys.FailureReason.SETPOINT_BLOCKED, f"at the exit, {verdict[0]}"
                    )
                self.feedback_message = f"in front of the exit, waiting: {verdict[0]}"
                return Status.RUNNING
            self.bb.set(EXIT_KEY, replace(current, verdict=DepthVerdict.DEEP))
            self.halt()
            self.feedback_message = f"in front of the exit ({current.sightings} sightings)"
            return Status.SUCCESS
        if self.stalled(remaining + 0.1 * abs(yaw)):
            return self.fail(keys.FailureReason.SETPOINT_BLOCKED, "blocked on the way to the exit")
        cmd = clear_of_remembered(out.command, memory, odom)
        if remaining < PASSAGE_ZONE and not passes_filter(out.command, cmd, self.points):
            # at the mouth, between a jamb and a side wall within the filter's reach (course
            # room 1430): the least turn of the drive that goes through, toward the target first
            turned = passable_turned(
                out.command,
                self.points,
                target.y,
                lambda c: clear_of_remembered(c, memory, odom),
            )
            cmd = cmd if turned is None else turned
        self.command(cmd)
        self.feedback_message = f"to the exit: {remaining:.2f} m, {math.degrees(yaw):+.0f} deg" + (
            " (around an obstacle)" if detour is not None else ""
        )
        return Status.RUNNING


class GiveUpExit(PicoBehaviour):
    """Count the last failure against the exit on ``/exit``; give the exit up when the
    failure says it is no exit (``give_up_on``; for a gap whose beams were seen to reach
    far beyond it, DEEP, not the ``counted_if_deep`` ones: a dead end met there may be a jamb
    met off-centre) or after ``max_failures`` failures.

    A given-up exit is kept in ``/exit_memory`` (``IsExitVisible`` and ``IsExitKnown`` pass
    it over from then on) and removed from ``/exit``. Succeeds when it has recorded the
    failure (the tree then starts over), fails when there is no exit to record it against.

    Blackboard: ``/failure`` (FailureReason, r), ``/exit`` (ExitEstimate, r/w),
    ``/exit_memory`` (ExitMemory, r/w).
    """

    class Params(BehaviourParams):
        give_up_on: list[keys.FailureReason] = Field(
            default=[keys.FailureReason.NOT_AN_EXIT, keys.FailureReason.DEAD_END],
            description="failures that show the candidate is no exit: give it up at once",
        )
        counted_if_deep: list[keys.FailureReason] = Field(
            default=[keys.FailureReason.DEAD_END],
            description="... except these, for a gap seen to lead far (DEEP): counted only",
        )
        max_failures: int = Field(
            default=3, ge=1, description="other failures before the candidate is given up"
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.READ)
        self.bb.register_key(EXIT_KEY, access=Access.WRITE)
        self.bb.register_key(EXIT_MEMORY_KEY, access=Access.WRITE)

    def update(self) -> Status:
        ex: ExitEstimate | None = self._read(EXIT_KEY)
        if ex is None:
            self.feedback_message = "no exit to give up"
            return Status.FAILURE
        reason = self._read(keys.FAILURE, keys.FailureReason.NONE)
        if not isinstance(reason, keys.FailureReason):
            reason = keys.FailureReason.NONE
        memory: ExitMemory = self._read(EXIT_MEMORY_KEY) or ExitMemory()
        old = memory.find(ex.centre)
        failures = (old.failures if old is not None else 0) + 1
        # a gap seen to lead far is not given up on one dead end: the robot may only have
        # met its jamb off-centre; it is after max_failures like any other failure
        deep = ex.verdict is DepthVerdict.DEEP
        at_once = reason in self.params.give_up_on and not (
            deep and reason in self.params.counted_if_deep
        )
        give_up = at_once or failures >= self.params.max_failures
        memory, rec = memory.with_failure(ex.centre, reason, give_up, ex.width, self.now, ex.normal)
        self.bb.set(EXIT_MEMORY_KEY, memory)
        if give_up:
            self.bb.set(EXIT_KEY, None)
            self.feedback_message = (
                f"gave the exit up ({reason.value}, after {rec.failures} failed tries)"
            )
        else:
            self.feedback_message = (
                f"exit failed {rec.failures} of {self.params.max_failures} times ({reason.value})"
            )
        return Status.SUCCESS
