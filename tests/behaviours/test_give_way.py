"""A move gives way to something that moved in and stands in its way (``GiveWay``): it steps
away (``motion.BackStep``: straight back blind only where a remembered scan saw the way
free), waits while it stands near, then drives on (a generated hospital, seed 65, under
moving_object: PICO pressing on towards a box that waited for it, 0.3 m apart in the hallway
for 30 s, no progress; seed 5410: backing blind the way it came, through a door passed at an
angle, PICO backed into the jamb)."""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.give_way import GIVE_WAY_BACK_M, GIVE_WAY_WAIT_S, GIVE_WAYS, GiveWay
from pico_bt.core.io import Command, OdometryData
from pico_bt.core.scan import ScanPoints
from tests.behaviours.helpers import scan_at, segments
from tests.behaviours.hospital_helpers import small_hospital

POSE = (3.0, 0.0, 0.0)  # in the small hospital's hallway; global = odometry frame here
# a box's face standing 0.6 m ahead, where it stepped in (x, y, when)
BOX = segments([(3.6, -0.2), (3.6, 0.2)])
MOVED = np.column_stack([np.full(20, 3.6), np.linspace(-0.18, 0.18, 20), np.zeros(20)])
HALL = small_hospital()


def _scan(pose: tuple[float, float, float], box: bool = True, t: float = 0.0) -> ScanPoints:
    return scan_at(pose, np.vstack([HALL, BOX]) if box else HALL, t)


def _step(
    g: GiveWay, t: float, pose: tuple[float, float, float], moved: np.ndarray | None, scan=None
) -> Command | None:  # type: ignore[no-untyped-def]
    scan = _scan(pose, t=t) if scan is None else scan
    return g.step(t, pose, OdometryData(*pose, t), moved, scan, Command(), lambda: 0.1)


def _came_along(g: GiveWay) -> float:
    """Drive ``g`` along the hallway to ``POSE`` seeing the way (nothing moved in): its
    scans see the way back free. The time then."""
    t = 0.0
    for x in np.linspace(1.5, POSE[0], 16)[:-1]:
        assert _step(g, t, (float(x), 0.0, 0.0), None) is None
        t += 0.1
    return t


def test_nothing_moved_in_and_nothing_given_way() -> None:
    g = GiveWay()
    assert _step(g, 0.0, POSE, None) is None
    assert _step(g, 0.1, POSE, np.zeros((0, 3))) is None


def test_a_box_gone_from_where_it_moved_in_is_not_given_way_to() -> None:
    g = GiveWay()
    assert _step(g, 0.0, POSE, MOVED, _scan(POSE, box=False)) is None


def test_backs_off_where_it_came_seeing_waits_while_it_stands_then_drives_on() -> None:
    g = GiveWay()
    t = _came_along(g)
    cmd = _step(g, t, POSE, MOVED)
    assert cmd is not None and cmd.vx < 0 and cmd.blind_reverse  # straight back: seen free
    back = (POSE[0] - GIVE_WAY_BACK_M, 0.0, 0.0)
    cmd = _step(g, t + 2.0, back, MOVED)
    assert cmd is not None and cmd.is_stop  # backed off: waits while it stands
    assert _step(g, t + 3.0, back, MOVED) is not None
    assert _step(g, t + 3.1, back, MOVED, _scan(back, box=False)) is None  # gone: drive on


def test_no_blind_reverse_where_the_way_back_was_not_seen_free() -> None:
    """Giving way at once (no scan yet saw behind PICO): the way straight back is not known
    free, so it steps aside in view, never blind."""
    g = GiveWay()
    cmd = _step(g, 0.0, POSE, MOVED)
    assert cmd is not None and not cmd.blind_reverse
    assert g.back is not None and not g.back.straight_back


def test_no_blind_reverse_into_a_jamb_seen_behind() -> None:
    """Seed 5410: a jamb seen on the way in lies in the way straight back: remembered, it is
    no way to back blind into."""
    g = GiveWay()
    jamb = segments([(2.6, -0.1), (2.6, 0.1)])  # seen ahead on the way, then passed
    t = 0.0
    for x in np.linspace(1.5, 2.3, 9):
        pose = (float(x), 0.0, 0.0)
        g.step(
            t,
            pose,
            OdometryData(*pose, t),
            None,
            scan_at(pose, np.vstack([HALL, jamb]), t),
            Command(),
            lambda: 0.1,
        )
        t += 0.1
    cmd = _step(g, t, POSE, MOVED)  # (the jamb gone from the scan: behind, out of view)
    assert cmd is not None and not cmd.blind_reverse


def test_waits_at_most_its_limit_and_gives_way_at_most_so_often() -> None:
    g = GiveWay()
    t = _came_along(g)
    for _ in range(GIVE_WAYS):
        assert _step(g, t, POSE, MOVED) is not None  # backs off ...
        t += 3.5  # ... for at most GIVE_WAY_BACK_S (not moving here)
        assert _step(g, t, POSE, MOVED) is not None  # waits
        t += GIVE_WAY_WAIT_S + 0.1
        assert _step(g, t, POSE, MOVED) is None  # gives up waiting
        t += 0.1
    assert _step(g, t, POSE, MOVED) is None  # no more


def test_backing_off_stops_at_a_wall_seen_beside_behind() -> None:
    """Backing, the way PICO came is not always the way behind (seed 5130: PICO had turned,
    and backed to 0.02 m from a wall): a return beside or behind it within 0.12 m of its
    footprint ends the backing off."""
    g = GiveWay()
    t = _came_along(g)
    wall = segments([(2.6, -0.3), (3.0, -0.3)])  # 0.3 m to the right, beside and behind
    cmd = _step(g, t, POSE, MOVED, scan_at(POSE, np.vstack([HALL, BOX, wall]), t))
    assert cmd is not None and cmd.is_stop  # no backing: it waits where it is
