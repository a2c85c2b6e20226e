"""Corners and doors of one scan in a synthetic hospital (rooms with doors off a hallway)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.averaging import AveragedDoor
from pico_bt.perception.exits import Exit, ScanDirection
from pico_bt.perception.features import (
    CornerKind,
    Door,
    FeatureParams,
    ScanFeatures,
    average_exits,
    detect_corners,
    extract_features,
    to_frame,
)
from pico_bt.perception.lines import segment_scan
from tests.pico_bt.perception.scenes import (
    Pose,
    escape_room,
    points_of,
    polyline,
    to_robot,
)

# --- a hospital: hallway x 0..11, y -0.7..0.7; rooms A, B north, C, D south, E behind D -----

HALLWAY_DOORS = {"A": ((2.5, 0.7), (3.3, 0.7)), "B": ((5.5, 0.7), (6.4, 0.7))}
DOOR_C = ((4.6, -0.7), (5.4, -0.7))
DOOR_D = ((8.6, -0.7), (9.4, -0.7))
DOOR_DE = ((7.0, -3.7), (7.8, -3.7))
ROOM_A_CORNERS = [(1.5, 0.7), (4.5, 0.7), (4.5, 3.7), (1.5, 3.7)]
ROOM_D_CORNERS = [(6.0, -0.7), (10.0, -0.7), (10.0, -3.7), (6.0, -3.7)]


def hospital() -> FloatArray:
    return np.vstack(
        [
            polyline((0.0, -0.7), (0.0, 0.7)),
            polyline((11.0, -0.7), (11.0, 0.7)),
            polyline((0.0, 0.7), (2.5, 0.7)),
            polyline((3.3, 0.7), (5.5, 0.7)),
            polyline((6.4, 0.7), (11.0, 0.7)),
            polyline((0.0, -0.7), (4.6, -0.7)),
            polyline((5.4, -0.7), (8.6, -0.7)),
            polyline((9.4, -0.7), (11.0, -0.7)),
            polyline((1.5, 0.7), (1.5, 3.7), (4.5, 3.7), (4.5, 0.7)),
            polyline((4.5, 3.7), (8.0, 3.7), (8.0, 0.7)),
            polyline((2.0, -0.7), (2.0, -3.7), (6.0, -3.7), (6.0, -0.7)),
            polyline((6.0, -3.7), (7.0, -3.7)),
            polyline((7.8, -3.7), (10.0, -3.7), (10.0, -0.7)),
            polyline((6.0, -3.7), (6.0, -6.2), (10.0, -6.2), (10.0, -3.7)),
        ]
    )


Jambs = tuple[tuple[float, float], tuple[float, float]]


def world_features(world: FloatArray, pose: Pose, **kw: Any) -> ScanFeatures:
    pts = points_of(world, pose, **kw)
    return to_frame(extract_features(pts), pose)


def nearest(p: tuple[float, float], candidates: list[FloatArray]) -> float:
    return min(float(np.hypot(*(c - np.asarray(p)))) for c in candidates)


def door_error(door: Door | AveragedDoor, jambs: Jambs) -> float:
    """The larger jamb error of ``door`` against the true ``jambs``, in the better order, m."""
    a, b = np.asarray(jambs[0]), np.asarray(jambs[1])
    same = max(np.hypot(*(door.first - a)), np.hypot(*(door.second - b)))
    swapped = max(np.hypot(*(door.first - b)), np.hypot(*(door.second - a)))
    return float(min(same, swapped))


# --- corners ------------------------------------------------------------------------------


def test_room_corners_from_inside_are_concave_and_accurate() -> None:
    world = hospital()
    pose = (3.0, 2.2, math.radians(135))  # in room A, facing its north-west corner
    f = world_features(world, pose, seed=1, dropout=0.01, spurious=5)
    # the view (+-2 rad) holds three of its corners (not the south-east one)
    assert len(f.corners) == 3
    for c in f.corners:
        assert c.kind is CornerKind.CONCAVE
        assert c.angle == pytest.approx(math.pi / 2, abs=math.radians(1))
        assert nearest(tuple(c.xy), [np.asarray(p) for p in ROOM_A_CORNERS]) < 0.02
        assert max(c.residuals) < 0.01
        assert max(c.gaps) < 0.05
        i, j = c.lines
        assert j == i + 1 and f.lines[i].cluster == f.lines[j].cluster


def test_corners_of_a_pillar_facing_the_robot_are_convex() -> None:
    room = polyline((0, 0), (6, 0), (6, 6), (0, 6), (0, 0))
    pillar = polyline((3.0, 2.7), (3.6, 2.7), (3.6, 3.3), (3.0, 3.3), (3.0, 2.7))
    pose = (1.0, 1.0, math.radians(30))  # sees the pillar's south and west faces
    f = world_features(np.vstack([room, pillar]), pose, seed=2)
    convex = [c for c in f.corners if c.kind is CornerKind.CONVEX]
    assert len(convex) == 1
    np.testing.assert_allclose(convex[0].xy, (3.0, 2.7), atol=0.02)


def test_jamb_of_an_exit_corridor_is_a_convex_corner() -> None:
    width = 0.8
    world = escape_room(width)
    # from below the gap the beams through it see the corridor's north wall, which meets the
    # room's wall at the north jamb: the wall turns away from the robot there
    pose = (4.5, 1.5, math.radians(50))
    f = world_features(world, pose, seed=3)
    convex = [c for c in f.corners if c.kind is CornerKind.CONVEX]
    assert len(convex) == 1
    np.testing.assert_allclose(convex[0].xy, (6.0, 3.0 + width / 2), atol=0.02)


CORNER = (3.0, 1.0)


def _bent_wall(turn_deg: float) -> FloatArray:
    """A wall 3 m ahead turning toward the robot (at the origin) by ``turn_deg`` at CORNER."""
    a = math.radians(90 + turn_deg)
    far = (CORNER[0] + 2.5 * math.cos(a), CORNER[1] + 2.5 * math.sin(a))
    return np.vstack([polyline((3.0, -2.0), CORNER), polyline(CORNER, far)])


@pytest.mark.parametrize(("turn", "corner"), [(40.0, False), (50.0, True), (90.0, True)])
def test_corner_angle_threshold(turn: float, corner: bool) -> None:
    pose = (0.0, 0.0, 0.0)
    f = world_features(_bent_wall(turn), pose, seed=4)
    assert (len(f.corners) == 1) is corner
    if corner:
        assert f.corners[0].kind is CornerKind.CONCAVE
        np.testing.assert_allclose(f.corners[0].xy, CORNER, atol=0.02)
        assert f.corners[0].angle == pytest.approx(math.radians(turn), abs=math.radians(1))


def test_corner_hidden_by_an_occluder_is_not_a_corner() -> None:
    # a post in front of the corner hides it: the walls' visible ends are far from the crossing
    post = polyline((1.5, 0.2), (1.5, 0.8))
    pose = (0.0, 0.0, 0.0)
    f = world_features(np.vstack([_bent_wall(90.0), post]), pose, seed=5)
    assert all(float(np.hypot(*(c.xy - CORNER))) > 0.1 for c in f.corners)
    # with the post gone it is found
    f = world_features(_bent_wall(90.0), pose, seed=5)
    assert len(f.corners) == 1


def test_corner_gap_threshold() -> None:
    pts = points_of(_bent_wall(90.0), (0.0, 0.0, 0.0), seed=6)
    lines = segment_scan(pts).lines
    assert len(detect_corners(lines)) == 1
    # ends nearer the crossing than a beam spacing are required: refused
    assert detect_corners(lines, FeatureParams(max_corner_gap=0.001)) == ()


# --- doors --------------------------------------------------------------------------------


def test_door_of_a_room_from_inside_found_both_ways_and_averaged() -> None:
    world = hospital()
    pose = (3.0, 2.5, -math.pi / 2)  # in room A facing its door
    f = world_features(world, pose, seed=7, dropout=0.01, spurious=5)
    assert len(f.doors) == 1
    (door,) = f.doors
    assert set(door.directions) == set(ScanDirection)
    assert len(door.sightings) == 2
    assert door_error(door, HALLWAY_DOORS["A"]) < 0.03
    assert door.width == pytest.approx(0.8, abs=0.03)
    np.testing.assert_allclose(door.normal, (0.0, -1.0), atol=0.02)  # out toward the hallway
    assert door.disagreement < 0.03
    assert all(i < len(f.lines) for i in door.lines)


@pytest.mark.parametrize(
    ("pose", "jambs"),
    [
        ((3.6, 0.0, math.radians(120)), HALLWAY_DOORS["A"]),  # from the hallway, 30 deg off
        ((5.0, 0.2, math.radians(60)), HALLWAY_DOORS["B"]),
        ((5.6, 0.0, math.radians(-100)), DOOR_C),
        ((8.0, -2.0, math.radians(-80)), DOOR_DE),  # the nested room E, from inside D
        ((8.0, -2.0, math.radians(60)), DOOR_D),  # D's door back to the hallway
    ],
)
def test_doors_of_the_hospital(pose: Pose, jambs: Jambs) -> None:
    f = world_features(hospital(), pose, seed=8, dropout=0.01, spurious=5)
    errors = [door_error(d, jambs) for d in f.doors]
    assert errors and min(errors) < 0.03, errors
    # nothing else taken for a door: every door found is one of the real ones
    real = [HALLWAY_DOORS["A"], HALLWAY_DOORS["B"], DOOR_C, DOOR_D, DOOR_DE]
    for d in f.doors:
        assert min(door_error(d, r) for r in real) < 0.05


def test_room_corners_of_d_seen_from_inside() -> None:
    pose = (8.0, -2.0, math.radians(-60))
    f = world_features(hospital(), pose, seed=9, dropout=0.01, spurious=5)
    concave = [c.xy for c in f.corners if c.kind is CornerKind.CONCAVE]
    seen = [p for p in ROOM_D_CORNERS if nearest(p, concave) < 0.02]
    assert len(seen) >= 2
    # corners of room E through the door may be seen as well; none is off the real ones
    real = ROOM_D_CORNERS + [(6.0, -6.2), (10.0, -6.2)]
    for c in f.corners:
        assert (
            nearest(tuple(c.xy), [np.asarray(p) for p in real]) < 0.03
            or c.kind is CornerKind.CONVEX
        )


@pytest.mark.parametrize(("width", "door"), [(0.4, False), (0.5, True), (1.5, True), (1.7, False)])
def test_door_width_limits(width: float, door: bool) -> None:
    world = escape_room(width)
    pose = (4.0, 2.5, 0.2)
    f = world_features(world, pose, seed=10, dropout=0.01)
    assert (len(f.doors) == 1) is door


def test_flush_corridor_is_found_in_one_direction_and_kept() -> None:
    # the room is x 0..4, y 0..4; its east wall stops 1 m short of the north wall, which runs
    # on east as the side wall of a 1 m corridor (y 3..4): the exit is flush with it
    room = polyline((4.0, 3.0), (4.0, 0.0), (0.0, 0.0), (0.0, 4.0), (8.0, 4.0))
    corridor = polyline((4.0, 3.0), (8.0, 3.0))
    pose = (1.5, 1.5, math.radians(30))
    f = world_features(np.vstack([room, corridor]), pose, seed=11)
    assert len(f.doors) == 1
    (door,) = f.doors
    assert len(door.directions) == 1
    assert door_error(door, ((4.0, 3.0), (4.0, 4.0))) < 0.03


@pytest.mark.parametrize(
    ("pose", "seed"),
    [((5.277, -0.121, 0.254), 840), ((4.979, -0.301, 0.411), 948), ((5.84, -0.352, 0.994), 984)],
)
def test_a_glimpse_through_a_door_is_not_extrapolated(pose: Pose, seed: int) -> None:
    """Looking down the hallway, a few beams through room D's door see its east wall: a
    line 0.25 m long whose extrapolation across the hallway is off by ~0.1 m. Regression:
    it was taken for a 1.45 m door across the hallway."""
    f = world_features(hospital(), pose, seed=seed, dropout=0.01, spurious=5)
    real = [HALLWAY_DOORS["A"], HALLWAY_DOORS["B"], DOOR_C, DOOR_D, DOOR_DE]
    for d in f.doors:
        assert min(door_error(d, r) for r in real) < 0.05


def test_dropouts_and_stray_returns_do_not_change_the_features() -> None:
    world = hospital()
    pose = (3.0, 2.5, -math.pi / 2)
    clean = world_features(world, pose, seed=12)
    for seed in range(13, 18):
        noisy = world_features(world, pose, seed=seed, dropout=0.01, spurious=8)
        assert len(noisy.corners) == len(clean.corners)
        assert len(noisy.doors) == len(clean.doors)
        for ca, cb in zip(noisy.corners, clean.corners, strict=True):
            assert float(np.hypot(*(ca.xy - cb.xy))) < 0.02
        for da, db in zip(noisy.doors, clean.doors, strict=True):
            assert float(np.hypot(*(da.centre - db.centre))) < 0.02


def _exit(
    direction: ScanDirection,
    first: tuple[float, float],
    second: tuple[float, float],
    normal: tuple[float, float],
) -> Exit:
    f, s = np.asarray(first, float), np.asarray(second, float)
    return Exit(
        first=f,
        second=s,
        centre=0.5 * (f + s),
        width=float(np.hypot(*(s - f))),
        normal=np.asarray(normal, float),
        incidence=0.0,
        direction=direction,
        lines=(0, 1),
        rejoin_residual=0.0,
        angle_difference=0.0,
        gap_beams=10,
        far_beams=10,
        invalid_beams=0,
    )


def test_average_exits_aligns_the_two_searches() -> None:
    r2l = _exit(ScanDirection.RIGHT_TO_LEFT, (2.0, -0.40), (2.0, 0.40), (1.0, 0.0))
    # left to right meets the left jamb first
    l2r = _exit(ScanDirection.LEFT_TO_RIGHT, (2.02, 0.42), (2.0, -0.38), (0.995, 0.0998))
    door = average_exits((r2l, l2r))
    np.testing.assert_allclose(door.first, (2.0, -0.39))
    np.testing.assert_allclose(door.second, (2.01, 0.41))
    assert float(np.hypot(*door.normal)) == pytest.approx(1.0)
    assert 0.0 < math.atan2(door.normal[1], door.normal[0]) < 0.1
    assert door.disagreement == pytest.approx(math.hypot(0.02, 0.02))
    assert door.directions == (ScanDirection.RIGHT_TO_LEFT, ScanDirection.LEFT_TO_RIGHT)
    assert door.lines == (0, 1)


def test_to_frame_moves_features_to_world_coordinates() -> None:
    pose = (3.0, 2.5, -math.pi / 2)
    pts = points_of(hospital(), pose, seed=19)
    local = extract_features(pts)
    world = to_frame(local, pose)
    for da, db in zip(local.doors, world.doors, strict=True):
        np.testing.assert_allclose(to_robot(db.centre, pose), da.centre, atol=1e-9)
        np.testing.assert_allclose(db.normal, (da.normal[1], -da.normal[0]), atol=1e-9)
    for ca, cb in zip(local.corners, world.corners, strict=True):
        np.testing.assert_allclose(to_robot(cb.xy, pose), ca.xy, atol=1e-9)
    assert world.lines is local.lines


def test_empty_scan_has_no_features() -> None:
    f = extract_features(ScanPoints.empty(1000))
    assert f.corners == () and f.doors == () and f.lines == ()
