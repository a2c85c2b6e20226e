"""A physics step with nothing due publishes nothing (``SimIO._step`` skips ``_publish``
then, issue 13's per-tick cost): every message a run reads is, bit for bit, what calling
``_publish`` on every step gave, with and without faults."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.core.faults import FaultSet
from pico_bt.core.io import ControlEffort, LaserData, OdometryData
from pico_bt.sim import SimIO
from tests.sim.worlds import box_map


class EverySteppedSimIO(SimIO):
    """``_publish`` called on every physics step, as before: the reference."""

    def _step(self) -> None:
        super()._step()
        k = self.world.steps
        due = k % self._laser_every == 0 or k % self._odom_every == 0 or k % self._effort_every == 0
        if not due and self.faults is None:  # the call the step now leaves out
            self._publish(laser=False, odom=False, effort=False)


def _message_bytes(msg: LaserData | OdometryData | ControlEffort | None) -> bytes | None:
    if msg is None:
        return None
    if isinstance(msg, LaserData):
        return np.asarray(msg.ranges).tobytes() + np.float64(msg.timestamp).tobytes()
    return np.asarray([getattr(msg, f) for f in msg.__dataclass_fields__], float).tobytes()


def _drive(sio: SimIO, seed: int, ticks: int) -> list[bytes | None]:
    """Random commands and reads, random sleeps (not whole ticks): what was read, in order."""
    rng = np.random.default_rng(seed)
    out: list[bytes | None] = []
    for _ in range(ticks):
        sio.send_base_reference(*rng.uniform([-0.2, -0.1, -0.6], [0.4, 0.1, 0.6]))
        out.append(_message_bytes(sio.read_laser_data()))
        out.append(_message_bytes(sio.read_odometry_data()))
        out.append(_message_bytes(sio.read_control_effort()))
        sio.sleep(float(rng.uniform(0.005, 0.2)))
    out.append(np.asarray(sio.world.pose).tobytes())
    return out


@pytest.mark.parametrize("profile", ["realistic", "hokuyo"])
@pytest.mark.parametrize("faults", ["", "laser_outage:1s,wheel_slip"])
def test_quiet_steps_publish_nothing(profile: str, faults: str) -> None:
    world = box_map()
    for seed in range(3):
        fs = FaultSet.parse(faults) if faults else None
        new = _drive(SimIO(world, profile=profile, seed=seed, faults=fs), seed, 80)
        old = _drive(EverySteppedSimIO(world, profile=profile, seed=seed, faults=fs), seed, 80)
        assert sum(m is not None for m in new) > 160  # messages were read
        assert new == old
