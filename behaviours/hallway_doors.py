"""Counting the hallway's doors seen standing still: ``AddHallwayDoors``; whether that is
needed beside the start: ``IsBesideStartSeen``.

The corridor drive sets off facing away from the parking wall and counts a door once seen in
several scans on the move: a door whose near jamb lies beside or just behind the start is in
the laser's unseen rear almost at once, and the drive back, setting off from the last room's
door (often beside the start), is still turning when it passes it. Standing near the start
facing along the hallway, ``AverageFeatures`` sees both of its jambs; this puts the averaged
doors lying in the hallway's walls into the world model, like the corridor drive's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.mapping.rooms import AveragedFeatures, Rectangle, doors_on_rectangle
from pico_bt.mapping.wall_coverage_start import BesideStart
from pico_bt.mapping.world_model import HALLWAY_ID, WorldModel

from .base import PicoBehaviour
from .exploration import add_doors


class AddHallwayDoors(PicoBehaviour):
    """Put the doors of ``/features`` lying in the hallway's walls (``/hallway``) that are not
    known yet into the world model, as doors of the hallway (PICO must be in it).

    Fails when there is no world model, no averaged scan or no measured hallway, or when PICO
    is not in the hallway.

    The doors counted go into ``/beside_start`` too (when gathered): they are explained.

    Blackboard: ``/features`` (r), ``/hallway`` (r), ``/world_model`` (r/w),
    ``/beside_start`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.READ)
        self.bb.register_key(keys.HALLWAY, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)
        self.bb.register_key(keys.BESIDE_START, access=Access.WRITE)

    def update(self) -> Status:
        model: WorldModel | None = self._read(keys.WORLD_MODEL)
        features: AveragedFeatures | None = self._read(keys.FEATURES)
        hall: Rectangle | None = self._read(keys.HALLWAY)
        if model is None or features is None or hall is None:
            self.feedback_message = "no world model, averaged scans or hallway"
            return Status.FAILURE
        if model.current_room != HALLWAY_ID:
            self.feedback_message = "not in the hallway"
            return Status.FAILURE
        doors = doors_on_rectangle(features.doors, hall)
        model, added = add_doors(model, doors)
        beside: BesideStart | None = self._read(keys.BESIDE_START)
        if beside is not None:  # these doors are counted now
            beside = beside.copy()
            for d in doors:
                beside.add_door(np.array(d.p1), np.array(d.p2))
            self.bb.set(keys.BESIDE_START, beside)
        self.bb.set(keys.WORLD_MODEL, model)
        self.feedback_message = f"{added} new door(s) in the hallway's walls"
        return Status.SUCCESS


class IsBesideStartSeen(PicoBehaviour):
    """Are both side walls of the hallway, from the parking wall to 1.8 m past the start,
    known to hold no door not counted yet (``/beside_start``, gathered by the corridor
    drives with ``watch_beside_start``: seen as wall or a counted door)? Then looking along
    the hallway from beside the start would show nothing new.

    Fails when some of it was not seen, or when nothing was gathered.

    Blackboard: ``/beside_start`` (r).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.BESIDE_START, access=Access.READ)

    def update(self) -> Status:
        beside: BesideStart | None = self._read(keys.BESIDE_START)
        if beside is None:
            self.feedback_message = "the walls beside the start were not watched"
            return Status.FAILURE
        unseen = beside.unseen()
        if unseen > 0.0:
            self.feedback_message = f"{unseen:.2f} m of wall beside the start not seen"
            return Status.FAILURE
        self.feedback_message = "every wall beside the start seen"
        return Status.SUCCESS
