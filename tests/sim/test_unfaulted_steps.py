"""``SimIO.sleep`` without faults steps the world in one loop (``_steps_unfaulted``, issue 13's
per-tick cost): every message read, the true trajectory and the drive's effort are, bit for
bit, what calling ``_step`` once a physics step gave, the watchdog lapsing in long sleeps and
the hidden objects revealed (the laser's geometry changing) mid-run included."""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.sim import SimIO
from pico_bt.sim.simio import PARKED_PHRASE
from pico_bt.worlds.maps import MapObject
from tests.sim.test_quiet_steps import _message_bytes
from tests.sim.worlds import box_map

HIDDEN = MapObject(
    name="late", circle={"center": (2.2, 1.6), "radius": 0.2}, appears="after_parking"
)


class StepByStep(SimIO):
    """``_step`` overridden (by itself): ``sleep`` calls it once a physics step, as before."""

    def _step(self) -> None:
        super()._step()


def _drive(sio: SimIO, seed: int, ticks: int) -> list[bytes | None]:
    rng = np.random.default_rng(seed)
    out: list[bytes | None] = []
    for i in range(ticks):
        if rng.random() < 0.8:  # sometimes nothing is sent: the watchdog lapses
            sio.send_base_reference(*rng.uniform([-0.2, -0.1, -0.6], [0.4, 0.1, 0.6]))
        if i == ticks // 2:
            sio.speak(PARKED_PHRASE)
        out.append(_message_bytes(sio.read_laser_data()))
        out.append(_message_bytes(sio.read_odometry_data()))
        out.append(_message_bytes(sio.read_control_effort()))
        sio.sleep(float(rng.choice([rng.uniform(0.005, 0.2), rng.uniform(0.4, 1.5)])))
    out.append(sio.world.truth.trajectory.tobytes())
    out.append(np.asarray([sio._effort.x, sio._effort.y, sio._effort.th]).tobytes())
    return out


@pytest.mark.parametrize("profile", ["realistic", "emc2018", "hokuyo"])
def test_one_loop_steps_as_step_by_step(profile: str) -> None:
    world = box_map(objects=(HIDDEN,))
    for seed in range(3):
        new = _drive(SimIO(world, profile=profile, seed=seed), seed, 60)
        old = _drive(StepByStep(world, profile=profile, seed=seed), seed, 60)
        assert sum(m is not None for m in new) > 100
        assert new == old


def test_the_watchdog_lapses_in_a_long_sleep() -> None:
    """(what the comparison above goes through: a command left alone stops the base)"""
    sio = SimIO(box_map(), profile="realistic")
    assert sio.profile.watchdog
    sio.send_base_reference(0.2, 0.0, 0.0)
    sio.sleep(1.0)
    assert sio.command == (0.0, 0.0, 0.0)
    assert abs(sio.world.robot_velocity()[0]) < 0.02
