"""The hospital's rules (``specs/mission.md``), checked on a map document's geometry alone.

``check_hospital`` re-derives every rule from the walls, the annotations (rooms, doors,
corridor, parking wall), the start pose and the object, so a generated map is checked, not
the generator's bookkeeping; a map that breaks a rule is a generator bug.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.worlds.layout_checks import (
    ANGLE_TOL_RAD,
    JAMB_WALL_M,
    BoolArray,
    check_enclosed,
    check_openings,
    cross,
    dist_to_segs,
    double_walls,
    interior_angles,
    loop_segs,
    on_walls,
    samples,
    side_lengths,
    wall_segs,
)
from pico_bt.worlds.maps import point_in_polygon

# --- the challenge rules (specs/mission.md); check_hospital enforces these -------------------
HALLWAY_WIDTH_RULE_M = (1.2, 1.5)
ROOM_COUNT_RULE = (3, 6)
START_TO_PARKING_WALL_MAX_M = 1.0
START_YAW_MAX_RAD = math.radians(10.0)  # "possibly not aligned": turned up to 10 degrees

# --- what the generator adds so a map is fair to a 0.4 m robot and its laser ----------------
MIN_ROOM_SIDE_M = 2.5  # room for the robot to turn and scan inside
OBJECT_CLEARANCE_M = 0.5  # free space around the object, to every wall
DOOR_FRONT_DEPTH_M = 1.0  # the strip this deep in front of a door stays free of the object
DOOR_FRONT_SIDE_M = ROBOT_RADIUS  # ... and this much wider than the door on each side
OBJECT_RADIUS_M = 0.15  # radius of a round object
START_CLEARANCE_M = ROBOT_RADIUS + 0.15  # hospital start to every wall: the team's safety distance


def _area(poly: FloatArray) -> float:
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2)


def _ccw(poly: FloatArray) -> FloatArray:
    x, y = poly[:, 0], poly[:, 1]
    signed = np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))
    return poly if signed > 0 else poly[::-1]


def _overlap_area(p: npt.ArrayLike, q: npt.ArrayLike) -> float:
    """Area shared by two convex polygons (Sutherland-Hodgman clipping), m^2."""
    subject = [tuple(v) for v in _ccw(np.asarray(p, dtype=float))]
    clip = _ccw(np.asarray(q, dtype=float))
    for i in range(len(clip)):
        c1, c2 = clip[i], clip[(i + 1) % len(clip)]
        ex, ey = c2 - c1

        def side(v: Sequence[float], c1: FloatArray = c1, ex: float = ex, ey: float = ey) -> float:
            return float(ex * (v[1] - c1[1]) - ey * (v[0] - c1[0]))

        out: list[tuple[float, ...]] = []
        for j in range(len(subject)):
            cur, nxt = subject[j], subject[(j + 1) % len(subject)]
            sc, sn = side(cur), side(nxt)
            if sc >= 0:
                out.append(cur)
            if (sc >= 0) != (sn >= 0):
                t = sc / (sc - sn)
                out.append((cur[0] + t * (nxt[0] - cur[0]), cur[1] + t * (nxt[1] - cur[1])))
        subject = out
        if not subject:
            return 0.0
    return _area(np.asarray(subject, dtype=float))


def door_key(door: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """A door's ends, rounded and ordered, so both rooms' copies of a door are one key."""
    a = (round(float(door[0][0]), 3), round(float(door[0][1]), 3))
    b = (round(float(door[1][0]), 3), round(float(door[1][1]), 3))
    return (a, b) if a <= b else (b, a)


def door_ends(rooms: Sequence[dict[str, Any]]) -> dict[tuple[tuple[float, float], ...], FloatArray]:
    """Each door's ends as drawn (in its key's order), by ``door_key``: the key is rounded to
    group both rooms' copies, and a rule measured on it would be off by up to 0.7 mm on a map
    whose coordinates are not whole millimetres (one turned about the origin)."""
    out: dict[tuple[tuple[float, float], ...], FloatArray] = {}
    for r in rooms:
        for d in r["doors"]:
            key = door_key(d)
            if key not in out:
                e = np.asarray(d, dtype=float)
                first = (round(float(e[0][0]), 3), round(float(e[0][1]), 3))
                out[key] = e if first == key[0] else e[::-1]
    return out


def _on_boundary(pts: FloatArray, poly: npt.ArrayLike) -> bool:
    return bool(on_walls(pts, loop_segs(poly)).all())


def in_front_of_door(
    centres: npt.ArrayLike, reach: float, door: npt.ArrayLike, room: npt.ArrayLike
) -> BoolArray:
    """Which things of radius ``reach`` at ``centres`` ``(K, 2)`` are in front of ``door``.

    "In front" is the strip where the robot drives when it comes through: the door widened
    by DOOR_FRONT_SIDE_M on each side, reaching DOOR_FRONT_DEPTH_M into ``room``.
    """
    a, b = np.asarray(door, dtype=float)
    ell = float(np.linalg.norm(b - a))
    u = (b - a) / ell
    n = np.array([-u[1], u[0]])
    if float((np.mean(np.asarray(room, dtype=float), axis=0) - a) @ n) < 0:
        n = -n  # point into the room
    rel = np.asarray(centres, dtype=float).reshape(-1, 2) - a
    along, depth = rel @ u, rel @ n
    lateral = np.abs(along - ell / 2) < ell / 2 + DOOR_FRONT_SIDE_M + reach
    return np.asarray(lateral & (depth > -reach) & (depth < DOOR_FRONT_DEPTH_M + reach))


def door_depths(doc: dict[str, Any]) -> dict[str, int]:
    """Doors from the hallway to each room (breadth-first over the rooms' shared doors)."""
    ann = doc["annotations"]
    rooms = ann["rooms"]
    corridor = ann["corridor"]
    owners: dict[tuple[tuple[float, float], ...], list[str]] = defaultdict(list)
    for r in rooms:
        for d in r["doors"]:
            owners[door_key(d)].append(r["name"])
    depth: dict[str, int] = {}
    frontier = []
    for key, names in owners.items():
        ends = np.asarray(key, dtype=float)
        if _on_boundary(np.vstack([ends, ends.mean(axis=0)]), corridor):
            for n in names:
                if n not in depth:
                    depth[n] = 1
                    frontier.append(n)
    while frontier:
        nxt = []
        for name in frontier:
            for names in owners.values():
                if name in names:
                    for other in names:
                        if other not in depth:
                            depth[other] = depth[name] + 1
                            nxt.append(other)
        frontier = nxt
    return depth


def _object_problems(doc: dict[str, Any], room: dict[str, Any], walls: FloatArray) -> list[str]:
    problems = []
    objects = doc.get("objects", [])
    if len(objects) != 1:
        return [f"expected exactly one object, found {len(objects)}"]
    o = objects[0]
    if o.get("appears") != "after_parking":
        problems.append("the object must appear after parking")
    if "circle" in o:
        centre = np.asarray(o["circle"]["center"], dtype=float)
        r = float(o["circle"]["radius"])
        if not 0.1 <= r <= 0.2:
            problems.append(f"round object radius {r} m is not about {OBJECT_RADIUS_M} m")
        clearance = float(dist_to_segs(centre[None, :], walls).min()) - r
        outline = centre[None, :] + r * np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
        reach = r
    else:
        poly = np.asarray(o["polygon"], dtype=float)
        centre = poly.mean(axis=0)
        reach = float(np.linalg.norm(poly - centre, axis=1).max())
        if not 0.1 <= reach <= 0.3:
            problems.append(f"object polygon reaches {reach:.3f} m from its centre, not ~0.3 m box")
        outline = np.vstack([samples(s[0:2], s[2:4]) for s in loop_segs(poly)])
        clearance = float(dist_to_segs(outline, walls).min())
    if not all(point_in_polygon(p, room["polygon"]) for p in outline):
        problems.append(f"the object is not inside the object room {room['name']}")
    if clearance < OBJECT_CLEARANCE_M - 1e-6:
        problems.append(
            f"the object is {clearance:.3f} m from a wall, less than {OBJECT_CLEARANCE_M} m"
        )
    for d in room["doors"]:
        if in_front_of_door(centre, reach, d, room["polygon"]).any():
            problems.append(f"the object is in front of door {np.round(np.asarray(d), 3).tolist()}")
    return problems


def check_hospital(doc: dict[str, Any]) -> list[str]:
    problems: list[str] = []
    walls = wall_segs(doc)
    ann = doc["annotations"]
    corridor = np.asarray(ann["corridor"], dtype=float)
    rooms = ann["rooms"]
    problems += double_walls(walls)

    # the hallway: a straight rectangle of the right width, closed except its doors
    sides = side_lengths(corridor)
    angles = interior_angles(corridor)
    if len(corridor) != 4 or np.abs(angles - math.pi / 2).max() > ANGLE_TOL_RAD:
        problems.append("the hallway is not a straight rectangle")
    width = float(sides.min())
    if not HALLWAY_WIDTH_RULE_M[0] - 1e-6 <= width <= HALLWAY_WIDTH_RULE_M[1] + 1e-6:
        problems.append(f"the hallway is {width:.3f} m wide, outside {HALLWAY_WIDTH_RULE_M} m")

    # rooms: count, rectangles, size, disjoint
    lo, hi = ROOM_COUNT_RULE
    if not lo <= len(rooms) <= hi:
        problems.append(f"{len(rooms)} rooms, outside {lo}-{hi}")
    spaces = [("the hallway", corridor)] + [
        (f"room {r['name']}", np.asarray(r["polygon"], dtype=float)) for r in rooms
    ]
    for r in rooms:
        poly = np.asarray(r["polygon"], dtype=float)
        if len(poly) != 4 or np.abs(interior_angles(poly) - math.pi / 2).max() > ANGLE_TOL_RAD:
            problems.append(f"room {r['name']} is not rectangular")
        if side_lengths(poly).min() < MIN_ROOM_SIDE_M - 1e-6:
            problems.append(f"room {r['name']} has a side under {MIN_ROOM_SIDE_M} m")
    for i in range(len(spaces)):
        for j in range(i + 1, len(spaces)):
            shared = _overlap_area(spaces[i][1], spaces[j][1])
            if shared > 1e-6:
                problems.append(f"{spaces[i][0]} and {spaces[j][0]} overlap by {shared:.3f} m^2")

    # doors: plain openings with jambs, away from room corners, each between two spaces
    doors_by_key: dict[tuple[tuple[float, float], ...], list[str]] = defaultdict(list)
    for r in rooms:
        for d in r["doors"]:
            doors_by_key[door_key(d)].append(r["name"])
    drawn = door_ends(rooms)
    all_doors = [drawn[k].tolist() for k in doors_by_key]
    door_segs = np.asarray(all_doors, dtype=float).reshape(-1, 4)
    problems += check_openings(all_doors, walls, "the")
    for key, owners in doors_by_key.items():
        ends = drawn[key]
        pts = np.vstack([ends, ends.mean(axis=0)])
        between = [name for name, poly in spaces if _on_boundary(pts, poly)]
        tag = f"door {np.round(ends, 3).tolist()}"
        if len(between) != 2:
            problems.append(f"{tag} lies on the boundary of {between}, not of exactly two spaces")
        listed = {f"room {n}" for n in owners}
        if listed != {n for n in between if n != "the hallway"}:
            problems.append(f"{tag} is listed by {sorted(listed)} but joins {between}")
        for name, poly in spaces:
            if name in between and name != "the hallway":
                corner = float(
                    dist_to_segs(np.asarray(poly), np.asarray([[*ends[0], *ends[1]]])).min()
                )
                if corner < JAMB_WALL_M - 1e-6:
                    problems.append(f"{tag} is {corner:.3f} m from a corner of {name}")
    for name, poly in spaces:
        problems += check_enclosed(poly.tolist(), door_segs, walls, name)

    # the door graph: a tree rooted at the hallway, with a room behind another room
    depths = door_depths(doc)
    n_doors = len(doors_by_key)
    if len(depths) != len(rooms):
        missing = sorted({r["name"] for r in rooms} - set(depths))
        problems.append(f"rooms {missing} cannot be reached from the hallway")
    if n_doors != len(rooms):
        problems.append(
            f"{n_doors} doors for {len(rooms)} rooms: the room/door graph is not a tree (has a loop)"
        )
    deepest = max(depths.values(), default=0)
    if deepest < 2:
        problems.append("no nested room: every room opens into the hallway")
    hall_rooms = [r for r in rooms if depths.get(r["name"]) == 1]
    axis = corridor[1] - corridor[0] if sides[0] >= sides[1] else corridor[2] - corridor[1]
    mid = corridor.mean(axis=0)
    side_signs = {
        float(np.sign(cross(axis, np.asarray(r["polygon"], dtype=float).mean(axis=0) - mid)))
        for r in hall_rooms
    }
    if side_signs != {-1.0, 1.0}:
        problems.append("the rooms are not on both sides of the hallway")

    # start pose: in the hallway, within 1 m of the parking wall, facing away from it (10 deg)
    s = doc["start"]
    sp = np.array([s["x"], s["y"]], dtype=float)
    pw = np.asarray(ann["parking_wall"], dtype=float)
    if not on_walls(samples(pw[0], pw[1]), walls).all():
        problems.append("the parking wall is not a wall")
    if not point_in_polygon(sp, corridor):
        problems.append("the start is not in the hallway")
    clearance = float(dist_to_segs(sp[None, :], walls).min())
    if clearance < START_CLEARANCE_M - 1e-6:
        problems.append(
            f"the start is {clearance:.3f} m from a wall, less than {START_CLEARANCE_M} m"
        )
    problems += start_by_parking_wall(sp, float(s["yaw"]), pw)

    # the object: in the deepest room
    target = ann.get("object_room")
    room = next((r for r in rooms if r["name"] == target), None)
    if room is None:
        problems.append(f"object_room {target!r} is not a room")
    else:
        if depths.get(target, 0) != deepest:
            problems.append(
                f"object room {target} is {depths.get(target)} doors from the start, but the "
                f"deepest room is {deepest}"
            )
        problems += _object_problems(doc, room, walls)
    return problems


def summarize_hospital(doc: dict[str, Any]) -> str:
    """One line about a generated hospital: rooms, doors and depth."""
    ann = doc.get("annotations", {})
    rooms = ann.get("rooms", [])
    depths = door_depths(doc)
    doors = {door_key(d) for r in rooms for d in r["doors"]}
    nested = [r["name"] for r in rooms if depths.get(r["name"], 0) >= 2]
    deepest = max(depths.values(), default=0)
    return (
        f"hospital, {len(rooms)} rooms ({len(rooms) - len(nested)} with a hallway door, "
        f"{len(nested)} nested: {', '.join(nested) or 'none'}), {len(doors)} doors, "
        f"deepest {deepest} doors from the start, object in room {ann.get('object_room')}"
    )


def start_by_parking_wall(sp: np.ndarray, yaw: float, pw: np.ndarray) -> list[str]:
    """What is wrong with a start at ``sp`` facing ``yaw`` for the parking wall ``pw``
    ((2, 2), m): it must be within 1 m of the wall and face away from it (10 deg)."""
    problems = []
    dist = float(dist_to_segs(sp[None, :], pw.reshape(1, 4))[0, 0])
    if dist > START_TO_PARKING_WALL_MAX_M + 1e-9:
        problems.append(f"the start is {dist:.3f} m from the parking wall, more than 1 m")
    t = (pw[1] - pw[0]) / np.linalg.norm(pw[1] - pw[0])
    away = np.array([-t[1], t[0]])
    if float((sp - pw[0]) @ away) < 0:
        away = -away
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    off = math.acos(float(np.clip(heading @ away, -1.0, 1.0)))
    if off > START_YAW_MAX_RAD + 1e-9:
        problems.append(
            f"the start is turned {math.degrees(off):.1f} deg from facing away from the parking "
            "wall, more than 10 deg"
        )
    return problems
