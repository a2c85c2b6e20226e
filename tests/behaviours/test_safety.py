"""WallRepulsion: overrules its child near walls, with hysteresis, and lets it resume."""

from __future__ import annotations

import math

import numpy as np
import py_trees
import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Status
from pydantic import ValidationError

from pico_bt.behaviours.safety import (
    WallRepulsion,
    WallRepulsionParams,
    assess_walls,
    blind_toward,
)
from pico_bt.core import keys
from pico_bt.core.io import PICO_BEAMS, ROBOT_RADIUS, Command, LaserData
from pico_bt.core.scan import ScanPoints, scan_to_points
from tests.scans import ANGLES, points_from_ranges, ranges_of_walls
from tests.scans import scan_of_walls as scan_of_open_walls

Segment = tuple[tuple[float, float], tuple[float, float]]
FAR = 5.0  # m, half length of the synthetic walls


# --- synthetic scans ---------------------------------------------------------------------


def wall_left(clearance: float) -> Segment:
    y = ROBOT_RADIUS + clearance
    return ((-FAR, y), (FAR, y))


def wall_right(clearance: float) -> Segment:
    y = -(ROBOT_RADIUS + clearance)
    return ((-FAR, y), (FAR, y))


def wall_ahead(clearance: float) -> Segment:
    x = ROBOT_RADIUS + clearance
    return ((x, -FAR), (x, FAR))


# Indoors a wall is in range everywhere: a scan's sector without returns is covered (unknown,
# not free; ``blind_toward``). The synthetic walls stand in a room 6 m square.
ROOM: tuple[Segment, ...] = (
    ((-3.0, -3.0), (3.0, -3.0)),
    ((3.0, -3.0), (3.0, 3.0)),
    ((3.0, 3.0), (-3.0, 3.0)),
    ((-3.0, 3.0), (-3.0, -3.0)),
)


def scan_of_walls(*walls: Segment) -> ScanPoints:
    return scan_of_open_walls(*walls, *ROOM)


# --- a scripted child and the blackboard -------------------------------------------------


class CountingChild(py_trees.behaviour.Behaviour):
    """Returns a scripted status and counts its lifecycle calls."""

    def __init__(self, status: Status = Status.RUNNING) -> None:
        super().__init__(name="child")
        self.scripted = status
        self.initialised = 0
        self.updated = 0
        self.terminated: list[Status] = []

    def initialise(self) -> None:
        self.initialised += 1

    def update(self) -> Status:
        self.updated += 1
        self.feedback_message = "child working"
        return self.scripted

    def terminate(self, new_status: Status) -> None:
        self.terminated.append(new_status)


def seed(points: ScanPoints) -> None:
    Blackboard.set(keys.POINTS, points)
    Blackboard.set(keys.COMMAND, Command())  # the IO layer resets it before every tick


def command() -> Command:
    cmd: Command = Blackboard.get(keys.COMMAND)
    return cmd


def safety_active() -> bool:
    return bool(Blackboard.get(keys.SAFETY_ACTIVE))


def make(**params: float) -> tuple[WallRepulsion, CountingChild]:
    child = CountingChild()
    deco = WallRepulsion(name="Safety", child=child, params=WallRepulsionParams(**params))
    return deco, child


def tick(deco: WallRepulsion, points: ScanPoints) -> Status:
    seed(points)
    deco.tick_once()
    return deco.status


# --- tests -------------------------------------------------------------------------------


def test_far_wall_ticks_the_child() -> None:
    deco, child = make()
    assert tick(deco, scan_of_walls(wall_left(0.5))) == Status.RUNNING
    assert (child.initialised, child.updated) == (1, 1)
    assert not safety_active()
    assert command().is_stop  # the child wrote nothing; the decorator did not either
    assert deco.feedback_message.startswith("clear: closest wall 0.50 m at +90 deg")
    assert deco.activations == 0


def test_wall_close_on_the_left_side_drives_right_without_ticking_the_child() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.5)))
    assert tick(deco, scan_of_walls(wall_left(0.10))) == Status.RUNNING
    assert child.updated == 1  # not ticked
    assert child.status == Status.RUNNING
    cmd = command()
    assert cmd.vy < 0.0 and cmd.vx == 0.0 and cmd.va == 0.0
    assert cmd.vy == pytest.approx(-0.1)
    assert safety_active()
    assert deco.activations == 1
    assert deco.feedback_message == "repulsing: wall 0.10 m at +90 deg, side-driving right"


def test_wall_close_on_the_right_side_drives_left() -> None:
    deco, _ = make()
    tick(deco, scan_of_walls(wall_right(0.08)))
    assert command().vy == pytest.approx(0.1)
    assert "side-driving left" in deco.feedback_message


def test_wall_in_front_turns_without_driving() -> None:
    deco, child = make()
    assert tick(deco, scan_of_walls(wall_ahead(0.10))) == Status.RUNNING
    cmd = command()
    assert (cmd.vx, cmd.vy) == (0.0, 0.0)
    assert abs(cmd.va) == pytest.approx(0.5)
    assert child.updated == 0
    assert "in front, turning" in deco.feedback_message


def test_wall_front_left_turns_right() -> None:
    deco, _ = make()
    # a wall across the front, slanted so its closest point is 0.1 m left of the centre line
    tilt = math.radians(20)
    foot = (ROBOT_RADIUS + 0.1) * np.array([math.cos(tilt), math.sin(tilt)])
    along = np.array([-math.sin(tilt), math.cos(tilt)])
    p, q = foot - FAR * along, foot + FAR * along
    tick(deco, scan_of_walls(((p[0], p[1]), (q[0], q[1]))))
    cmd = command()
    assert (cmd.vx, cmd.vy) == (0.0, 0.0) and cmd.va < 0.0
    assert "turning right" in deco.feedback_message


def test_activation_threshold_both_sides() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.16)))
    assert not safety_active() and child.updated == 1
    tick(deco, scan_of_walls(wall_left(0.14)))
    assert safety_active() and child.updated == 1


def test_hysteresis_then_resume_without_reinitialising() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.5)))  # child starts
    assert (child.initialised, child.updated) == (1, 1)

    tick(deco, scan_of_walls(wall_left(0.10)))
    assert safety_active() and child.updated == 1

    # backed off to 0.17 m: above distance_m but not above distance_m + release_margin_m
    assert tick(deco, scan_of_walls(wall_left(0.17))) == Status.RUNNING
    assert safety_active() and child.updated == 1
    assert command().vy < 0.0

    # 0.21 m: released, the child resumes where it was
    assert tick(deco, scan_of_walls(wall_left(0.21))) == Status.RUNNING
    assert not safety_active()
    assert child.updated == 2
    assert child.initialised == 1  # resumed, not restarted
    assert child.terminated == []
    assert deco.activations == 1
    assert deco.feedback_message == "clear: closest wall 0.21 m at +90 deg; child running"

    # a fresh approach to 0.17 m does not activate (only below 0.15 m does)
    tick(deco, scan_of_walls(wall_left(0.17)))
    assert not safety_active() and child.updated == 3


def test_reactivation_counts_activations() -> None:
    deco, _ = make()
    for clearance in (0.10, 0.30, 0.12, 0.30):
        tick(deco, scan_of_walls(wall_left(clearance)))
    assert deco.activations == 2


def test_centred_in_a_half_metre_corridor_is_not_active() -> None:
    deco, child = make()
    corridor = scan_of_walls(wall_left(0.05), wall_right(0.05))
    assert tick(deco, corridor) == Status.RUNNING
    assert not safety_active()
    assert child.updated == 1
    assert command().is_stop
    assert deco.feedback_message.startswith("centred between walls")


def test_becoming_centred_releases() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.10), wall_right(0.16)))
    assert safety_active() and child.updated == 0
    tick(deco, scan_of_walls(wall_left(0.125), wall_right(0.135)))
    assert not safety_active() and child.updated == 1


def test_off_centre_in_a_narrow_corridor_side_drives_toward_the_centre_slowly() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.10), wall_right(0.16)))
    cmd = command()
    assert cmd.vy < 0.0 and cmd.vx == 0.0 and cmd.va == 0.0
    # half the offset (0.03 m) in CENTRING_TIME (0.5 s): 0.06 m/s, not the full 0.1 m/s
    assert cmd.vy == pytest.approx(-0.06, abs=1e-3)
    assert deco.feedback_message.startswith("centring: wall 0.10 m at +90 deg")
    assert child.updated == 0


def test_squeezed_between_walls_both_too_close_it_lets_the_child_drive() -> None:
    """Off-centre between two walls both within the velocity filter's safety distance, a
    side-drive toward the farther one is refused by the filter: repulsing would hold PICO
    there for good (found in generated escape rooms under moving_object and 0.2 s scan
    latency: 0.09 m and 0.13 m, no progress for 30 s). It passes through instead."""
    deco, child = make()
    assert tick(deco, scan_of_walls(wall_left(0.09), wall_right(0.13))) == Status.RUNNING
    assert not safety_active() and child.updated == 1
    assert deco.feedback_message.startswith("squeezed between walls (0.09 m at +90 deg")


@pytest.mark.parametrize("near", [0.0, 0.02, 0.05, 0.09, 0.12])
@pytest.mark.parametrize("gap", [0.031, 0.04, 0.08, 0.15])
def test_off_centre_between_two_walls_it_never_commands_what_the_filter_refuses(
    near: float, gap: float
) -> None:
    """Whatever the repulsion commands beside a wall with another opposite, the final filter
    lets it move (or the repulsion lets the child drive): never a standstill of its making."""
    from pico_bt.control.velocity_filter import filter_command

    points = scan_of_walls(wall_left(near), wall_right(near + gap))
    decision = assess_walls(points, WallRepulsionParams(), was_active=True)
    if decision.active:
        assert decision.command is not None
        sent = filter_command(decision.command, points)
        assert math.hypot(sent.vx, sent.vy) > 0.0 or sent.va != 0.0


def test_balance_within_tolerance_both_sides() -> None:
    params = WallRepulsionParams()
    inside = scan_of_walls(wall_left(0.13), wall_right(0.13 + 0.029))
    outside = scan_of_walls(wall_left(0.12), wall_right(0.12 + 0.031))
    assert not assess_walls(inside, params, was_active=False).active
    assert assess_walls(outside, params, was_active=False).active


def test_child_result_passes_through_when_clear() -> None:
    child = CountingChild(Status.SUCCESS)
    deco = WallRepulsion(name="Safety", child=child)
    assert tick(deco, scan_of_walls(wall_left(0.5))) == Status.SUCCESS
    assert deco.feedback_message.endswith("child success")


def test_no_points_passes_through() -> None:
    deco, child = make()
    assert tick(deco, ScanPoints.empty(PICO_BEAMS)) == Status.RUNNING
    assert child.updated == 1 and not safety_active()
    assert deco.feedback_message.startswith("no laser points")


def test_missing_points_key_passes_through() -> None:
    deco, child = make()
    deco.tick_once()
    assert child.updated == 1 and not safety_active()


def test_spurious_single_beam_does_not_trigger() -> None:
    ranges = np.zeros(PICO_BEAMS)
    ranges[700] = 0.25
    points = scan_to_points(LaserData(0.01, 10.0, -2.0, 2.0, 4.0 / 999.0, ranges, 0.0))
    deco, child = make()
    tick(deco, points)
    assert not safety_active() and child.updated == 1
    assert deco.feedback_message.startswith("no supported laser points")


def test_interrupted_while_active_resets_the_hysteresis() -> None:
    deco, child = make()
    tick(deco, scan_of_walls(wall_left(0.5)))
    tick(deco, scan_of_walls(wall_left(0.10)))
    deco.stop(Status.INVALID)
    assert child.terminated == [Status.INVALID]
    assert not deco.active
    tick(deco, scan_of_walls(wall_left(0.17)))
    assert not safety_active() and child.initialised == 2


def test_params_are_validated_and_have_defaults() -> None:
    p = WallRepulsionParams()
    assert (p.distance_m, p.release_margin_m) == (0.15, 0.05)
    assert WallRepulsion.KIND == "decorator"
    assert WallRepulsion.Params is WallRepulsionParams
    with pytest.raises(ValidationError):
        WallRepulsionParams(distance_m=-0.1)
    with pytest.raises(ValidationError):
        WallRepulsionParams(repulse_speed=0.8)  # above the base's 0.5 m/s
    with pytest.raises(ValidationError):
        WallRepulsionParams.model_validate({"distance": 0.1})  # unknown key


def test_custom_distances() -> None:
    deco, _ = make(distance_m=0.3, release_margin_m=0.1, repulse_speed=0.2)
    tick(deco, scan_of_walls(wall_left(0.25)))
    assert command().vy == pytest.approx(-0.2)
    tick(deco, scan_of_walls(wall_left(0.39)))
    assert safety_active()
    tick(deco, scan_of_walls(wall_left(0.41)))
    assert not safety_active()


# --- giving way when wedged (issue 9: no stall left to the referee) ----------------------


def tick_at(deco: WallRepulsion, points: ScanPoints, t: float) -> Status:
    Blackboard.set(keys.TIME, t)
    return tick(deco, points)


def test_a_wedged_repulsion_gives_way_to_the_child_then_resumes() -> None:
    deco, child = make(stall_s=3.0, yield_s=8.0)
    # a wall 0.05 m left, and the same scan tick after tick: the side-drive away from it
    # does not move PICO (wedged: the base or the velocity filter keeps it there)
    wedged = scan_of_walls(wall_left(0.05))
    t = 0.0
    while t < 2.95:
        tick_at(deco, wedged, t)
        assert safety_active() and child.updated == 0, t
        t += 0.1
    assert deco.yields == 0
    tick_at(deco, wedged, 3.05)  # no clearance gained for 3 s: the child runs
    assert not safety_active()
    assert child.updated == 1 and deco.yields == 1
    assert deco.feedback_message.startswith("yielding to the subtree: repulsing made no headway")
    assert Blackboard.get(keys.SAFETY_YIELD) == pytest.approx(3.05 + 8.0)
    for k in range(1, 80):  # ... for yield_s, 8 s
        tick_at(deco, wedged, 3.05 + 0.1 * k)
        assert child.updated == k + 1
    tick_at(deco, wedged, 11.1)  # then the repulsion acts again, a fresh run of it
    assert safety_active() and child.updated == 80 and deco.yields == 1


def test_a_repulsion_that_gains_clearance_does_not_give_way() -> None:
    deco, child = make(stall_s=3.0, yield_s=8.0)
    for k in range(60):  # 6 s, the clearance rising 1 cm every 0.6 s (2 cm in under 3 s)
        tick_at(deco, scan_of_walls(wall_left(0.03 + 0.0017 * k)), 0.1 * k)
        assert safety_active()
    assert child.updated == 0 and deco.yields == 0


def test_without_a_clock_it_never_gives_way() -> None:
    deco, child = make(stall_s=3.0)
    wedged = scan_of_walls(wall_left(0.05))
    for _ in range(200):
        tick(deco, wedged)
    assert safety_active() and child.updated == 0 and deco.yields == 0


def test_the_old_give_way_parameters_are_refused() -> None:
    """One way of giving way, one set of parameters: the second one's are gone."""
    with pytest.raises(ValidationError):
        WallRepulsionParams(give_way_after_s=3.0)  # type: ignore[call-arg]
    with pytest.raises(ValidationError):
        WallRepulsionParams(give_way_for_s=8.0)  # type: ignore[call-arg]


def test_a_wall_behind_the_footprint_seen_by_the_hokuyo_is_not_repulsed_from() -> None:
    """The real PICO's laser sees +-135 degrees: standing before the parking wall
    with its back to it 0.23 m away, the wall seen at +-135 deg is 0.13 m clear. Side-driving
    cannot get away from them (the hokuyo hospital, seed 3, side-drove left and right in
    front of the parking wall until no progress); a wall beside is still repulsed from."""
    from tests.pico_bt.control.test_velocity_filter import hokuyo_points

    behind = hokuyo_points(((-0.23, -2.0), (-0.23, 2.0)))
    d = assess_walls(behind, WallRepulsionParams(), was_active=False)
    assert not d.active and d.message.startswith("clear: closest wall")
    beside = hokuyo_points(((-2.0, -0.3), (2.0, -0.3)), *ROOM)
    assert assess_walls(beside, WallRepulsionParams(), was_active=False).active


# --- giving way: no headway, and declared passages -------------------------------------------


def seed_at(points: ScanPoints, now: float) -> None:
    seed(points)
    Blackboard.set(keys.TIME, now)


def test_a_repulsion_that_makes_no_headway_yields_to_the_child() -> None:
    """A wall in front: turning away gains no clearance. After stall_s the layer gives way
    for yield_s (the child's own stall detection then acts), then repulses again."""
    deco, child = make(stall_s=3.0, yield_s=2.0)
    front = scan_of_walls(wall_ahead(0.10))
    statuses = []
    for k in range(80):  # 8 s at 10 Hz
        seed_at(front, 10.0 + 0.1 * k)
        deco.tick_once()
        statuses.append(bool(Blackboard.get(keys.SAFETY_ACTIVE)))
    first_yield = statuses.index(False)
    assert 30 <= first_yield <= 32  # repulsed for the stall time
    assert not any(statuses[first_yield : first_yield + 19])  # gave way for yield_s
    assert statuses[first_yield + 21]  # and repulses again afterwards
    assert deco.yields >= 1 and child.updated >= 19
    assert Blackboard.get(keys.SAFETY_YIELD) == pytest.approx(10.0 + 0.1 * first_yield + 2.0)


def test_a_repulsion_that_gains_clearance_keeps_going() -> None:
    deco, child = make(stall_s=1.0)
    for k in range(30):
        clearance = 0.02 + 0.004 * k  # backing away steadily
        seed_at(scan_of_walls(wall_left(clearance)), 0.1 * k)
        deco.tick_once()
        if clearance < 0.15:
            assert safety_active(), k
    assert deco.yields == 0


def test_every_layer_gives_way_together() -> None:
    """Nested layers (one per tree file) share the yield: an inner one does not take over
    while the outer one gives way."""
    inner_child = CountingChild()
    inner = WallRepulsion(name="Inner", child=inner_child, params=WallRepulsionParams(stall_s=1.0))
    outer = WallRepulsion(name="Outer", child=inner, params=WallRepulsionParams(stall_s=1.0))
    front = scan_of_walls(wall_ahead(0.10))
    for k in range(25):
        seed_at(front, 0.1 * k)
        outer.tick_once()
    assert outer.yields == 1
    assert inner.yields == 0  # it never had to find out for itself
    assert not inner.active and inner_child.updated >= 10


@pytest.mark.parametrize(("until", "active"), [(5.5, False), (4.9, True)])
def test_a_declared_passage_lowers_the_distance_until_it_lapses(until: float, active: bool) -> None:
    deco, child = make()
    Blackboard.set(keys.PASSAGE, keys.Passage(0.03, until))
    seed_at(scan_of_walls(wall_left(0.06)), 5.0)
    deco.tick_once()
    assert safety_active() == active
    assert child.updated == (0 if active else 1)


def test_a_passage_does_not_let_the_robot_touch() -> None:
    deco, _ = make()
    Blackboard.set(keys.PASSAGE, keys.Passage(0.03, 10.0))
    seed_at(scan_of_walls(wall_left(0.02)), 5.0)
    deco.tick_once()
    assert safety_active()  # closer than the passage's clearance: repulsed
    assert command().vy < 0.0


def test_the_side_drive_keeps_from_what_the_grid_remembers_behind() -> None:
    from pico_bt.behaviours.frontiers import OccupancyMap
    from pico_bt.control.drive import Pose2D
    from pico_bt.mapping.occupancy import OccupancyParams, new_grid

    params = OccupancyParams(x_range=(-2.0, 2.0), y_range=(-2.0, 2.0))
    frame, logodds = new_grid(params)
    r, c = frame.cells(np.array([[-0.2, -0.15]]))  # behind-right, out of the laser's sight
    logodds[r, c] = 2.0
    deco, _ = make()
    Blackboard.set(keys.POSE, Pose2D(0.0, 0.0, 0.0))
    Blackboard.set(keys.OCCUPANCY, OccupancyMap(frame, logodds, params))
    tick(deco, scan_of_walls(wall_left(0.10)))  # repulsing: side-driving right
    cmd = command()
    u = np.array([-0.2, -0.15]) / 0.25
    assert float(np.array([cmd.vx, cmd.vy]) @ u) <= 1e-9 and cmd.vy < 0.0
    Blackboard.set(keys.OCCUPANCY, None)  # no grid: the plain side-drive
    tick(deco, scan_of_walls(wall_left(0.10)))
    assert command().vy == pytest.approx(-0.1) and command().vx == 0.0


# --- a covered sector is unknown, not free (a generated map, seed 10412, blanked_sector) ----

L, R = ROBOT_RADIUS + 0.11, -(ROBOT_RADIUS + 0.14)  # the jambs' faces: 0.11 m left, 0.14 m right
JAMBS = (((-0.3, L), (0.1, L)), ((-0.3, R), (0.1, R)), ((3.0, -3.0), (3.0, 3.0)))


def blanked(ranges: np.ndarray, lo: float, hi: float) -> ScanPoints:
    """The scan of ``ranges`` with the beams between bearings ``lo`` and ``hi`` reading 0."""
    r, bearing = ranges.copy(), ANGLES
    r[(bearing >= lo) & (bearing <= hi)] = 0.0
    return points_from_ranges(r)


def test_no_side_drive_toward_a_covered_sector() -> None:
    params = WallRepulsionParams()
    ranges = ranges_of_walls(JAMBS)
    seen = assess_walls(points_from_ranges(ranges), params, was_active=False)
    assert not seen.active and "passing through" in seen.message  # both jambs seen
    # the right jamb goes blind (175 beams reading 0 from -2.0 to -1.3 rad): the left one
    # alone must not push PICO right, into what it cannot see
    blind = assess_walls(blanked(ranges, -2.0, -1.3), params, was_active=False)
    assert not blind.active, blind.message
    assert "blind to the right" in blind.message
    assert blind.command is None or blind.command.vy >= 0.0


def test_a_covered_sector_on_the_far_side_leaves_the_side_drive() -> None:
    # a wall close on the left, a covered sector on the left too (behind it): the side-drive
    # right, toward what the scan sees free, stands
    params = WallRepulsionParams()
    near_left = blanked(ranges_of_walls([wall_left(0.1), *ROOM]), 1.3, 2.0)
    r = assess_walls(near_left, params, was_active=False)
    assert r.active and r.command is not None and r.command.vy < 0.0
    assert not blind_toward(near_left, -1.0) and blind_toward(near_left, 1.0)
    # lost beams here and there are no covered sector
    ranges = ranges_of_walls([wall_left(0.1), wall_right(1.0), *ROOM])
    ranges[::20] = 0.0
    assert not blind_toward(points_from_ranges(ranges), -1.0)
