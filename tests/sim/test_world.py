"""pico_bt.sim.world and sim.obstacles: contacts, stalls, clearance, the parking wall."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.missions.hospital.scoring import PARKING_FACE_M
from pico_bt.sim.obstacles import PARKING_TOLERANCE_M, Obstacles, split_along_parking_wall
from pico_bt.sim.world import SimWorld
from pico_bt.worlds.maps import Annotations, MapObject
from tests.sim.worlds import box_map

PENETRATION_LIMIT = 0.005  # m


def test_driving_into_a_wall_stops_without_sinking_in():
    w = SimWorld(box_map(start=(1.0, 1.5, math.pi)), 0.01)
    for _ in range(300):  # 3 s at 0.5 m/s, forward into the x = 0 wall
        w.step(0.5, 0.0, 0.0)
    traj = w.truth.trajectory
    assert traj[-1, 0] == pytest.approx(3.0)
    x = traj[:, 1]
    assert x.min() > ROBOT_RADIUS - PENETRATION_LIMIT
    assert abs(x[-1] - x[-50]) < 1e-3  # stalled for the last 0.5 s
    assert traj[-1, 2] == pytest.approx(1.5, abs=1e-6)  # pushed straight, no sliding
    assert w.truth.min_clearance > -PENETRATION_LIMIT
    assert w.truth.min_clearance < 0.001
    assert w.truth.collisions == 1
    (c,) = w.truth.contacts
    assert c.label == "wall" and not c.parking
    assert c.segment is not None and c.segment[0] == c.segment[2] == 0.0
    assert (c.x, c.y) == pytest.approx((0.0, 1.5), abs=0.01)
    assert c.time == pytest.approx(1.6 + 0.02, abs=0.02)  # 0.8 m at 0.5 m/s, plus the 0.04 s ramp
    assert w.load.x > 0.99  # the drive pushes at its force limit
    assert w.truth.distance == pytest.approx(0.8, abs=0.01)


def test_free_driving_follows_the_command_in_the_robot_frame():
    w = SimWorld(box_map(start=(1.0, 1.0, math.pi / 2)), 0.01)
    for _ in range(100):
        w.step(0.2, -0.1, 0.0)  # forward is +y in the world, right is +x
    x, y, yaw = w.pose
    assert (x, y) == pytest.approx((1.0 + 0.1, 1.0 + 0.2), abs=0.005)
    assert yaw == pytest.approx(math.pi / 2)
    assert w.truth.collisions == 0
    assert abs(w.load.x) < 0.05 and abs(w.load.y) < 0.05


def test_turning_on_the_spot_and_the_robot_frame_rotates_with_it():
    w = SimWorld(box_map(start=(2.0, 1.5, 0.0)), 0.01)
    for _ in range(100):
        w.step(0.0, 0.0, 1.0)
    assert w.pose[2] == pytest.approx(1.0, abs=0.02)
    for _ in range(100):
        w.step(0.3, 0.0, 0.0)
    x, y, _ = w.pose
    assert (x - 2.0, y - 1.5) == pytest.approx((0.3 * math.cos(1.0), 0.3 * math.sin(1.0)), abs=0.01)


def test_hidden_object_is_added_only_when_revealed():
    box = MapObject(
        name="box",
        polygon=[(2.5, 1.2), (3.1, 1.2), (3.1, 1.8), (2.5, 1.8)],
        appears="after_parking",
    )
    w = SimWorld(box_map(start=(1.0, 1.5, 0.0), objects=(box,)), 0.01)
    assert len(w.obstacles.laser_segments()) == 4
    assert w.reveal_hidden_objects() is True
    assert len(w.obstacles.laser_segments()) == 8
    assert w.reveal_hidden_objects() is False
    for _ in range(400):
        w.step(0.5, 0.0, 0.0)
    assert w.pose[0] == pytest.approx(2.5 - ROBOT_RADIUS, abs=PENETRATION_LIMIT)
    assert [c.label for c in w.truth.contacts] == ["object:box"]


def test_circle_object_blocks_the_robot():
    post = MapObject(name="post", circle={"center": (2.0, 1.5), "radius": 0.2})
    w = SimWorld(box_map(start=(1.0, 1.5, 0.0), objects=(post,)), 0.01)
    for _ in range(300):
        w.step(0.5, 0.0, 0.0)
    assert w.pose[0] == pytest.approx(2.0 - 0.4, abs=PENETRATION_LIMIT)
    assert w.truth.contacts[0].label == "object:post"
    assert w.truth.contacts[0].segment is None


def test_parking_wall_is_split_out_of_a_longer_wall():
    walls = np.array([[0.0, 0.0, 0.0, 3.0], [0.0, 3.0, 4.0, 3.0]])
    segs, parking = split_along_parking_wall(walls, ((0.02, 1.0), (0.02, 2.0)))
    assert parking.tolist() == [False, True, False, False]
    np.testing.assert_allclose(segs[1], [0.0, 0.95, 0.0, 2.05])  # PARKING_END_M past its ends
    np.testing.assert_allclose(segs[0], [0.0, 0.0, 0.0, 0.95])
    # a perpendicular wall touching the parking wall's end is not part of it
    segs, parking = split_along_parking_wall(walls, ((0.0, 2.0), (0.0, 3.0)))
    assert parking.tolist() == [False, True, False]


def test_touching_the_parking_wall_is_kept_apart_from_collisions():
    ann = Annotations(parking_wall=((0.0, 0.0), (0.0, 3.0)))
    w = SimWorld(box_map(start=(1.0, 1.5, 0.0), annotations=ann), 0.01)
    for _ in range(300):  # backwards into the x = 0 wall, as parking does
        w.step(-0.3, 0.0, 0.0)
    assert w.truth.collisions == 0
    assert len(w.truth.parking_contacts) == 1
    assert w.truth.parking_contacts[0].label == "parking_wall"
    assert w.truth.min_parking_clearance < 0.001
    assert w.truth.min_clearance == pytest.approx(1.5 - ROBOT_RADIUS, abs=1e-6)  # the y walls
    assert w.truth.clearance_now == pytest.approx(1.3, abs=1e-6)


def test_wall_beyond_the_parking_wall_still_counts_for_clearance():
    ann = Annotations(parking_wall=((0.0, 0.5), (0.0, 2.5)))  # the middle of the x = 0 wall
    w = SimWorld(box_map(start=(1.0, 1.5, 0.0), annotations=ann), 0.01)
    for _ in range(300):
        w.step(-0.3, 0.0, 0.0)
    assert w.truth.collisions == 0 and len(w.truth.parking_contacts) == 1
    x, y, _ = w.pose
    # nearest non-parking wall: the x = 0 wall's piece ending 0.05 m beyond the annotation
    want = math.hypot(x, y - 0.45) - ROBOT_RADIUS
    assert w.truth.clearance_now == pytest.approx(want, abs=1e-6)


def test_clearance_counts_circles_and_is_negative_inside():
    post = MapObject(name="post", circle={"center": (2.0, 1.5), "radius": 0.3})
    obs = Obstacles(box_map(objects=(post,)))
    other, parking = obs.clearances(np.array([[1.0, 1.5], [2.0, 1.5]]))
    np.testing.assert_allclose(other, [0.5, -0.5])
    assert np.isposinf(parking).all()


def test_a_raster_parking_wall_drawn_thick_with_bumps_is_the_parking_wall():
    # the outline of a wall drawn 4 px thick at 0.025 m/px about x = 0 (face at x = 0.05),
    # a one-pixel bump on its face (to x = 0.075) with its two steps across, and a side wall
    # leaving the corner: course hospital seed 1000 touched the bump while parking (x = -7.1
    # before a parking wall annotated at -7.175) and it counted as a collision
    walls = np.array(
        [
            [0.05, 0.0, 0.05, 1.0],
            [0.05, 1.0, 0.075, 1.0],  # the bump's steps ...
            [0.075, 1.0, 0.075, 1.025],
            [0.075, 1.025, 0.05, 1.025],
            [0.05, 1.025, 0.05, 2.0],
            [0.05, 2.0, 3.0, 2.0],  # the side wall
        ]
    )
    segs, parking = split_along_parking_wall(walls, ((0.0, 0.0), (0.0, 2.0)))
    assert parking.tolist() == [True, True, True, True, True, False]
    np.testing.assert_allclose(segs[-1], walls[-1])


def test_a_three_pixel_stub_on_the_parking_wall_is_the_parking_wall():
    # course hospital seed 11653 (dd21316): the parking wall annotated at x = -6.825 drawn with
    # its face at -6.775 and a stub three pixels long (to -6.7) and one wide on it, 0.145 m
    # beside where PICO backed in; its rear touched the stub's tip before the face, and the
    # contacts counted as 4 collisions. Here the same about x = 0, with a box 0.3 m out
    # (a cabinet standing at the wall) that stays a wall.
    walls = np.array(
        [
            [0.05, 0.0, 0.05, 1.0],
            [0.05, 1.0, 0.125, 1.0],  # the stub's steps and its tip ...
            [0.125, 1.0, 0.125, 1.025],
            [0.125, 1.025, 0.05, 1.025],
            [0.05, 1.025, 0.05, 2.0],
            [0.35, 1.4, 0.35, 1.8],  # the box's face
            [0.05, 2.0, 3.0, 2.0],  # the side wall
        ]
    )
    segs, parking = split_along_parking_wall(walls, ((0.0, 0.0), (0.0, 2.0)))
    assert parking.tolist() == [True, True, True, True, True, False, False]


def test_backing_onto_a_stub_of_the_parking_wall_is_parking_not_a_collision():
    # the box map's x = 0 wall as the parking wall's face, annotated 0.05 m behind it (the
    # middle of a 4-pixel wall), a three-pixel stub on it at y = 1.35-1.375, PICO backing in
    # along y = 1.5 (the stub 0.125-0.15 m beside its centre line, inside its 0.2 m radius):
    # the stub is touched first
    ann = Annotations(parking_wall=((-0.05, 0.0), (-0.05, 3.0)))
    stub = np.array(
        [
            [0.0, 1.35, 0.075, 1.35],
            [0.075, 1.35, 0.075, 1.375],
            [0.075, 1.375, 0.0, 1.375],
        ]
    )
    world = box_map(start=(1.0, 1.5, 0.0), annotations=ann)
    world = replace(world, walls=np.vstack([np.asarray(world.walls, dtype=float), stub]))
    w = SimWorld(world, 0.01)
    for _ in range(300):
        w.step(-0.3, 0.0, 0.0)
    assert w.truth.collisions == 0
    on_stub = [
        c
        for c in w.truth.contacts
        if c.segment is not None and max(c.segment[0], c.segment[2]) > 0.05
    ]
    assert on_stub and {c.label for c in on_stub} == {"parking_wall"}


def test_the_scorer_measures_parking_on_the_faces_the_simulator_calls_the_parking_wall():
    assert PARKING_FACE_M == PARKING_TOLERANCE_M
