"""The escape room challenge (EMC 2018, challenge 1): the plug-in, its scoring and its bound.

May import ``pico_bt.core``, ``pico_bt.worlds``, ``pico_bt.control`` and
``pico_bt.missions.base``.
"""

from pico_bt.missions.escape_room.mission import MISSION, EscapeRoom

__all__ = ["MISSION", "EscapeRoom"]
