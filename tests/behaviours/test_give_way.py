"""A move gives way to something that moved in and stands in its way (``GiveWay``): it backs
off the way it came, waits while it stands near, then drives on (a generated hospital, seed
65, under moving_object: PICO pressing on towards a box that waited for it, 0.3 m apart in
the hallway for 30 s, no progress)."""

from __future__ import annotations

import numpy as np

from pico_bt.behaviours.give_way import (
    GIVE_WAY_BACK_M,
    GIVE_WAY_WAIT_S,
    GIVE_WAYS,
    GiveWay,
)

POSE = (1.0, 0.0, 0.0)  # global; the odometry frame is the global one here
BOX_FACE = np.column_stack([np.full(20, 1.6), np.linspace(-0.2, 0.2, 20)])  # 0.6 m ahead
MOVED = np.column_stack([BOX_FACE, np.zeros(20)])  # where it stepped in (x, y, when)


def scan_with_box(pose: tuple[float, float, float]) -> np.ndarray:
    """Robot-frame points of the box face seen from ``pose`` (heading 0)."""
    return BOX_FACE - np.array(pose[0:2])


def test_nothing_moved_in_and_nothing_given_way() -> None:
    g = GiveWay()
    assert g.step(0.0, POSE, POSE, None, scan_with_box(POSE)) is None
    assert g.step(0.1, POSE, POSE, np.zeros((0, 3)), scan_with_box(POSE)) is None


def test_a_box_gone_from_where_it_moved_in_is_not_given_way_to() -> None:
    g = GiveWay()
    assert g.step(0.0, POSE, POSE, MOVED, np.array([[3.0, 0.0]])) is None


def test_backs_off_waits_while_it_stands_then_drives_on() -> None:
    g = GiveWay()
    cmd = g.step(0.0, POSE, POSE, MOVED, scan_with_box(POSE))
    assert cmd is not None and cmd.vx < 0 and cmd.blind_reverse
    back = (POSE[0] - GIVE_WAY_BACK_M, 0.0, 0.0)
    cmd = g.step(2.0, back, back, MOVED, scan_with_box(back))
    assert cmd is not None and cmd.is_stop  # backed off: waits while it stands
    assert g.step(3.0, back, back, MOVED, scan_with_box(back)) is not None
    assert g.step(3.1, back, back, MOVED, np.array([[3.0, 0.0]])) is None  # gone: drive on


def test_waits_at_most_its_limit_and_gives_way_at_most_so_often() -> None:
    g = GiveWay()
    t = 0.0
    for _ in range(GIVE_WAYS):
        assert g.step(t, POSE, POSE, MOVED, scan_with_box(POSE)) is not None  # backs off ...
        t += 3.5  # ... for at most GIVE_WAY_BACK_S (not moving here)
        assert g.step(t, POSE, POSE, MOVED, scan_with_box(POSE)) is not None  # waits
        t += GIVE_WAY_WAIT_S + 0.1
        assert g.step(t, POSE, POSE, MOVED, scan_with_box(POSE)) is None  # gives up waiting
        t += 0.1
    assert g.step(t, POSE, POSE, MOVED, scan_with_box(POSE)) is None  # no more


def test_backing_off_stops_at_a_wall_seen_beside_behind() -> None:
    """Backing blind, the way PICO came is not always the way behind (seed 5130: PICO had
    turned, and backed to 0.02 m from a wall): a return beside or behind it within 0.12 m of
    its footprint ends the backing off."""
    g = GiveWay()
    wall = np.column_stack([np.linspace(-0.4, 0.0, 10), np.full(10, -0.3)])  # 0.3 m right
    seen = np.vstack([scan_with_box(POSE), wall])
    cmd = g.step(0.0, POSE, POSE, MOVED, seen)
    assert cmd is not None and cmd.is_stop  # no backing: it waits where it is
