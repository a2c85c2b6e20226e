"""What every pico-bt behaviour shares: parameters, blackboard access, time, commands.

A behaviour class declares

* ``KIND``: ``"action"``, ``"condition"`` or ``"decorator"`` (how trees and renders show it);
* ``Params``: a pydantic model (``extra="forbid"``) of its YAML parameters, with units in
  the field names or descriptions;

and is built as ``cls(name=..., params=Params(...))`` (decorators also get ``child=``).
``StallMonitor`` is the one stall rule every move shares: a measure of what is left to do
that has not shrunk by ``progress`` for ``window_s`` on the IO clock means the move is
stuck; the move then fails with a ``FailureReason`` for a recovery to act on, instead of
waiting for the mission's no-progress referee.
The constructor only stores parameters and registers blackboard keys, so every tree loads
and renders without a simulator. Time is the IO clock written to ``/time`` by the IO layer
each tick; randomness, when a behaviour needs it, is a ``numpy.random.Generator`` given to
``setup(rng=...)``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import py_trees
from py_trees.common import Access, Status
from pydantic import BaseModel, ConfigDict

from pico_bt.core import keys
from pico_bt.core.io import Command, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.trees import board

STALL_WINDOW_S = 3.0  # s without progress: the move is stuck (a tenth of the 30 s referee)
STALL_PROGRESS = 0.02  # m or rad of progress that restarts the window


@dataclass
class StallMonitor:
    """Is a move stuck? ``remaining`` (m, rad or any measure of what is left to do) must
    shrink by ``progress`` at least once every ``window_s`` seconds of IO time.

    ``reset(now)`` when the move starts; ``stalled(now, remaining)`` every tick.
    ``idle(now)`` is the time since the last progress (s).
    """

    window_s: float = STALL_WINDOW_S
    progress: float = STALL_PROGRESS
    best: float = field(default=math.inf, init=False)
    since: float = field(default=0.0, init=False)

    def reset(self, now: float) -> None:
        self.best = math.inf
        self.since = now

    def stalled(self, now: float, remaining: float) -> bool:
        """True when ``remaining`` has not shrunk by ``progress`` for ``window_s``."""
        if remaining < self.best - self.progress:
            self.best = remaining
            self.since = now
        return now - self.since > self.window_s

    def idle(self, now: float) -> float:
        return now - self.since


class NoParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class BehaviourParams(BaseModel):
    """Base of behaviour parameter models: unknown keys and NaN/inf are refused."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


# every status there is, in py_trees' order (a leaf's update must return one of them)
_STATUSES = tuple(Status)


class PicoBehaviour(py_trees.behaviour.Behaviour):
    """A leaf with typed parameters and the sensor snapshot at hand.

    Blackboard (every subclass): ``/time`` (float, s, r).
    Subclasses register the other keys they use with ``self.bb.register_key``.
    """

    KIND: ClassVar[str] = "action"
    Params: ClassVar[type[BaseModel]] = NoParams

    def __init__(self, name: str, params: BaseModel | None = None) -> None:
        super().__init__(name=name)
        self.params: Any = params if params is not None else self.Params()
        self.bb = self.attach_blackboard_client(name=name)
        self.bb.register_key(keys.TIME, access=Access.READ)
        self.rng: np.random.Generator = np.random.default_rng(0)

    def setup(self, **kwargs: Any) -> None:
        rng = kwargs.get("rng")
        if isinstance(rng, np.random.Generator):
            self.rng = rng

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """``py_trees.behaviour.Behaviour.tick``, step for step, without the work it does for
        nothing on every tick of every leaf: the debug line is formatted only when py_trees
        logs at debug level, and the status is checked against the statuses listed once
        (``_STATUSES``, compared with ``==`` as ``list(Status)`` is), not listed anew."""
        if py_trees.logging.level < py_trees.logging.Level.INFO:
            self.logger.debug(f"{self.__class__.__name__}.tick()")
        if self.status != Status.RUNNING:
            self.initialise()
        new_status = self.update()
        if new_status not in _STATUSES:
            self.logger.error(
                f"A behaviour returned an invalid status, setting to INVALID [{new_status}]"
                f"[{self.name}]"
            )
            new_status = Status.INVALID
        if new_status != Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    # --- reading the snapshot -------------------------------------------------------

    @property
    def now(self) -> float:
        return float(board.get(self.bb, keys.TIME))

    def _read(self, key: str, default: Any = None) -> Any:
        return board.read(self.bb, key, default)


class MovingBehaviour(PicoBehaviour):
    """An action that drives the base: it writes ``/command`` and stops when interrupted.

    Blackboard: ``/points`` (ScanPoints, robot frame m, r), ``/odometry`` (OdometryData, r),
    ``/command_sent`` (Command, r), ``/command`` (Command, w).
    """

    def __init__(self, name: str, params: BaseModel | None = None) -> None:
        super().__init__(name, params)
        for key in (keys.POINTS, keys.ODOMETRY, keys.COMMAND_SENT):
            self.bb.register_key(key, access=Access.READ)
        self.bb.register_key(keys.COMMAND, access=Access.WRITE)

    @property
    def points(self) -> ScanPoints:
        pts = self._read(keys.POINTS)
        return pts if pts is not None else ScanPoints.empty()

    @property
    def odometry(self) -> OdometryData | None:
        odom: OdometryData | None = self._read(keys.ODOMETRY)
        return odom

    @property
    def last_command(self) -> Command:
        cmd: Command | None = self._read(keys.COMMAND_SENT)
        return cmd if cmd is not None else Command()

    def command(self, cmd: Command) -> None:
        board.write(self.bb, keys.COMMAND, cmd)

    def halt(self) -> None:
        board.write(self.bb, keys.COMMAND, Command())

    # No terminate() override is needed to stop motion: the IO layer resets ``/command`` to
    # STOP before every tick, so an interrupted behaviour that no longer writes stops the base.
    # (Writing STOP from terminate() would overwrite the command of the sibling that
    # pre-empted it, since py_trees stops the old child after ticking the new one.)
