"""Detection on synthetic scans: wall lines, exits, the furthest point.

Scans are cast with ``sim.laser.cast_rays`` in segment worlds, relative to the robot pose,
with "no hit" reported as 0 (as the EMC simulator does), PICO's uniform +-0.01 m noise,
random dropouts and spurious short returns, all from a seeded generator.

The world helpers (``escape_room``, ``laser_scan``, ...) are shared with the feature tests.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    PICO_ANGLE_MIN,
    PICO_BEAMS,
    PICO_RANGE_MAX,
    PICO_RANGE_MIN,
    FloatArray,
    LaserData,
)
from pico_bt.core.scan import ScanPoints, closest_point, scan_to_points
from pico_bt.core.scan import closest_point as scan_closest_point
from pico_bt.perception.exits import Exit, ExitParams, ScanDirection, detect_exits
from pico_bt.perception.furthest import FurthestPointParams, furthest_point
from pico_bt.perception.lines import LineParams, fit_lines, reject_isolated_returns, segment_scan
from pico_bt.sim.laser import cast_rays

INCREMENT = (PICO_ANGLE_MAX - PICO_ANGLE_MIN) / (PICO_BEAMS - 1)
BEAM_ANGLES: FloatArray = PICO_ANGLE_MIN + INCREMENT * np.arange(PICO_BEAMS, dtype=float)
NOISE = 0.01  # m, PICO's simulator: uniform +-0.01 m
Pose = tuple[float, float, float]

# --- worlds -------------------------------------------------------------------------------


def polyline(*pts: tuple[float, float]) -> FloatArray:
    p = np.asarray(pts, dtype=float)
    return np.hstack([p[:-1], p[1:]])


def closed_room(w: float = 6.0, h: float = 6.0) -> FloatArray:
    return polyline((0, 0), (w, 0), (w, h), (0, h), (0, 0))


def escape_room(
    width: float,
    *,
    w: float = 6.0,
    h: float = 6.0,
    centre: float = 3.0,
    corridor: float = 4.0,
    tilt_right: float = 0.0,
    tilt_left: float = 0.0,
) -> FloatArray:
    """A w x h room with its exit in the east wall (x = w), centred at y = ``centre``.

    The corridor runs east, perpendicular to the wall, open at its far end. ``tilt_right``
    and ``tilt_left`` (rad) turn the wall pieces below and above the gap about their jambs
    (a crooked wall).
    """
    j1 = (w, centre - width / 2)
    j2 = (w, centre + width / 2)
    x1 = w + j1[1] * math.tan(tilt_right)  # where the lower piece meets y = 0
    x2 = w - (h - j2[1]) * math.tan(tilt_left)  # where the upper piece meets y = h
    room = polyline(j1, (x1, 0.0), (0.0, 0.0), (0.0, h), (x2, h), j2)
    a = 0.5 * (tilt_right + tilt_left)
    out = np.array([math.cos(a), math.sin(a)]) * corridor
    corr = np.vstack(
        [
            polyline(j1, (j1[0] + out[0], j1[1] + out[1])),
            polyline(j2, (j2[0] + out[0], j2[1] + out[1])),
        ]
    )
    return np.vstack([room, corr])


def laser_scan(
    segments: FloatArray,
    pose: Pose,
    *,
    seed: int | None = 0,
    noise: float = NOISE,
    dropout: float = 0.0,
    spurious: int = 0,
    blank: tuple[int, int] | None = None,
) -> LaserData:
    """A PICO scan from ``pose`` (world x, y, yaw): 0 for no hit, seeded noise and faults."""
    x, y, yaw = pose
    r = cast_rays(np.array([x, y]), yaw + BEAM_ANGLES, segments, max_range=PICO_RANGE_MAX)
    r = np.where(np.isfinite(r), r, 0.0)
    if seed is not None:
        rng = np.random.default_rng(seed)
        hit = r > 0
        r = np.where(hit, r + rng.uniform(-noise, noise, len(r)), 0.0)
        if dropout:
            r[rng.random(len(r)) < dropout] = 0.0
        if spurious:
            candidates = np.flatnonzero(r > 0.5)
            k = rng.choice(candidates, spurious, replace=False)
            r[k] *= rng.uniform(0.3, 0.7, spurious)
    if blank is not None:
        r[blank[0] : blank[1]] = 0.0
    return LaserData(
        PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, INCREMENT, r, 0.0
    )


def points_of(segments: FloatArray, pose: Pose, **kw: Any) -> ScanPoints:
    return scan_to_points(laser_scan(segments, pose, **kw))


def to_robot(p: tuple[float, float] | FloatArray, pose: Pose) -> FloatArray:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = float(p[0]) - x, float(p[1]) - y
    return np.array([c * dx + s * dy, -s * dx + c * dy])


def bearing(p: FloatArray) -> float:
    return math.atan2(float(p[1]), float(p[0]))


def pose_facing(
    target: tuple[float, float],
    distance: float,
    incidence_deg: float,
    yaw_offset: float = 0.0,
    normal_deg: float = 0.0,
) -> Pose:
    """A pose ``distance`` from ``target``, seeing it ``incidence_deg`` off the wall normal
    ``normal_deg`` (the normal points from the robot through the target), facing it plus
    ``yaw_offset`` rad."""
    a = math.radians(normal_deg + incidence_deg)
    x = target[0] - distance * math.cos(a)
    y = target[1] - distance * math.sin(a)
    return (x, y, a + yaw_offset)


EXIT_X, EXIT_Y = 6.0, 3.0  # the gap centre of ``escape_room``


def jambs(width: float) -> tuple[tuple[float, float], tuple[float, float]]:
    return (EXIT_X, EXIT_Y - width / 2), (EXIT_X, EXIT_Y + width / 2)


def exit_error(ex: Exit, width: float, pose: Pose) -> float:
    """Largest endpoint error of a right-to-left exit against the true jambs, m."""
    j1, j2 = jambs(width)
    first, second = ex.first, ex.second
    return max(
        float(np.hypot(*(first - to_robot(j1, pose)))),
        float(np.hypot(*(second - to_robot(j2, pose)))),
    )


# --- line fitting -------------------------------------------------------------------------


def _distance_to_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> float:
    d = b - a
    t = float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * d))))


def test_walls_of_a_closed_room_are_fitted_accurately() -> None:
    world = closed_room()
    pose = (2.5, 3.2, 0.1)
    pts = points_of(world, pose, seed=1)
    lines = fit_lines(pts)
    # from inside, facing +x with a 229 degree view: the south, east and north walls
    assert len(lines) == 3
    walls = [to_robot(world[i, :2], pose) for i in range(4)] + [to_robot(world[0, :2], pose)]
    for line in lines:
        assert line.rms < 0.008  # uniform +-0.01 noise has a standard deviation of 0.0058
        # both ends on one true wall within 2 cm, and the direction within 0.3 degrees
        best = min(
            range(4),
            key=lambda k: (
                _distance_to_segment(line.start, walls[k], walls[k + 1])
                + _distance_to_segment(line.end, walls[k], walls[k + 1])
            ),
        )
        a, b = walls[best], walls[best + 1]
        assert _distance_to_segment(line.start, a, b) < 0.02
        assert _distance_to_segment(line.end, a, b) < 0.02
        true_dir = (b - a) / np.hypot(*(b - a))
        assert abs(float(line.direction @ true_dir)) > math.cos(math.radians(0.3))
        assert line.length == pytest.approx(float(np.hypot(*(line.end - line.start))))
        assert float(line.normal @ line.direction) == pytest.approx(0.0, abs=1e-12)
        assert float(line.start @ line.normal) > 0  # the normal points away from the robot


def test_lines_are_in_beam_order_and_do_not_overlap() -> None:
    pts = points_of(escape_room(0.8), (2.0, 2.0, 0.4), seed=2, dropout=0.01, spurious=5)
    lines = fit_lines(pts)
    for a, b in zip(lines, lines[1:], strict=False):
        assert a.first <= a.last < b.first <= b.last


def test_noise_free_corner_is_where_the_lines_cross() -> None:
    world = closed_room()
    pose = (3.0, 3.0, math.radians(45))  # facing the north-east corner (6, 6)
    lines = fit_lines(points_of(world, pose, seed=None))
    assert len(lines) == 4  # the south, east, north and west walls, in beam order
    assert all(ln.rms < 1e-4 for ln in lines)
    a, b = lines[1], lines[2]  # east (to the right) and north
    cross = np.linalg.solve(np.vstack([a.normal, b.normal]), [a.offset, b.offset])
    np.testing.assert_allclose(cross, to_robot((6.0, 6.0), pose), atol=1e-3)
    # the ends stop within one beam spacing (4.2 m / cos 45 deg * 0.004 rad) of it
    assert float(np.hypot(*(a.end - cross))) < 0.025
    assert float(np.hypot(*(b.start - cross))) < 0.025


def test_spurious_returns_and_dropouts_do_not_split_a_wall() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))  # one long wall 2 m ahead
    pose = (0.0, 0.0, 0.0)
    for seed in range(20):
        pts = points_of(world, pose, seed=seed, dropout=0.01, spurious=8)
        lines = fit_lines(pts)
        assert len(lines) == 1, seed
        assert lines[0].n >= 0.95 * len(pts) - 8


def test_isolated_returns_are_rejected_but_walls_kept() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    pts = points_of(world, (0.0, 0.0, 0.0), seed=3, spurious=10)
    keep = reject_isolated_returns(pts)
    close = pts.ranges < 0.9 * 2.0 / np.abs(np.cos(pts.angles))
    assert close.sum() == 10
    assert not keep[close].any()
    assert keep[~close].all()


def test_two_stray_beams_in_a_row_are_rejected() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    scan = laser_scan(world, (0.0, 0.0, 0.0), seed=4)
    scan.ranges[500] = 0.8
    scan.ranges[501] = 1.2
    pts = scan_to_points(scan)
    keep = reject_isolated_returns(pts)
    stray = np.isin(pts.index, [500, 501])
    assert not keep[stray].any()
    assert keep[~stray].all()
    assert len(fit_lines(pts)) == 1


def test_beams_missing_over_a_large_angle_split_the_wall() -> None:
    world = polyline((2.0, -6.0), (2.0, 6.0))
    pose = (0.0, 0.0, 0.0)
    # 12 invalid beams in a row: more than max_missing_angle (0.05 rad)
    assert len(fit_lines(points_of(world, pose, seed=5, blank=(500, 512)))) == 2
    # 8 in a row: bridged
    assert len(fit_lines(points_of(world, pose, seed=5, blank=(500, 508)))) == 1


def test_glimpses_shorter_than_min_points_are_not_lines() -> None:
    # a 3 cm wide post 1 m ahead covers ~7 beams, its face 5: not a wall line
    post = polyline((1.0, -0.015), (1.0, 0.015))
    wall = polyline((3.0, -6.0), (3.0, 6.0))
    pts = points_of(np.vstack([post, wall]), (0.0, 0.0, 0.0), seed=6)
    lines = fit_lines(pts)
    assert all(abs(float(ln.start[0]) - 1.0) > 0.1 for ln in lines)
    assert len(fit_lines(pts, LineParams(min_points=3, min_length=0.01))) > len(lines)


def test_empty_scan() -> None:
    pts = ScanPoints.empty(1000)
    assert fit_lines(pts) == ()
    assert detect_exits(pts) == ()
    assert furthest_point(pts) is None


# --- exits --------------------------------------------------------------------------------


@pytest.mark.parametrize("width", [0.5, 0.8, 1.5])
@pytest.mark.parametrize("incidence", [0, 30, 60, -30, -60])
@pytest.mark.parametrize("distance", [1.0, 2.0, 3.0])
def test_exit_found_with_jambs_within_3cm(width: float, incidence: float, distance: float) -> None:
    world = escape_room(width)
    errors = []
    for seed in range(4):
        pose = pose_facing((EXIT_X, EXIT_Y), distance, incidence, yaw_offset=0.3 * (seed - 1.5))
        pts = points_of(world, pose, seed=seed, dropout=0.01, spurious=5)
        exits = detect_exits(pts)
        assert len(exits) == 1, (seed, pose)
        ex = exits[0]
        errors.append(exit_error(ex, width, pose))
        assert ex.width == pytest.approx(width, abs=0.05)
        assert float(np.hypot(*ex.normal)) == pytest.approx(1.0)
        assert float(ex.normal @ ex.centre) > 0  # away from the robot
        # the normal is the wall's: out of the room (+x in the world)
        assert float(ex.normal @ to_robot((1.0, 0.0), (0.0, 0.0, pose[2]))) > math.cos(
            math.radians(2)
        )
        assert ex.incidence == pytest.approx(math.radians(abs(incidence)), abs=math.radians(3))
        # most beams through the gap see past the wall (the rest hit a corridor wall near a jamb)
        assert ex.far_beams + ex.invalid_beams > 0.75 * ex.gap_beams
    assert max(errors) < 0.035


def _in_view_with_wall(pose: Pose, width: float, wall: float = 0.3) -> bool:
    """Both jambs and ``wall`` m of wall beyond each inside the laser's view."""
    j1, j2 = jambs(width)
    probes = [j1, j2, (j1[0], j1[1] - wall), (j2[0], j2[1] + wall)]
    return all(abs(bearing(to_robot(p, pose))) < PICO_ANGLE_MAX - 0.02 for p in probes)


def test_exit_found_from_anywhere_in_the_room() -> None:
    """A grid over the room, three headings each: wherever the gap is in view at <= 60 deg."""
    width = 0.8
    world = escape_room(width)
    tested = 0
    for i, x in enumerate(np.arange(0.5, 5.6, 0.5)):
        for j, y in enumerate(np.arange(0.5, 5.6, 0.5)):
            to_gap = math.atan2(EXIT_Y - y, EXIT_X - x)
            if abs(to_gap) > math.radians(60):
                continue
            for k, offset in enumerate((-1.0, 0.0, 1.0)):
                pose = (float(x), float(y), to_gap + offset)
                if not _in_view_with_wall(pose, width):
                    continue
                seed = 100 * i + 10 * j + k
                pts = points_of(world, pose, seed=seed, dropout=0.01, spurious=5)
                exits = detect_exits(pts)
                assert len(exits) == 1, pose
                assert exits[0].width == pytest.approx(width, abs=0.06), pose
                if math.hypot(EXIT_X - x, EXIT_Y - y) <= 3.0:
                    assert exit_error(exits[0], width, pose) < 0.035, pose
                tested += 1
    assert tested > 150


def test_no_exit_in_a_closed_room() -> None:
    world = closed_room()
    for seed, pose in enumerate(
        [(3.0, 3.0, 0.0), (1.0, 1.0, 0.8), (5.0, 3.0, 0.0), (5.5, 0.5, 2.0), (0.5, 5.5, -0.8)]
    ):
        pts = points_of(world, pose, seed=seed, dropout=0.01, spurious=5)
        for direction in ScanDirection:
            assert detect_exits(pts, direction=direction) == (), pose


@pytest.mark.parametrize(("width", "found"), [(0.4, False), (0.5, True), (1.5, True), (1.7, False)])
def test_width_limits(width: float, found: bool) -> None:
    world = escape_room(width)
    for seed, incidence in enumerate([0, 30, -45]):
        pose = pose_facing((EXIT_X, EXIT_Y), 2.0, incidence)
        exits = detect_exits(points_of(world, pose, seed=seed, dropout=0.01))
        assert (len(exits) == 1) is found, (width, incidence)


def test_width_limits_are_parameters() -> None:
    world = escape_room(0.4)
    pts = points_of(world, pose_facing((EXIT_X, EXIT_Y), 2.0, 0), seed=1)
    assert detect_exits(pts) == ()
    assert len(detect_exits(pts, ExitParams(min_width=0.3))) == 1


@pytest.mark.parametrize(
    ("tilt_right", "tilt_left"), [(3.0, 3.0), (-4.0, -4.0), (2.0, -2.0), (-3.0, 1.0)]
)
def test_exit_in_a_crooked_wall(tilt_right: float, tilt_left: float) -> None:
    width = 0.8
    world = escape_room(
        width, tilt_right=math.radians(tilt_right), tilt_left=math.radians(tilt_left)
    )
    for seed, incidence in enumerate([0, 40, -40]):
        pose = pose_facing((EXIT_X, EXIT_Y), 2.0, incidence)
        exits = detect_exits(points_of(world, pose, seed=seed, dropout=0.01, spurious=5))
        assert len(exits) == 1, incidence
        assert exit_error(exits[0], width, pose) < 0.035
        assert exits[0].angle_difference == pytest.approx(
            math.radians(abs(tilt_right - tilt_left)), abs=math.radians(1)
        )


def test_occluding_corner_is_not_an_exit() -> None:
    # a partition from the north wall hides 0.5-1.5 m of it: the two visible pieces of the
    # north wall are collinear and the right distance apart, but the partition is in front
    world = np.vstack([closed_room(), polyline((3.0, 6.0), (3.0, 4.0))])
    for seed, pose in enumerate([(1.0, 1.0, 1.2), (1.5, 2.0, 1.4), (1.0, 3.0, 1.0)]):
        pts = points_of(world, pose, seed=seed, dropout=0.01)
        for direction in ScanDirection:
            assert detect_exits(pts, direction=direction) == (), pose


def test_box_in_front_of_a_wall_is_not_an_exit() -> None:
    box = polyline((4.0, 2.6), (4.0, 3.4), (4.4, 3.4), (4.4, 2.6), (4.0, 2.6))
    world = np.vstack([closed_room(), box])
    for seed, pose in enumerate([(2.0, 3.0, 0.0), (2.0, 2.0, 0.3), (1.0, 4.0, -0.5)]):
        pts = points_of(world, pose, seed=seed)
        assert detect_exits(pts) == (), pose


def test_exit_half_out_of_view_is_not_reported() -> None:
    width = 0.8
    world = escape_room(width)
    j1, j2 = jambs(width)
    # the robot at (4, 3) turned left so that the north jamb lies beyond the view's right
    # edge (-2 rad), the south jamb inside it
    for yaw in (math.radians(150), math.radians(160)):
        pose = (4.0, 3.0, yaw)
        b1, b2 = bearing(to_robot(j1, pose)), bearing(to_robot(j2, pose))
        assert max(b1, b2) > -2.0 > min(b1, b2) or abs(b1) > 2.0 or abs(b2) > 2.0
        assert detect_exits(points_of(world, pose, seed=1)) == ()


def test_wall_interrupted_by_dropouts_is_not_an_exit() -> None:
    world = closed_room()
    pose = (3.0, 3.0, 0.0)
    # 5% dropouts and a burst of 25 invalid beams in a row on the east wall, 3 m away (a 0.3 m
    # hole in the data). A hole as wide as a door cannot be told from an opening with nothing
    # behind it in one scan; averaging over scans (pico_bt.perception.averaging) rejects it.
    for seed in range(5):
        pts = points_of(world, pose, seed=seed, dropout=0.05, spurious=5, blank=(480, 505))
        for direction in ScanDirection:
            assert detect_exits(pts, direction=direction) == ()


def test_open_gap_with_no_returns_is_an_exit() -> None:
    # a gap in a single wall with nothing behind it (the beams through it see nothing)
    world = np.vstack([polyline((2.0, -6.0), (2.0, -0.4)), polyline((2.0, 0.4), (2.0, 6.0))])
    pts = points_of(world, (0.0, 0.0, 0.0), seed=7)
    (ex,) = detect_exits(pts)
    assert ex.width == pytest.approx(0.8, abs=0.03)
    assert ex.far_beams == 0 and ex.invalid_beams == ex.gap_beams


def test_both_directions_find_the_same_exit() -> None:
    width = 1.0
    world = escape_room(width)
    pose = pose_facing((EXIT_X, EXIT_Y), 2.5, 35)
    pts = points_of(world, pose, seed=3, dropout=0.01, spurious=5)
    lines = segment_scan(pts)
    (r2l,) = detect_exits(pts, lines=lines, direction=ScanDirection.RIGHT_TO_LEFT)
    (l2r,) = detect_exits(pts, lines=lines, direction=ScanDirection.LEFT_TO_RIGHT)
    # search order: right-to-left leaves the right wall first, left-to-right the left wall
    np.testing.assert_allclose(r2l.first, l2r.second, atol=0.02)
    np.testing.assert_allclose(r2l.second, l2r.first, atol=0.02)
    assert r2l.lines == l2r.lines[::-1]
    assert float(r2l.normal @ l2r.normal) > math.cos(math.radians(1))
    # the lines may be given as a plain tuple too
    (again,) = detect_exits(pts, lines=lines.lines)
    np.testing.assert_allclose(again.centre, r2l.centre)


def stub_room(stub: float, mirror: bool = False) -> tuple[FloatArray, FloatArray]:
    """A 3 x 3 m room with a door in its north wall (y = 3) from x = 2 to ``3 - stub``: a wall
    stub ``stub`` m long (too short for a wall line) lies between the east jamb and the
    room's north-east corner. A second room lies behind the door. ``mirror``: x -> 3 - x.
    Returns the walls and the jambs (west, east before mirroring)."""
    world = np.vstack(
        [
            polyline((2.0, 3.0), (0.0, 3.0), (0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (3.0 - stub, 3.0)),
            polyline((0.0, 3.0), (0.0, 5.0), (3.6, 5.0), (3.6, 3.0), (3.0, 3.0)),
        ]
    )
    door = np.array([[2.0, 3.0], [3.0 - stub, 3.0]])
    if mirror:
        world[:, [0, 2]] = 3.0 - world[:, [0, 2]]
        door[:, 0] = 3.0 - door[:, 0]
    return world, door


@pytest.mark.parametrize("stub", [0.05, 0.08])
@pytest.mark.parametrize("mirror", [False, True])
def test_jamb_beside_a_short_wall_stub(stub: float, mirror: bool) -> None:
    """The second door point is where the points rejoin the extrapolated wall line: where a
    stub too short to be a wall line begins, not where the next wall line (the room's east
    wall, past the stub) crosses the extrapolation (``stub`` m farther)."""
    world, door = stub_room(stub, mirror)
    stub_mid = door[1] + (0.5 * stub if not mirror else -0.5 * stub, 0.0)
    # the search that leaves the north wall's long piece toward the stub
    direction = ScanDirection.RIGHT_TO_LEFT if mirror else ScanDirection.LEFT_TO_RIGHT
    for k, (x, y, yaw) in enumerate(
        [(1.0, 1.0, 1.0), (1.5, 1.5, 1.2), (2.0, 1.0, 1.6), (0.8, 1.8, 0.6)]
    ):
        pose = (3.0 - x, y, math.pi - yaw) if mirror else (x, y, yaw)
        first, second = to_robot(door[0], pose), to_robot(door[1], pose)
        mid = to_robot(stub_mid, pose)
        for seed in range(3):
            pts = points_of(world, pose, seed=10 * k + seed, dropout=0.01, spurious=5)
            lines = segment_scan(pts)
            # the stub is no wall line of its own
            assert all(
                max(float(np.hypot(*(ln.start - mid))), float(np.hypot(*(ln.end - mid)))) > 0.1
                for ln in lines.lines
            )
            (ex,) = detect_exits(pts, lines=lines, direction=direction)
            assert float(np.hypot(*(ex.first - first))) < 0.03, (pose, seed)
            assert float(np.hypot(*(ex.second - second))) < 0.03, (pose, seed)
            assert ex.width == pytest.approx(1.0 - stub, abs=0.04)


def test_emc_escape_room_map(shared_data: Path) -> None:
    """The EMC 2019 escape rooms (heightmaps, thick walls) from the start, turning around.

    ER_large's corridor is flush with the room's west wall (which runs on as the corridor's
    side wall): only the search that follows the bottom wall toward the west wall finds it.
    """
    from PIL import Image

    from pico_bt.worlds.maps import EMC_RESOLUTION, FREE_PIXEL, heightmap_segments

    widths = {"ER_small.png": 0.525, "ER_normal.png": 0.625, "ER_large.png": 1.45}
    for name, width in widths.items():
        with Image.open(shared_data / "emc" / name) as im:
            wall = np.asarray(im.convert("L")) < FREE_PIXEL
        world = heightmap_segments(wall, EMC_RESOLUTION)
        seen = 0
        for seed, yaw in enumerate(np.linspace(-math.pi, math.pi, 12, endpoint=False)):
            pts = points_of(world, (0.0, 0.0, float(yaw)), seed=seed, dropout=0.01)
            lines = segment_scan(pts)
            exits = [e for d in ScanDirection for e in detect_exits(pts, lines=lines, direction=d)]
            if exits:
                seen += 1
            for ex in exits:
                assert ex.width == pytest.approx(width, abs=0.05), (name, yaw)
                assert float(np.hypot(*(ex.centre - exits[0].centre))) < 0.05, (name, yaw)
        assert seen >= 3, name


# --- furthest and closest points ----------------------------------------------------------


def _ranges_scan(ranges: FloatArray) -> ScanPoints:
    return scan_to_points(
        LaserData(
            PICO_RANGE_MIN, PICO_RANGE_MAX, PICO_ANGLE_MIN, PICO_ANGLE_MAX, INCREMENT, ranges, 0.0
        )
    )


def test_furthest_point_needs_five_consistent_beams() -> None:
    r = np.full(PICO_BEAMS, 2.0)
    r[300] = 9.0  # a single far beam: not a furthest point
    r[600:604] = 8.0  # four consistent beams: not enough
    r[700:705] = 6.0  # five: the furthest point
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None
    assert fp.distance == pytest.approx(6.0)
    assert fp.bearing == pytest.approx(BEAM_ANGLES[702])
    np.testing.assert_allclose(fp.xy, 6.0 * np.array([math.cos(fp.bearing), math.sin(fp.bearing)]))
    r[604] = 8.0  # now five at 8 m
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.distance == pytest.approx(8.0)


def test_furthest_point_consistency_tolerance() -> None:
    r = np.full(PICO_BEAMS, 2.0)
    r[500:505] = [7.0, 7.05, 7.09, 7.02, 7.0]  # within 0.1 m
    r[800:805] = [9.0, 9.2, 9.0, 9.1, 9.0]  # spread 0.2 m: inconsistent
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.window_min == pytest.approx(7.0)
    fp = furthest_point(_ranges_scan(r), FurthestPointParams(range_tolerance=0.25))
    assert fp is not None and fp.window_min == pytest.approx(9.0)


def test_furthest_point_needs_consecutive_valid_beams() -> None:
    r = np.zeros(PICO_BEAMS)
    r[100:104] = 3.0
    r[105:109] = 3.0  # an invalid beam at 104 breaks the run: 4 + 4 beams
    assert furthest_point(_ranges_scan(r)) is None
    r[104] = 3.0
    fp = furthest_point(_ranges_scan(r))
    assert fp is not None and fp.distance == pytest.approx(3.0)


def test_furthest_point_in_a_room_is_a_far_corner_or_the_exit() -> None:
    world = escape_room(0.8)
    pose = (1.0, 3.0, 0.0)
    fp = furthest_point(points_of(world, pose, seed=1, dropout=0.01, spurious=5))
    assert fp is not None
    assert fp.distance > 5.0


def test_closest_point_is_the_scan_modules() -> None:
    assert closest_point is scan_closest_point
    pts = points_of(closed_room(), (1.0, 3.0, math.pi), seed=1, spurious=5)
    cp = closest_point(pts)
    assert cp is not None and cp.distance == pytest.approx(1.0, abs=0.02)
    assert cp.bearing == pytest.approx(0.0, abs=0.05)
