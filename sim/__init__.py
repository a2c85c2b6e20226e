"""A fast 2-D simulator of PICO: one ``pico_bt.core.io.RobotIO`` implementation among others.

Imports only the IO contract and the map model from ``pico_bt`` (never trees or behaviours).
"""

from .laser import RayCaster, cast_rays
from .profiles import PROFILES, SimProfile, get_profile
from .simio import SimIO

__all__ = ["PROFILES", "RayCaster", "SimIO", "SimProfile", "cast_rays", "get_profile"]
