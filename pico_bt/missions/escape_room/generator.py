"""Random escape rooms that follow the EMC 2018 challenge rules (``specs/mission.md``).

A rectangle (optionally with its corners perturbed so each wall is up to about 2 degrees
off), one exit corridor perpendicular to a random wall, open at its far end, and a finish
line more than 3 m into it. ``check_escape_room`` re-derives the rules from the geometry.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.worlds.generation import MapGenerationError
from pico_bt.worlds.layout_checks import (
    ANGLE_TOL_RAD,
    JAMB_WALL_M,
    OPENING_WIDTH_RULE_M,
    check_enclosed,
    check_openings,
    cross,
    dist_to_segs,
    double_walls,
    interior_angles,
    loop_segs,
    on_walls,
    polyline_segs,
    round_to,
    samples,
    side_lengths,
    wall_segs,
)
from pico_bt.worlds.maps import point_in_polygon

# --- the challenge rules (specs/mission.md); check_escape_room enforces these -----------------
ESCAPE_SIDE_RULE_M = (3.0, 6.0)
FINISH_DEPTH_MIN_M = 3.0  # the finish line is more than this far into the corridor
CORRIDOR_BEYOND_FINISH_M = (0.5, 1.0)  # corridor length past the finish line
CROOKED_MAX_RAD = math.radians(2.0)  # how far an escape-room wall may be off true
ESCAPE_START_CLEARANCE_M = 0.5  # escape room: start this far from every wall

# --- the drawing ------------------------------------------------------------------------------
# Escape-room drawing ranges, metres.
ESCAPE_SIDE_DRAWN_M = (3.3, 5.7)  # inside the rule with room for the crooked corners
EXIT_WIDTH_DRAWN_M = (0.6, 1.5)  # the rules allow 0.5 m; see DOOR_WIDTH_MM
CROOKED_SHARE = 0.4  # share of escape rooms with slightly crooked walls
CROOKED_CORNER_SHIFT = 0.0165  # corner shift per metre of the shortest side: atan(2 * s) < 2 deg
CROOKED_CORRIDOR_RAD = math.radians(1.0)  # corridor walls off the wall's normal, at most
FINISH_DEPTH_DRAWN_M = (3.1, 4.0)
BEYOND_FINISH_DRAWN_M = (0.55, 0.95)
START_ATTEMPTS = 1000


def _rot(v: FloatArray, a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _pt(p: FloatArray) -> list[float]:
    return [round_to(p[0], 4), round_to(p[1], 4)]


def _compass(v: FloatArray) -> str:
    k = round(math.atan2(float(v[1]), float(v[0])) / (math.pi / 2)) % 4
    return ("east", "north", "west", "south")[k]


def draw_escape_room(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    a = round(float(rng.uniform(*ESCAPE_SIDE_DRAWN_M)), 2)
    b = round(float(rng.uniform(*ESCAPE_SIDE_DRAWN_M)), 2)
    crooked = bool(rng.random() < CROOKED_SHARE)
    corners = np.array([[0.0, 0.0], [a, 0.0], [a, b], [0.0, b]])  # counter-clockwise
    if crooked:
        corners += rng.uniform(-1.0, 1.0, (4, 2)) * CROOKED_CORNER_SHIFT * min(a, b)
    corners = np.round(corners, 4)

    k = int(rng.integers(4))  # the exit is in the wall from corner k to corner k + 1
    p, q = corners[k], corners[(k + 1) % 4]
    ell = float(np.linalg.norm(q - p))
    u = (q - p) / ell
    out = np.array([u[1], -u[0]])  # outward normal of a counter-clockwise polygon's edge
    width = round(float(rng.uniform(*EXIT_WIDTH_DRAWN_M)), 2)
    t = float(rng.uniform(JAMB_WALL_M + 0.01, ell - JAMB_WALL_M - 0.01 - width))
    g1 = np.array(_pt(p + u * t))
    g2 = np.array(_pt(p + u * (t + width)))

    finish = round(float(rng.uniform(*FINISH_DEPTH_DRAWN_M)), 2)
    length = finish + float(rng.uniform(*BEYOND_FINISH_DRAWN_M))
    d1 = d2 = out
    if crooked:
        a1, a2 = rng.uniform(-CROOKED_CORRIDOR_RAD, CROOKED_CORRIDOR_RAD, 2)
        d1, d2 = _rot(out, float(a1)), _rot(out, float(a2))
        far_width = float(np.linalg.norm((g2 + length * d2) - (g1 + length * d1)))
        if not (EXIT_WIDTH_DRAWN_M[0] <= far_width <= OPENING_WIDTH_RULE_M[1]):
            d2 = d1
    f1, f2 = g1 + finish * d1, g2 + finish * d2
    e1, e2 = g1 + length * d1, g2 + length * d2

    room = [_pt(corners[(k + i) % 4]) for i in range(4)]  # starts at p, counter-clockwise
    walls = [
        [_pt(g2), room[1], room[2], room[3], room[0], _pt(g1)],
        [_pt(g1), _pt(e1)],
        [_pt(g2), _pt(e2)],
    ]
    segs = np.vstack([polyline_segs(w) for w in walls])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    for _ in range(START_ATTEMPTS):
        s = rng.uniform(lo + ESCAPE_START_CLEARANCE_M, hi - ESCAPE_START_CLEARANCE_M)
        s = np.round(s, 3) + 0.0
        if point_in_polygon(s, np.asarray(room)) and dist_to_segs(s[None, :], segs).min() >= (
            ESCAPE_START_CLEARANCE_M + 0.01
        ):
            break
    else:
        raise MapGenerationError("no start pose in the escape room")
    yaw = round_to(rng.uniform(-math.pi, math.pi), 4)

    look = "slightly crooked walls" if crooked else "straight walls"
    description = (
        f"Generated escape room (seed {seed}): a {a:.2f} x {b:.2f} m room with {look} and a "
        f"{width:.2f} m exit corridor in its {_compass(out)} wall; the finish line is "
        f"{finish:.2f} m into the corridor."
    )
    return {
        "name": f"escape-room-seed{seed}",
        "description": description,
        "mission": "escape_room",
        "start": {"x": float(s[0]), "y": float(s[1]), "yaw": yaw},
        "walls": walls,
        "annotations": {
            "corridor": [_pt(g1), _pt(e1), _pt(e2), _pt(g2)],
            "rooms": [{"name": "room", "polygon": room, "doors": [[_pt(g1), _pt(g2)]]}],
            "finish_line": [_pt(f1), _pt(f2)],
        },
    }


def finish_depth(doc: dict[str, Any]) -> float:
    """How far the finish line's centre is from the exit's line, m."""
    ann = doc["annotations"]
    g = np.asarray(ann["rooms"][0]["doors"][0], dtype=float)
    f = np.asarray(ann["finish_line"], dtype=float).mean(axis=0)
    u = (g[1] - g[0]) / np.linalg.norm(g[1] - g[0])
    return abs(cross(u, f - g[0]))


def check_escape_room(doc: dict[str, Any]) -> list[str]:
    problems: list[str] = []
    walls = wall_segs(doc)
    ann = doc["annotations"]
    problems += double_walls(walls)
    if len(ann["rooms"]) != 1 or len(ann["rooms"][0]["doors"]) != 1:
        return problems + ["an escape room has one room with exactly one exit"]
    room = ann["rooms"][0]
    poly = np.asarray(room["polygon"], dtype=float)

    # the room: a rectangle 3-6 m per side, walls at most ~2 deg off true
    if len(poly) != 4:
        problems.append("the room is not a quadrilateral")
    sides = side_lengths(poly)
    lo, hi = ESCAPE_SIDE_RULE_M
    if sides.min() < lo - 1e-6 or sides.max() > hi + 1e-6:
        problems.append(f"room sides {np.round(sides, 3).tolist()} m, outside {lo}-{hi} m")
    bend = float(np.abs(interior_angles(poly) - math.pi / 2).max())
    if bend > 2 * CROOKED_MAX_RAD + ANGLE_TOL_RAD:
        problems.append(f"a room corner is {math.degrees(bend):.1f} deg off square")

    # the exit: one opening in one wall, 0.3 m from the corners
    exit_ = np.asarray(room["doors"][0], dtype=float)
    g1, g2 = exit_[0], exit_[1]
    edges = loop_segs(poly)
    host = [
        k for k, e in enumerate(edges) if on_walls(exit_, e[None, :]).all()
    ]  # the wall holding the exit
    if len(host) != 1:
        return problems + ["the exit does not lie in one wall of the room"]
    k = host[0]
    corner = float(dist_to_segs(poly, exit_.reshape(1, 4)).min())
    if corner < JAMB_WALL_M - 1e-6:
        problems.append(f"the exit is {corner:.3f} m from a room corner, less than {JAMB_WALL_M} m")
    problems += check_openings([exit_], walls, "the exit")
    problems += check_enclosed(poly, exit_.reshape(1, 4), walls, "the room")

    # the corridor: from the exit's ends, perpendicular to the wall, walled, open at its far end
    cor = np.asarray(ann["corridor"], dtype=float)
    if len(cor) != 4 or not (np.allclose(cor[0], g1) and np.allclose(cor[3], g2)):
        return problems + ["the corridor polygon must be [exit start, far, far, exit end]"]
    e = edges[k]
    wall_dir = (e[2:4] - e[0:2]) / np.linalg.norm(e[2:4] - e[0:2])
    out = np.array([wall_dir[1], -wall_dir[0]])
    if float((cor[1] - cor[0]) @ out) < 0:  # polygon given clockwise
        out = -out
    for a, b in ((cor[0], cor[1]), (cor[3], cor[2])):
        along = (b - a) / np.linalg.norm(b - a)
        off = math.acos(float(np.clip(along @ out, -1.0, 1.0)))
        if off > CROOKED_MAX_RAD + ANGLE_TOL_RAD:
            problems.append(f"a corridor wall is {math.degrees(off):.1f} deg off perpendicular")
        if not on_walls(samples(a, b), walls).all():
            problems.append(f"the corridor side {np.round([a, b], 3).tolist()} is not all wall")
    far = samples(cor[1], cor[2], trim=0.02)
    if on_walls(far, walls).any() or float(dist_to_segs(far, walls).min()) < 0.01:
        problems.append("the corridor is not open at its far end")
    for a, b in ((cor[1], cor[2]), (cor[0], cor[3])):
        w = float(np.linalg.norm(b - a))
        if not OPENING_WIDTH_RULE_M[0] - 1e-6 <= w <= OPENING_WIDTH_RULE_M[1] + 1e-6:
            problems.append(f"the corridor is {w:.3f} m wide somewhere, outside 0.5-1.5 m")

    # the finish line: across the corridor, more than 3 m in, 0.5-1 m before its end
    fl = np.asarray(ann["finish_line"], dtype=float)
    sides_segs = np.asarray([[*cor[0], *cor[1]], [*cor[3], *cor[2]]])
    if not (on_walls(fl[0:1], sides_segs[0:1]).all() and on_walls(fl[1:2], sides_segs[1:2]).all()):
        problems.append("the finish line does not run from one corridor wall to the other")
    depth = finish_depth(doc)
    if depth <= FINISH_DEPTH_MIN_M:
        problems.append(f"the finish line is {depth:.3f} m into the corridor, not more than 3 m")
    for a, b, f in ((cor[0], cor[1], fl[0]), (cor[3], cor[2], fl[1])):
        beyond = float(np.linalg.norm(b - a) - np.linalg.norm(f - a))
        blo, bhi = CORRIDOR_BEYOND_FINISH_M
        if not blo - 1e-3 <= beyond <= bhi + 1e-3:
            problems.append(
                f"the corridor runs {beyond:.3f} m past the finish line, not {blo}-{bhi} m"
            )

    # the start: inside the room, 0.5 m from every wall
    s = doc["start"]
    sp = np.array([s["x"], s["y"]], dtype=float)
    if not point_in_polygon(sp, poly):
        problems.append("the start is not inside the room")
    clearance = float(dist_to_segs(sp[None, :], walls).min())
    if clearance < ESCAPE_START_CLEARANCE_M - 1e-6:
        problems.append(f"the start is {clearance:.3f} m from a wall, less than 0.5 m")
    return problems


def summarize_escape_room(doc: dict[str, Any]) -> str:
    """One line about a generated escape room: its size, the exit and the finish line."""
    ann = doc.get("annotations", {})
    room = ann["rooms"][0]
    (a, b) = room["doors"][0]
    sides = side_lengths(np.asarray(room["polygon"], dtype=float))
    return (
        f"escape room {sides[0]:.2f} x {sides[1]:.2f} m, exit "
        f"{math.dist(a, b):.2f} m wide, finish line {finish_depth(doc):.2f} m into the corridor"
    )
