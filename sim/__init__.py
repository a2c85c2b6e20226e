"""A fast 2-D simulator of PICO: one ``pico_bt.core.io.RobotIO`` implementation among others.

Installed as ``pico_bt.sim``. pymunk bodies and static wall segments, a prepared vectorised
ray caster for the laser, odometry and control effort with a profile's errors, a command
watchdog, speech and the ground truth scoring reads. It knows nothing of trees, behaviours
or missions: it imports only the IO contract (``pico_bt.core``) and the map model
(``pico_bt.worlds``).
"""

from .laser import RayCaster, cast_rays
from .profiles import PROFILES, SimProfile, get_profile
from .simio import SimIO

__all__ = ["PROFILES", "RayCaster", "SimIO", "SimProfile", "cast_rays", "get_profile"]
