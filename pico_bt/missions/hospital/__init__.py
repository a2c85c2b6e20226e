"""The hospital challenge (EMC 2018, challenge 2): the plug-in, its scoring and its bound.

May import ``pico_bt.core``, ``pico_bt.worlds``, ``pico_bt.mapping``, ``pico_bt.control``
and ``pico_bt.missions.base``.
"""

from pico_bt.missions.hospital.mission import MISSION, Hospital

__all__ = ["MISSION", "Hospital"]
