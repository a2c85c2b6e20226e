"""The door stack's exploration handing over to the occupancy grid's (issue 9).

The default tree explores the seed design's way (the door stack: the corridor drive, then
room by room). Where the building is not the one that design models (open bays, rooms
with several doors, clutter, T hallways: the course's hospitals) it either fails saying
why (``walls_unseen``) or runs out of doors with a room never seen. Then it hands over to
the grid's frontier exploration from where PICO stands, and the run goes on the grid's
way (its return and search):

* ``IsEverySeenWallInARoom``: the door stack's end checked against what the laser saw
  (``pico_bt.mapping.model_fit``): fails ``rooms_unseen`` when the mapped walls reach
  beyond every room the model holds;
* ``WatchDoorStack``: beside the door stack's exploration, fails (``rooms_unseen``) as soon
  as its picture is clearly wrong, before its end: a room measured twice (a loop's second
  door), or no room measured and no door taken off the stack for a minute (stuck at a door);
  and (``standing``) once PICO has stood ``STANDING_S`` (below);
* ``HandOverToGrid``: starts the grid (``/grid_handover``; ``MapOccupancyOnceHandedOver``
  maps from then on), forgets the door stack's rooms (the grid's segmentation puts its
  own) and waits, standing, for the grid's first scan;
* ``IsHandedOverToGrid``: which way the rest of the run goes;
* ``MapOccupancyOnceHandedOver``: ``MapOccupancy`` from the hand-over on; until then it
  writes nothing (no ``/occupancy``: the door stack's run, the safety layer's rear guard
  included, decides exactly as without it);
* ``WatchStanding`` and ``GiveUpFrontier``: beside the grid's exploration after the hand-over
  (``trees/hospital/explore_frontiers_watched.yaml``), fail once PICO has stood
  ``STANDING_S``, then give the frontier it was going to up (a back-off follows, and the
  exploration re-plans).

No stall is left to the mission guard (issue 9). A move's own stall rule (``StallMonitor``)
restarts its window after every pause the safety layer makes it take, so a move and the
safety layer taking turns (course 9529, 9584, 9592, 9611, 9619, 9631, 9678: a drive toward a
door's front or through a door pushing at a jamb, the safety layer pushing PICO back, 0.1 m
to and fro for 30 s) never fails. The watches judge what the guard judges, the base's
displacement (the guard's ``/still_since``: more than 0.1 m from a reference moved with
it), over ``STANDING_S`` = 15 s. The longest honest standing is far shorter (the guard's
measure over the runs' logs): 3.5 s in the default family's exploration (generated
8300-8314; 4.4 s in the whole run, the search's half turns), 10.0 s on a course hospital
(9671: a room's look-around, "Turn as far as the view needs"), 5.8 s on the grid (9519:
"Look all around there"). 15 s leaves the recoveries 15 s before the guard's 30 s: three
firings (15, 20 and 25 s stood) while PICO still stands.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.core import keys
from pico_bt.mapping.model_fit import rooms_counted_twice, walls_beyond_rooms
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import WorldModel, new_world_model

from .base import BehaviourParams, MovingBehaviour, PicoBehaviour
from .frontiers import FrontierPlan, MapOccupancy, OccupancyMap
from .mission import StandingRule

# s: the watches' window of standing (``WatchDoorStack``, ``WatchStanding``): the base moved
# less than the referee's 0.1 m for this long is stuck, whatever its moves report. Well
# inside the referee's 30 s (``MissionGuard``), so that a recovery still has time to move it,
# and above the longest honest standing of the default tree (the module docstring).
STANDING_S = 15.0
# s: while it still stands, a watch fires again this often (one more recovery's chance):
# at 15, 20 and 25 s stood, all before the referee's 30 s.
REARM_S = 5.0


class StandingParams(BehaviourParams):
    standing_s: float = Field(
        default=STANDING_S,
        gt=0.0,
        description="s stood (moved less than the mission guard's min_progress_m): stuck",
    )
    rearm_s: float = Field(
        default=REARM_S,
        gt=0.0,
        description="s: while still standing, fail again this often (a recovery each time)",
    )


class IsEverySeenWallInARoom(PicoBehaviour):
    """Does the world model hold every wall the laser mapped?

    Every mapped wall (``/map_walls``) must lie within some room's extent or the hallway's
    (``pico_bt.mapping.model_fit.walls_beyond_rooms``); more than ``BoxParams.max_beyond_m``
    of wall beyond them all is a room the door stack never entered: it fails with
    ``ROOMS_UNSEEN`` (the door stack's "every room explored" would be a false success);
    without a world model, ``NO_WORLD_MODEL``.

    Blackboard: ``/world_model``, ``/map_walls``, ``/hallway`` (r); ``/failure`` (w).
    """

    KIND = "condition"

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (keys.WORLD_MODEL, keys.MAP_WALLS, keys.HALLWAY):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        if model is None:
            self.bb.set(keys.FAILURE, keys.FailureReason.NO_WORLD_MODEL)
            self.feedback_message = "no world model"
            return Status.FAILURE
        walls = self._read(keys.MAP_WALLS)
        walls = np.zeros((0, 4)) if walls is None else np.asarray(walls, dtype=float)
        hall: Rectangle | None = self._read(keys.HALLWAY)
        fit = walls_beyond_rooms(model, walls, hall)
        if fit.holds:
            self.feedback_message = (
                f"{fit.walls} walls, {fit.beyond_m:.2f} m beyond the {fit.rooms} rooms' extents"
            )
            return Status.SUCCESS
        self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
        at = f", most at ({fit.where[0]:.1f}, {fit.where[1]:.1f})" if fit.where else ""
        self.feedback_message = (
            f"{fit.beyond_m:.2f} m of wall beyond every room the model holds{at}: "
            "a room not entered"
        )
        return Status.FAILURE


class WatchDoorStack(PicoBehaviour):
    """Beside the door stack's exploration (a ``Parallel`` with it): RUNNING while its
    picture holds, FAILURE (``rooms_unseen``) as soon as it is clearly wrong, so the tree
    hands over to the grid then rather than after the door stack ran out of doors:

    * two of its rooms overlap by more than ``max_share`` of the smaller one's extent
      (``pico_bt.mapping.model_fit.rooms_counted_twice``: a room entered again through a
      loop's second door and measured as a new one; course 4402 explored 377 s so, room I
      holding 99 % of room E at 180 s; rooms side by side on the default family share at
      most 12 %, generated 8300-8304);
    * ``stuck_s`` without progress: no room measured and the door stack unchanged (course
      6328: 96 s passing one door, then the 30 s without moving that ended the mission; the
      default family's longest stretch is about 21 s, a room's exploration);
    * the base stood ``standing_s`` (``STANDING_S``; fails ``standing``): moved less than the
      mission guard's distance (``/still_since``), whatever the door stack's moves report
      (course 9678: a drive to a door's front and the safety layer taking turns, 0.1 m back
      and forth for 30 s, each pause of the move restarting its own stall window).

    It writes only ``/failure``, and only when it fails: beside a door stack whose picture
    holds, every decision is as without it.

    Blackboard: ``/world_model``, ``/door_stack``, ``/hallway``, ``/still_since``,
    ``/odometry`` (r); ``/failure`` (w).
    """

    KIND = "condition"

    class Params(StandingParams):
        max_share: float = Field(
            default=0.5,
            gt=0.0,
            le=1.0,
            description="two rooms overlapping by more than this share of the smaller "
            "one's extent are one room measured twice",
        )
        stuck_s: float = Field(
            default=60.0,
            gt=0.0,
            description="s without a room measured or the door stack changed: stuck",
        )

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        for key in (
            keys.WORLD_MODEL,
            keys.DOOR_STACK,
            keys.HALLWAY,
            keys.STILL_SINCE,
            keys.ODOMETRY,
        ):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.progress: tuple[int, tuple[int, ...]] | None = None
        self.since = 0.0
        self.checked: WorldModel | None = None
        self.standing = StandingRule(self.params.standing_s, self.params.rearm_s)

    def initialise(self) -> None:
        self.progress = None
        self.since = self.now
        self.checked = None

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        stack = tuple(self._read(keys.DOOR_STACK) or ())
        measured = 0 if model is None else sum(1 for r in model.rooms if r.corners)
        progress = (measured, stack)
        if progress != self.progress:
            self.progress, self.since = progress, self.now
        idle = self.now - self.since
        stood = self.standing.fires(
            self.now, self._read(keys.STILL_SINCE), self._read(keys.ODOMETRY)
        )
        if stood is not None:
            self.bb.set(keys.FAILURE, keys.FailureReason.STANDING)
            self.feedback_message = f"PICO stood {stood:.0f} s without moving: stuck"
            return Status.FAILURE
        if idle > self.params.stuck_s:
            self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
            self.feedback_message = (
                f"no room measured and the door stack unchanged for {idle:.0f} s: stuck"
            )
            return Status.FAILURE
        if model is not None and model is not self.checked:
            self.checked = model
            hall: Rectangle | None = self._read(keys.HALLWAY)
            twice = rooms_counted_twice(model, hall.angle if hall is not None else model.axis)
            if twice is not None and twice.share > self.params.max_share:
                self.bb.set(keys.FAILURE, keys.FailureReason.ROOMS_UNSEEN)
                self.feedback_message = (
                    f"room {twice.room} holds {twice.share:.0%} of room {twice.other}: "
                    "a room measured twice"
                )
                return Status.FAILURE
        self.feedback_message = f"{measured} room(s) measured, {len(stack)} door(s) on the stack"
        return Status.RUNNING


class HandOverToGrid(MovingBehaviour):
    """Hand the exploration over to the occupancy grid, from where PICO stands.

    The first tick sets ``/grid_handover`` (the reason: the last ``/failure``), puts a world
    model holding only the hallway (as ``StartWorldModel`` does, PICO's pose kept: the
    grid's segmentation puts the rooms and doorways) and an empty door stack; the mapped
    walls and the measured hallway stay (the localiser's map, the parking wall). It
    stands until the grid holds a scan (``MapOccupancyOnceHandedOver`` maps on the next
    tick), then succeeds (at once, when handed over already).

    Blackboard: ``/failure`` (r), ``/world_model`` (r/w), ``/grid_handover``,
    ``/door_stack`` (w), ``/occupancy`` (r), ``/command`` (w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.READ)
        self.bb.register_key(keys.OCCUPANCY, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.GRID_HANDOVER, access=Access.WRITE)
        self.bb.register_key(keys.DOOR_STACK, access=Access.WRITE)

    def update(self) -> Status:
        self.halt()
        handed: keys.FailureReason | None = self._read(keys.GRID_HANDOVER)
        if handed is None:
            reason = self._read(keys.FAILURE, keys.FailureReason.NONE)
            if not isinstance(reason, keys.FailureReason):
                reason = keys.FailureReason.NONE
            model: WorldModel | None = self._read(keys.WORLD_MODEL)
            fresh = new_world_model(model.pose if model is not None else None)
            self.bb.set(keys.WORLD_MODEL, fresh)
            self.bb.set(keys.DOOR_STACK, [])
            self.bb.set(keys.GRID_HANDOVER, reason)
            self.feedback_message = f"the door stack stopped ({reason.value}): the grid starts"
            return Status.RUNNING
        grid: OccupancyMap | None = self._read(keys.OCCUPANCY)
        if grid is None or grid.version < 1:
            self.feedback_message = "waiting for the grid's first scan"
            return Status.RUNNING
        self.feedback_message = f"the grid explores from here ({handed.value})"
        return Status.SUCCESS


class IsHandedOverToGrid(PicoBehaviour):
    """Has the exploration been handed over to the occupancy grid (``HandOverToGrid``)?

    Blackboard: ``/grid_handover`` (r).
    """

    KIND = "condition"

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.GRID_HANDOVER, access=Access.READ)

    def update(self) -> Status:
        handed = self._read(keys.GRID_HANDOVER)
        if handed is None:
            self.feedback_message = "the door stack's run"
            return Status.FAILURE
        self.feedback_message = f"on the grid since the door stack stopped ({handed.value})"
        return Status.SUCCESS


class MapOccupancyOnceHandedOver(MapOccupancy):
    """``MapOccupancy`` once the exploration is handed over to the grid; RUNNING forever.

    Before the hand-over it reads only ``/grid_handover`` and writes nothing (the door
    stack's run has no grid: every decision as without this node).

    Blackboard: ``/grid_handover`` (r), and ``MapOccupancy``'s.
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.GRID_HANDOVER, access=Access.READ)

    def update(self) -> Status:
        if self._read(keys.GRID_HANDOVER) is None:
            self.feedback_message = "no grid: the door stack explores"
            return Status.RUNNING
        return super().update()


class WatchStanding(PicoBehaviour):
    """Beside the grid's exploration (a ``Parallel`` with it): RUNNING while the base moves,
    FAILURE (``standing``) once it has stood ``standing_s`` (moved less than the mission
    guard's distance, ``/still_since``), and again every ``rearm_s`` while it still stands,
    so that a recovery acts (``GiveUpFrontier``, a back-off) well before the mission guard
    ends the run, whatever the grid's moves report.

    Entered afresh (after a recovery, or a phase begun where PICO stood), it fires no sooner
    than ``rearm_s`` after: the branch it watches gets its chance to move PICO first (a
    recovery that could not move PICO would otherwise end the fresh branch in its first tick).

    Blackboard: ``/still_since``, ``/odometry`` (r); ``/failure`` (w).
    """

    KIND = "condition"

    class Params(StandingParams):
        pass

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.STILL_SINCE, access=Access.READ)
        self.bb.register_key(keys.ODOMETRY, access=Access.READ)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        # kept when the Parallel is entered again: standing is counted across recoveries
        self.standing = StandingRule(self.params.standing_s, self.params.rearm_s)
        self.entered = -math.inf

    def initialise(self) -> None:
        self.entered = self.now

    def update(self) -> Status:
        still_since = self._read(keys.STILL_SINCE)
        odom = self._read(keys.ODOMETRY)
        held = self.now - self.entered < self.params.rearm_s
        stood = None if held else self.standing.fires(self.now, still_since, odom)
        if stood is not None:
            self.bb.set(keys.FAILURE, keys.FailureReason.STANDING)
            self.feedback_message = f"PICO stood {stood:.0f} s without moving: stuck"
            return Status.FAILURE
        self.feedback_message = (
            f"moving (stood {self.standing.stood(self.now, still_since, odom):.1f} s)"
        )
        return Status.RUNNING


class GiveUpFrontier(PicoBehaviour):
    """Give up the frontier the grid's exploration was going to (``/frontier_plan``'s goal
    added to ``/given_up``, as ``PlanToFrontier`` gives one up after its visits): the next
    plan goes elsewhere, and the final check gives it one more chance (``ForgiveFrontiers``).
    Succeeds, also when there is no frontier to give up.

    Blackboard: ``/frontier_plan`` (r); ``/given_up`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FRONTIER_PLAN, access=Access.READ)
        self.bb.register_key(keys.GIVEN_UP, access=Access.WRITE)

    def update(self) -> Status:
        plan: FrontierPlan | None = self._read(keys.FRONTIER_PLAN)
        if plan is None:
            self.feedback_message = "no frontier planned to give up"
            return Status.SUCCESS
        given_up = list(self._read(keys.GIVEN_UP) or [])
        goal = (float(plan.goal[0]), float(plan.goal[1]))
        if goal not in given_up:
            given_up.append(goal)
            self.bb.set(keys.GIVEN_UP, given_up)
        self.feedback_message = (
            f"the frontier at ({goal[0]:.1f}, {goal[1]:.1f}) given up ({len(given_up)} given up)"
        )
        return Status.SUCCESS
