"""Exits on synthetic scans (``pico_bt.perception.exits``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pico_bt.core.io import (
    PICO_ANGLE_MAX,
    FloatArray,
)
from pico_bt.perception.exits import ExitParams, ScanDirection, detect_exits
from pico_bt.perception.lines import segment_scan
from tests.pico_bt.perception.scenes import (
    EXIT_X,
    EXIT_Y,
    Pose,
    bearing,
    closed_room,
    escape_room,
    exit_error,
    jambs,
    points_of,
    polyline,
    pose_facing,
    to_robot,
)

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


# --- a small block standing before the exit ---------------------------------------------------


def _block(cx: float, cy: float, half: float) -> np.ndarray:
    return polyline((cx - half, cy - half), (cx + half, cy - half), (cx + half, cy + half),
                    (cx - half, cy + half), (cx - half, cy - half))  # fmt: skip


@pytest.mark.parametrize("seed", range(3))
def test_a_small_block_before_the_exit_vetoes_it_unless_allowed(seed: int) -> None:
    """A 0.1 m block 0.6 m in front of a 0.8 m exit hides part of it from 3 m away: with
    ``max_occluder`` it is taken for what it is, a block standing free, and the exit is
    found; by default (0) any occluder vetoes the gap, as before."""
    world = np.vstack([escape_room(0.8), _block(EXIT_X - 0.6, EXIT_Y + 0.05, 0.05)])
    pose = (EXIT_X - 3.0, EXIT_Y, 0.0)
    pts = points_of(world, pose, seed=seed)
    assert detect_exits(pts) == ()
    found = detect_exits(pts, ExitParams(max_occluder=0.25))
    assert len(found) == 1
    assert exit_error(found[0], 0.8, pose) < 0.03


def test_a_large_occluder_still_vetoes_the_gap() -> None:
    """A partition 0.6 m long standing before the gap is more than a small block."""
    world = np.vstack(
        [escape_room(0.8), polyline((EXIT_X - 0.6, EXIT_Y - 0.3), (EXIT_X - 0.6, EXIT_Y + 0.3))]
    )
    pts = points_of(world, (EXIT_X - 3.0, EXIT_Y + 0.2, 0.0), seed=1)
    assert detect_exits(pts, ExitParams(max_occluder=0.25)) == ()
