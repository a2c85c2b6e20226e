"""The wall-repulsion safety decorator the tree loader puts over every subtree.

It keeps the team's 0.15 m from walls (``specs/mission.md``, "Safety") and never stands in
the way of what it protects: a repulsion the velocity filter would refuse (a side-drive
toward a wall as close as the one it flees, between the jambs of a 0.5 m corridor) does not
overrule the subtree; one that gains no clearance for ``stall_s`` yields to the subtree for
``yield_s`` (whose own stall detection then fails it with a reason for a recovery), and a
move passing a narrow opening may declare on ``/passage`` the smaller clearance the
opening leaves (a corridor 0.5 m wide leaves 5 cm beside the disc).
"""

from __future__ import annotations

import math
import typing
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt
import py_trees
from py_trees.common import Access, Status
from pydantic import BaseModel, Field

from pico_bt.control import compiled
from pico_bt.control.velocity_filter import SAFETY_DISTANCE as FILTER_SAFETY_DISTANCE
from pico_bt.control.velocity_filter import filter_command
from pico_bt.core import keys
from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    PICO_ANGLE_MAX,
    ROBOT_RADIUS,
    Command,
    FloatArray,
)
from pico_bt.core.scan import ScanPoints, supported_mask
from pico_bt.perception.moving_view import COVERED_BEAMS
from pico_bt.trees import board

from .base import BehaviourParams

# The band in front of the robot that a forward move would sweep is a little wider than the
# disc, as in the velocity filter: laser noise is +-0.01 m.
SWEPT_MARGIN = 0.02  # m
# A wall this close to dead ahead (lateral offset of its closest point, m) gives no side to
# turn away from; the freer half of the scan decides instead.
DEAD_AHEAD = 0.01  # m
# rad: the sector the repulsion guards, the EMC laser's (a scan's rounding allowed for).
GUARDED_HALF_ANGLE = PICO_ANGLE_MAX + 1e-6
# Off-centre in a narrow corridor the side-drive is proportional to the offset: the robot
# would reach the centre in about this time, so it slows down there instead of overshooting.
CENTRING_TIME = 0.5  # s
# rad: a side-drive goes toward what lies within this of its direction (+-90 deg), inside the
# guarded sector: a covered sector there (``moving_view.COVERED_BEAMS`` adjacent beams without
# a return) hides what it would drive into (a generated map, seed 10412, under blanked_sector: a
# jamb 0.14 m to the right went blind, and the side-drive from the left jamb hit it)
SIDE_CONE = math.pi / 3


class WallRepulsionParams(BehaviourParams):
    distance_m: float = Field(
        0.15, gt=0.0, description="clearance beyond the footprint (m) below which it repulses"
    )
    release_margin_m: float = Field(
        0.05, ge=0.0, description="hysteresis (m): released above distance_m + this"
    )
    repulse_speed: float = Field(
        0.1, gt=0.0, le=MAX_TRANSLATION, description="side-drive speed away from the wall (m/s)"
    )
    turn_speed: float = Field(
        0.5, gt=0.0, le=MAX_ROTATION, description="turn rate away from a wall in front (rad/s)"
    )
    balance_tolerance_m: float = Field(
        0.03,
        ge=0.0,
        description="centred (m): opposite clearance within this of the near one, do nothing",
    )
    stall_s: float = Field(
        3.0,
        gt=0.0,
        description="s: a repulsion (over activations less than this apart) that has not gained "
        "clearance for this long gives way to the subtree (wedged: turning gains nothing, or "
        "the velocity filter stops the side-drive)",
    )
    yield_s: float = Field(
        3.0,
        ge=0.0,
        description="s the subtree then runs unrepulsed, every nested layer with it (long "
        "enough for the subtree's own progress check to fail it, so that a recovery acts)",
    )


@dataclass(frozen=True)
class Repulsion:
    """What the decorator decided this tick: repulse with ``command``, or let the child run."""

    active: bool
    message: str
    command: Command | None = None
    clearance: float = math.inf  # m, the closest supported point beyond the footprint


def _side(y: float) -> str:
    return "left" if y > 0.0 else "right"


def blind_toward(points: ScanPoints, side: float) -> bool:
    """Does a covered sector of ``points``' scan (``COVERED_BEAMS`` or more adjacent beams
    without a point) lie within ``SIDE_CONE`` of a side-drive to the left (``side`` > 0) or
    the right (< 0), inside the guarded sector? There the scan knows nothing: not free
    (indoors a wall is in range everywhere)."""
    if points.n_beams == 0:
        return False
    kept = np.concatenate(([-1], np.asarray(points.index, dtype=np.int64), [points.n_beams]))
    gaps = np.flatnonzero(np.diff(kept) - 1 >= COVERED_BEAMS)
    if len(gaps) == 0:
        return False
    centre = math.copysign(math.pi / 2, side)
    lo = max(centre - SIDE_CONE, -GUARDED_HALF_ANGLE)
    hi = min(centre + SIDE_CONE, GUARDED_HALF_ANGLE)
    first = points.angle_min + (kept[gaps] + 1) * points.angle_increment  # the gap's bearings
    last = points.angle_min + (kept[gaps + 1] - 1) * points.angle_increment
    return bool(np.any((first <= hi) & (last >= lo)))


def closest_supported(
    xy: FloatArray, supported: npt.NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray, int, int] | None:
    """The supported points of ``xy``, their ranges, the argmin of those and the argmin among
    those in the guarded sector (-1: none); None without supported points (the numpy form of
    ``compiled.closest_supported``, which answers the same bits)."""
    xy = xy[supported]
    if len(xy) == 0:
        return None
    ranges = np.hypot(xy[:, 0], xy[:, 1])
    nearest = int(np.argmin(ranges))
    # The repulsion guards the sector the design's laser saw (the EMC framework's +-2 rad).
    # What a wider laser (the real PICO's Hokuyo, +-135 deg) sees behind that is not repulsed
    # from: side-driving is no escape from a wall behind, parking backs into one on purpose,
    # and the velocity filter still refuses any motion into what is too close.
    bearing = np.abs(np.arctan2(xy[:, 1], xy[:, 0]))
    ahead = np.flatnonzero(bearing <= GUARDED_HALF_ANGLE)
    i = int(ahead[np.argmin(ranges[ahead])]) if len(ahead) else -1
    return xy, ranges, nearest, i


def assess_walls(points: ScanPoints, params: WallRepulsionParams, was_active: bool) -> Repulsion:
    """Decide whether to repulse from the closest supported scan point, and how.

    Pure: the scan in the robot frame, the parameters and the hysteresis state in.
    """
    if len(points) == 0:
        return Repulsion(False, "no laser points: passing through")
    supported = supported_mask(points)
    found = compiled.closest_supported(points.xy, supported, GUARDED_HALF_ANGLE)
    if found is None:  # no supported point, or a bearing on the sector's edge: numpy's
        found = closest_supported(points.xy, supported)
        if found is None:
            return Repulsion(False, "no supported laser points: passing through")
    xy, ranges, nearest, i = found
    # (i: the closest within the guarded sector, -1 if none)
    clearance = float(ranges[i]) - ROBOT_RADIUS if i >= 0 else math.inf
    if i < 0:
        i = nearest
    closest = xy[i]
    where = f"{clearance:.2f} m at {math.degrees(math.atan2(closest[1], closest[0])):+.0f} deg"

    threshold = params.distance_m + (params.release_margin_m if was_active else 0.0)
    too_close = clearance <= threshold if was_active else clearance < threshold
    if not too_close:
        c = xy[nearest]
        gap = float(ranges[nearest]) - ROBOT_RADIUS
        return Repulsion(
            False,
            f"clear: closest wall {gap:.2f} m at {math.degrees(math.atan2(c[1], c[0])):+.0f} deg",
            clearance=clearance,
        )

    # The opposite side: the nearest point on the other side of the robot (left vs right).
    # Side-driving away from one wall only helps when the other side has more room: at the
    # mouth of a corridor as narrow as the robot both jambs are about equally close.
    near_left = closest[1] > 0.0
    other = (xy[:, 1] < 0.0) if near_left else (xy[:, 1] > 0.0)
    other &= xy[:, 0] > -ROBOT_RADIUS  # beside or ahead: where a side-drive would go
    opposite = float(ranges[other].min()) - ROBOT_RADIUS if other.any() else None
    in_front = closest[0] > 0.0 and abs(float(closest[1])) < ROBOT_RADIUS + SWEPT_MARGIN
    if not in_front and opposite is not None and opposite - clearance <= params.balance_tolerance_m:
        return Repulsion(
            False,
            f"centred between walls ({where}, {opposite:.2f} m opposite): passing through",
            clearance=clearance,
        )

    if not in_front and opposite is not None and opposite < FILTER_SAFETY_DISTANCE:
        # Centring would drive toward a wall the final velocity filter already keeps PICO from
        # (it refuses any motion toward a point this close): repulsing could only stop PICO
        # between the two for good. Let the child drive along them, as when centred.
        return Repulsion(
            False,
            f"squeezed between walls ({where}, {opposite:.2f} m opposite): passing through",
            clearance=clearance,
        )

    lateral_offset = float(closest[1])
    if in_front:
        # Wall in front: turn away without driving; turning right puts a wall that is
        # front-left further left, out of the swept band.
        if abs(lateral_offset) > DEAD_AHEAD:
            turn_left = lateral_offset < 0.0
        else:
            left = ranges[xy[:, 1] > 0.0]
            right = ranges[xy[:, 1] < 0.0]
            turn_left = (left.mean() if len(left) else 0.0) >= (right.mean() if len(right) else 0.0)
        va = params.turn_speed if turn_left else -params.turn_speed
        return Repulsion(
            True,
            f"repulsing: wall {where} in front, turning {'left' if turn_left else 'right'}",
            Command(0.0, 0.0, va),
            clearance,
        )

    away = -1.0 if lateral_offset > 0.0 else 1.0
    direction = _side(away)
    if blind_toward(points, away):
        # The side it would drive to sees nothing (a hand or a person on the laser, the
        # blanked_sector fault): unknown, not free. Let the child drive on (the velocity
        # filter still stops every motion into what is seen too close).
        return Repulsion(
            False,
            f"wall {where}, blind to the {direction}: passing through",
            clearance=clearance,
        )
    narrow = opposite is not None and opposite < params.distance_m + params.release_margin_m
    if narrow:
        assert opposite is not None
        speed = min(params.repulse_speed, 0.5 * (opposite - clearance) / CENTRING_TIME)
        message = f"centring: wall {where}, {opposite:.2f} m opposite, side-driving {direction}"
    else:
        speed = params.repulse_speed
        message = f"repulsing: wall {where}, side-driving {direction}"
    return Repulsion(True, message, Command(0.0, away * speed, 0.0), clearance)


# A repulsion whose translation the velocity filter cuts below this share is refused.
REFUSED_SHARE = 0.5
GAIN_M = 0.02  # m of clearance a run of repulsions must gain to count as headway


# The loader nests a safety layer per tree file, so each tick several decorators assess the
# same scan: the last few decisions are kept per (scan, parameters, hysteresis state).
# (Keyed by the parameters' identity, not their value: hashing and comparing a pydantic
# model costs more than the lookup; the layers of a tree file share one parameters object,
# and an equal one under another identity only assesses again, to the same decision.)
_decisions: dict[tuple[int, int, bool], tuple[ScanPoints, WallRepulsionParams, Repulsion]] = {}
_DECISIONS_KEPT = 8  # distinct (params, state) pairs seen in one tick, with room to spare
# the parameters with ``distance_m`` lowered to a passage's clearance, per (parameters, clearance)
_narrowed: dict[tuple[int, float], tuple[WallRepulsionParams, WallRepulsionParams]] = {}


def _assess_once(points: ScanPoints, params: WallRepulsionParams, was_active: bool) -> Repulsion:
    key = (id(points), id(params), was_active)
    hit = _decisions.get(key)
    if hit is not None and hit[0] is points and hit[1] is params:  # ids are reused after GC
        return hit[2]
    decision = assess_walls(points, params, was_active)
    if len(_decisions) >= _DECISIONS_KEPT:
        _decisions.clear()
    _decisions[key] = (points, params, decision)
    return decision


class WallRepulsion(py_trees.decorators.Decorator):
    """Overrule the subtree while a wall is too close; then let it resume where it was.

    While the closest supported point of ``/points`` is within ``distance_m`` of the
    footprint, it writes a repulsion command (side-drive away from the wall; with the wall in
    front, turn away without driving) and returns RUNNING *without ticking its child*, which
    keeps its RUNNING status and is not initialised again when it resumes. It releases above
    ``distance_m + release_margin_m`` (hysteresis). Between two walls about equally close (a
    narrow corridor, clearances within ``balance_tolerance_m``) it does nothing, as repulsing
    from one into the other is useless; off-centre there it side-drives toward the centre,
    unless the farther wall is itself within the final velocity filter's safety distance (the
    filter refuses a side-drive toward it): then it lets the child drive along the two.

    Where an occupancy grid is mapped (``/occupancy``, ``/pose``), its side-drive moves
    toward no occupied cell the grid remembers just behind PICO, out of the laser's sight.

    Nor does it side-drive toward a covered sector of the scan (``blind_toward``: 50 or
    more adjacent beams without a return, a hand or a person on the laser): what lies there
    is unknown, not free; it lets the child drive on instead.

    Blackboard:

    | key | type | unit | r/w |
    |---|---|---|---|
    | ``/points`` | ScanPoints | robot frame, m | r |
    | ``/time`` | float | s | r |
    | ``/passage`` | keys.Passage or None | m, s | r (a smaller ``distance_m`` until then) |
    | ``/safety_yield`` | float | s | r/w (all layers give way until then) |
    | ``/occupancy``, ``/pose`` | OccupancyMap, Pose2D | global, m | r (where mapped) |
    | ``/command`` | Command | m/s, rad/s | w (only while repulsing) |
    | ``/safety_active`` | bool | | w (every tick) |

    Giving way (one mechanism, ``stall_s`` and ``yield_s``): a repulsion the velocity filter
    would mostly refuse does not overrule (the robot would only stand still); one that has
    not gained ``GAIN_M`` of clearance for ``stall_s``, over activations less than
    ``stall_s`` apart (wedged: turning from a wall in front gains nothing, or the filter
    stops the side-drive), yields to the subtree for ``yield_s``, as if the wall were not
    there (the velocity filter still stops every motion into it), so that the subtree's own
    progress check fails it with a ``FailureReason`` and the tree's recovery acts instead of
    a stall the referee ends. Every layer yields together (``/safety_yield``), or the nested
    layers would take turns. Without ``/time`` on the blackboard it never yields.

    ``activations`` counts how often it took over, ``yields`` how often it gave way.
    """

    KIND: ClassVar[str] = "decorator"
    Params: ClassVar[type[BaseModel]] = WallRepulsionParams

    def __init__(
        self, name: str, child: py_trees.behaviour.Behaviour, params: BaseModel | None = None
    ) -> None:
        super().__init__(name=name, child=child)
        self.params: Any = params if params is not None else self.Params()
        self.bb = self.attach_blackboard_client(name=name)
        self.bb.register_key(keys.POINTS, access=Access.READ)
        self.bb.register_key(keys.TIME, access=Access.READ)
        self.bb.register_key(keys.PASSAGE, access=Access.READ)
        self.bb.register_key(keys.SAFETY_YIELD, access=Access.WRITE)
        self.bb.register_key(keys.OCCUPANCY, access=Access.READ)
        self.bb.register_key(keys.POSE, access=Access.READ)
        self.bb.register_key(keys.COMMAND, access=Access.WRITE)
        self.bb.register_key(keys.SAFETY_ACTIVE, access=Access.WRITE)
        self.active = False
        self.activations = 0
        self.yields = 0
        self._passing = ""
        self._episode_since = -math.inf  # when the current run of repulsions last gained
        self._episode_best = -math.inf  # m, the best clearance it reached
        self._last_active = -math.inf

    def _guarded(self, cmd: Command) -> Command:
        """``cmd`` kept from the occupied cells the grid remembers just behind PICO, out of
        the laser's sight (``frontiers.guard_rear``), where a grid is mapped."""
        from .frontiers import REAR_GUARD_M, guard_rear, remembered_cells

        try:
            grid = board.get(self.bb, keys.OCCUPANCY)
            pose = board.get(self.bb, keys.POSE)
        except KeyError:
            return cmd
        if grid is None or pose is None:
            return cmd
        return guard_rear(cmd, remembered_cells(grid, pose, ROBOT_RADIUS + REAR_GUARD_M))

    def _points(self) -> ScanPoints:
        points: ScanPoints | None = board.read(self.bb, keys.POINTS)
        return points if points is not None else ScanPoints.empty()

    def _read(self, key: str) -> Any:
        return board.read(self.bb, key)  # (None when not on the blackboard yet)

    def _params(self, now: float | None) -> WallRepulsionParams:
        """The parameters, with ``distance_m`` lowered to ``/passage`` while it holds."""
        passage = self._read(keys.PASSAGE)
        if (
            not isinstance(passage, keys.Passage)
            or now is None
            or now > passage.until_s
            or passage.clearance_m >= self.params.distance_m
        ):
            return typing.cast(WallRepulsionParams, self.params)
        clearance = max(passage.clearance_m, 1e-3)
        base = typing.cast(WallRepulsionParams, self.params)
        hit = _narrowed.get((id(base), clearance))
        if hit is not None and hit[0] is base:
            return hit[1]
        # one object for every layer of the same parameters (``_assess_once`` is keyed by it)
        narrow = base.model_copy(update={"distance_m": clearance})
        if len(_narrowed) >= _DECISIONS_KEPT:
            _narrowed.clear()
        _narrowed[(id(base), clearance)] = (base, narrow)
        return narrow

    def _gives_way(self, decision: Repulsion, points: ScanPoints, now: float | None) -> Repulsion:
        """The decision, unless it should give way to the subtree (class docstring)."""
        if not decision.active:
            return decision
        cmd = decision.command
        assert cmd is not None
        want = math.hypot(cmd.vx, cmd.vy)
        if want > 0.0:
            got = filter_command(cmd, points)
            if math.hypot(got.vx, got.vy) < REFUSED_SHARE * want:
                return Repulsion(
                    False,
                    f"{decision.message}: refused by the velocity filter, passing through",
                    clearance=decision.clearance,
                )
        if now is None:
            return decision
        until = self._read(keys.SAFETY_YIELD)
        if isinstance(until, int | float) and now < until:
            self._last_active = -math.inf  # after the yield, a fresh run of repulsions
            return Repulsion(False, "yielding to the subtree: repulsing made no headway")
        fresh = now - self._last_active > self.params.stall_s  # a new run of repulsions
        if fresh or decision.clearance > self._episode_best + GAIN_M:
            self._episode_since, self._episode_best = now, decision.clearance
        self._last_active = now
        if now - self._episode_since > self.params.stall_s:
            board.write(self.bb, keys.SAFETY_YIELD, now + self.params.yield_s)
            self.yields += 1
            self._last_active = -math.inf
            return Repulsion(False, "yielding to the subtree: repulsing made no headway")
        return decision

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        points = self._points()
        time = self._read(keys.TIME)
        now = float(time) if isinstance(time, int | float) else None
        decision = self._gives_way(
            _assess_once(points, self._params(now), self.active), points, now
        )
        if decision.active and not self.active:
            self.activations += 1
        self.active = decision.active
        board.write(self.bb, keys.SAFETY_ACTIVE, decision.active)
        if not decision.active:
            self._passing = decision.message
            yield from super().tick()
            return
        # Overrule: the child is not ticked, so it keeps its status and resumes later.
        if self.status != Status.RUNNING:
            self.initialise()
        assert decision.command is not None
        board.write(self.bb, keys.COMMAND, self._guarded(decision.command))
        self.feedback_message = decision.message
        self.status = Status.RUNNING
        yield self

    def update(self) -> Status:
        """Pass the child's status through (called only when the child was ticked)."""
        self.feedback_message = f"{self._passing}; child {self.decorated.status.value.lower()}"
        return self.decorated.status

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            # Interrupted by a higher priority: start the hysteresis afresh when re-entered.
            self.active = False
