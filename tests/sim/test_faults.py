"""pico_bt.sim.faults and sim.moving: each fault does what it says, drawn from the seed, and no
fault changes anything it is not about."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.faults import FaultSet
from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.sim import SimIO
from pico_bt.sim.faults import BUMP_TIME_S
from pico_bt.worlds.maps import Annotations, MapObject, Motion, RoomAnnotation
from tests.sim.worlds import box_map

TICK = 0.1


def run(sio: SimIO, seconds: float, command=(0.0, 0.0, 0.0)) -> list[tuple[float, object, object]]:
    """Tick at 10 Hz sending ``command``; (time, scan or None, odometry or None) per tick."""
    out = []
    for _ in range(round(seconds / TICK)):
        out.append((sio.now(), sio.read_laser_data(), sio.read_odometry_data()))
        sio.send_base_reference(*command)
        sio.sleep(TICK)
    return out


def faulted(text: str, seed: int = 0, world=None, profile: str = "emc2018") -> SimIO:
    return SimIO(world or box_map(), profile, seed, faults=FaultSet.parse(text))


def test_no_faults_and_an_empty_fault_set_are_the_same_run() -> None:
    a = run(SimIO(box_map(), "realistic", 5), 3.0, (0.2, 0.0, 0.3))
    b = run(SimIO(box_map(), "realistic", 5, faults=FaultSet()), 3.0, (0.2, 0.0, 0.3))
    for (_, sa, oa), (_, sb, ob) in zip(a, b, strict=True):
        assert np.array_equal(sa.ranges, sb.ranges) and oa == ob  # type: ignore[union-attr]


def test_laser_outage_silences_the_laser_and_leaves_the_other_scans_alone() -> None:
    sio = faulted("laser_outage:1s:every=100s", seed=3, profile="realistic")
    ticks = run(sio, 60.0)
    (t0, text), *_ = sio.fault_events
    assert "laser outage" in text and 2.0 <= t0 <= 52.0
    silent = [t for t, scan, _ in ticks if scan is None]
    assert silent and min(silent) == pytest.approx(t0, abs=1e-9)
    assert max(silent) == pytest.approx(t0 + 0.9, abs=1e-9)  # ten scans missing
    assert len(silent) == 10
    # the scans that came are those of the run without the fault (its noise is untouched)
    plain = run(SimIO(box_map(), "realistic", 3), 60.0)
    for (_, a, _), (_, b, _) in zip(ticks, plain, strict=True):
        if a is not None:
            assert np.array_equal(a.ranges, b.ranges)  # type: ignore[union-attr]


def test_the_seed_draws_when_a_fault_strikes() -> None:
    firsts = set()
    for seed in range(6):
        sio = faulted("laser_outage", seed=seed)
        run(sio, 20.0)
        firsts.add(sio.fault_events[0][0])
    assert len(firsts) >= 4  # times are whole 0.1 s scans: two seeds may share one


def test_scan_latency_delivers_scans_late_in_order() -> None:
    sio = faulted("scan_latency:0.3s:jitter=0.1s")
    ticks = run(sio, 5.0)
    arrived = [(t, scan.timestamp) for t, scan, _ in ticks if scan is not None]  # type: ignore[union-attr]
    assert arrived[0][1] == 0.0 and arrived[0][0] >= 0.3
    ages = [t - ts for t, ts in arrived]
    assert min(ages) >= 0.3 - 1e-9 and max(ages) <= 0.4 + 0.1 + 1e-9
    stamps = [ts for _, ts in arrived]
    assert stamps == sorted(stamps)


def test_blanked_sector_reads_no_return_in_one_sector() -> None:
    sio = faulted("blanked_sector:60deg:duration=100s:every=100s", seed=1)
    ticks = run(sio, 60.0)
    (t0, _), *_ = sio.fault_events
    scan = next(s for t, s, _ in ticks if t > t0 + 1.0)
    blank = scan.ranges == 0.0  # type: ignore[union-attr]
    angles = scan.angles[blank]  # type: ignore[union-attr]
    assert angles.max() - angles.min() == pytest.approx(math.radians(60), abs=0.01)
    assert np.all(np.diff(np.flatnonzero(blank)) == 1)  # one contiguous sector
    before = next(s for t, s, _ in ticks if t < t0)
    assert not np.any(before.ranges == 0.0)  # type: ignore[union-attr]


def test_odometry_jump_moves_the_odometry_not_the_robot() -> None:
    sio = faulted("odometry_jump:0.3m:angle=0.1rad:every=100s", seed=2)
    ticks = run(sio, 60.0)
    (t0, _), *_ = sio.fault_events
    odoms = [(t, o) for t, _, o in ticks if o is not None]
    before = [o for t, o in odoms if t < t0][-1]
    after = [o for t, o in odoms if t > t0 + 0.05][0]
    assert math.hypot(after.x - before.x, after.y - before.y) == pytest.approx(0.3, abs=1e-6)
    assert abs(after.a - before.a) == pytest.approx(0.1, abs=1e-6)
    assert sio.truth.pose[:2] == pytest.approx((1.0, 1.5))  # the robot did not move


def test_wheel_slip_shows_motion_while_the_base_is_stalled() -> None:
    world = box_map(start=(4.0 - ROBOT_RADIUS - 0.01, 1.5, 0.0))  # nose at the east wall
    plain = SimIO(world, "emc2018", 0)
    run(plain, 2.0, (0.3, 0.0, 0.0))
    slip = faulted("wheel_slip", world=world)
    ticks = run(slip, 2.0, (0.3, 0.0, 0.0))
    last = [o for _, _, o in ticks if o is not None][-1]
    assert plain.truth.pose[0] == pytest.approx(slip.truth.pose[0], abs=1e-3)  # both stalled
    assert plain._odom.x < 0.02  # without slip the odometry stays put
    assert last.x == pytest.approx(0.3 * 1.9, abs=0.1)  # with slip it shows the command
    ((t0, text),) = slip.fault_events  # one spell of slipping, from the first stalled step
    assert t0 < 0.3 and text.startswith("wheel slip")


def test_wheel_slip_leaves_no_event_while_the_base_moves_freely() -> None:
    sio = faulted("wheel_slip", world=box_map(start=(1.0, 1.5, 0.0)))
    run(sio, 2.0, (0.3, 0.0, 0.2))  # 0.6 m ahead of 3 m of room, turning: never stalled
    assert sio.fault_events == []


def test_bump_pushes_the_base_without_the_odometry_seeing_it() -> None:
    sio = faulted("bump:0.1m:every=100s", seed=4, world=box_map(start=(2.0, 1.5, 0.0)))
    ticks = run(sio, 60.0)
    (t0, text), *_ = sio.fault_events
    assert "bump 0.10 m" in text
    x, y, _ = sio.truth.pose
    assert math.hypot(x - 2.0, y - 1.5) == pytest.approx(0.1, abs=0.02)
    last = [o for _, _, o in ticks if o is not None][-1]
    assert math.hypot(last.x, last.y) < 0.02  # only the base's coasting once the push ends
    assert sio.truth.collisions == 0
    assert BUMP_TIME_S < 1.0


def test_a_bump_hides_only_the_push_from_the_odometry_not_the_base_turning() -> None:
    # the odometry skipped whole physics steps during a push: PICO turning at 1.2 rad/s lost
    # 0.24 rad (14 deg) of heading to a 0.1 m bump, and the localiser then matched 13 deg off
    sio = faulted("bump:0.1m:every=100s", seed=4, world=box_map(start=(2.0, 1.5, 0.0)))
    run(sio, 60.0, (0.0, 0.0, 1.2))
    assert sio.fault_events
    last = sio.read_odometry_data()  # of now, as the true pose
    assert last is not None
    _, _, yaw = sio.truth.pose
    assert math.remainder(last.a - yaw, 2 * math.pi) == pytest.approx(0.0, abs=0.01)


def test_a_bump_waits_for_room() -> None:
    world = box_map(start=(ROBOT_RADIUS + 0.05, 1.5, 0.0))  # 5 cm from the west wall
    sio = faulted("bump:0.1m:every=100s", seed=4, world=world)
    run(sio, 30.0)
    assert sio.fault_events == []  # never room for a 0.1 m push: no bump, no collision
    assert sio.truth.collisions == 0


def test_command_latency_delays_what_the_base_does() -> None:
    sio = faulted("command_latency:0.3s:jitter=0s")
    sio.send_base_reference(0.4, 0.0, 0.0)
    sio.sleep(0.25)
    assert sio.command == (0.0, 0.0, 0.0)
    sio.sleep(0.1)
    assert sio.command == (0.4, 0.0, 0.0)


def test_door_closed_after_it_was_seen_and_a_room_closed_before_is_sealed() -> None:
    # a room x in [2.5, 4] with its door across y in [1.0, 2.0] at x = 2.5 (a wall with a gap)
    room = RoomAnnotation(
        name="A",
        polygon=[(2.5, 0.0), (4.0, 0.0), (4.0, 3.0), (2.5, 3.0)],
        doors=[((2.5, 1.0), (2.5, 2.0))],
    )
    world = box_map(start=(1.0, 1.5, 0.0), annotations=Annotations(rooms=[room]))
    sio = faulted("door_closed:delay=1s:seen=2m", world=world)
    run(sio, 3.0)
    ((t, text),) = sio.fault_events
    assert t == pytest.approx(1.0, abs=0.011) and "before PICO was in" in text
    assert sio.truth.sealed_rooms == ["A"]
    scan = sio.read_laser_data() or run(sio, 0.1)[0][1]
    ahead = scan.ranges[len(scan.ranges) // 2]  # type: ignore[union-attr]
    assert ahead == pytest.approx(1.5, abs=0.03)  # the laser sees the closed door


def test_door_closed_is_a_no_op_without_single_door_rooms() -> None:
    sio = faulted("door_closed")
    run(sio, 3.0)
    assert [e for _, e in sio.fault_events] == [
        "door_closed: no room with a single door to close on this map"
    ]


def test_a_box_crosses_ahead_and_leaves() -> None:
    sio = faulted(
        "moving_object:speed=0.5m/s:every=8s",
        world=box_map(start=(0.5, 3.0, 0.0), width=8.0, height=6.0),
    )
    ticks = run(sio, 40.0)
    (t0, text), *_ = sio.fault_events
    assert "a box crosses" in text
    seen = [s for t, s, _ in ticks if s is not None and t0 < t < t0 + 1.0]
    assert any(float(np.min(s.ranges[400:600])) < 2.5 for s in seen)  # ahead, in the way
    assert sio.world.movers == []  # it left
    assert sio.truth.collisions == 0


def test_a_declared_moving_object_moves_when_pico_comes_near_and_waits_for_it() -> None:
    box = MapObject(
        name="cart",
        polygon=[(2.8, 0.3), (3.2, 0.3), (3.2, 0.7), (2.8, 0.7)],
        moves=Motion(to=(3.0, 2.5), speed=0.5, trigger_radius=1.0, safety_radius=0.3),
    )
    sio = SimIO(box_map(start=(1.0, 1.5, 0.0), objects=(box,)), "emc2018", 0)
    run(sio, 2.0)
    assert sio.world.movers[0].state == "waiting"  # PICO is 1.3 m away
    run(sio, 4.0, (0.3, 0.0, 0.0))  # PICO drives toward it: it starts, then waits for PICO
    mover = sio.world.movers[0]
    assert mover.state in ("moving", "done")
    assert mover.offset[1] > 0.0


def test_a_mover_waits_while_pico_is_within_its_safety_radius() -> None:
    from pico_bt.sim.moving import Mover, box_pieces

    m = Mover("m", box_pieces("m", 0.0, 0.0, 0.4), (0.0, 0.0), (2.0, 0.0), 0.5, 5.0, 0.3)
    assert m.velocity((3.0, 0.0)) == (0.5, 0.0)  # within the trigger radius: it goes
    near = 0.2 * math.sqrt(2) + ROBOT_RADIUS + 0.2  # 0.2 m of clearance: within 0.3
    assert m.velocity((near, 0.0)) == (0.0, 0.0) and m.paused  # ahead, in its way: it waits
    assert m.velocity((0.0, near)) == (0.5, 0.0) and not m.paused  # beside its path: it walks on
    assert m.velocity((-near, 0.0)) == (0.5, 0.0)  # behind it
    for _ in range(100):
        m.advance(*m.velocity((-3.0, 0.0)), 0.1)
    assert m.state == "done" and m.centre == pytest.approx((2.0, 0.0))


def test_a_mover_judges_its_way_by_the_band_it_sweeps_not_its_bounding_circle() -> None:
    """A 0.4 m box sweeps a band 0.2 m either side of its path: a PICO whose disc is 0.1 m clear
    of that band is not in its way (found as a deadlock in a generated escape room: the box
    waited for PICO beside the corridor's mouth, PICO waited for the box)."""
    from pico_bt.sim.moving import Mover, box_pieces

    m = Mover("m", box_pieces("m", 0.0, 0.0, 0.4), (0.0, 0.0), (0.0, -2.0), 0.3, 5.0, 0.5)
    clear = 0.2 + 0.1 + ROBOT_RADIUS  # centre to centre across the path: 0.1 m clear
    assert m.velocity((clear, -0.35)) == (0.0, -0.3) and not m.paused  # ahead, beside: walks on
    grazing = 0.2 + 0.02 + ROBOT_RADIUS  # 0.02 m clear: within the side margin
    assert m.velocity((grazing, -0.35)) == (0.0, 0.0) and m.paused  # in its way: it waits


def test_a_moving_object_must_appear_always() -> None:
    with pytest.raises(ValueError, match="must appear 'always'"):
        MapObject(
            name="x",
            circle={"center": (1.0, 1.0), "radius": 0.2},  # type: ignore[arg-type]
            appears="after_parking",
            moves=Motion(to=(2.0, 2.0)),
        )
