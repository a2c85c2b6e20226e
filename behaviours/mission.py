"""Mission-level behaviours: phases, speech, stopping, and the mission guard.

``MissionGuard`` is the challenge referee inside the tree: the run fails, with a reason on
the blackboard, after the time limit or after too long without sensible movement (the
escape room's 30 s rule). Both read the IO clock (``/time``), never the wall clock.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

import py_trees
from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.core import keys
from pico_bt.core.io import OdometryData
from pico_bt.trees import board

from .base import BehaviourParams, MovingBehaviour, PicoBehaviour

STOPPED_SPEED = 1e-3  # m/s or rad/s: a sent command below this counts as standing still


@dataclass
class StandingClock:
    """How long has the base stood? The referee's measure (``MissionGuard``): a reference
    position, moved to the odometry whenever the odometry is more than ``min_move_m`` from
    it; ``since`` is when it last moved (s, IO clock). Turning in place, or a shuffle
    within ``min_move_m`` of the reference, is standing.

    ``reset(now)`` starts it (no reference yet); ``observe(now, odom)`` every tick returns
    the time stood (s).
    """

    min_move_m: float = 0.1
    ref: tuple[float, float] | None = field(default=None, init=False)
    since: float = field(default=0.0, init=False)

    def reset(self, now: float) -> None:
        self.ref = None
        self.since = now

    def observe(self, now: float, odom: OdometryData | None) -> float:
        if odom is not None and (
            self.ref is None
            or math.hypot(odom.x - self.ref[0], odom.y - self.ref[1]) > self.min_move_m
        ):
            self.ref = (odom.x, odom.y)
            self.since = now
        return now - self.since


@dataclass
class StandingRule:
    """A watch's rule on standing: it fires once the base has stood ``standing_s`` (s), and
    again every ``rearm_s`` while it still stands (each firing is one recovery's chance).

    The time stood is the referee's own (``/still_since``, the mission guard's), or, without
    a guard above, this rule's ``StandingClock`` over the odometry it is shown.
    ``fires(now, still_since, odom)`` every tick: the time stood when it fires, else None.
    """

    standing_s: float
    rearm_s: float
    own: StandingClock = field(default_factory=StandingClock)
    started: bool = field(default=False, init=False)
    fired_at: float | None = field(default=None, init=False)

    def stood(self, now: float, still_since: float | None, odom: OdometryData | None) -> float:
        if not self.started:
            self.own.reset(now)
            self.started = True
        own = self.own.observe(now, odom)
        return own if still_since is None else now - float(still_since)

    def fires(
        self, now: float, still_since: float | None, odom: OdometryData | None
    ) -> float | None:
        stood = self.stood(now, still_since, odom)
        if stood < self.standing_s:
            return None
        if self.fired_at is not None and now - self.fired_at < self.rearm_s:
            return None
        self.fired_at = now
        return stood


class SetPhase(PicoBehaviour):
    """Name the mission phase (shown in progress lines and logs).

    Blackboard: ``/phase`` (str, w).
    """

    class Params(BehaviourParams):
        phase: str = Field(min_length=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.PHASE, access=Access.WRITE)

    def update(self) -> Status:
        self.bb.set(keys.PHASE, self.params.phase)
        self.feedback_message = f"phase: {self.params.phase}"
        return Status.SUCCESS


class Say(PicoBehaviour):
    """Say a sentence (the IO layer speaks it after the tick).

    Blackboard: ``/speech`` (list[str], w: appended).
    """

    class Params(BehaviourParams):
        text: str = Field(min_length=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.SPEECH, access=Access.WRITE)

    def update(self) -> Status:
        queued = list(self._read(keys.SPEECH) or [])
        queued.append(self.params.text)
        self.bb.set(keys.SPEECH, queued)
        self.feedback_message = f'said "{self.params.text}"'
        return Status.SUCCESS


class Stop(MovingBehaviour):
    """Stop the base and succeed once the command actually sent is a stop."""

    def update(self) -> Status:
        self.halt()
        sent = self.last_command
        if max(abs(sent.vx), abs(sent.vy), abs(sent.va)) < STOPPED_SPEED:
            self.feedback_message = "stopped"
            return Status.SUCCESS
        self.feedback_message = "stopping"
        return Status.RUNNING


DEFAULT_TIME_LIMIT_S = 300.0  # s: without a run around it (a unit test), the escape room's


class MissionGuard(py_trees.decorators.Decorator):
    """Fail the mission after its time limit or after too long without progress.

    Progress is translation: the guard keeps a reference position and moves it whenever
    the robot is more than ``min_progress_m`` away from it (``StandingClock``);
    ``no_progress_s`` after the last such move, the mission fails with
    ``FailureReason.NO_PROGRESS``. It publishes when that last move was (``/still_since``),
    for the tree's own watches of standing (``handover.WatchStanding``), which act on it
    well before the guard ends the run.

    ``time_limit_s`` defaults to the run's time limit (the tree header's ``time_limit_s``,
    the mission's, or ``--time-limit``), which the runner puts on ``/time_limit``: a tree
    writes its limit once, in its header.

    Blackboard: ``/time`` (float, s, r), ``/time_limit`` (float, s, r), ``/odometry``
    (OdometryData, r), ``/failure`` (FailureReason, w), ``/still_since`` (float, s, w).
    """

    KIND: ClassVar[str] = "decorator"
    ABOVE_SAFETY: ClassVar[bool] = True  # the loader puts the safety layer under the guard

    class Params(BehaviourParams):
        time_limit_s: float | None = Field(
            default=None,
            gt=0,
            description="s; default: the run's time limit (the tree header's time_limit_s)",
        )
        no_progress_s: float = Field(default=30.0, gt=0)
        min_progress_m: float = Field(default=0.1, gt=0)

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, params: Any = None) -> None:
        super().__init__(name=name, child=child)
        self.params = params if params is not None else self.Params()
        self.bb = self.attach_blackboard_client(name=name)
        self.bb.register_key(keys.TIME, access=Access.READ)
        self.bb.register_key(keys.TIME_LIMIT, access=Access.READ)
        self.bb.register_key(keys.ODOMETRY, access=Access.READ)
        self.bb.register_key(keys.FAILURE, access=Access.WRITE)
        self.bb.register_key(keys.STILL_SINCE, access=Access.WRITE)
        self.start_time: float | None = None
        self.standing = StandingClock(self.params.min_progress_m)

    def initialise(self) -> None:
        self.start_time = None

    def _observe(self, now: float, odom: OdometryData | None) -> float:
        """The time stood (s); ``/still_since`` written when it changes."""
        first = self.start_time is None
        if first:
            self.start_time = now
            self.standing.reset(now)
        before = self.standing.since
        idle = self.standing.observe(now, odom)
        if first or self.standing.since != before:
            board.write(self.bb, keys.STILL_SINCE, self.standing.since)
        return idle

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        if self.status != Status.RUNNING:
            self.initialise()
        now = float(board.get(self.bb, keys.TIME))
        odom = board.read(self.bb, keys.ODOMETRY)
        idle = self._observe(now, odom)
        assert self.start_time is not None
        elapsed = now - self.start_time
        limit = self.time_limit_s()
        if elapsed >= limit:
            yield from self._give_up(
                keys.FailureReason.TIME_LIMIT,
                f"time limit {limit:.0f} s reached",
            )
            return
        if idle >= self.params.no_progress_s:
            yield from self._give_up(
                keys.FailureReason.NO_PROGRESS,
                f"no progress for {idle:.0f} s (moved less than {self.params.min_progress_m} m)",
            )
            return
        # Decorator.tick() would call initialise() a second time and lose the start time,
        # so the guard runs its child itself.
        yield from self.decorated.tick()
        new_status = self.update()
        if new_status != Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def time_limit_s(self) -> float:
        """Its own ``time_limit_s``, else the run's (``/time_limit``), else 300 s."""
        if self.params.time_limit_s is not None:
            return float(self.params.time_limit_s)
        try:
            return float(self.bb.get(keys.TIME_LIMIT))
        except KeyError:
            return DEFAULT_TIME_LIMIT_S

    def _give_up(
        self, reason: keys.FailureReason, message: str
    ) -> Iterator[py_trees.behaviour.Behaviour]:
        self.bb.set(keys.FAILURE, reason)
        self.feedback_message = message
        self.stop(Status.FAILURE)
        yield self

    def update(self) -> Status:
        status = self.decorated.status
        self.feedback_message = self.decorated.feedback_message
        return status
