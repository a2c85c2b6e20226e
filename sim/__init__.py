"""A fast 2-D simulator of PICO: one ``pico_bt.io.RobotIO`` implementation among others.

Imports only the IO contract and the map model from ``pico_bt`` (never trees or behaviours).
"""

from sim.laser import RayCaster, cast_rays
from sim.profiles import PROFILES, SimProfile, get_profile
from sim.simio import SimIO

__all__ = ["PROFILES", "RayCaster", "SimIO", "SimProfile", "cast_rays", "get_profile"]
