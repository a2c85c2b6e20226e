"""A scan is drawn when it is due and cast when it is read (``SimIO``, issue 13's "scans cast
once"): what a run reads is, bit for bit, what casting every scan as it fell due gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.io import LaserData
from pico_bt.sim import SimIO
from pico_bt.sim.simio import PARKED_PHRASE
from pico_bt.worlds.maps import MapObject, Motion
from tests.sim.worlds import box_map


class EagerSimIO(SimIO):
    """Every scan cast the moment it falls due, as before: the reference."""

    def _publish(self, *, laser: bool, odom: bool, effort: bool) -> None:
        super()._publish(laser=laser, odom=odom, effort=effort)
        if laser:
            self._cast_pending()


def _scan_bytes(scan: LaserData | None) -> bytes | None:
    if scan is None:
        return None
    return np.asarray(scan.ranges).tobytes() + np.float64(scan.timestamp).tobytes()


def _drive(sio: SimIO, ticks: int, read_every: int) -> list[bytes | None]:
    """Read the laser every ``read_every``-th tick of 0.1 s while driving a curve; at tick 31
    say the parking phrase (hidden objects appear) and then read; what was read."""
    out: list[bytes | None] = []
    for k in range(ticks):
        sio.send_base_reference(0.2, 0.05, 0.4 * math.sin(0.2 * k))
        if k == 31:
            sio.speak(PARKED_PHRASE)  # the scan due before, read next, does not show them
        if k % read_every == 0 or k == 31:
            out.append(_scan_bytes(sio.read_laser_data()))
        sio.sleep(0.1)
    return out


@pytest.mark.parametrize("profile", ["hokuyo", "realistic", "emc2018"])
@pytest.mark.parametrize("read_every", [1, 3])
def test_scans_read_are_the_very_scans_cast_when_due(profile: str, read_every: int) -> None:
    hidden = MapObject(
        name="late", circle={"center": (2.2, 1.6), "radius": 0.2}, appears="after_parking"
    )
    world = box_map(objects=(hidden,))
    lazy = _drive(SimIO(world, profile=profile, seed=4), 60, read_every)
    eager = _drive(EagerSimIO(world, profile=profile, seed=4), 60, read_every)
    assert sum(s is not None for s in lazy) >= 60 // read_every
    assert lazy == eager
    if profile == "hokuyo" and read_every == 3:  # the object is seen: the test can tell
        assert lazy[-1] != _drive(SimIO(box_map(), profile=profile, seed=4), 60, 3)[-1]


def test_a_scan_is_drawn_when_due_so_the_random_stream_is_the_same() -> None:
    """Unread scans still take their draws: the stream after them is the eager one's."""
    world = box_map()
    a, b = SimIO(world, profile="hokuyo", seed=7), EagerSimIO(world, profile="hokuyo", seed=7)
    for sio in (a, b):
        sio.send_base_reference(0.1, 0.0, 0.2)
        sio.sleep(1.0)  # about 36 scans due, none read
    assert a.rng.random() == b.rng.random()
    assert _scan_bytes(a.read_laser_data()) == _scan_bytes(b.read_laser_data())


@pytest.mark.parametrize("read_every", [1, 2])
def test_a_scan_due_before_an_object_moves_does_not_see_it_moved(read_every: int) -> None:
    """A moving object (a map's ``moves``) changes the geometry between two reads: the scan
    due before is cast on the geometry it was due in."""
    mover = MapObject(
        name="cart",
        circle={"center": (2.4, 1.5), "radius": 0.2},
        moves=Motion(to=(2.4, 0.6), speed=1.0, trigger_radius=5.0, safety_radius=0.0),
    )
    world = box_map(objects=(mover,))
    lazy = _drive(SimIO(world, profile="hokuyo", seed=2), 30, read_every)
    eager = _drive(EagerSimIO(world, profile="hokuyo", seed=2), 30, read_every)
    assert lazy == eager
    assert lazy[2] != lazy[-1]  # (the robot moves too: the scans differ anyway)
