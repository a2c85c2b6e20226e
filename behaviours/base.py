"""What every pico-bt behaviour shares: parameters, blackboard access, time, commands.

A behaviour class declares

* ``KIND``: ``"action"``, ``"condition"`` or ``"decorator"`` (how trees and renders show it);
* ``Params``: a pydantic model (``extra="forbid"``) of its YAML parameters, with units in
  the field names or descriptions;

and is built as ``cls(name=..., params=Params(...))`` (decorators also get ``child=``).
The constructor only stores parameters and registers blackboard keys, so every tree loads
and renders without a simulator. Time is the IO clock written to ``/time`` by the IO layer
each tick; randomness, when a behaviour needs it, is a ``numpy.random.Generator`` given to
``setup(rng=...)``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import py_trees
from py_trees.common import Access
from pydantic import BaseModel, ConfigDict

from pico_bt.core import keys
from pico_bt.core.io import Command, OdometryData
from pico_bt.core.scan import ScanPoints
from pico_bt.trees import board


class NoParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class BehaviourParams(BaseModel):
    """Base of behaviour parameter models: unknown keys and NaN/inf are refused."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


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
