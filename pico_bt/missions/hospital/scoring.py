"""Scoring a hospital run against the map's ground-truth annotations (the robot never reads them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.mapping.world_model import WorldModel
from pico_bt.worlds.maps import WorldMap, point_in_polygon, point_segment_distance, polygon_segments

PARKED_PHRASE = "I am parked!"
FOUND_PHRASE = "I found the object!"
# m: "against the wall": the disc's clearance to the parking wall when PICO says it is parked.
PARKED_CONTACT_M = 0.02
# rad: PICO parks backwards: its back faces the wall within this angle.
PARKED_HEADING_RAD = math.radians(45.0)
# m: "next to the object": the disc's clearance to it when PICO says it found it.
OBJECT_NEAR_M = 0.3


@dataclass(frozen=True)
class HospitalScore:
    """The hospital's result from ground truth (``specs/cli.md``)."""

    rooms_found: int  # annotated rooms that an explored room of the world model lies in
    rooms_total: int
    parked: bool  # said "I am parked!" with its back against the parking wall
    object_found: bool  # said "I found the object!" within OBJECT_NEAR_M of it
    object_distance_m: float | None  # clearance to the object when it said so (else at the end)


def model_to_world(world: WorldMap, xy: FloatArray) -> FloatArray:
    """Points of the world model's frame (start = origin) in the map's frame."""
    s = world.start
    c, sn = math.cos(s.yaw), math.sin(s.yaw)
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([s.x + c * p[:, 0] - sn * p[:, 1], s.y + sn * p[:, 0] + c * p[:, 1]])


def rooms_found(world: WorldMap, model: WorldModel | None) -> int:
    """How many annotated rooms hold the centre of an explored room of ``model``."""
    if model is None:
        return 0
    centres = [
        model_to_world(world, np.array([[c.x, c.y] for c in r.corners]).mean(axis=0))[0]
        for r in model.rooms
        if r.kind == "room" and r.explored and r.corners
    ]
    return sum(
        1
        for room in world.annotations.rooms
        if any(point_in_polygon(c, room.polygon) for c in centres)
    )


def room_names(world: WorldMap, model: WorldModel | None) -> dict[str, str | None]:
    """The robot's name of each explored room (in the order it found them) -> the name of the
    annotated room its centre lies in (None: in none), so a summary speaks the map's names."""
    if model is None:
        return {}
    out: dict[str, str | None] = {}
    for r in model.rooms:
        if r.kind != "room" or not r.explored or not r.corners:
            continue
        centre = model_to_world(world, np.array([[c.x, c.y] for c in r.corners]).mean(axis=0))[0]
        out[r.name] = next(
            (a.name for a in world.annotations.rooms if point_in_polygon(centre, a.polygon)), None
        )
    return out


def _pose_at(trajectory: FloatArray, t: float) -> FloatArray:
    """The true (x, y, yaw) at time ``t`` from a ``(T, 4)`` t, x, y, yaw trajectory."""
    k = int(np.clip(np.searchsorted(trajectory[:, 0], t), 0, len(trajectory) - 1))
    return np.asarray(trajectory[k, 1:4])


def _said_at(speech: list[tuple[float, str]], text: str) -> float | None:
    return next((t for t, said in speech if said == text), None)


def object_clearance(world: WorldMap, x: float, y: float) -> float | None:
    """Clearance (m) of the robot disc at (x, y) to the after-parking objects, None if none."""
    p = np.array([x, y])
    best: float | None = None
    for o in world.objects:
        if o.appears != "after_parking":
            continue
        if o.polygon is not None:
            d = float(point_segment_distance(p, polygon_segments(o.polygon)).min())
            if point_in_polygon(p, o.polygon):
                d = -d
        else:
            assert o.circle is not None
            d = math.dist(p, o.circle.center) - o.circle.radius
        c = d - ROBOT_RADIUS
        best = c if best is None else min(best, c)
    return best


# m: wall pieces this close to the annotated parking wall's line are its faces (a heightmap
# draws the wall a few pixels thick, with stubs of up to three pixels on it: PICO touches
# its face, not the line through it); the simulator's band for the same wall is as wide
PARKING_FACE_M = 0.15


def _parking_faces(world: WorldMap, seg: FloatArray) -> FloatArray:
    """The world's wall pieces along the annotated parking wall ``seg`` ``(1, 4)``, or
    ``seg`` itself when there are none."""
    a, b = seg[0, 0:2], seg[0, 2:4]
    length = float(np.hypot(*(b - a)))
    if length <= 0 or not len(world.walls):
        return seg
    u = (b - a) / length
    n = np.array([-u[1], u[0]])
    w = np.asarray(world.walls, dtype=float).reshape(-1, 4)
    ends = np.vstack([w[:, 0:2], w[:, 2:4]]) - a
    off = np.abs(ends @ n).reshape(2, -1).max(axis=0)
    along = (ends @ u).reshape(2, -1)
    inside = (along.max(axis=0) >= -PARKING_FACE_M) & (along.min(axis=0) <= length + PARKING_FACE_M)
    faces = w[(off <= PARKING_FACE_M) & inside]
    return faces if len(faces) else seg


def score_hospital(
    world: WorldMap,
    model: WorldModel | None,
    trajectory: FloatArray,
    speech: list[tuple[float, str]],
) -> HospitalScore:
    """Score a hospital run from the map's annotations, the true trajectory and the speech."""
    traj = np.asarray(trajectory, dtype=float).reshape(-1, 4)
    total = len(world.annotations.rooms)
    parked = False
    t_park = _said_at(speech, PARKED_PHRASE)
    wall = world.annotations.parking_wall
    if t_park is not None and wall is not None and len(traj):
        x, y, yaw = _pose_at(traj, t_park)
        seg = np.array([[*wall[0], *wall[1]]], dtype=float)
        clearance = (
            float(point_segment_distance(np.array([x, y]), _parking_faces(world, seg)).min())
            - ROBOT_RADIUS
        )
        a, b = np.asarray(wall[0], float), np.asarray(wall[1], float)
        d = b - a
        t = float(np.clip((np.array([x, y]) - a) @ d / float(d @ d), 0.0, 1.0))
        to_wall = a + t * d - np.array([x, y])
        back = np.array([-math.cos(yaw), -math.sin(yaw)])
        facing = float(back @ to_wall) / max(float(np.hypot(*to_wall)), 1e-9)
        parked = clearance <= PARKED_CONTACT_M and facing >= math.cos(PARKED_HEADING_RAD)
    distance: float | None = None
    found = False
    t_found = _said_at(speech, FOUND_PHRASE)
    if len(traj):
        when = t_found if t_found is not None else float(traj[-1, 0])
        x, y, _ = _pose_at(traj, when)
        distance = object_clearance(world, float(x), float(y))
        found = t_found is not None and distance is not None and distance <= OBJECT_NEAR_M
    return HospitalScore(rooms_found(world, model), total, parked, found, distance)
