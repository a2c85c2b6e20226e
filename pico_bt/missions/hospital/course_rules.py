"""The rules of a course-style hospital, checked on a map document's geometry alone.

A course-style hospital keeps the challenge's core (a hallway 1.2-1.5 m wide with rooms off
it, doors that are plain openings with jambs, a start within 1 m of the parking wall, the
object in a room with the most doors from the start) and drops the 2018 simplifications:
the hallway may be L- or T-shaped, rooms may have several doorways (loops) and bays open
sides wider than a door, and clutter the annotations do not know stands in the rooms and
the hallway. ``check_course_hospital`` re-derives from the geometry:

* the spaces: rooms and bays are rectangles, disjoint from each other and the hallway;
* every doorway joins exactly two spaces and is 0.5-1.5 m wide with jambs (a bay's open
  side: 1.5-2.5 m), and (vector maps) every space is closed except its doorways;
* solvable: on the floor as drawn (walls, cabinets, obstacles, the object), the robot's
  disc (``REACH_RADIUS_M``) reaches, from the start, every room, the whole of the hallway
  but its corners, and a place next to the object;
* the start and the object as in the 2018 rules (the object may stand near clutter).

For a raster map the floor is the picture itself (what the simulator and the loader see).
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Any

import numpy as np
from scipy import ndimage

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.missions.hospital.map_rules import (
    HALLWAY_WIDTH_RULE_M,
    OBJECT_RADIUS_M,
    START_CLEARANCE_M,
    _on_boundary,
    _overlap_area,
    door_depths,
    door_ends,
    door_key,
    start_by_parking_wall,
)
from pico_bt.worlds.layout_checks import (
    ANGLE_TOL_RAD,
    check_enclosed,
    check_openings,
    dist_to_segs,
    interior_angles,
    samples,
    wall_segs,
)
from pico_bt.worlds.maps import point_in_polygon
from pico_bt.worlds.raster import FREE, Frame, RasterStyle, draw_segments, fill_polygons, frame_for

REACH_RADIUS_M = ROBOT_RADIUS + 0.05  # the disc that must get everywhere (passages >= 0.5 m)
GRID_M = 0.025  # floor grid of the reachability check (vector maps)
ROOM_COUNT_RULE = (3, 10)
DOOR_RULE_M = (0.5, 1.5)
BAY_RULE_M = (1.5, 2.5)
MIN_SIDE_M = 1.8  # bays may be this shallow; rooms are 2.5 m and more
MIN_REACHED_M2 = 0.5  # of each room's floor the disc's centre must reach
NEAR_OBJECT_M = 0.3  # the disc must reach a place this close to the object (clearance)


def _door_groups(rooms: list[dict[str, Any]]) -> dict[tuple[tuple[float, float], ...], list[str]]:
    owners: dict[tuple[tuple[float, float], ...], list[str]] = defaultdict(list)
    for r in rooms:
        for d in r["doors"]:
            owners[door_key(d)].append(r["name"])
    return owners


def _floor_of_vector(doc: dict[str, Any]) -> tuple[np.ndarray, Frame]:
    """Wall pixels of a vector map drawn one pixel thick, with the object, and the frame."""
    segs = wall_segs(doc)
    frame = frame_for(segs, GRID_M)
    img = np.full((frame.h, frame.w), FREE, dtype=np.uint8)
    draw_segments(img, frame, segs, np.random.default_rng(0), RasterStyle(GRID_M, (1, 1)))
    return img < FREE, frame


def _add_object(wall: np.ndarray, frame: Frame, obj: dict[str, Any]) -> np.ndarray:
    img = np.where(wall, 0, FREE).astype(np.uint8)
    if "polygon" in obj:
        fill_polygons(img, frame, [np.asarray(obj["polygon"], dtype=float)])
    else:
        xs, ys = frame.centres()
        (cx, cy), r = obj["circle"]["center"], float(obj["circle"]["radius"])
        img[np.hypot(xs - cx, ys - cy) <= r] = 0
    return img < FREE


def _object_centre(obj: dict[str, Any]) -> tuple[np.ndarray, float]:
    if "circle" in obj:
        return np.asarray(obj["circle"]["center"], dtype=float), float(obj["circle"]["radius"])
    poly = np.asarray(obj["polygon"], dtype=float)
    c = poly.mean(axis=0)
    return c, float(np.hypot(*(poly - c).T).max())


def check_floor(doc: dict[str, Any], wall: np.ndarray, frame: Frame, res: float) -> list[str]:
    """Solvability on a wall-pixel picture: the disc reaches every space and the object."""
    problems: list[str] = []
    ann = doc["annotations"]
    objects = [o for o in doc.get("objects", []) if o.get("appears") == "after_parking"]
    floor = _add_object(wall, frame, objects[0]) if objects else wall
    clearance = ndimage.distance_transform_edt(~floor) * res
    ok = clearance > REACH_RADIUS_M
    labels, _ = ndimage.label(ok)
    s = doc["start"]
    r, c = frame.pixel(float(s["x"]), float(s["y"]))
    if not (0 <= r < frame.h and 0 <= c < frame.w) or not ok[r, c]:
        return [f"the start has no room for the robot's disc (radius {REACH_RADIUS_M} m)"]
    reached = labels == labels[r, c]
    xs, ys = frame.centres()
    from pico_bt.worlds.raster import mask_of_polygon

    cell = res * res
    for room in ann["rooms"]:
        mask = mask_of_polygon(frame, np.asarray(room["polygon"], dtype=float))
        area = float(np.count_nonzero(mask & reached)) * cell
        if area < MIN_REACHED_M2:
            problems.append(
                f"the robot's disc reaches only {area:.2f} m^2 of room {room['name']} from the start"
            )
    hall = mask_of_polygon(frame, np.asarray(ann["corridor"], dtype=float))
    inner = hall & (clearance > REACH_RADIUS_M + 0.15)  # the hallway less its wall bands
    missed = float(np.count_nonzero(inner & ~reached)) * cell
    if missed > 0.05:
        problems.append(f"{missed:.2f} m^2 of the hallway is cut off from the start")
    if objects:
        centre, reach = _object_centre(objects[0])
        near = np.hypot(xs - centre[0], ys - centre[1]) <= reach + ROBOT_RADIUS + NEAR_OBJECT_M
        if not (near & reached).any():
            problems.append("the robot cannot get next to the object")
    return problems


def check_structure(doc: dict[str, Any]) -> list[str]:
    """The annotations' rules: spaces, doorways, depths, start and object room."""
    problems: list[str] = []
    ann = doc["annotations"]
    corridor = np.asarray(ann["corridor"], dtype=float)
    rooms = ann["rooms"]
    lo, hi = ROOM_COUNT_RULE
    if not lo <= len(rooms) <= hi:
        problems.append(f"{len(rooms)} rooms, outside {lo}-{hi}")
    spaces = [("the hallway", corridor)] + [
        (f"room {r['name']}", np.asarray(r["polygon"], dtype=float)) for r in rooms
    ]
    if np.abs(interior_angles(corridor) - math.pi / 2).max() > ANGLE_TOL_RAD:
        problems.append("the hallway has a corner that is not square")
    for r in rooms:
        poly = np.asarray(r["polygon"], dtype=float)
        if len(poly) != 4 or np.abs(interior_angles(poly) - math.pi / 2).max() > ANGLE_TOL_RAD:
            problems.append(f"room {r['name']} is not rectangular")
        sides = np.hypot(*(np.roll(poly, -1, axis=0) - poly).T)
        if sides.min() < MIN_SIDE_M - 1e-6:
            problems.append(f"room {r['name']} has a side under {MIN_SIDE_M} m")
    for i in range(1, len(spaces)):
        for j in range(i + 1, len(spaces)):
            shared = _overlap_area(spaces[i][1], spaces[j][1])
            if shared > 1e-6:
                problems.append(f"{spaces[i][0]} and {spaces[j][0]} overlap by {shared:.3f} m^2")
        inside = [point_in_polygon(p, corridor) for p in _inset(spaces[i][1])]
        if any(inside):
            problems.append(f"{spaces[i][0]} overlaps the hallway")
    # the hallway's width: its narrowest arm
    hall_w = _hallway_width(corridor)
    if not HALLWAY_WIDTH_RULE_M[0] - 1e-6 <= hall_w <= HALLWAY_WIDTH_RULE_M[1] + 1e-6:
        problems.append(f"the hallway is {hall_w:.3f} m wide, outside {HALLWAY_WIDTH_RULE_M} m")
    groups = _door_groups(rooms)
    walls = wall_segs(doc) if "walls" in doc else None
    doors, bays = [], []
    drawn = door_ends(rooms)  # the ends as drawn (a turned map's are not whole mm)
    for key, owners in groups.items():
        ends = drawn[key]
        width = float(np.hypot(*(ends[1] - ends[0])))
        pts = np.vstack([ends, ends.mean(axis=0)])
        between = [name for name, poly in spaces if _on_boundary(pts, poly)]
        tag = f"doorway {np.round(ends, 3).tolist()}"
        if len(between) != 2:
            problems.append(f"{tag} lies on the boundary of {between}, not of exactly two spaces")
        if {f"room {n}" for n in owners} != {n for n in between if n != "the hallway"}:
            problems.append(f"{tag} is listed by {sorted(owners)} but joins {between}")
        if width > DOOR_RULE_M[1] + 1e-6:
            bays.append((tag, width))
        else:
            doors.append(ends.tolist())
    for tag, width in bays:
        if not BAY_RULE_M[0] - 1e-6 <= width <= BAY_RULE_M[1] + 1e-6:
            problems.append(f"{tag} is {width:.3f} m wide, outside the bay rule {BAY_RULE_M} m")
    if walls is not None:
        problems += check_openings(doors, walls, "the")
        door_segs = np.asarray([drawn[k] for k in groups], dtype=float).reshape(-1, 4)
        for name, poly in spaces:
            problems += check_enclosed(poly.tolist(), door_segs, walls, name)
    depths = door_depths(doc)
    if len(depths) != len(rooms):
        missing = sorted({r["name"] for r in rooms} - set(depths))
        problems.append(f"rooms {missing} have no doorway path from the hallway")
    deepest = max(depths.values(), default=0)
    target = ann.get("object_room")
    if target not in depths:
        problems.append(f"object_room {target!r} is not a room reached from the hallway")
    elif depths[target] != deepest:
        problems.append(
            f"object room {target} is {depths[target]} doors from the start, the deepest {deepest}"
        )
    problems += _start_problems(doc, corridor, walls)
    problems += _object_problems(doc, rooms, target)
    return problems


def _inset(poly: np.ndarray, d: float = 0.05) -> list[np.ndarray]:
    c = poly.mean(axis=0)
    return [p + d * (c - p) / max(float(np.hypot(*(c - p))), 1e-9) for p in poly] + [c]


def _hallway_width(corridor: np.ndarray) -> float:
    """The hallway's width: the shortest distance across it between parallel sides."""
    edges = np.hstack([corridor, np.roll(corridor, -1, axis=0)])
    best = math.inf
    for i, e in enumerate(edges):
        u = (e[2:4] - e[0:2]) / max(float(np.hypot(*(e[2:4] - e[0:2]))), 1e-9)
        n = np.array([-u[1], u[0]])
        for j, f in enumerate(edges):
            if i == j:
                continue
            v = (f[2:4] - f[0:2]) / max(float(np.hypot(*(f[2:4] - f[0:2]))), 1e-9)
            if abs(u[0] * v[1] - u[1] * v[0]) > 1e-6:
                continue
            t0, t1 = sorted([float((f[0:2] - e[0:2]) @ u), float((f[2:4] - e[0:2]) @ u)])
            if min(t1, float(np.hypot(*(e[2:4] - e[0:2])))) - max(t0, 0.0) <= 1e-6:
                continue
            gap = abs(float((f[0:2] - e[0:2]) @ n))
            if gap > 1e-6:
                best = min(best, gap)
    return best


def _start_problems(
    doc: dict[str, Any], corridor: np.ndarray, walls: np.ndarray | None
) -> list[str]:
    problems = []
    s = doc["start"]
    sp = np.array([s["x"], s["y"]], dtype=float)
    pw = np.asarray(doc["annotations"]["parking_wall"], dtype=float)
    if not point_in_polygon(sp, corridor):
        problems.append("the start is not in the hallway")
    if walls is not None:
        clearance = float(dist_to_segs(sp[None, :], walls).min())
        if clearance < START_CLEARANCE_M - 1e-6:
            problems.append(f"the start is {clearance:.3f} m from a wall")
        if not (dist_to_segs(samples(pw[0], pw[1], trim=0.01), walls).min(axis=1) < 1e-3).all():
            problems.append("the parking wall is not a wall")
    return problems + start_by_parking_wall(sp, float(s["yaw"]), pw)


def _object_problems(doc: dict[str, Any], rooms: list[dict[str, Any]], target: Any) -> list[str]:
    objects = doc.get("objects", [])
    if len(objects) != 1 or objects[0].get("appears") != "after_parking":
        return ["expected exactly one object, appearing after parking"]
    room = next((r for r in rooms if r["name"] == target), None)
    if room is None:
        return []
    centre, reach = _object_centre(objects[0])
    problems = []
    if "circle" in objects[0] and abs(reach - OBJECT_RADIUS_M) > 0.05:
        problems.append(f"round object radius {reach} m is not about {OBJECT_RADIUS_M} m")
    if not point_in_polygon(centre, room["polygon"]):
        problems.append(f"the object is not inside the object room {target}")
    return problems


def check_course_hospital(doc: dict[str, Any]) -> list[str]:
    """Every way a course-style hospital document breaks its rules; [] if none.

    A vector document is checked on its walls; a raster one (``image`` an array, or a
    ``uint8`` picture already loaded) on its picture."""
    problems = check_structure(doc)
    image = doc.get("image")
    if isinstance(image, np.ndarray):
        res = float(doc.get("resolution", 0.025))
        frame = Frame(image.shape[0], image.shape[1], res)
        problems += check_floor(doc, image < FREE, frame, res)
    else:
        wall, frame = _floor_of_vector(doc)
        problems += check_floor(doc, wall, frame, GRID_M)
    return problems
