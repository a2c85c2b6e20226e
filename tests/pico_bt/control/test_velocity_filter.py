"""The last velocity filter: limits, non-finite commands, walls in the direction of motion,
the unseen rear and spurious returns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.control.velocity_filter import (
    FilterParams,
    filter_command,
    is_blind_direction,
)
from pico_bt.core.io import PICO_BEAMS, ROBOT_RADIUS, Command
from pico_bt.core.scan import ScanPoints
from tests.scans import points_from_ranges, ranges_of_walls

Segment = tuple[tuple[float, float], tuple[float, float]]
FAR = 5.0  # m, half length of the synthetic walls
# No beam points exactly along x or y, so the nearest wall point is a few mrad off the motion
# direction and removing the component toward it leaves a slide along the wall of
# speed * sin(few mrad): real, and far below anything the base executes.
SLIDE = 1e-3  # m/s


def scan_of_walls(*walls: Segment) -> ScanPoints:
    return points_from_ranges(ranges_of_walls(list(walls)))


def wall_ahead(clearance: float) -> Segment:
    x = ROBOT_RADIUS + clearance
    return ((x, -FAR), (x, FAR))


def wall_left(clearance: float) -> Segment:
    y = ROBOT_RADIUS + clearance
    return ((-FAR, y), (FAR, y))


def wall_right(clearance: float) -> Segment:
    y = -(ROBOT_RADIUS + clearance)
    return ((-FAR, y), (FAR, y))


NOTHING = ScanPoints.empty(PICO_BEAMS)


# --- limits and non-finite commands -----------------------------------------------------


def test_each_component_is_clamped_to_its_own_limit() -> None:
    out = filter_command(Command(0.8, -0.9, 2.0), NOTHING)
    assert (out.vx, out.vy, out.va) == (0.5, -0.5, 1.2)
    assert out.clamped and out.modified
    assert "clamped" in out.reason


def test_command_within_limits_is_unchanged() -> None:
    out = filter_command(Command(0.3, 0.2, -0.5), NOTHING)
    assert (out.vx, out.vy, out.va) == (0.3, 0.2, -0.5)
    assert not out.modified
    assert out.reason == "unchanged"


def test_negative_rotation_is_clamped() -> None:
    out = filter_command(Command(0.0, 0.0, -1.3), NOTHING)
    assert out.va == -1.2 and out.clamped


@pytest.mark.parametrize(
    "cmd",
    [Command(math.nan, 0.0, 0.5), Command(0.1, math.inf, 0.0), Command(0.1, 0.0, -math.inf)],
)
def test_non_finite_command_stops_everything(cmd: Command) -> None:
    out = filter_command(cmd, NOTHING)
    assert (out.vx, out.vy, out.va) == (0.0, 0.0, 0.0)
    assert out.non_finite and out.modified
    assert out.command.is_stop


# --- walls in the direction of motion ----------------------------------------------------


def test_forward_toward_a_near_wall_ahead_is_blocked_but_rotation_passes() -> None:
    out = filter_command(Command(0.3, 0.0, 0.4), scan_of_walls(wall_ahead(0.10)))
    assert out.vx == pytest.approx(0.0, abs=SLIDE)
    assert out.vy == pytest.approx(0.0, abs=SLIDE)
    assert out.va == 0.4
    assert out.blocked
    assert out.blocking_bearing == pytest.approx(0.0, abs=0.01)
    assert out.blocking_distance == pytest.approx(0.30, abs=1e-3)
    assert "blocked" in out.reason


def test_wall_ahead_just_inside_the_safety_distance_blocks() -> None:
    out = filter_command(Command(0.3, 0.0, 0.0), scan_of_walls(wall_ahead(0.14)))
    assert out.vx == pytest.approx(0.0, abs=SLIDE)
    assert out.blocked


def test_wall_ahead_just_outside_the_safety_distance_does_not_block() -> None:
    out = filter_command(Command(0.3, 0.0, 0.0), scan_of_walls(wall_ahead(0.16)))
    assert (out.vx, out.vy) == (0.3, 0.0)
    assert not out.blocked


def test_backing_away_from_a_wall_ahead_is_not_blocked_by_it() -> None:
    # Sideways away from nothing, with the wall ahead: the wall is not in the motion's path.
    out = filter_command(Command(0.0, -0.3, 0.0), scan_of_walls(wall_ahead(0.05)))
    assert (out.vx, out.vy) == (0.0, -0.3)


def test_sliding_along_a_close_wall_is_allowed() -> None:
    out = filter_command(Command(0.3, 0.0, 0.0), scan_of_walls(wall_left(0.10)))
    assert (out.vx, out.vy) == (0.3, 0.0)
    assert not out.blocked


def test_diagonal_into_a_wall_keeps_only_the_sliding_part() -> None:
    out = filter_command(Command(0.3, 0.2, 0.0), scan_of_walls(wall_left(0.10)))
    assert out.blocked
    assert out.vx > 0.1  # still slides forward
    assert out.vy <= 1e-9  # but no longer toward the wall on the left
    assert math.hypot(out.vx, out.vy) < math.hypot(0.3, 0.2)


def test_sideways_into_a_wall_is_refused() -> None:
    out = filter_command(Command(0.0, 0.3, 0.0), scan_of_walls(wall_left(0.10)))
    assert out.vx == pytest.approx(0.0, abs=SLIDE)
    assert out.vy == pytest.approx(0.0, abs=SLIDE)
    assert out.blocked
    assert out.blocking_bearing == pytest.approx(math.pi / 2, abs=0.01)


def test_sideways_away_from_a_wall_is_allowed() -> None:
    out = filter_command(Command(0.0, -0.3, 0.0), scan_of_walls(wall_left(0.10)))
    assert (out.vx, out.vy) == (0.0, -0.3)


def test_forward_in_a_half_metre_corridor_is_allowed() -> None:
    # 0.5 m wide: the 0.4 m disc has 0.05 m each side, far inside the safety distance.
    corridor = scan_of_walls(wall_left(0.05), wall_right(0.05))
    out = filter_command(Command(0.5, 0.0, 0.0), corridor)
    assert (out.vx, out.vy) == (0.5, 0.0)
    assert not out.modified


def test_forward_in_a_half_metre_corridor_is_allowed_with_laser_noise() -> None:
    rng = np.random.default_rng(3)
    ranges = ranges_of_walls([wall_left(0.05), wall_right(0.05)])
    noisy = np.where(ranges > 0.0, ranges + rng.uniform(-0.01, 0.01, ranges.shape), 0.0)
    out = filter_command(Command(0.5, 0.0, 0.0), points_from_ranges(noisy))
    assert (out.vx, out.vy) == (0.5, 0.0)


def test_cornered_robot_cannot_translate_into_the_corner() -> None:
    corner = scan_of_walls(wall_ahead(0.05), wall_left(0.05))
    out = filter_command(Command(0.3, 0.3, 0.2), corner)
    assert out.vx == pytest.approx(0.0, abs=SLIDE)
    assert out.vy == pytest.approx(0.0, abs=SLIDE)
    assert out.va == 0.2


def test_rotation_is_always_allowed_even_touching_walls() -> None:
    out = filter_command(Command(0.0, 0.0, 1.0), scan_of_walls(wall_ahead(0.0), wall_left(0.0)))
    assert out.va == 1.0
    assert not out.modified


# --- the unseen rear ---------------------------------------------------------------------


def test_backward_is_refused_without_blind_reverse() -> None:
    out = filter_command(Command(-0.2, 0.0, 0.0), NOTHING)
    assert (out.vx, out.vy) == (0.0, 0.0)
    assert out.blocked_reverse and not out.blind_reverse_used
    assert "unseen rear" in out.reason


def test_backward_is_allowed_with_blind_reverse() -> None:
    out = filter_command(Command(-0.2, 0.0, 0.0, blind_reverse=True), NOTHING)
    assert (out.vx, out.vy) == (-0.2, 0.0)
    assert out.blind_reverse_used and not out.blocked_reverse
    assert out.command.blind_reverse


def test_backward_diagonal_keeps_only_its_sideways_part() -> None:
    out = filter_command(Command(-0.2, 0.3, 0.0), NOTHING)
    assert (out.vx, out.vy) == (0.0, 0.3)
    assert out.blocked_reverse


def test_pure_sideways_and_slightly_backward_are_seen_directions() -> None:
    assert not is_blind_direction(0.0, 0.3)
    assert not is_blind_direction(-0.05, 0.3)  # 99.5 deg, inside 1.75 rad
    assert is_blind_direction(-0.3, 0.3)  # 135 deg
    assert not is_blind_direction(0.0, 0.0)
    out = filter_command(Command(-0.05, -0.3, 0.0), NOTHING)
    assert (out.vx, out.vy) == (-0.05, -0.3)


def test_blind_margin_is_a_parameter() -> None:
    strict = FilterParams(blind_margin=0.5)  # seen up to 1.5 rad: pure sideways is now blind
    out = filter_command(Command(0.0, 0.3, 0.0), NOTHING, strict)
    assert out.blocked_reverse
    assert math.atan2(out.vy, out.vx) == pytest.approx(1.5, abs=1e-5)  # onto the cone's edge
    assert math.hypot(out.vx, out.vy) == pytest.approx(0.3 * math.cos(math.pi / 2 - 1.5), abs=1e-5)
    out = filter_command(Command(-0.3, 0.0, 0.0), NOTHING, strict)
    assert (out.vx, out.vy) == (0.0, 0.0)


# --- spurious returns --------------------------------------------------------------------


def test_single_beam_spurious_return_ahead_is_ignored() -> None:
    ranges = np.zeros(PICO_BEAMS)
    ranges[500] = 0.25  # one beam, dead ahead, 0.05 m from the footprint
    out = filter_command(Command(0.3, 0.0, 0.0), points_from_ranges(ranges))
    assert (out.vx, out.vy) == (0.3, 0.0)
    assert not out.blocked


def test_spurious_returns_in_a_free_corridor_are_ignored() -> None:
    ranges = ranges_of_walls([wall_left(0.05), wall_right(0.05)])
    ranges[[480, 500, 520]] = 0.22  # three isolated beams just ahead
    out = filter_command(Command(0.4, 0.0, 0.0), points_from_ranges(ranges))
    assert (out.vx, out.vy) == (0.4, 0.0)


def test_a_small_real_object_of_several_beams_blocks() -> None:
    ranges = np.zeros(PICO_BEAMS)
    ranges[495:505] = 0.25  # ten neighbouring beams agree: something is there
    out = filter_command(Command(0.3, 0.0, 0.0), points_from_ranges(ranges))
    assert out.vx == pytest.approx(0.0, abs=SLIDE)
    assert out.blocked


def hokuyo_points(*walls) -> ScanPoints:
    """A noise-free scan of the real PICO's Hokuyo (1081 beams over +-135 degrees)."""
    from pico_bt.core.io import LaserData
    from pico_bt.core.scan import scan_to_points
    from pico_bt.sim.laser import cast_rays

    inc = math.radians(270.0) / 1080
    angles = -math.radians(135.0) + inc * np.arange(1081)
    segs = np.asarray([[p[0], p[1], q[0], q[1]] for p, q in walls], dtype=float)
    r = cast_rays(np.zeros(2), angles, segs)
    r = np.where(np.isfinite(r), r, 60.0)
    return scan_to_points(LaserData(0.023, 60.0, angles[0], angles[-1], inc, r, 0.0))


def test_parking_reverses_onto_a_wall_the_hokuyo_sees_behind_its_sides() -> None:
    """The Hokuyo sees the ends of the parking wall at +-133..135 deg, inside the swept band;
    a blind reverse is the request to touch that wall (the hokuyo hospital on
    hospital_small, seed 4, stalled 1 cm short of it and failed to park)."""
    pts = hokuyo_points(((-0.21, -2.0), (-0.21, 2.0)))  # 1 cm behind the footprint
    behind = pts.xy[(pts.xy[:, 0] < 0) & (np.abs(pts.xy[:, 1]) < ROBOT_RADIUS + 0.02)]
    assert len(behind) >= 4  # seen, in the band
    out = filter_command(Command(-0.15, 0.0, 0.0, blind_reverse=True), pts)
    assert (out.vx, out.vy) == (-0.15, 0.0) and not out.blocked
    refused = filter_command(Command(-0.15, 0.0, 0.0), pts)
    assert refused.vx == 0.0  # without the request the rear stays refused
    side = hokuyo_points(((-1.0, -0.25), (1.0, -0.25)))  # a wall 5 cm beside on the right
    slid = filter_command(Command(-0.1, -0.1, 0.0, blind_reverse=True), side)
    assert slid.vy > -0.1 and slid.blocked  # what is beside still blocks a blind reverse


def test_the_seen_cone_is_the_scans_own_when_narrower() -> None:
    """A laser over +-1.5 rad does not see a pure side-drive's direction (pi/2 is beyond
    1.5 - 0.25 rad): the filter takes the field of view from the message, not +-2 rad."""
    from pico_bt.core.io import LaserData
    from pico_bt.core.scan import scan_to_points

    n = 700
    inc = 3.0 / (n - 1)
    narrow = scan_to_points(LaserData(0.01, 10.0, -1.5, 1.5, inc, np.full(n, 3.0), 0.0))
    out = filter_command(Command(0.0, 0.2, 0.0), narrow)
    assert out.blocked_reverse  # projected onto the seen cone's edge, 1.25 rad
    assert math.atan2(out.vy, out.vx) == pytest.approx(1.25, abs=1e-5) and out.vy < 0.2
    wide = scan_to_points(LaserData(0.01, 10.0, -2.0, 2.0, 4.0 / 999, np.full(1000, 3.0), 0.0))
    assert filter_command(Command(0.0, 0.2, 0.0), wide).vy == 0.2
