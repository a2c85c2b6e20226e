"""Exploring on the occupancy grid: map what the laser sees, go where the unknown begins.

Whatever the layout (an L- or T-shaped hallway, bays open to it, rooms with several doors,
clutter no map shows), the building is explored once no reachable *frontier* is left: a
free cell beside an unknown one (``pico_bt.mapping.occupancy``). The leaves:

* ``MapOccupancy`` runs beside the mission (RUNNING forever): it puts each scan into the
  grid (``/occupancy``) from the localised pose, whenever PICO has moved or turned a little;
* ``IsExplored`` asks whether a reachable frontier is left, and keeps the plan to the
  nearest one (``/frontier_plan``: the path on the grid, ``pico_bt.control.grid_paths``);
* ``PlanToFrontier`` writes that path as ``/route``; a frontier it has sent PICO to
  ``GIVE_UP_AFTER`` times without it being seen is given up (``/given_up``);
* ``FollowPath`` drives a route as ``FollowRoute`` does, and fails with ``PATH_BLOCKED``
  when clutter seen since the plan lies on the rest of it (the recovery re-plans), or
  succeeds early once the frontier it drives to has been seen;
The moves and recoveries on the grid are ``grid_moves`` (``PlanPathTo``, ``BackOffOnGrid``,
``ForgiveFrontiers``); the rooms from the grid ``rooms_from_grid`` (``SegmentRooms``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.control.drive import Pose2D
from pico_bt.control.grid_paths import (
    CostField,
    GridPlannerParams,
    clearance_along,
    cost_field,
    narrow_points,
    nearest_group,
    path_blocked,
    route_ahead,
    waypoints,
)
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.geometry import to_child, wrap_angle
from pico_bt.core.io import PICO_ANGLE_MAX, ROBOT_RADIUS, Command
from pico_bt.mapping.cracks import behind_cracks
from pico_bt.mapping.occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    GridFrame,
    OccupancyParams,
    decode_states,
    encode_states,
    frontier_cells,
    frontier_cells_at,
    integrate_scan,
    known_window,
    new_grid,
    states,
    wall_gap_groups,
)
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.views import first_in_sight
from pico_bt.mapping.world_model import GridSnapshot, WorldModel

from .base import BehaviourParams, PicoBehaviour
from .motion import declare_passage
from .navigation import FollowRoute, pose_tuple

MAP_EVERY_M = 0.05  # m driven between grid updates ...
MAP_EVERY_RAD = 0.1  # ... or rad turned ...
MAP_EVERY_S = 0.5  # ... or s standing (a scan now and then keeps noise from piling up)
HOME_BEFORE_M = 1.0  # m before the hallway's -u end the tour ends (PlanPathTo's default)
VIEW_NEAR = 0.5  # m: a frontier is looked at from a drivable cell this close to it ...
VIEW_DISTANCE = 1.2  # m: ... or, when there is none, this close ...
VIEW_CLEARANCE = ROBOT_RADIUS + 0.22  # m ... clear of walls beyond the safety distance
# FollowPath fails when its distance to go has not shrunk by PROGRESS_M in PROGRESS_S, pauses
# by the safety layer included (a goal the safety layer keeps PICO from is not reached)
PROGRESS_S = 6.0
PROGRESS_M = 0.05
GIVE_UP_AFTER = 2  # visits to a frontier that stays unseen before it is given up
# cells: the final check ignores frontiers shorter than this (2 m: the mouth of a wedge
# between a slanted wall and its wall, a pocket behind a cabinet or clutter; a room seen
# only through its door leaves a frontier across the room, longer than that)
STRICT_MIN_CELLS = 40
GIVE_UP_RADIUS = 0.6  # m: frontier cells this close to a given-up goal are ignored
SEEN_SHARE = 0.8  # of a frontier's cells no longer frontier: it has been seen
CHECK_EVERY_S = 0.5  # s between FollowPath's checks of the grid
# m: the rest of a route closer than this to an occupied cell is blocked (the disc, and a
# little less than the planner's margin, so that the cells of a wall along the path do not
# block it again and again)
BLOCK_CLEARANCE = ROBOT_RADIUS - 0.02
# m: ... or, on a route planned nearer than that to what the grid held (through a 0.5 m door),
# this much less than the route's own clearance then, but never under BLOCK_FLOOR (jamb cells
# 0.17 m from PICO's line into such a door blocked it again every 0.5 s: bundled
# hospital_small, seed 0, the frontier behind the door given up)
BLOCK_MARGIN = 0.05
BLOCK_FLOOR = 0.1
# m of the route ahead of PICO its check leaves out: what stands that near is the laser's
# and the velocity filter's (PICO at a 0.5 m door's mouth, its line to the next waypoint
# grazing the jamb, was blocked again at every check: bundled hospital_small, seed 0)
BLOCK_SKIP = ROBOT_RADIUS + 0.1


SNAPSHOT_FREE, SNAPSHOT_OCCUPIED = -2.0, 2.0  # log-odds a loaded grid starts from
# m: a view point stands where the planner is comfortable when it can (its tight cells, a
# 0.5 m door's, are for passing: views there made PICO look into rooms from their
# doorways only, bundled hospital_large seeds 0-2, a room then merged into the hallway)
COMFORTABLE = GridPlannerParams().min_clearance
# m: FollowPath declares /passage while PICO is this near a narrow stretch of its route ...
PASSAGE_NEAR = 0.4
# m: ... one with occupied cells this near on both sides: an opening under 0.56 m, a 0.5 m
# door (the rules' narrowest) with the grid's notches; the safety layer's 0.15 m cannot be
# kept there, and repulsing from one jamb toward the other wedged PICO in bundled
# hospital_small's door until the referee's 30 s
PASSAGE_HALF_WIDTH = ROBOT_RADIUS + 0.08


class OccupancyMap:
    """The grid on the blackboard: its frame, the log-odds (updated in place) and a version.

    A plain class (not a dataclass): the run log keeps its short ``repr`` per tick, not a
    million cells."""

    def __init__(self, frame: GridFrame, logodds: np.ndarray, params: OccupancyParams) -> None:
        self.frame = frame
        self.logodds = logodds
        self.params = params
        self.version = 0
        self._states: np.ndarray | None = None
        self._states_version = -1

    def states(self) -> np.ndarray:
        if self._states is None or self._states_version != self.version:
            self._states = states(self.logodds, self.params)
            self._states_version = self.version
        return self._states

    def snapshot(self) -> GridSnapshot:
        st = self.states()
        return GridSnapshot(
            origin=self.frame.origin,
            resolution=self.frame.resolution,
            rows=st.shape[0],
            cols=st.shape[1],
            cells=encode_states(st),
        )

    @staticmethod
    def from_snapshot(snap: GridSnapshot, params: OccupancyParams | None = None) -> OccupancyMap:
        params = params if params is not None else OccupancyParams()
        st = decode_states(snap.cells, (snap.rows, snap.cols))
        logodds = np.zeros(st.shape, dtype=np.float32)
        logodds[st == FREE] = SNAPSHOT_FREE
        logodds[st == OCCUPIED] = SNAPSHOT_OCCUPIED
        frame = GridFrame((float(snap.origin[0]), float(snap.origin[1])), snap.resolution, st.shape)
        return OccupancyMap(frame, logodds, params)

    def __repr__(self) -> str:
        return f"OccupancyMap(version {self.version}, {self.frame.shape[0]}x{self.frame.shape[1]})"


class MapOccupancy(PicoBehaviour):
    """Put the scans into the occupancy grid from the localised pose; RUNNING forever.

    Blackboard: ``/points`` (r), ``/pose`` (r), ``/occupancy`` (OccupancyMap, r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.POINTS, access=Access.READ)
        self.bb.register_key(keys.POSE, access=Access.READ)
        self.bb.register_key(keys.OCCUPANCY, access=Access.WRITE)
        self.last: tuple[float, float, float] | None = None
        self.last_time = -math.inf
        self.last_scan: float | None = None

    def update(self) -> Status:
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        if grid is None:
            params = OccupancyParams()
            grid = OccupancyMap(*new_grid(params), params)
            self.bb.set(keys.OCCUPANCY, grid)
        pose: Pose2D | None = self._read(keys.POSE)
        points = self._read(keys.POINTS)
        if pose is None or points is None or len(points) == 0 or points.timestamp == self.last_scan:
            self.feedback_message = f"grid version {grid.version}"
            return Status.RUNNING
        p = pose_tuple(pose)
        due = (
            self.last is None
            or math.hypot(p[0] - self.last[0], p[1] - self.last[1]) >= MAP_EVERY_M
            or abs(wrap_angle(p[2] - self.last[2])) >= MAP_EVERY_RAD
            or self.now - self.last_time >= MAP_EVERY_S
        )
        if due:
            integrate_scan(grid.logodds, grid.frame, p, points.xy, grid.params)
            grid.version += 1
            self.last, self.last_time, self.last_scan = p, self.now, points.timestamp
        self.feedback_message = f"grid version {grid.version}"
        return Status.RUNNING


@dataclass(frozen=True, eq=False)
class FrontierPlan:
    """The way to the nearest reachable frontier, as planned at ``time`` (s)."""

    time: float
    route: tuple[tuple[float, float], ...]  # global waypoints, m
    goal: tuple[float, float]  # the frontier cell looked at (global, m)
    cells: np.ndarray  # (K, 2) full-grid (row, col) of the frontier's cells
    frontiers: int  # reachable frontier groups left (this one included)
    cost: float  # m (weighted) to the goal
    facing: float | None  # rad, the heading at the goal that looks at the frontier


def _grid_and_field(
    behaviour: PicoBehaviour, pose: Pose2D
) -> tuple[OccupancyMap, np.ndarray, CostField | None]:
    grid: OccupancyMap = behaviour._read(keys.OCCUPANCY)
    st = grid.states()
    window = known_window(st, margin=4)
    field = cost_field(st, grid.frame, window, np.array([pose.x, pose.y]))
    return grid, st, field


def _home_field(behaviour: PicoBehaviour, st: np.ndarray, field: CostField) -> CostField | None:
    """The path costs over ``field``'s window from where the tour ends (``HOME_BEFORE_M``
    before the -u end of ``/hallway``: the parking approach), or None before it is measured."""
    hall: Rectangle | None = behaviour._read(keys.HALLWAY)
    if hall is None:
        return None
    home = hall.from_frame(np.array([-hall.half_u + HOME_BEFORE_M, 0.0]))
    return cost_field(st, field.frame, field.window, home)


def seen_through_cracks(st: np.ndarray, field: CostField, min_cells: int) -> list[Any]:
    """A point of each frontier group seen only through a crack PICO cannot pass
    (``pico_bt.mapping.cracks``): no room lies beyond one (a room seen so and not told
    apart makes the rooms' segmentation fail instead)."""
    sub = st[field.window.rows, field.window.cols]
    labels, _ = frontier_cells(sub, min_cells)
    reach = field.drivable & np.isfinite(field.cost)
    out: list[Any] = []
    for g in behind_cracks(sub, labels, reach, field.frame.resolution):
        r, c = np.nonzero(labels == g)
        out.append(tuple(float(v) for v in field.world(r[:1], c[:1])[0]))
    return out


def _beside(st: np.ndarray, r: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``(U, 2)`` the unknown cells 4-beside the cells (r, c) of ``st``, each once."""
    h, w = st.shape
    out = []
    for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        rr, cc = np.clip(r + dr, 0, h - 1), np.clip(c + dc, 0, w - 1)
        k = st[rr, cc] == UNKNOWN
        out.append(np.stack([rr[k], cc[k]], axis=1))
    return np.unique(np.concatenate(out), axis=0)


def _view_cell(
    sub: np.ndarray,
    field: CostField,
    reach: np.ndarray,
    cells_r: np.ndarray,
    cells_c: np.ndarray,
    at: tuple[int, int],
) -> tuple[int, int] | None:
    """The window cell to look at the frontier (cells ``cells_r``, ``cells_c``) from, near
    its cell ``at``: from where the safety layer lets PICO stand (clear of walls), the
    nearest cell that sees the unknown beside the frontier (course hospital 1005: the
    nearest cell 1.2 m from a room's frontier seen through a 0.65 m door stood beside the
    door, the jamb between: visited twice unseen, given up, the room never explored);
    farther or closer to walls if need be; at last the nearest cell, seen or not; None
    when no reachable cell is within ``2 * VIEW_DISTANCE`` of ``at``."""
    rc = np.mgrid[0 : sub.shape[0], 0 : sub.shape[1]]
    d_mid = np.hypot(*(rc - np.array(at)[:, None, None])) * field.frame.resolution
    unknown = _beside(sub, cells_r, cells_c)
    nearest: tuple[int, int] | None = None
    for d_max, c_min in (
        (VIEW_NEAR, VIEW_CLEARANCE),
        (VIEW_DISTANCE, VIEW_CLEARANCE),
        (VIEW_DISTANCE, COMFORTABLE),
        (2 * VIEW_DISTANCE, COMFORTABLE),
        (2 * VIEW_DISTANCE, 0.0),
    ):
        vr, vc = np.nonzero(reach & (d_mid <= d_max) & (field.clearance >= c_min))
        if not len(vr):
            continue
        order = np.argsort(field.cost[vr, vc], kind="stable")
        vr, vc = vr[order], vc[order]
        if nearest is None:
            nearest = (int(vr[0]), int(vc[0]))
        k = first_in_sight(sub, np.stack([vr, vc], axis=1), unknown)
        if k is not None:
            return (int(vr[k]), int(vc[k]))
    return nearest


def plan_to_frontier(
    grid: OccupancyMap,
    st: np.ndarray,
    field: CostField,
    given_up: list[Any],
    now: float,
    min_cells: int,
    heading: float | None = None,
    home: CostField | None = None,
) -> FrontierPlan | None:
    """The nearest reachable frontier and the path to look at it from: nearest by path
    cost, plus, given PICO's ``heading`` (rad), the turn in place of a route that sets off
    behind PICO (``turn_penalty``), less, given ``home`` (costs from where the tour ends),
    a share of the way back from it (``nearest_group``)."""
    sub = st[field.window.rows, field.window.cols]
    labels, n = frontier_cells(sub, min_cells)
    if n == 0:
        return None
    res = grid.frame.resolution
    rr, cc = np.nonzero(labels)
    if given_up:  # a frontier group with a cell near a given-up point is given up whole
        xy = field.world(rr, cc)
        g = np.asarray(given_up, dtype=float).reshape(-1, 2)
        near = np.zeros(len(rr), dtype=bool)
        for q in g:
            near |= np.hypot(*(xy - q).T) <= GIVE_UP_RADIUS
        dropped = np.unique(labels[rr[near], cc[near]])
        labels[np.isin(labels, dropped)] = 0
    labels[np.isin(labels, wall_gap_groups(sub, labels, res))] = 0  # along walls: no floor
    from scipy import ndimage

    front = labels > 0
    if not front.any():
        return None
    dist, (ir, ic) = ndimage.distance_transform_edt(~front, return_indices=True)
    reach = field.drivable & np.isfinite(field.cost)
    # the nearest frontier group by path cost (looked at from near any of its cells) ...
    near_any = reach & (dist * res <= VIEW_DISTANCE)
    if not near_any.any():
        return None
    reachable = np.unique(labels[ir[near_any], ic[near_any]])
    reachable = reachable[reachable > 0]
    # the group looked at soonest, then the others (one no view of which is found, a fan of
    # rays seen through a gap, its middle far in the unknown, is no building explored:
    # course hospital 4243, emc2018, an L hallway's arm behind a slanted wall left unseen);
    # in its middle, the cell nearest its centroid (a frontier running into a room, seen
    # through its door, is looked at from inside the room); only when no group's middle
    # can be, beside its cell nearest the cheapest cell that has it nearest
    nearest_of = labels[ir, ic]
    goal: tuple[int, int] | None = None
    for from_middle in (True, False):
        left = reachable
        while goal is None and len(left):
            target = nearest_group(field, nearest_of, near_any, left, heading, home)
            left = left[left != target]
            cells_r, cells_c = np.nonzero(labels == target)
            if from_middle:
                m = int(np.argmin(np.hypot(cells_r - cells_r.mean(), cells_c - cells_c.mean())))
                fr, fc = int(cells_r[m]), int(cells_c[m])
            else:
                k = int(np.argmin(np.where(near_any & (nearest_of == target), field.cost, np.inf)))
                fr, fc = int(ir.reshape(-1)[k]), int(ic.reshape(-1)[k])
            goal = _view_cell(sub, field, reach, cells_r, cells_c, (fr, fc))
        if goal is not None:
            break
    if goal is None:
        return None
    full_r, full_c = field.window.to_full(cells_r, cells_c)
    wps = waypoints(field, goal)
    g_xy = field.world(np.array([goal[0]]), np.array([goal[1]]))[0]
    if len(wps) == 0:
        wps = g_xy.reshape(1, 2)
    # face the frontier at the end: the laser sees 4 of the 2 pi rad around PICO
    f_xy = field.world(np.array([fr]), np.array([fc]))[0]
    look = f_xy - g_xy
    if float(np.hypot(*look)) < 1e-6:  # standing on it: face the unknown beside it
        look = f_xy - field.world(np.array([field.start[0]]), np.array([field.start[1]]))[0]
    facing = math.atan2(float(look[1]), float(look[0])) if float(np.hypot(*look)) > 1e-6 else None
    return FrontierPlan(
        now,
        tuple((float(x), float(y)) for x, y in wps),
        (float(f_xy[0]), float(f_xy[1])),
        np.column_stack([full_r, full_c]),
        int(len(reachable[reachable > 0])),
        float(field.cost[goal]),
        facing,
    )


class IsExplored(PicoBehaviour):
    """Is no reachable frontier left (every room seen)? Keeps the plan to the nearest one.

    With ``strict`` the frontiers given up count too (the final check before success).

    Blackboard: ``/pose``, ``/occupancy``, ``/given_up``, ``/hallway`` (r); ``/frontier_plan`` (w).
    """

    KIND = "condition"

    class Params(BehaviourParams):
        strict: bool = False
        min_frontier_cells: int = Field(default=OccupancyParams().min_frontier_cells, ge=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.POSE, keys.OCCUPANCY, keys.GIVEN_UP, keys.HALLWAY):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.FRONTIER_PLAN, access=Access.WRITE)

    def update(self) -> Status:
        pose: Pose2D | None = self._read(keys.POSE)
        if pose is None or self._read(keys.OCCUPANCY) is None:
            self.feedback_message = "no pose or grid yet"
            return Status.FAILURE
        grid, st, field = _grid_and_field(self, pose)
        if field is None:
            self.bb.set(keys.FRONTIER_PLAN, None)
            self.feedback_message = "no drivable cell near PICO: cannot tell"
            return Status.FAILURE
        given_up = [] if self.params.strict else list(self._read(keys.GIVEN_UP) or [])
        min_cells = self.params.min_frontier_cells
        if self.params.strict:  # a pocket behind a cabinet is not a room left unseen
            min_cells = max(min_cells, STRICT_MIN_CELLS)
            given_up = seen_through_cracks(st, field, min_cells)
        home = _home_field(self, st, field)
        plan = plan_to_frontier(grid, st, field, given_up, self.now, min_cells, pose.yaw, home)
        self.bb.set(keys.FRONTIER_PLAN, plan)
        if plan is None:
            self.feedback_message = "explored: no reachable frontier left"
            return Status.SUCCESS
        self.feedback_message = f"{plan.frontiers} frontier(s) left, nearest {plan.cost:.1f} m away"
        return Status.FAILURE


class PlanToFrontier(PicoBehaviour):
    """Write the path to the nearest reachable frontier as ``/route`` (from ``IsExplored``'s
    plan of this tick, or planned afresh); a frontier sent to ``GIVE_UP_AFTER`` times is
    given up first. Fails with ``FRONTIER_UNREACHABLE`` when none is left.

    Blackboard: ``/pose``, ``/occupancy``, ``/hallway`` (r); ``/frontier_plan``, ``/given_up`` (r/w);
    ``/route``, ``/failure`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.POSE, keys.OCCUPANCY, keys.HALLWAY):
            self.bb.register_key(key, access=Access.READ)
        for key in (keys.FRONTIER_PLAN, keys.GIVEN_UP, keys.ROUTE, keys.FAILURE):
            self.bb.register_key(key, access=Access.WRITE)
        self.visits: list[tuple[tuple[float, float], int]] = []
        self.last: FrontierPlan | None = None

    def _fail(self, message: str) -> Status:
        self.bb.set(keys.FAILURE, keys.FailureReason.FRONTIER_UNREACHABLE)
        self.feedback_message = message
        return Status.FAILURE

    def _forget_seen(self, st: np.ndarray) -> None:
        """The last frontier sent to was seen: its visits do not count against it."""
        last = self.last
        if last is None or not len(last.cells):
            return
        r, c = last.cells[:, 0], last.cells[:, 1]
        if frontier_cells_at(st, r, c) <= (1.0 - SEEN_SHARE) * len(r):
            self.visits = [
                (g, n) for g, n in self.visits if math.dist(g, last.goal) > GIVE_UP_RADIUS
            ]
        self.last = None

    def _count(self, goal: tuple[float, float]) -> int:
        for i, (g, n) in enumerate(self.visits):
            if math.dist(g, goal) <= GIVE_UP_RADIUS:
                self.visits[i] = (g, n + 1)
                return n + 1
        self.visits.append((goal, 1))
        return 1

    def update(self) -> Status:
        pose: Pose2D | None = self._read(keys.POSE)
        if pose is None or self._read(keys.OCCUPANCY) is None:
            return self._fail("no pose or grid")
        given_up = list(self._read(keys.GIVEN_UP) or [])
        plan: FrontierPlan | None = self._read(keys.FRONTIER_PLAN)
        grid_now: OccupancyMap = self._read(keys.OCCUPANCY)
        self._forget_seen(grid_now.states())
        for _ in range(GIVE_UP_AFTER + 1):
            if plan is None or plan.time != self.now:
                grid, st, field = _grid_and_field(self, pose)
                if field is None:
                    return self._fail("no drivable cell near PICO")
                plan = plan_to_frontier(
                    grid,
                    st,
                    field,
                    given_up,
                    self.now,
                    OccupancyParams().min_frontier_cells,
                    pose.yaw,
                    _home_field(self, st, field),
                )
            if plan is None:
                self.bb.set(keys.FRONTIER_PLAN, None)
                return self._fail("no reachable frontier left")
            if self._count(plan.goal) <= GIVE_UP_AFTER:
                break
            given_up.append(plan.goal)
            self.bb.set(keys.GIVEN_UP, given_up)
            plan = None
        if plan is None:
            return self._fail("every frontier given up")
        self.bb.set(keys.FRONTIER_PLAN, plan)
        self.last = plan
        self.bb.set(
            keys.ROUTE,
            Route(
                plan.route,
                plan.facing,
                f"to the frontier at ({plan.goal[0]:.1f}, {plan.goal[1]:.1f})",
            ),
        )
        self.feedback_message = (
            f"to the nearest of {plan.frontiers} frontier(s): {len(plan.route)} waypoint(s)"
        )
        return Status.SUCCESS


class FollowPath(FollowRoute):
    """``FollowRoute`` on a path planned on the grid: fails with ``PATH_BLOCKED`` when clutter
    seen since lies on the rest of the route beyond ``BLOCK_SKIP`` ahead (nearer than
    ``BLOCK_CLEARANCE``, or than the route's own clearance at the start less
    ``BLOCK_MARGIN``); with ``until_seen`` it succeeds once the
    frontier it drives to (``/frontier_plan``) has been seen. Its commands move toward no
    occupied cell the grid remembers just behind PICO, out of the laser's sight
    (``guard_rear``). Within ``PASSAGE_NEAR`` of a narrow stretch of the route (occupied
    cells within ``PASSAGE_HALF_WIDTH`` on both sides: a 0.5 m door) it declares
    ``/passage``, so that the safety layer keeps only ``motion.PASSAGE_CLEARANCE`` there.

    Blackboard (besides ``FollowRoute``'s): ``/occupancy`` (r), ``/frontier_plan`` (r),
    ``/passage`` (w).
    """

    class Params(FollowRoute.Params):
        until_seen: bool = False

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.OCCUPANCY, access=Access.READ)
        self.bb.register_key(keys.FRONTIER_PLAN, access=Access.READ)
        self.bb.register_key(keys.PASSAGE, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        self.checked = self.now
        self.plan: FrontierPlan | None = (
            self._read(keys.FRONTIER_PLAN) if self.params.until_seen else None
        )
        self.best_left = math.inf
        self.best_at = self.now
        self.tight = np.zeros((0, 2))
        self.block_clearance = BLOCK_CLEARANCE
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        pose = self.pose
        if grid is not None and pose is not None and self.route is not None:
            here, wps = np.array([pose.x, pose.y]), np.asarray(self.route.waypoints, float)
            line = np.vstack([here, wps])
            st = grid.states()
            self.tight = narrow_points(st, grid.frame, line, PASSAGE_HALF_WIDTH)
            ahead = route_ahead(here, wps, BLOCK_SKIP)
            own = clearance_along(st, grid.frame, ahead, BLOCK_CLEARANCE)
            self.block_clearance = max(min(BLOCK_CLEARANCE, own - BLOCK_MARGIN), BLOCK_FLOOR)

    def _passage(self) -> None:
        """Declare ``/passage`` while PICO is near a narrow stretch of the route."""
        pose = self.pose
        if pose is None or not len(self.tight):
            return
        if float(np.hypot(*(self.tight - [pose.x, pose.y]).T).min()) <= PASSAGE_NEAR:
            declare_passage(self.bb, self.now)

    def _progress(self) -> Status | None:
        pose, route = self.pose, self.route
        if pose is None or route is None:
            return None
        here = np.array([pose.x, pose.y])
        left = Route(tuple(route.waypoints[self.index :])).length_from(here)
        if left < self.best_left - PROGRESS_M:
            self.best_left, self.best_at = left, self.now
        if self.now - self.best_at > PROGRESS_S:
            return self.fail(
                keys.FailureReason.SETPOINT_BLOCKED,
                f"no progress for {PROGRESS_S:.0f} s, {left:.2f} m to go",
            )
        return None

    def _check(self) -> Status | None:
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        pose = self.pose
        if grid is None or pose is None or self.route is None:
            return None
        st = grid.states()
        if self.plan is not None and len(self.plan.cells):
            r, c = self.plan.cells[:, 0], self.plan.cells[:, 1]
            still = frontier_cells_at(st, r, c)
            if still <= (1.0 - SEEN_SHARE) * len(r):
                return Status.SUCCESS
        rest = route_ahead(
            np.array([pose.x, pose.y]),
            np.asarray(self.route.waypoints[self.index :], float),
            BLOCK_SKIP,
        )
        if path_blocked(st, grid.frame, rest, self.block_clearance):
            return self.fail(keys.FailureReason.PATH_BLOCKED, "clutter on the way: re-plan")
        return None

    def command(self, cmd: Command) -> None:
        """The route's command, kept from what the grid remembers just behind PICO."""
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        pose = self.pose
        if grid is not None and pose is not None:
            cmd = guard_rear(cmd, remembered_cells(grid, pose, ROBOT_RADIUS + REAR_GUARD_M))
        super().command(cmd)

    def update(self) -> Status:
        if self.now - self.checked >= CHECK_EVERY_S:
            self.checked = self.now
            status = self._check()
            if status == Status.SUCCESS:
                # the frontier is seen: drive on along the route this tick, not stop, so the
                # next frontier's route starts from PICO's speed (stopping at each one and
                # accelerating again cost ~0.35 s a frontier, one every 1-2 s of exploring)
                super().update()
                self.feedback_message = "the frontier has been seen"
                return Status.SUCCESS
            if status is not None:
                return status
        status = self._progress()
        if status is not None:
            return status
        self._passage()
        return super().update()


def known_grid_from(model: WorldModel) -> OccupancyMap | None:
    """The saved grid of ``model`` (phase 1), or None."""
    return None if model.occupancy is None else OccupancyMap.from_snapshot(model.occupancy)


# m beyond the disc: a remembered occupied cell this near and out of the laser's sight
# (behind PICO) stops any motion toward it (a grid cell's centre is up to half a cell, 2.5 cm,
# off the surface it stands for; a step of 0.05 s at 0.5 m/s is 2.5 cm more)
REAR_GUARD_M = 0.1
# rad: bearings beyond this are out of the laser's sight (PICO's +-2 rad, a little less)
UNSEEN_BEARING = PICO_ANGLE_MAX - 0.1


def remembered_cells(grid: OccupancyMap, pose: Pose2D, reach: float) -> np.ndarray:
    """The occupied cells of ``grid`` within ``reach`` (m) of ``pose``, robot frame ``(N, 2)``."""
    frame = grid.frame
    k = int(math.ceil(reach / frame.resolution))
    r0, c0 = frame.cells(np.array([[pose.x, pose.y]]))
    rr, cc = np.mgrid[int(r0[0]) - k : int(r0[0]) + k + 1, int(c0[0]) - k : int(c0[0]) + k + 1]
    rr, cc = rr.ravel(), cc.ravel()
    ok = frame.inside(rr, cc)
    rr, cc = rr[ok], cc[ok]
    occ = grid.states()[rr, cc] == OCCUPIED
    xy = frame.centre(rr[occ], cc[occ])
    if not len(xy):
        return np.zeros((0, 2))
    near = to_child(pose_tuple(pose), xy)
    return np.asarray(near[np.hypot(near[:, 0], near[:, 1]) <= reach])


def guard_rear(cmd: Command, remembered: np.ndarray) -> Command:
    """``cmd`` without its translation toward a remembered occupied cell (robot frame) that
    is out of the laser's sight and within ``REAR_GUARD_M`` of the disc: the velocity filter
    sees only what the laser sees, and a side-drive or a turn on the way brushes what stands
    just behind (course hospital 1022: 9 contacts behind-left while following a path)."""
    if len(remembered) == 0 or (cmd.vx == 0.0 and cmd.vy == 0.0):
        return cmd
    d = np.hypot(remembered[:, 0], remembered[:, 1])
    bearing = np.abs(np.arctan2(remembered[:, 1], remembered[:, 0]))
    close = (d <= ROBOT_RADIUS + REAR_GUARD_M) & (bearing > UNSEEN_BEARING) & (d > 1e-6)
    if not close.any():
        return cmd
    v = np.array([cmd.vx, cmd.vy])
    for u in remembered[close] / d[close, None]:
        toward = float(v @ u)
        if toward > 0.0:
            v = v - toward * u
    return Command(float(v[0]), float(v[1]), cmd.va, cmd.blind_reverse)
