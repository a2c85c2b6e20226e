"""Counting the hallway's doors seen standing still: ``AddHallwayDoors``.

The corridor drive sets off facing away from the parking wall and counts a door once seen in
several scans on the move: a door whose near jamb lies beside or just behind the start is in
the laser's unseen rear almost at once, and the drive back, setting off from the last room's
door (often beside the start), is still turning when it passes it. Standing near the start
facing along the hallway, ``AverageFeatures`` sees both of its jambs; this puts the averaged
doors lying in the hallway's walls into the world model, like the corridor drive's.
"""

from __future__ import annotations

from typing import Any

from py_trees.common import Access, Status

from pico_bt.core import keys
from pico_bt.mapping.rooms import AveragedFeatures, Rectangle, doors_on_rectangle
from pico_bt.mapping.world_model import HALLWAY_ID, WorldModel

from .base import PicoBehaviour
from .exploration import add_doors


class AddHallwayDoors(PicoBehaviour):
    """Put the doors of ``/features`` lying in the hallway's walls (``/hallway``) that are not
    known yet into the world model, as doors of the hallway (PICO must be in it).

    Fails when there is no world model, no averaged scan or no measured hallway, or when PICO
    is not in the hallway.

    Blackboard: ``/features`` (r), ``/hallway`` (r), ``/world_model`` (r/w).
    """

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FEATURES, access=Access.READ)
        self.bb.register_key(keys.HALLWAY, access=Access.READ)
        self.bb.register_key(keys.WORLD_MODEL, access=Access.WRITE)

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
        model, added = add_doors(model, doors_on_rectangle(features.doors, hall))
        self.bb.set(keys.WORLD_MODEL, model)
        self.feedback_message = f"{added} new door(s) in the hallway's walls"
        return Status.SUCCESS
