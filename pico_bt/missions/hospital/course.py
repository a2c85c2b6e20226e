"""Course-style hospital maps: the layout (``course_layout``) as a map document, vector or raster.

``draw_course_hospital`` draws one map from a seed: the structure, the clutter, the start
and the object, the annotations (the hallway's outline, every room and bay with all its
doorways, the parking wall, the object's room), then, for ``RASTER_SHARE`` of the seeds,
the whole drawing as an EMC heightmap with the course's imperfections
(``pico_bt.worlds.raster``; ``write_map`` writes the picture and its sidecar). The cabinets
and the obstacles are in the walls (vector) or in the picture (raster), never in the
annotations: the robot must find them. The rules are checked on the vector drawing and,
for a raster, again on the picture (``course_rules``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pico_bt.missions.hospital.course_clutter import Clutter, clutter
from pico_bt.missions.hospital.course_layout import (
    Layout,
    corridor_polygon,
    depths,
    edge_points,
    place_object,
    start_pose,
    structure,
    wall_edges,
)
from pico_bt.worlds.generation import MapGenerationError
from pico_bt.worlds.raster import (
    FREE,
    RasterStyle,
    centre_on_origin,
    disc_mask,
    frame_for,
    mask_of_polygon,
    rasterize,
)

DRAW_ATTEMPTS = 20  # a layout with no place for the object is drawn again
RASTER_SHARE = 0.5  # of the seeds drawn as heightmaps
FINE_SHARE = 0.25  # of the rasters drawn at 0.0125 m/px (the rest at 0.025)
COURSE_STYLE = RasterStyle(
    wall_px=(1, 4),
    antialias=0.3,
    jagged=0.03,
    notches=40,
    stubs=20,
    stray_pixels=60,
    stray_pieces=6,
)
# m: the door openings and the start's disc are kept free of stubs and bumps, except this
# close to a jamb (a one-pixel stub at a jamb is what the course's drawings have).
JAMB_ROUGH_M = 0.03
START_KEEP_M = 0.5
DOOR_KEEP_DEPTH_M = 0.15  # m each side of a doorway's line kept open


def _room_names(lay: Layout) -> dict[int, str]:
    rooms = [k for k, s in enumerate(lay.spaces) if s.kind != "arm"]
    rooms.sort(key=lambda k: (lay.spaces[k].depth, lay.spaces[k].x0, lay.spaces[k].y0))
    out = {}
    for n, k in enumerate(rooms):
        out[k] = chr(ord("A") + n) if n < 26 else f"R{n}"
    return out


def _obstacle_walls(c: Clutter) -> list[list[list[float]]]:
    """The obstacles as wall polylines of the vector map (a closed loop for a triangle)."""
    out = []
    for _kind, segs, _filled in c.obstacles:
        pts = [segs[0, 0:2].tolist()] + [s[2:4].tolist() for s in segs]
        out.append([[round(float(x), 3), round(float(y), 3)] for x, y in pts])
    return out


def vector_document(rng: np.random.Generator, seed: int) -> tuple[dict[str, Any], Clutter]:
    """The course-style hospital of ``seed`` as a vector map document, and its clutter."""
    lay = structure(rng)
    walls = [edge_points(e) for e in wall_edges(lay)]
    wall_segs = np.asarray(walls, dtype=float).reshape(-1, 4)
    start = start_pose(rng, lay)
    c = clutter(rng, lay, np.array([start["x"], start["y"]]), wall_segs)
    names = _room_names(lay)
    d = depths(lay)
    room_docs = []
    for k, name in sorted(names.items(), key=lambda kv: kv[1]):
        s = lay.spaces[k]
        doors = [edge_points(o.edge) for o in lay.openings if k in (o.a, o.b)]
        room_docs.append({"name": name, "polygon": s.polygon(), "doors": doors})
    deepest = max(d[k] for k in names)
    tied = [k for k in sorted(names) if d[k] == deepest and lay.spaces[k].kind == "room"]
    if not tied:  # every deepest space is a bay: the object goes in one of them
        tied = [k for k in sorted(names) if d[k] == deepest]
    target = tied[int(rng.integers(len(tied)))]
    obstacle_segs = [segs for _, segs, _ in c.obstacles]
    clutter_segs = np.vstack(obstacle_segs) if obstacle_segs else np.zeros((0, 4))
    solid = np.vstack([wall_segs] + [_closed(b) for b in c.cabinets])
    target_doors = [edge_points(o.edge) for o in lay.openings if target in (o.a, o.b)]
    obj = place_object(rng, lay.spaces[target], target_doors, solid, clutter_segs)
    hw = lay.spaces[0].y1 / 1000.0
    bays = sum(1 for s in lay.spaces if s.kind == "bay")
    loops = len(lay.openings) - (len(lay.spaces) - len(lay.arms))
    description = (
        f"Course-style hospital (seed {seed}): a {lay.shape} hallway {2 * hw:.2f} m wide with "
        f"{len(names)} rooms ({bays} open bays), {loops} loop door(s), "
        f"{len(c.cabinets)} cabinets and {len(c.obstacles)} unmapped obstacles; the object "
        f"is in {names[target]}, {deepest} doors from the start, after parking."
    )
    doc: dict[str, Any] = {
        "name": f"hospital-course-seed{seed}",
        "description": description,
        "mission": "hospital",
        "start": start,
        "walls": walls + c.cabinet_lines + _obstacle_walls(c),
        "objects": [obj],
        "annotations": {
            "corridor": corridor_polygon(lay),
            "rooms": room_docs,
            "parking_wall": [[0.0, -hw], [0.0, hw]],
            "object_room": names[target],
        },
    }
    return doc, c


def _closed(poly: np.ndarray) -> np.ndarray:
    p = np.asarray(poly, dtype=float)
    return np.hstack([p, np.roll(p, -1, axis=0)])


def raster_document(
    vector: dict[str, Any], c: Clutter, rng: np.random.Generator, seed: int
) -> dict[str, Any]:
    """``vector`` drawn as an EMC heightmap sidecar (the picture in ``image`` as an array)."""
    doc, dx, dy = centre_on_origin(vector, _all_segments(vector))
    fine = bool(rng.random() < FINE_SHARE)
    style = COURSE_STYLE if not fine else RasterStyle(
        resolution=0.0125, wall_px=(1, 4), antialias=0.3, jagged=0.03, notches=80,
        stubs=40, stray_pixels=120, stray_pieces=6,
    )  # fmt: skip
    segs = _all_segments(doc)
    shift = np.array([dx, dy])
    frame = frame_for(segs, style.resolution)
    filled = [b + shift for b in c.cabinets] + [
        np.vstack([s[:, 0:2]]) + shift for _, s, f in c.obstacles if f
    ]
    ann = doc["annotations"]
    inside = mask_of_polygon(frame, np.asarray(ann["corridor"]), grow=0.1)
    for r in ann["rooms"]:
        inside |= mask_of_polygon(frame, np.asarray(r["polygon"]), grow=0.1)
    keep = disc_mask(frame, doc["start"]["x"], doc["start"]["y"], START_KEEP_M)
    openings = np.zeros_like(keep)
    for r in ann["rooms"]:
        for d in r["doors"]:
            a, b = np.asarray(d, dtype=float)
            u = (b - a) / max(float(np.hypot(*(b - a))), 1e-9)
            a2, b2 = a + JAMB_ROUGH_M * u, b - JAMB_ROUGH_M * u
            n = np.array([-u[1], u[0]]) * DOOR_KEEP_DEPTH_M
            openings |= mask_of_polygon(frame, np.array([a2 - n, b2 - n, b2 + n, a2 + n]))
    image, frame = rasterize(
        segs, filled, rng, style, inside=inside, keep_free=keep | openings, frame=frame
    )
    # a thick wall drawn to a jamb reaches past it by half its thickness: the opening is
    # where the drawing says it is (up to a pixel or two of roughness at the jamb)
    image[openings] = FREE
    out = {k: v for k, v in doc.items() if k != "walls"}
    out["name"] = f"hospital-course-seed{seed}"
    out["description"] = vector["description"].replace(
        "Course-style hospital", "Course-style hospital drawn as an EMC heightmap"
    )
    out["image"] = image
    out["resolution"] = style.resolution
    out["origin"] = "emc"
    return out


def _all_segments(doc: dict[str, Any]) -> np.ndarray:
    rows = []
    for line in doc["walls"]:
        p = np.asarray(line, dtype=float)
        rows.append(np.hstack([p[:-1], p[1:]]))
    return np.vstack(rows)


def draw_course_hospital(
    rng: np.random.Generator, seed: int
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """(vector document, raster document or None) of the course-style hospital of ``seed``."""
    from pico_bt.missions.hospital.course_rules import check_course_hospital

    problems: list[str] = []
    for _ in range(DRAW_ATTEMPTS):
        # a layout that breaks a rule is drawn again from the same generator: the seed
        # still repeats the map; the caller checks the result once more before writing it
        try:
            vector, c = vector_document(rng, seed)
        except MapGenerationError as exc:
            problems = [str(exc)]
            continue
        problems = check_course_hospital(vector)
        if problems:
            continue
        if rng.random() >= RASTER_SHARE:
            return vector, None
        raster = raster_document(vector, c, rng, seed)
        problems = check_course_hospital(raster)
        if not problems:
            return vector, raster
    raise MapGenerationError(
        f"hospital (course) seed {seed}: no map in {DRAW_ATTEMPTS} draws; last: "
        + "; ".join(problems)
    )
